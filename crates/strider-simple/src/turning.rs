//! Turning (thesis §4.2.6): heading change by foot placement.
//!
//! # Model
//! The point walker ([`crate::walker`]) has no orientation: its heading is only the frame the
//! swing angles are read in. [`TurningWalker`] adds a yaw input: `u = (u1, u2, psi)` places the
//! swing foot at the angles `(u1, u2)` read in the stance frame turned by `psi` about `+z`
//! (`psi > 0` counter-clockwise in the stance-left frame), and the next step is expressed in
//! that turned frame (then mirrored, as always). The guard does not change (a yaw keeps
//! heights); the impact uses the turned new-leg vector `R_z(psi) e_new`, so the push-off still
//! balances the energy exactly and the cycles keep their families. In the world a yaw `psi`
//! turns the heading by `+psi` after a left stance and by `-psi` after a right one
//! ([`crate::World::advance`]): a walker turning left commands `+psi, -psi, +psi, ...` in its
//! own (mirrored) frames.
//!
//! # Walking a circle
//! A constant world turn `psi` per step is periodic only every two steps (the inner and the
//! outer leg alternate), so a circle gait is a fixed point of the two-step map
//! `T(x) = S(S(x, (u1, u2, psi)), (u1, u2, -psi))`: [`circle_gait`] finds it by continuation
//! in `psi` from the straight cycle, Newton with `A_T = A_2 A_1`. Every circle gait turns the
//! heading by `2 psi` per two steps; the same-side footprints lie on a circle whose centre is
//! the fixed point of that rotation.

use nalgebra::SMatrix;
use strider_hybrid::{
    eigenvalues, fixed_point_by, Direction, EventValues, HybridModel, Impact, Linearization, Real,
    StrideOptions,
};

use crate::cycle::{nontrivial_eigenvalue, CycleOptions};
use crate::error::{check, SimpleError};
use crate::model::{midstance_of, ImpactEnergy, Walker};
use crate::walk::World;
use crate::walker::{SimpleFall, SimpleWalker};
use crate::{describe_fall, find_cycle, SpeedSpec};

/// The point walker with a yaw input. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurningWalker {
    /// The walker.
    pub walker: SimpleWalker,
}

impl TurningWalker {
    fn placement<T: Copy>(u: &[T; 3]) -> [T; 2] {
        [u[0], u[1]]
    }
}

impl HybridModel<4, 3> for TurningWalker {
    type Fall = SimpleFall;
    fn flow<T: Real>(&self, x: &[T; 4], u: &[T; 3]) -> [T; 4] {
        self.walker.flow(x, &Self::placement(u))
    }
    fn guard<T: Real>(&self, x: &[T; 4], u: &[T; 3]) -> T {
        self.walker.guard(x, &Self::placement(u))
    }
    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }
    fn reset<T: Real>(&self, x: &[T; 4], u: &[T; 3]) -> [T; 4] {
        self.walker
            .impact_turned(x, &Self::placement(u), Some(u[2].sin_cos()))
            .x_plus
    }
    fn check_impact(&self, x: &[f64; 4], u: &[f64; 3]) -> Result<(), SimpleFall> {
        let d = self
            .walker
            .impact_turned(x, &Self::placement(u), Some(u[2].sin_cos()));
        if d.l_dot_plus >= 0.0 || d.l_dot_minus < 0.0 {
            return Err(SimpleFall::ImpactPull);
        }
        Ok(())
    }
    fn fall_event_count(&self) -> usize {
        self.walker.fall_event_count()
    }
    fn fall_events(&self, x: &[f64; 4], u: &[f64; 3], out: &mut [f64]) {
        self.walker.fall_events(x, &Self::placement(u), out)
    }
    fn event_values(&self, x: &[f64; 4], fx: &[f64; 4], u: &[f64; 3]) -> EventValues {
        self.walker.event_values(x, fx, &Self::placement(u))
    }
    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        self.walker.fall_event(i)
    }
}

