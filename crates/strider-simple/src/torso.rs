//! An upper body (thesis §4.2.5): a torso on the hip, kept upright by a hip torque.
//!
//! # Model (conventions of [`crate::walker`]; layout of [`crate::model`])
//! - The point walker (hip mass `m`, massless legs of length `l`, point feet, the swing leg
//!   placed at `u` from the start of the step) with a rigid torso on the hip: mass `m_t`,
//!   centre of mass at height `d` above the hip along the torso's axis, isotropic inertia
//!   `m_t k^2` about its centre of mass (`k` the radius of gyration). The torso pitches
//!   (`theta_p`) and rolls (`theta_r`) with the legs' convention, `R_t = R_y(theta_p)
//!   R_x(theta_r)`, axis `n = (cos r sin p, -sin r, cos r cos p)`: `theta_p > 0` leans it
//!   forward, `theta_r > 0` toward the stance leg's splay side (`-y` in the stance-left
//!   frame); like the splay, the roll changes sign at every impact (mirror of `y`). No yaw.
//! - State `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot, theta_p, theta_p_dot,
//!   theta_r, theta_r_dot, E0)`, input `u = (u1, u2)`. `E0` is the energy the step started
//!   with (constant during a step, kept by the reset).
//! - **Hip torque**: a PD between the stance leg and the torso keeps the torso upright,
//!   `tau = -K_p theta - K_d theta_dot` on `(theta_p, theta_r)` and `-tau` on the stance leg's
//!   `(phi_hip, phi_splay)` (the swing leg is massless: it takes nothing). The gains scale with
//!   the torso's inertia about the hip, `K_p = I_h w^2`, `K_d = 2 zeta I_h w`,
//!   `I_h = m_t (k^2 + d^2)`, so the torso's own response does not depend on its mass and the
//!   torque vanishes with it.
//! - Stance equations: virtual work of the hip mass and the torso on `q = (h, s, p, r)`,
//!   `M(q) q_ddot = -m J_h^T (c_h + g e_z) - m_t J_c^T (c_c + g e_z) + [-tau; tau]`,
//!   `M = m J_h^T J_h + m_t J_c^T J_c + m_t k^2 diag(0, 0, 1, 1)` (a 4 x 4 Cholesky solve).
//! - The torque does work and its damping dissipates, so the energy is not conserved in a
//!   step: the **balanced push-off restores the start-of-step energy** `E0` (for a flow that
//!   conserves energy this is the thesis' rule). The impact: the push-off impulse along the old
//!   leg and the heel-strike impulse along the new leg act at the hip, on the hip mass and,
//!   through the (torque-free at the instant) hip joint, on the torso: in the free coordinates
//!   `(r_hip, theta)` with mass matrix `M5`, each impulse `P` along `n` changes the
//!   velocities by `M5^-1 [n; 0] P`; the heel strike's makes the new leg's extension rate
//!   zero, the push-off's is the positive root of `E(x+) = E0` (quadratic in `P`).
//! - **Bisecting-angle rule** ([`TorsoRule::Bisect`], the classic rule of Wisse's walkers):
//!   the same PD, but about the bisector of the two legs instead of the vertical,
//!   `tau = -K_p (theta - theta*) - K_d (theta_dot - theta*_dot)`, `theta*` the mean of the
//!   stance leg's and the swing leg's angles in each plane (pitch, roll). The point walker's
//!   swing leg is massless and only its placement matters, so the rule needs its path: it
//!   mirrors the stance leg up to mid-stance (`a = (-h, s)`, the old stance leg's angles at a
//!   symmetric impact) and then moves to the placement as the massive-feet swing law's last
//!   blend, `a = (-h, s) + (u - (-h, s)) psi(h / (-reach u1))` with `reach =`
//!   [`BISECT_REACH`]. Then `theta* = ((u1 + h) psi / 2, (s - u2) psi / 2)`: **before
//!   mid-stance the bisector is the vertical** (the rule is the upright PD there, so the flow
//!   before mid-stance still ignores `u`), and after it the torso follows the legs' bisector,
//!   which is upright again at a symmetric impact.
//! - Limit: `m_t -> 0` gives today's walker for the first four components (the torso's
//!   motion feeds back with weight `m_t`).
#![allow(clippy::needless_range_loop)] // small fixed-size matrices read best with indices

