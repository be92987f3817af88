//! Larger feet (thesis §4.2.2): curved feet that roll on the floor without slipping, with
//! radius `r_x` in the sagittal plane and `r_y` in the lateral plane, instead of point feet.
//!
//! # Model (conventions of [`crate::walker`]; layout of [`crate::model`])
//! - Hip point mass `m`; each massless leg carries a rigid foot whose sole is a torus: the
//!   circle of radius `r_x - r_y` in the leg's own x-z plane swept by a tube of radius `r_y`.
//!   At its lowest point the sole has curvature radius `r_x` fore-aft and `r_y` sideways,
//!   the bottom of the thesis biped's ellipsoid foot to second order (semi-axes 0.15, 0.075,
//!   0.05 m give `a^2/c = 0.45` m and `b^2/c = 0.11` m: [`ArcFeet::thesis_biped`]). `l` is the
//!   distance from the hip to the sole's lowest point with the leg vertical.
//! - The leg's orientation is `R = R_y(h) R_x(s)` (the point walker's `p = l R e_z`), so its
//!   angular velocity is `omega = h_dot e_y + s_dot (cos h, 0, -sin h)`. With `rho(h, s)` the
//!   vector from the contact point to the hip,
//!   `rho = (l - r_x) e + (r_x - r_y) (cos th e - sin th f) + r_y e_z`, `f = R e_x`,
//!   `(sin th, cos th) = (sin h, cos s cos h) / sqrt(sin^2 h + cos^2 s cos^2 h)`, the hip height
//!   is `rho_z = (l - r_x) cos s cos h + (r_x - r_y) sqrt(sin^2 h + cos^2 s cos^2 h) + r_y`.
//! - Rolling without slip: the sole point in contact is at rest, so `v_hip = omega x rho =
//!   G q_dot` (`G = [e_y x rho, f x rho]`). The constraint is not integrable (a rolling
//!   sphere's contact path depends on the path of the angles), so the contact's travel
//!   `(c_x, c_y)` since the step's start is integrated as two more states:
//!   `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot, c_x, c_y)`, `c_dot = v_hip -
//!   d rho/dt` (m, stance-left frame). Input `u = (u1, u2)`.
//! - Stance equations: d'Alembert with the rolling-consistent virtual displacements,
//!   `m G^T (G q_ddot + c + g e_z) = 0`, `c = (d omega/dt at q_ddot = 0) x rho + omega x
//!   rho_dot`. The contact force does no work and the constraint is time independent, so
//!   the energy `1/2 m |v_hip|^2 + m g rho_z` is conserved.
//! - Impact: the point walker's, with the leg unit vectors replaced by the contact-to-hip
//!   directions `rho_hat` of the old and the new leg (the massless leg and foot pass a force
//!   along that line): push-off along `rho_hat_old`, the heel strike removes the velocity
//!   along `rho_hat_new`, `l_dot- = -b / (1 + a)` balances the energy, and the new rates solve
//!   `G(u)^T G(u) q_dot+ = G(u)^T v+` (mirrored). The guard is the swing sole's lowest point,
//!   `rho_z(h, s) - rho_z(u1, u2)`.
//! - Limit: `r_x, r_y -> 0` gives `rho = l e`, `G = l [e_h, e_s]`: today's walker exactly.

use strider_hybrid::{Direction, HybridModel, Real};

use crate::error::{check, SimpleError};
use crate::kin::{
    accelerations, add, cross, dot, ground_force, mirror, scale, solve_spd, sub, PointMass, V3,
};
use crate::model::{ImpactEnergy, Walker};
use crate::walker::{PushOff, SimpleFall, SimpleWalker};

/// The very simple walker on rolling torus feet. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ArcFeet {
    /// The parameters it shares with the point walker (leg length `l` (m; for rolling feet
    /// hip to the lowest sole point with the leg vertical), gravity `g` (m/s^2), hip mass `m`
    /// (kg), push-off, friction, floor offset): the point walker it reduces to.
    #[serde(flatten)]
    pub point: SimpleWalker,
    /// Sole radius in the sagittal plane `r_x` (m), `r_y <= r_x < l`.
    pub radius_x: f64,
    /// Sole radius in the lateral plane `r_y` (m), `0 <= r_y <= r_x`.
    pub radius_y: f64,
}

impl Default for ArcFeet {
    fn default() -> Self {
        ArcFeet::thesis_biped()
    }
}