impl Walker<4, 3> for TurningWalker {
    fn model_name(&self) -> &'static str {
        "turning"
    }
    fn state_names(&self) -> [&'static str; 4] {
        self.walker.state_names()
    }
    fn input_names(&self) -> [&'static str; 3] {
        [
            "u1 (swing phi_hip, rad)",
            "u2 (swing phi_splay, rad)",
            "yaw of the new stance frame (rad)",
        ]
    }
    fn point_params(&self) -> &SimpleWalker {
        &self.walker
    }
    fn point_params_mut(&mut self) -> &mut SimpleWalker {
        &mut self.walker
    }
    fn validated(self) -> Result<Self, SimpleError> {
        Ok(TurningWalker {
            walker: self.walker.validated()?,
        })
    }
    fn energy<T: Real>(&self, x: &[T; 4], u: &[T; 3]) -> T {
        Walker::energy(&self.walker, x, &Self::placement(u))
    }
    fn has_family(&self) -> bool {
        self.walker.has_family()
    }
    fn impact_energy(&self, x_minus: &[f64; 4], u: &[f64; 3]) -> ImpactEnergy {
        let d = self
            .walker
            .impact_turned(x_minus, &Self::placement(u), Some(u[2].sin_cos()));
        let m = self.walker.mass;
        ImpactEnergy {
            pushoff_rate: d.l_dot_minus,
            energy_added: 0.5 * m * d.l_dot_minus * d.l_dot_minus,
            energy_lost: 0.5 * m * d.l_dot_plus * d.l_dot_plus,
        }
    }
    fn leg_force(&self, x: &[f64; 4], _u: &[f64; 3]) -> f64 {
        self.walker.leg_force(x)
    }
    fn hip_position(&self, x: &[f64; 4]) -> [f64; 3] {
        self.walker.hip_position(x)
    }
    fn next_foot(&self, x_minus: &[f64; 4], u: &[f64; 3]) -> [f64; 3] {
        let p = self.walker.hip_position(x_minus);
        let l = self.walker.leg_length;
        let e = [u[1].cos() * u[0].sin(), u[1].sin(), u[1].cos() * u[0].cos()];
        let (sy, cy) = u[2].sin_cos();
        let e = [cy * e[0] - sy * e[1], sy * e[0] + cy * e[1], e[2]];
        std::array::from_fn(|i| p[i] - l * e[i])
    }
    fn yaw(&self, u: &[f64; 3]) -> f64 {
        u[2]
    }
    fn push(&self, x: &[f64; 4], u: &[f64; 3], dv: f64) -> [f64; 4] {
        Walker::push(&self.walker, x, &Self::placement(u), dv)
    }
    fn input(&self, placement: [f64; 2], yaw: f64) -> [f64; 3] {
        [placement[0], placement[1], yaw]
    }
    fn homotopy(&self, _t: f64) -> Self {
        *self
    }
    fn lift(&self, _x_minus: &[f64; 4], x_plus: &[f64; 4], _u: &[f64; 3]) -> [f64; 4] {
        *x_plus
    }
    fn cycle_unknowns(&self) -> [bool; 4] {
        self.walker.cycle_unknowns()
    }
}

/// A gait walking a circle: a fixed point of the two-step map (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CircleGait {
    /// World turn per step (rad, > 0 left).
    pub yaw_per_step: f64,
    /// The placement both steps use.
    pub placement: [f64; 2],
    /// The state at the start of the left-stance step (the inner leg for a left turn).
    pub x_star: [f64; 4],
    /// The state at the start of the right-stance step.
    pub x_mid: [f64; 4],
    /// Durations of the two steps (s).
    pub step_times: [f64; 2],
    /// Radius (m) of the circle through the left footprints and of the one through the right.
    pub foot_radii: [f64; 2],
    /// Mean speed along the circle (m/s): the hip's arc per two steps over their time.
    pub speed: f64,
    /// `phi_splay_dot` at the two mid-stances (rad/s).
    pub midstance_splay_rates: [f64; 2],
    /// Eigenvalues of the two-step map's `A`, `(re, im)`, by decreasing modulus.
    #[serde(skip)]
    pub eig: [(f64, f64); 4],
    /// The eigenvalue that decides stability over two steps (as [`nontrivial_eigenvalue`]).
    pub lambda: (f64, f64),
    /// `max |T(x*) - x*|`.
    pub residual: f64,
}

fn two_step(
    w: &TurningWalker,
    x: &[f64; 4],
    u: [f64; 2],
    yaw: f64,
    opts: &StrideOptions,
) -> Result<(Impact<4>, Impact<4>), strider_hybrid::Fall<4, SimpleFall>> {
    let a = w.step(x, &[u[0], u[1], yaw], opts)?;
    let b = w.step(&a.x_plus, &[u[0], u[1], -yaw], opts)?;
    Ok((a, b))
}