use strider_hybrid::{Direction, HybridModel, Real};

use crate::error::{check, SimpleError};
use crate::kin::{add, dot, leg_frame, mirror, scale, smooth_step, solve_spd, V3};
use crate::model::{ImpactEnergy, Walker};
use crate::walker::{PushOff, SimpleFall, SimpleWalker};

/// What the hip torque holds the torso to (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorsoRule {
    /// Upright: the PD acts on the torso's pitch and roll from the vertical.
    #[default]
    Pd,
    /// Bisecting angle: the PD acts on the torso's angles from the bisector of the two legs.
    Bisect,
}

impl TorsoRule {
    /// The name (`pd`, `bisect`).
    pub fn name(self) -> &'static str {
        match self {
            TorsoRule::Pd => "pd",
            TorsoRule::Bisect => "bisect",
        }
    }
}

/// Fraction of `|u1|` past mid-stance at which the bisecting rule's (massless) swing leg
/// arrives at the placement (the massive-feet walker's default reach).
pub const BISECT_REACH: f64 = 0.8;

/// The very simple walker with a torso. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Torso {
    /// The parameters it shares with the point walker (leg length `l` (m; for rolling feet
    /// hip to the lowest sole point with the leg vertical), gravity `g` (m/s^2), hip mass `m`
    /// (kg), push-off, friction, floor offset): the point walker it reduces to.
    #[serde(flatten)]
    pub point: SimpleWalker,
    /// Torso mass `m_t` (kg).
    pub torso_mass: f64,
    /// Height of the torso's centre of mass above the hip `d` (m).
    pub torso_height: f64,
    /// Radius of gyration of the torso about its centre of mass `k` (m).
    pub torso_gyration: f64,
    /// Natural frequency of the upright PD `w` (rad/s).
    pub upright_frequency: f64,
    /// Damping ratio of the upright PD `zeta`.
    pub upright_damping: f64,
    /// What the hip torque holds the torso to.
    #[serde(default)]
    pub rule: TorsoRule,
}

impl Default for Torso {
    fn default() -> Self {
        Torso {
            point: SimpleWalker::default(),
            torso_mass: 1.0,
            torso_height: 0.3,
            torso_gyration: 0.15,
            upright_frequency: 8.0,
            upright_damping: 1.0,
            rule: TorsoRule::Pd,
        }
    }
}

/// Largest torso tilt before the walker counts as fallen (rad).
const TORSO_LIMIT: f64 = std::f64::consts::FRAC_PI_3;

/// The quantities the flow, the energy and the impact share at one state.
struct Kin<T> {
    /// `[d r_hip/dq]` (only `h`, `s` columns nonzero), then the torso centre's.
    j_hip: [V3<T>; 2],
    j_c: [V3<T>; 4],
    c_hip: V3<T>,
    c_c: V3<T>,
    v_hip: V3<T>,
    v_c: V3<T>,
    z_hip: T,
    z_c: T,
}

impl Torso {
    fn kin<T: Real>(&self, x: &[T; 9]) -> Kin<T> {
        let (l, d) = (self.point.leg_length, self.torso_height);
        let (hd, sd, pd, rd) = (x[1], x[3], x[5], x[7]);
        let f = leg_frame(x[0], x[2]);
        let n = leg_frame(x[4], x[6]);
        let lt = T::cst(l);
        let dt = T::cst(d);
        let j_hip = [scale(&f.e_h, lt), scale(&f.e_s, lt)];
        let c_hip = scale(
            &add(
                &add(&scale(&f.e_hh, hd * hd), &scale(&f.e_hs, hd * sd * 2.0)),
                &scale(&f.e_ss, sd * sd),
            ),
            lt,
        );
        let j_c = [j_hip[0], j_hip[1], scale(&n.e_h, dt), scale(&n.e_s, dt)];
        let c_c = add(
            &c_hip,
            &scale(
                &add(
                    &add(&scale(&n.e_hh, pd * pd), &scale(&n.e_hs, pd * rd * 2.0)),
                    &scale(&n.e_ss, rd * rd),
                ),
                dt,
            ),
        );
        let v_hip = add(&scale(&j_hip[0], hd), &scale(&j_hip[1], sd));
        let v_c = add(&v_hip, &add(&scale(&j_c[2], pd), &scale(&j_c[3], rd)));
        let z_hip = f.e[2] * l;
        Kin {
            j_hip,
            j_c,
            c_hip,
            c_c,
            v_hip,
            v_c,
            z_hip,
            z_c: z_hip + n.e[2] * d,
        }
    }