/// The contact-to-hip vector, its partial derivatives and the leg's angular-velocity axes.
struct Geometry<T> {
    rho: V3<T>,
    rho_h: V3<T>,
    rho_s: V3<T>,
    /// `f = R e_x`, the splay axis, and its derivative in `h`.
    f: V3<T>,
    f_h: V3<T>,
}

impl ArcFeet {
    /// The thesis biped's ellipsoid feet (semi-axes 0.15, 0.075, 0.05 m) at their lowest
    /// point: `r_x = 0.15^2 / 0.05 = 0.45` m, `r_y = 0.075^2 / 0.05 = 0.1125` m (the 0.11 m of
    /// the issue), on the default 1 m leg.
    pub fn thesis_biped() -> Self {
        ArcFeet {
            point: SimpleWalker::default(),
            radius_x: 0.15 * 0.15 / 0.05,
            radius_y: 0.075 * 0.075 / 0.05,
        }
    }

    fn geometry<T: Real>(&self, h: T, s: T) -> Geometry<T> {
        let (l, rx, ry) = (self.point.leg_length, self.radius_x, self.radius_y);
        let rt = rx - ry;
        let (sh, ch) = h.sin_cos();
        let (ss, cs) = s.sin_cos();
        let z = T::cst(0.0);
        let e = [cs * sh, -ss, cs * ch];
        let e_h = [cs * ch, z, -(cs * sh)];
        let e_s = [-(ss * sh), -cs, -(ss * ch)];
        let f = [ch, z, -sh];
        let f_h = [-sh, z, -ch];
        let w = (sh * sh + cs * cs * ch * ch).sqrt();
        let w_h = sh * ch * ss * ss / w;
        let w_s = -(cs * ss * ch * ch) / w;
        let cth = cs * ch / w;
        let sth = sh / w;
        let w2 = w * w;
        let cth_h = (-(cs * sh * w) - cs * ch * w_h) / w2;
        let cth_s = (-(ss * ch * w) - cs * ch * w_s) / w2;
        let sth_h = (ch * w - sh * w_h) / w2;
        let sth_s = -(sh * w_s) / w2;
        let ez = [z, z, T::cst(1.0)];
        let rho = add(
            &add(
                &scale(&e, T::cst(l - rx)),
                &scale(&sub(&scale(&e, cth), &scale(&f, sth)), T::cst(rt)),
            ),
            &scale(&ez, T::cst(ry)),
        );
        let rho_h = add(
            &scale(&e_h, T::cst(l - rx)),
            &scale(
                &add(
                    &sub(&scale(&e, cth_h), &scale(&f, sth_h)),
                    &sub(&scale(&e_h, cth), &scale(&f_h, sth)),
                ),
                T::cst(rt),
            ),
        );
        let rho_s = add(
            &scale(&e_s, T::cst(l - rx)),
            &scale(
                &add(
                    &sub(&scale(&e, cth_s), &scale(&f, sth_s)),
                    &scale(&e_s, cth),
                ),
                T::cst(rt),
            ),
        );
        Geometry {
            rho,
            rho_h,
            rho_s,
            f,
            f_h,
        }
    }

    /// Hip height above the lowest sole point for leg angles `(h, s)` (m).
    pub fn hip_height<T: Real>(&self, h: T, s: T) -> T {
        let (l, rx, ry) = (self.point.leg_length, self.radius_x, self.radius_y);
        let (sh, ch) = h.sin_cos();
        let cs = s.cos();
        cs * ch * (l - rx) + (sh * sh + cs * cs * ch * ch).sqrt() * (rx - ry) + ry
    }

    /// The rolling point mass: `G` and `c` at `x`.
    fn point_mass<T: Real>(&self, x: &[T; 6]) -> (PointMass<T>, Geometry<T>, V3<T>) {
        let (h, hd, s, sd) = (x[0], x[1], x[2], x[3]);
        let geo = self.geometry(h, s);
        let ey = [T::cst(0.0), T::cst(1.0), T::cst(0.0)];
        let g0 = cross(&ey, &geo.rho);
        let g1 = cross(&geo.f, &geo.rho);
        let omega = add(&scale(&ey, hd), &scale(&geo.f, sd));
        let rho_dot = add(&scale(&geo.rho_h, hd), &scale(&geo.rho_s, sd));
        let omega_dot_q = scale(&geo.f_h, hd * sd);
        let c = add(&cross(&omega_dot_q, &geo.rho), &cross(&omega, &rho_dot));
        (
            PointMass {
                m: self.point.mass,
                j: [g0, g1],
                c,
            },
            geo,
            rho_dot,
        )
    }