/// The circle gait turning `yaw` (rad, |yaw| < 0.5) per step with placement `u` on the member of
/// the family whose left step starts at `phi_hip_dot = hd`, by continuation in the yaw from
/// the straight cycle.
pub fn circle_gait(
    walker: &SimpleWalker,
    u: [f64; 2],
    yaw: f64,
    hd: f64,
    opts: &CycleOptions,
) -> Result<CircleGait, SimpleError> {
    check(
        "yaw per step",
        yaw,
        |v| v != 0.0 && v.abs() < 0.5,
        "0 < |yaw| < 0.5 rad per step (0 is the straight cycle)",
    )?;
    let straight = find_cycle(walker, u, SpeedSpec::HipRate(hd), opts)?;
    let w = TurningWalker { walker: *walker };
    let so = opts.stride;
    let unknowns = walker.cycle_unknowns();
    let solve = |x0: &[f64; 4], psi: f64| {
        fixed_point_by(
            |x| two_step(&w, x, u, psi, &so).map(|(_, b)| b.x_plus),
            |x| {
                let l1 = w.step_linearized(x, &[u[0], u[1], psi], &so)?;
                let l2 = w.step_linearized(&l1.impact.x_plus, &[u[0], u[1], -psi], &so)?;
                // The yaw enters the second step with the opposite sign.
                let flip =
                    SMatrix::<f64, 3, 3>::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
                Ok(Linearization {
                    impact: l2.impact,
                    a: l2.a * l1.a,
                    b: l2.a * l1.b + l2.b * flip,
                    dt_dx0: l1.dt_dx0,
                    dt_du: l1.dt_du,
                    phi: l1.phi,
                })
            },
            x0,
            &unknowns,
            &opts.newton,
        )
    };
    let (mut psi, mut dpsi) = (0.0_f64, yaw / 4.0);
    let mut x = straight.x_star;
    let mut fp = None;
    while psi != yaw {
        let next = if (yaw - psi).abs() <= dpsi.abs() {
            yaw
        } else {
            psi + dpsi
        };
        match solve(&x, next) {
            Ok(f) => {
                x = f.x;
                psi = next;
                fp = Some(f);
            }
            Err(e) => {
                dpsi *= 0.5;
                if dpsi.abs() < yaw.abs() / 256.0 {
                    return Err(SimpleError::NoCycle(format!(
                        "the circle gait stops at {psi:.4} rad per step of the {yaw:.4} asked: {e:?}"
                    )));
                }
            }
        }
    }
    let fp = match fp {
        Some(f) => f,
        None => solve(&x, yaw).map_err(|e| SimpleError::NoCycle(format!("{e:?}")))?,
    };
    summarize(&w, u, yaw, fp.x, fp.residual, &fp.linearization.a, opts)
}

fn summarize(
    w: &TurningWalker,
    u: [f64; 2],
    yaw: f64,
    x: [f64; 4],
    residual: f64,
    a: &SMatrix<f64, 4, 4>,
    opts: &CycleOptions,
) -> Result<CircleGait, SimpleError> {
    let so = opts.stride;
    let fall =
        |f: strider_hybrid::Fall<4, SimpleFall>| SimpleError::NoCycle(describe_fall(&f.cause));
    // Three steps on the world: the left footprints k = 0, 2 and the right one k = 1.
    let mut world = World::default();
    let mut feet = Vec::new();
    let mut xs = x;
    let mut times = [0.0; 2];
    let mut hips = Vec::new();
    #[allow(clippy::needless_range_loop)] // k is the step's index, not only an index
    for k in 0..3 {
        let uk = [u[0], u[1], if k % 2 == 0 { yaw } else { -yaw }];
        feet.push(world.stance_foot);
        hips.push(world.hip(w, &midstance_of(w, &xs, &uk, &so).map_err(fall)?.1));
        let imp = w.step(&xs, &uk, &so).map_err(fall)?;
        if k < 2 {
            times[k] = imp.t;
        }
        world.advance(w, &imp.x_minus, &uk);
        xs = imp.x_plus;
    }
    let x_mid = w.step(&x, &[u[0], u[1], yaw], &so).map_err(fall)?.x_plus;
    // The centre c of the rotation by 2 yaw taking footprint 0 to footprint 2:
    // (I - R) c = p2 - R p0.
    let (s2, c2) = (2.0 * yaw).sin_cos();
    let (p0, p2) = (feet[0], feet[2]);
    let rp0 = [c2 * p0[0] - s2 * p0[1], s2 * p0[0] + c2 * p0[1]];
    let rhs = [p2[0] - rp0[0], p2[1] - rp0[1]];
    let m = [[1.0 - c2, s2], [-s2, 1.0 - c2]];
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let centre = [
        (rhs[0] * m[1][1] - rhs[1] * m[0][1]) / det,
        (m[0][0] * rhs[1] - m[1][0] * rhs[0]) / det,
    ];
    let dist = |p: [f64; 3]| (p[0] - centre[0]).hypot(p[1] - centre[1]);
    let r_hip = 0.5 * (dist(hips[0]) + dist(hips[1]));
    let ev = eigenvalues(a);
    let eig: [(f64, f64); 4] = std::array::from_fn(|i| ev[i]);
    let mid = |x: &[f64; 4], psi: f64| {
        midstance_of(w, x, &[u[0], u[1], psi], &so)
            .map(|m| m.1[3])
            .unwrap_or(f64::NAN)
    };
    Ok(CircleGait {
        yaw_per_step: yaw,
        placement: u,
        x_star: x,
        x_mid,
        step_times: times,
        foot_radii: [dist(feet[0]), dist(feet[1])],
        speed: r_hip * 2.0 * yaw.abs() / (times[0] + times[1]),
        midstance_splay_rates: [mid(&x, yaw), mid(&x_mid, -yaw)],
        eig,
        lambda: nontrivial_eigenvalue(&eig),
        residual,
    })
}