    /// Torso inertia about the hip `m_t (k^2 + d^2)` (kg m^2).
    fn hip_inertia(&self) -> f64 {
        self.torso_mass * (self.torso_gyration.powi(2) + self.torso_height.powi(2))
    }

    /// The torso's target `(theta_p*, theta_p*_dot, theta_r*, theta_r*_dot)` (rad, rad/s) at
    /// `x` in a step with input `u`: the vertical for the PD, the legs' bisector for the
    /// bisecting rule (see the module docs).
    pub fn target<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> [T; 4] {
        let z = T::cst(0.0);
        if self.rule == TorsoRule::Pd || x[0].re() <= 0.0 {
            return [z; 4];
        }
        let reach = if -u[0].re() * BISECT_REACH > 1e-3 {
            -(u[0] * BISECT_REACH)
        } else {
            T::cst(1e-3)
        };
        // psi(h / reach) and its derivative in h.
        let [p, dp, _] = smooth_step(x[0] / reach);
        let dp = dp / reach;
        let (h, hd, s, sd) = (x[0], x[1], x[2], x[3]);
        [
            (u[0] + h) * p * 0.5,
            (hd * p + (u[0] + h) * dp * hd) * 0.5,
            (s - u[1]) * p * 0.5,
            (sd * p + (s - u[1]) * dp * hd) * 0.5,
        ]
    }

    /// The hip torque on `(theta_p, theta_r)` (N m).
    fn torque<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> [T; 2] {
        let ih = self.hip_inertia();
        let w = self.upright_frequency;
        let (kp, kd) = (ih * w * w, 2.0 * self.upright_damping * ih * w);
        let r = self.target(x, u);
        [
            -((x[4] - r[0]) * kp) - (x[5] - r[1]) * kd,
            -((x[6] - r[2]) * kp) - (x[7] - r[3]) * kd,
        ]
    }