    /// The impact in detail (see the module docs).
    pub fn impact<T: Real>(&self, x: &[T; 6], u: &[T; 2]) -> crate::walker::ImpactDetail<T> {
        let (pm, geo, _) = self.point_mass(x);
        let v = add(&scale(&pm.j[0], x[1]), &scale(&pm.j[1], x[3]));
        let unit = |r: &V3<T>| scale(r, T::cst(1.0) / dot(r, r).sqrt());
        let e_old = unit(&geo.rho);
        let g_new = self.geometry(u[0], u[1]);
        let e_new = unit(&mirror(&g_new.rho));
        let a = dot(&e_old, &e_new);
        let b = dot(&v, &e_new);
        let l_dot_minus = match self.point.push_off {
            PushOff::Balanced => -b / (a + 1.0),
            PushOff::Rate(r) => T::cst(r),
            PushOff::Impulse(p) => T::cst(p / self.point.mass),
            PushOff::Scaled(k) => -b / (a + 1.0) * k,
        };
        let v_pre = add(&v, &scale(&e_old, l_dot_minus));
        let l_dot_plus = dot(&v_pre, &e_new);
        let w = mirror(&sub(&v_pre, &scale(&e_new, l_dot_plus)));
        // Rates of the new stance leg: G(u)^T G(u) q_dot = G(u)^T w.
        let ey = [T::cst(0.0), T::cst(1.0), T::cst(0.0)];
        let g0 = cross(&ey, &g_new.rho);
        let g1 = cross(&g_new.f, &g_new.rho);
        let q = solve_spd(
            &[
                [dot(&g0, &g0), dot(&g0, &g1)],
                [dot(&g0, &g1), dot(&g1, &g1)],
            ],
            &[dot(&g0, &w), dot(&g1, &w)],
        );
        crate::walker::ImpactDetail {
            l_dot_minus,
            l_dot_plus,
            x_plus: [u[0], q[0], u[1], q[1]],
        }
    }

    fn ground_reaction(&self, x: &[f64; 6]) -> [f64; 3] {
        let (pm, _, _) = self.point_mass(x);
        let qdd = accelerations(&[pm], self.point.gravity, [0.0, 0.0]);
        ground_force(&[pm], self.point.gravity, qdd)
    }
}

impl HybridModel<6, 2> for ArcFeet {
    type Fall = SimpleFall;

    fn flow<T: Real>(&self, x: &[T; 6], _u: &[T; 2]) -> [T; 6] {
        let (pm, _, rho_dot) = self.point_mass(x);
        let qdd = accelerations(&[pm], self.point.gravity, [T::cst(0.0), T::cst(0.0)]);
        let v = add(&scale(&pm.j[0], x[1]), &scale(&pm.j[1], x[3]));
        let c_dot = sub(&v, &rho_dot);
        [x[1], qdd[0], x[3], qdd[1], c_dot[0], c_dot[1]]
    }

    fn guard<T: Real>(&self, x: &[T; 6], u: &[T; 2]) -> T {
        self.hip_height(x[0], x[2]) - self.hip_height(u[0], u[1]) - self.point.floor_offset
    }

    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }

    fn reset<T: Real>(&self, x: &[T; 6], u: &[T; 2]) -> [T; 6] {
        let p = self.impact(x, u).x_plus;
        let z = T::cst(0.0);
        [p[0], p[1], p[2], p[3], z, z]
    }

    fn check_impact(&self, x: &[f64; 6], u: &[f64; 2]) -> Result<(), SimpleFall> {
        crate::walker::check_pull(&self.impact(x, u))
    }

    fn fall_event_count(&self) -> usize {
        crate::walker::fall_count(self.point.friction)
    }

    fn fall_events(&self, x: &[f64; 6], _u: &[f64; 2], out: &mut [f64]) {
        let wt = self.point.mass * self.point.gravity;
        crate::walker::contact_fall_values(
            x,
            self.ground_reaction(x),
            wt,
            self.point.friction,
            out,
        );
    }

    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        crate::walker::point_fall_event(i)
    }
}