    fn accelerations<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> [T; 4] {
        let k = self.kin(x);
        let (m, mt, g) = (self.point.mass, self.torso_mass, self.point.gravity);
        let z = T::cst(0.0);
        let mut a = [[z; 4]; 4];
        let jh = [k.j_hip[0], k.j_hip[1], [z; 3], [z; 3]];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = dot(&jh[i], &jh[j]) * m + dot(&k.j_c[i], &k.j_c[j]) * mt;
            }
        }
        let rot = mt * self.torso_gyration.powi(2);
        a[2][2] = a[2][2] + rot;
        a[3][3] = a[3][3] + rot;
        let ch = [k.c_hip[0], k.c_hip[1], k.c_hip[2] + g];
        let cc = [k.c_c[0], k.c_c[1], k.c_c[2] + g];
        let tau = self.torque(x, u);
        let q = [-tau[0], -tau[1], tau[0], tau[1]];
        let b: [T; 4] =
            std::array::from_fn(|i| q[i] - dot(&jh[i], &ch) * m - dot(&k.j_c[i], &cc) * mt);
        solve_spd(&a, &b)
    }

    /// Mechanical energy (J): hip, torso translation and rotation, gravity.
    pub fn energy_of<T: Real>(&self, x: &[T; 9]) -> T {
        let k = self.kin(x);
        let (m, mt, g) = (self.point.mass, self.torso_mass, self.point.gravity);
        let rot = mt * self.torso_gyration.powi(2);
        dot(&k.v_hip, &k.v_hip) * (0.5 * m)
            + dot(&k.v_c, &k.v_c) * (0.5 * mt)
            + (x[5] * x[5] + x[7] * x[7]) * (0.5 * rot)
            + k.z_hip * (m * g)
            + k.z_c * (mt * g)
    }

    /// The free-coordinate mass matrix `M5` of `(r_hip, theta_p, theta_r)` and the velocity.
    fn free<T: Real>(&self, x: &[T; 9]) -> ([[T; 5]; 5], [T; 5]) {
        let k = self.kin(x);
        let (m, mt) = (self.point.mass, self.torso_mass);
        let z = T::cst(0.0);
        let mut a = [[z; 5]; 5];
        let rot = mt * self.torso_gyration.powi(2);
        for i in 0..3 {
            a[i][i] = T::cst(m + mt);
            for j in 0..2 {
                a[i][3 + j] = k.j_c[2 + j][i] * mt;
                a[3 + j][i] = k.j_c[2 + j][i] * mt;
            }
        }
        for i in 0..2 {
            for j in 0..2 {
                a[3 + i][3 + j] = dot(&k.j_c[2 + i], &k.j_c[2 + j]) * mt;
            }
            a[3 + i][3 + i] = a[3 + i][3 + i] + rot;
        }
        (a, [k.v_hip[0], k.v_hip[1], k.v_hip[2], x[5], x[7]])
    }

    /// The impact: push-off impulse, heel-strike impulse, the post-impact state, and the
    /// extension rates of the old and the new leg (push-off `l_dot-`, heel strike `l_dot+`).
    fn impact_full<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> ([T; 9], T, T, [T; 3]) {
        let l = self.point.leg_length;
        let (a5, xi) = self.free(x);
        let z = T::cst(0.0);
        let e_old = leg_frame(x[0], x[2]).e;
        let (su1, cu1) = u[0].sin_cos();
        let (su2, cu2) = u[1].sin_cos();
        let e_new = [cu2 * su1, su2, cu2 * cu1];
        let b_old = [e_old[0], e_old[1], e_old[2], z, z];
        let b_new = [e_new[0], e_new[1], e_new[2], z, z];
        let m_old = solve_spd(&a5, &b_old);
        let m_new = solve_spd(&a5, &b_new);
        let dot5 = |p: &[T; 5], q: &[T; 5]| {
            p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3] + p[4] * q[4]
        };
        let quad = |p: &[T; 5]| {
            let mut s = z;
            for i in 0..5 {
                for j in 0..5 {
                    s = s + p[i] * a5[i][j] * p[j];
                }
            }
            s * 0.5
        };
        // After the heel strike: xi+ = Pn (xi + m_old P), Pn removing the new leg's rate.
        let kn = dot5(&b_new, &m_new);
        let strike = |v: &[T; 5]| -> [T; 5] {
            let lam = dot5(&b_new, v) / kn;
            std::array::from_fn(|i| v[i] - m_new[i] * lam)
        };
        let s0 = strike(&xi);
        let s1 = strike(&m_old);
        let ko = dot5(&b_old, &m_old);
        let k_before = quad(&xi);
        let p_imp = match self.point.push_off {
            PushOff::Balanced | PushOff::Scaled(_) => {
                // E(x+) = E0: KE(P) = K0 + K1 P + K2 P^2 after the strike; positions keep.
                let pe = self.energy_of(x) - k_before;
                let target = x[8] - pe;
                let k0 = quad(&s0);
                let k2 = quad(&s1);
                let mut k1 = z;
                for i in 0..5 {
                    for j in 0..5 {
                        k1 = k1 + s0[i] * a5[i][j] * s1[j];
                    }
                }
                let disc = k1 * k1 - k2 * (k0 - target) * 4.0;
                // The root that pushes, without cancellation.
                let k = match self.point.push_off {
                    PushOff::Scaled(k) => k,
                    _ => 1.0,
                };
                (target - k0) * 2.0 / (k1 + disc.sqrt()) * k
            }
            PushOff::Rate(r) => T::cst(r) / ko,
            PushOff::Impulse(p) => T::cst(p),
        };
        let pre: [T; 5] = std::array::from_fn(|i| xi[i] + m_old[i] * p_imp);
        let l_dot_minus = p_imp * ko;
        let l_dot_plus = dot5(&b_new, &pre);
        let post: [T; 5] = std::array::from_fn(|i| s0[i] + s1[i] * p_imp);
        let w = mirror(&[post[0], post[1], post[2]]);
        let f = leg_frame(u[0], u[1]);
        let hd = dot(&w, &f.e_h) / (dot(&f.e_h, &f.e_h) * l);
        let sd = dot(&w, &f.e_s) / (dot(&f.e_s, &f.e_s) * l);
        let x_plus = [u[0], hd, u[1], sd, x[4], post[3], -x[6], -post[4], x[8]];
        (
            x_plus,
            l_dot_minus,
            l_dot_plus,
            [k_before, quad(&pre), quad(&post)],
        )
    }

    /// The ground reaction on the stance foot (N) at `x` in a step with input `u`.
    pub fn ground_reaction(&self, x: &[f64; 9], u: &[f64; 2]) -> [f64; 3] {
        let k = self.kin(x);
        let qdd = self.accelerations(x, u);
        let mut f = [0.0; 3];
        for i in 0..3 {
            let a_h = k.j_hip[0][i] * qdd[0] + k.j_hip[1][i] * qdd[1] + k.c_hip[i];
            let a_c = (0..4).map(|j| k.j_c[j][i] * qdd[j]).sum::<f64>() + k.c_c[i];
            let gz = if i == 2 { self.point.gravity } else { 0.0 };
            f[i] = self.point.mass * (a_h + gz) + self.torso_mass * (a_c + gz);
        }
        f
    }
}

impl HybridModel<9, 2> for Torso {
    type Fall = SimpleFall;

    fn flow<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> [T; 9] {
        let a = self.accelerations(x, u);
        [x[1], a[0], x[3], a[1], x[5], a[2], x[7], a[3], T::cst(0.0)]
    }

    fn flow_uses_input(&self) -> bool {
        // After mid-stance the bisector follows the swing leg toward the placement.
        self.rule == TorsoRule::Bisect
    }

    fn guard<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> T {
        (x[2].cos() * x[0].cos() - u[1].cos() * u[0].cos()) * self.point.leg_length
            - self.point.floor_offset
    }

    fn reset<T: Real>(&self, x: &[T; 9], u: &[T; 2]) -> [T; 9] {
        self.impact_full(x, u).0
    }

    fn check_impact(&self, x: &[f64; 9], u: &[f64; 2]) -> Result<(), SimpleFall> {
        let (xp, ldm, ldp, _) = self.impact_full(x, u);
        if ldp >= 0.0 || ldm.is_nan() || ldm < 0.0 || !xp.iter().all(|v| v.is_finite()) {
            return Err(SimpleFall::ImpactPull);
        }
        Ok(())
    }

    fn fall_event_count(&self) -> usize {
        5
    }

    fn fall_events(&self, x: &[f64; 9], u: &[f64; 2], out: &mut [f64]) {
        let wt = (self.point.mass + self.torso_mass) * self.point.gravity;
        crate::walker::contact_fall_values(x, self.ground_reaction(x, u), wt, None, out);
        out[4] = TORSO_LIMIT - x[4].hypot(x[6]);
    }

    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        if i == 4 {
            (Direction::Falling, SimpleFall::TorsoDown)
        } else {
            crate::walker::point_fall_event(i)
        }
    }
}