impl Walker<6, 2> for ArcFeet {
    fn model_name(&self) -> &'static str {
        "arc-feet"
    }
    fn state_names(&self) -> [&'static str; 6] {
        crate::model::leg_states_then(&[
            "contact travel x since the step's start (m)",
            "contact travel y since the step's start (m)",
        ])
    }
    fn input_names(&self) -> [&'static str; 2] {
        crate::model::PLACEMENT_NAMES
    }
    fn point_params(&self) -> &SimpleWalker {
        &self.point
    }
    fn point_params_mut(&mut self) -> &mut SimpleWalker {
        &mut self.point
    }
    fn validated(self) -> Result<Self, SimpleError> {
        self.point_limit().validated()?;
        check(
            "lateral foot radius",
            self.radius_y,
            |v| v >= 0.0,
            "a finite radius >= 0 m",
        )?;
        check(
            "sagittal foot radius",
            self.radius_x,
            |v| v >= self.radius_y && v < self.point.leg_length,
            "a finite radius with r_y <= r_x < leg length (m)",
        )?;
        Ok(self)
    }
    fn energy<T: Real>(&self, x: &[T; 6], _u: &[T; 2]) -> T {
        let (pm, geo, _) = self.point_mass(x);
        let v = add(&scale(&pm.j[0], x[1]), &scale(&pm.j[1], x[3]));
        dot(&v, &v) * (0.5 * self.point.mass) + geo.rho[2] * (self.point.mass * self.point.gravity)
    }
    fn has_family(&self) -> bool {
        matches!(self.point.push_off, PushOff::Balanced)
    }
    fn impact_energy(&self, x_minus: &[f64; 6], u: &[f64; 2]) -> ImpactEnergy {
        let d = self.impact(x_minus, u);
        ImpactEnergy {
            pushoff_rate: d.l_dot_minus,
            energy_added: 0.5 * self.point.mass * d.l_dot_minus * d.l_dot_minus,
            energy_lost: 0.5 * self.point.mass * d.l_dot_plus * d.l_dot_plus,
        }
    }
    fn leg_force(&self, x: &[f64; 6], _u: &[f64; 2]) -> f64 {
        let rho = self.geometry(x[0], x[2]).rho;
        dot(&self.ground_reaction(x), &rho) / dot(&rho, &rho).sqrt()
    }
    fn hip_position(&self, x: &[f64; 6]) -> [f64; 3] {
        add(&[x[4], x[5], 0.0], &self.geometry(x[0], x[2]).rho)
    }
    fn next_foot(&self, x_minus: &[f64; 6], u: &[f64; 2]) -> [f64; 3] {
        sub(
            &self.hip_position(x_minus),
            &mirror(&self.geometry(u[0], u[1]).rho),
        )
    }
    fn push(&self, x: &[f64; 6], _u: &[f64; 2], dv: f64) -> [f64; 6] {
        // An impulse m dv e_y on the hip: G^T G dq_dot = G^T (dv e_y).
        let (pm, _, _) = self.point_mass(x);
        let [g0, g1] = pm.j;
        let dq = solve_spd(
            &[
                [dot(&g0, &g0), dot(&g0, &g1)],
                [dot(&g0, &g1), dot(&g1, &g1)],
            ],
            &[g0[1] * dv, g1[1] * dv],
        );
        let mut y = *x;
        y[1] += dq[0];
        y[3] += dq[1];
        y
    }
    fn input(&self, placement: [f64; 2], _yaw: f64) -> [f64; 2] {
        placement
    }
    fn homotopy(&self, t: f64) -> Self {
        ArcFeet {
            radius_x: self.radius_x * t,
            radius_y: self.radius_y * t,
            ..*self
        }
    }
    fn lift(&self, _x_minus: &[f64; 4], x_plus: &[f64; 4], _u: &[f64; 2]) -> [f64; 6] {
        [x_plus[0], x_plus[1], x_plus[2], x_plus[3], 0.0, 0.0]
    }
    fn cycle_unknowns(&self) -> [bool; 6] {
        [false, !self.has_family(), false, true, false, false]
    }
    fn cycle_extras(&self, x_star: &[f64; 6], u: &[f64; 2]) -> Vec<(String, f64)> {
        let rho = self.geometry(x_star[0], x_star[2]).rho;
        vec![
            ("sagittal foot radius r_x (m)".into(), self.radius_x),
            ("lateral foot radius r_y (m)".into(), self.radius_y),
            (
                "effective leg |rho| at the step's start (m)".into(),
                dot(&rho, &rho).sqrt(),
            ),
            (
                "hip height at impact (m)".into(),
                self.hip_height(u[0], u[1]),
            ),
        ]
    }
}