impl Walker<9, 2> for Torso {
    fn model_name(&self) -> &'static str {
        "torso"
    }
    fn state_names(&self) -> [&'static str; 9] {
        crate::model::leg_states_then(&[
            "torso pitch theta_p (rad)",
            "torso pitch rate (rad/s)",
            "torso roll theta_r (rad)",
            "torso roll rate (rad/s)",
            "energy at the step's start E0 (J)",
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
        if self.point.friction.is_some() {
            // The stance foot's contact force is not checked against a cone here.
            return Err(SimpleError::NotApplicable {
                name: "friction",
                model: "torso",
            });
        }
        check(
            "torso mass",
            self.torso_mass,
            |v| v > 0.0,
            "a finite mass > 0 kg",
        )?;
        check(
            "torso height",
            self.torso_height,
            |v| v >= 0.0,
            "a finite height >= 0 m",
        )?;
        check(
            "torso radius of gyration",
            self.torso_gyration,
            |v| v > 0.0,
            "a finite radius > 0 m",
        )?;
        check(
            "upright damping ratio",
            self.upright_damping,
            |v| v >= 0.0,
            "a finite ratio >= 0",
        )?;
        // The PD must beat gravity on the inverted torso: w^2 > g d / (k^2 + d^2).
        let k2 = self.torso_gyration.powi(2) + self.torso_height.powi(2);
        let w_min = (self.point.gravity * self.torso_height / k2).sqrt();
        check(
            "upright frequency",
            self.upright_frequency,
            |v| v > w_min,
            "a finite frequency above sqrt(g d / (k^2 + d^2)) rad/s (the torso's own fall rate)",
        )?;
        Ok(self)
    }
    fn energy<T: Real>(&self, x: &[T; 9], _u: &[T; 2]) -> T {
        self.energy_of(x)
    }
    fn has_family(&self) -> bool {
        matches!(self.point.push_off, PushOff::Balanced)
    }
    fn family_invariant<T: Real>(&self, x: &[T; 9], _u: &[T; 2]) -> T {
        x[8]
    }
    fn impact_energy(&self, x_minus: &[f64; 9], u: &[f64; 2]) -> ImpactEnergy {
        let (_, ldm, _, [k0, k1, k2]) = self.impact_full(x_minus, u);
        ImpactEnergy {
            pushoff_rate: ldm,
            energy_added: k1 - k0,
            energy_lost: k1 - k2,
        }
    }
    fn leg_force(&self, x: &[f64; 9], u: &[f64; 2]) -> f64 {
        dot(&self.ground_reaction(x, u), &leg_frame(x[0], x[2]).e)
    }
    fn hip_position(&self, x: &[f64; 9]) -> [f64; 3] {
        scale(&leg_frame(x[0], x[2]).e, self.point.leg_length)
    }
    fn next_foot(&self, x_minus: &[f64; 9], u: &[f64; 2]) -> [f64; 3] {
        let p = self.hip_position(x_minus);
        let l = self.point.leg_length;
        let e_new = [u[1].cos() * u[0].sin(), u[1].sin(), u[1].cos() * u[0].cos()];
        std::array::from_fn(|i| p[i] - l * e_new[i])
    }
    fn push(&self, x: &[f64; 9], _u: &[f64; 2], dv: f64) -> [f64; 9] {
        // An impulse m dv e_y on the hip: M dq_dot = J_hip^T (m dv e_y), q = (h, s, p, r).
        let k = self.kin(x);
        let z = 0.0;
        let jh = [k.j_hip[0], k.j_hip[1], [z; 3], [z; 3]];
        let mut a = [[z; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = self.point.mass * dot(&jh[i], &jh[j])
                    + self.torso_mass * dot(&k.j_c[i], &k.j_c[j]);
            }
        }
        let rot = self.torso_mass * self.torso_gyration.powi(2);
        a[2][2] += rot;
        a[3][3] += rot;
        let b: [f64; 4] = std::array::from_fn(|i| self.point.mass * dv * jh[i][1]);
        let dq = solve_spd(&a, &b);
        let mut y = *x;
        y[1] += dq[0];
        y[3] += dq[1];
        y[5] += dq[2];
        y[7] += dq[3];
        y
    }
    fn input(&self, placement: [f64; 2], _yaw: f64) -> [f64; 2] {
        placement
    }
    fn homotopy(&self, t: f64) -> Self {
        // A torso of exactly zero mass has no dynamics: the limit keeps a vanishing one.
        Torso {
            torso_mass: self.torso_mass * t.max(1e-12),
            ..*self
        }
    }
    fn lift(&self, _x_minus: &[f64; 4], x_plus: &[f64; 4], _u: &[f64; 2]) -> [f64; 9] {
        let mut x = [
            x_plus[0], x_plus[1], x_plus[2], x_plus[3], 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        x[8] = self.energy_of(&x);
        x
    }
    fn cycle_unknowns(&self) -> [bool; 9] {
        let f = self.has_family();
        [false, !f, false, true, true, true, true, true, f]
    }
    fn cycle_extras(&self, x_star: &[f64; 9], _u: &[f64; 2]) -> Vec<(String, f64)> {
        let (m, mt, d) = (self.point.mass, self.torso_mass, self.torso_height);
        let l = self.point.leg_length;
        vec![
            ("torso mass m_t (kg)".into(), mt),
            ("torso height d (m)".into(), d),
            (
                "centre of mass height at mid-stance (m)".into(),
                (m * l + mt * (l + d)) / (m + mt),
            ),
            ("torso pitch at the step's start (rad)".into(), x_star[4]),
            ("torso roll at the step's start (rad)".into(), x_star[6]),
        ]
    }
}
