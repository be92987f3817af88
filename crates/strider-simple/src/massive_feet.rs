//! Finite-mass feet (thesis §4.2.1): the very simple walker with a point mass `m_f` at each
//! foot, so the swing leg has dynamics and the heel strike exchanges momentum.
//!
//! # Model (conventions of [`crate::walker`]; layout of [`crate::model`])
//! - Hip point mass `m`, massless rigid legs of length `l`, a point mass `m_f` at each foot.
//!   The stance foot rests on the floor; the swing foot moves with the swing leg.
//! - State `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot, a0_hip, a0_splay, h0)`: the
//!   stance leg as in the point walker, then the swing leg's angles at lift-off (the old
//!   stance leg's at the last impact) and the stance angle `h0` the step started at. The last
//!   three are constant during a step (memory the swing law needs). Input `u = (u1, u2)`.
//! - **Swing actuation**: a hip actuator makes the swing leg follow a virtual constraint
//!   `a(phi_hip)`: the swing angles are a function of the stance angle, not of time. With
//!   `psi` the C-infinity smooth step (0 below 0, 1 above 1, every derivative 0 at both ends),
//!   the swing hip angle blends from `a0_hip` to the mirror of the stance leg, `m(h) = a0 +
//!   (-h - a0) psi((h - h0) / (-h0 / 2))` (complete halfway to mid-stance), and then to the
//!   placement, `a1 = m + (u1 - m) psi(h / (-reach u1))`; the splay goes
//!   `a2 = a0_splay + (u2 - a0_splay) psi(h / (-reach u1))`. So the leg starts at rest
//!   relative to the hip, moves with the stance leg mirrored through mid-stance, arrives at
//!   rest at `u` when `h = -reach u1` (`reach` in (0, 1)) and is held there until impact;
//!   before mid-stance nothing depends on `u`, and the law is smooth, so the integrator keeps
//!   its order for the state and its sensitivities (a piecewise polynomial law with a jump
//!   in a higher derivative cost the exact Jacobian 1e-1 of accuracy). Because
//!   the constraint does not depend on time, the actuator's constraint forces do no net work:
//!   **the energy `E = 1/2 m |v_hip|^2 + 1/2 m_f |v_swing|^2 + m g z_hip + m_f g z_swing` is
//!   conserved during a step**, and before mid-stance the motion does not depend on `u` (a
//!   controller may decide there).
//! - Stance equations: virtual work of the two point masses on `(h, s)`,
//!   `sum_i m_i J_i^T (J_i q_ddot + J_i_dot q_dot + g e_z) = 0` with `J_hip = l [e_h, e_s]` and
//!   `J_swing = J_hip + l (dd/da a'(h)) e_1^T`; for `m_f = 0` these are the point walker's
//!   inverted-spherical-pendulum equations exactly.
//! - Foot scuffing: with equal rigid legs the swing foot passes the floor near mid-stance;
//!   as in Garcia et al. (1998) it is ignored: the impact guard is armed only once the swing
//!   leg has reached `u` (`g = z_swing + l (1 - R)`, `R` the reach progress, 1 from arrival on).
//! - **Impact**: (1) push-off: the old stance leg extends at rate `l_dot-`, moving hip and
//!   swing foot together (the actuator holds the swing leg); (2) heel strike: the landing foot
//!   stops (its momentum goes to the floor), the old stance foot is lifted with the hip (the
//!   swing law starts with zero slope), so the generalized momentum along the new stance
//!   angles gives `V+ = P v_pre / (1 + m_f/m)`, `P` the projection normal to the new leg.
//!   The balanced push-off makes the kinetic energy after equal to the kinetic energy before
//!   (`|P v_pre|^2 = (1 + mu)(|v|^2 + mu |v_swing|^2)`, `mu = m_f/m`, the root that pushes),
//!   so with the conserved flow the energy is invariant step to step and the cycles still form
//!   one-parameter families.
//! - Limit: `m_f -> 0` gives today's walker (same stance equations, same guard after the
//!   reach, the same impact with `-b / (1 + a)`); the memory states then feed back nowhere.
//!
//! # A prescribed knee profile ([`MassiveFeet::prescribed_knee`]; the passive knee of §4.2.4 is
//! [`crate::knee`])
//! The same walker with a knee at `thigh_fraction l` from the hip. The stance knee is locked
//! straight (its lock carries no torque: the stance force runs along the straight leg). The
//! swing knee flexes on the same kind of virtual constraint,
//! `kappa(h) = kappa_max psi((h - h0) / (-h0 / 2)) (1 - psi(h / (-reach u1)))`: it bends with
//! the lift-off, stays bent through mid-stance and is back at full extension, where it
//! locks, exactly when the swing leg arrives at `u`; the foot then lands on a straight leg
//! (landing earlier is a fall, [`SimpleFall::EarlyLanding`]). The shank's direction is the
//! thigh's turned by `kappa` about the knee's hinge (the leg's lateral axis), so the foot
//! sits at `r_hip + l_t d(a) + l_s mirror(-R_y(a1) R_x(a2) (sin kappa, 0, cos kappa))`; its
//! first two derivatives in `phi_hip` come from second-order forward differentiation (jets).
//! The knee moves the foot mass up and in during the swing and lifts the foot clear of the
//! floor ([`MassiveFeet::midstance_foot_height`]). The knee is actuated along the profile (as the
//! hip is), unlike the 8-DOF biped's passive knee with a lock ([`crate::knee`], whose knee
//! strike is a second event inside the step); it stays as the actuated comparison (the
//! passive knee's timing is set by the shank's pendulum, this one's by the profile). Limits: a stiff knee
//! (`kappa_max -> 0`) is the massive-feet walker, and `m_f -> 0` today's walker.

use strider_hybrid::{Direction, HybridModel, Real};

use crate::error::{check, SimpleError};
use crate::kin::{
    accelerations, add, dot, ground_force, leg_frame, mirror, scale, smooth_step_jet, solve_spd,
    sub, swing_dir, Jet2, PointMass, V3,
};
use crate::model::{ImpactEnergy, Walker};
use crate::walker::{PushOff, SimpleFall, SimpleWalker};

/// The very simple walker with point-mass feet. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MassiveFeet {
    /// The parameters it shares with the point walker (leg length `l` (m; for rolling feet
    /// hip to the lowest sole point with the leg vertical), gravity `g` (m/s^2), hip mass `m`
    /// (kg), push-off, friction, floor offset): the point walker it reduces to.
    #[serde(flatten)]
    pub point: SimpleWalker,
    /// Mass of each foot `m_f` (kg).
    pub foot_mass: f64,
    /// Fraction of `|u1|` past mid-stance at which the swing leg reaches the placement.
    pub reach: f64,
    /// Thigh length over leg length (the knee's position on the leg).
    pub thigh_fraction: f64,
    /// Peak swing-knee flexion (rad): 0 is a stiff (straight) swing leg, the massive-feet
    /// model; > 0 the kneed walker ([`MassiveFeet::kneed`]).
    pub knee_flexion: f64,
}

/// The default foot-to-hip mass ratio. Garcia et al.'s simplest walker is the limit
/// `m_f / m -> 0`; 0.05 lies between the thesis biped's foot (0.2 kg of 6.5 kg, 0.03) and a
/// human shank and foot (about 0.06 of the body).
pub const DEFAULT_FOOT_MASS_RATIO: f64 = 0.05;

impl Default for MassiveFeet {
    fn default() -> Self {
        MassiveFeet {
            point: SimpleWalker::default(),
            foot_mass: DEFAULT_FOOT_MASS_RATIO,
            reach: 0.8,
            thigh_fraction: 0.5,
            knee_flexion: 0.0,
        }
    }
}

/// The swing leg at one state: its hip-joint angles, the reach progress, and the foot's
/// position relative to the hip with its first two derivatives in `phi_hip`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Swing<T> {
    pub(crate) a: [T; 2],
    /// 0 before mid-stance, rising to 1 at arrival.
    pub(crate) progress: T,
    pub(crate) rel: [Jet2<T>; 3],
}

/// Everything the flow, the events and the energy share at one state.
struct Kin<T> {
    masses: [PointMass<T>; 2],
    v_hip: V3<T>,
    v_swing: V3<T>,
    z_hip: T,
    z_swing: T,
    swing: Swing<T>,
}

/// The kneed walker's default peak swing-knee flexion (rad), about 46 degrees (a human's
/// swing knee peaks near 60).
pub const DEFAULT_KNEE_FLEXION: f64 = 0.8;

impl MassiveFeet {
    /// The massive-feet walker with a prescribed swing-knee profile (an actuated knee): the
    /// swing knee flexes on a profile and is straight again when the swing leg arrives; the
    /// stance knee is locked straight throughout. The passive knee with a lock, the thesis'
    /// 8-DOF biped's, is [`crate::knee::KneedWalker`].
    pub fn prescribed_knee() -> Self {
        MassiveFeet {
            knee_flexion: DEFAULT_KNEE_FLEXION,
            ..Default::default()
        }
    }

    /// Height (m) of the swing foot above the floor at mid-stance (`phi_hip = 0`) of the step
    /// from `x0` with input `u`: a straight swing leg passes there within a millimetre of
    /// the floor (0.7 mm on the reference cycle; elsewhere its guard ignores scuffing), the
    /// kneed walker's 0.15 m above it.
    pub fn midstance_foot_height(
        &self,
        x0: &[f64; 7],
        u: &[f64; 2],
        opts: &strider_hybrid::StrideOptions,
    ) -> Option<f64> {
        let (_, xm) = crate::model::midstance_of(self, x0, u, opts).ok()?;
        Some(self.kin(&xm, u).z_swing - self.point.floor_offset)
    }

    /// Foot-to-hip mass ratio `mu = m_f / m`.
    pub fn mass_ratio(&self) -> f64 {
        self.foot_mass / self.point.mass
    }

    /// The swing law `a(h)` (and the knee's `kappa(h)`), see the module docs.
    fn swing<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> Swing<T> {
        self.swing_along(x, u, Jet2::var(x[0]), None)
    }

    /// The swing law along a jet `h` of the stance angle (the foot's derivatives along any
    /// direction of motion), with the knee on the prescribed profile (`kappa = None`) or at a
    /// knee angle of its own (a jet too: the passive knee of [`crate::knee`]).
    pub(crate) fn swing_along<T: Real>(
        &self,
        x: &[T; 7],
        u: &[T; 2],
        h: Jet2<T>,
        kappa: Option<Jet2<T>>,
    ) -> Swing<T> {
        let (a01, a02, h0) = (x[4], x[5], x[6]);
        // From the lift-off angle to the mirror of the stance leg, complete halfway to
        // mid-stance.
        let d1 = if -h0.re() > 2e-3 {
            -(h0 * 0.5)
        } else {
            T::cst(1e-3)
        };
        let p1 = smooth_step_jet(h, h0, d1);
        let m = Jet2::of(a01).add(h.neg().sub(Jet2::of(a01)).mul(p1));
        // From there to the placement, complete at h = reach |u1| (exactly 0 before mid-stance).
        let d2 = if -u[0].re() * self.reach > 1e-3 {
            -(u[0] * self.reach)
        } else {
            T::cst(1e-3)
        };
        let p2 = smooth_step_jet(h, T::cst(0.0), d2);
        let a1 = m.add(Jet2::of(u[0]).sub(m).mul(p2));
        let a2 = Jet2::of(a02).add(Jet2::of(u[1] - a02).mul(p2));
        // The knee flexes with the lift-off and is back at full extension (locked) on arrival.
        let kappa = kappa.unwrap_or_else(|| {
            Jet2::cst(self.knee_flexion)
                .mul(p1)
                .mul(Jet2::cst(1.0).sub(p2))
        });
        let (s1, c1) = a1.sin_cos();
        let (s2, c2) = a2.sin_cos();
        let (sk, ck) = kappa.sin_cos();
        let lt = Jet2::cst(self.point.leg_length * self.thigh_fraction);
        let ls = Jet2::cst(self.point.leg_length * (1.0 - self.thigh_fraction));
        // Thigh d(a) = (-c2 s1, -s2, -c2 c1); shank = mirror(-R_y(a1) R_x(a2) (sin k, 0, cos k)).
        let thigh = [c2.mul(s1).neg(), s2.neg(), c2.mul(c1).neg()];
        let shank = [
            c1.mul(sk).add(s1.mul(c2).mul(ck)).neg(),
            s2.mul(ck).neg(),
            s1.mul(sk).sub(c1.mul(c2).mul(ck)),
        ];
        let rel = std::array::from_fn(|i| lt.mul(thigh[i]).add(ls.mul(shank[i])));
        Swing {
            a: [a1.v, a2.v],
            progress: p2.v,
            rel,
        }
    }

    fn kin<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> Kin<T> {
        let l = self.point.leg_length;
        let (h, hd, s, sd) = (x[0], x[1], x[2], x[3]);
        let f = leg_frame(h, s);
        let j_hip = [scale(&f.e_h, T::cst(l)), scale(&f.e_s, T::cst(l))];
        let c_hip = scale(
            &add(
                &add(&scale(&f.e_hh, hd * hd), &scale(&f.e_hs, hd * sd * 2.0)),
                &scale(&f.e_ss, sd * sd),
            ),
            T::cst(l),
        );
        let sw = self.swing(x, u);
        // The swing foot at r_hip + rel(h): dr/dh gains rel', the acceleration hd^2 rel''.
        let rel_h = [sw.rel[0].d, sw.rel[1].d, sw.rel[2].d];
        let rel_hh = [sw.rel[0].dd, sw.rel[1].dd, sw.rel[2].dd];
        let j_sw0 = add(&j_hip[0], &rel_h);
        let c_sw = add(&c_hip, &scale(&rel_hh, hd * hd));
        let v_hip = add(&scale(&j_hip[0], hd), &scale(&j_hip[1], sd));
        let v_swing = add(&scale(&j_sw0, hd), &scale(&j_hip[1], sd));
        let z_hip = f.e[2] * l;
        Kin {
            masses: [
                PointMass {
                    m: self.point.mass,
                    j: j_hip,
                    c: c_hip,
                },
                PointMass {
                    m: self.foot_mass,
                    j: [j_sw0, j_hip[1]],
                    c: c_sw,
                },
            ],
            v_hip,
            v_swing,
            z_hip,
            z_swing: z_hip + sw.rel[2].v,
            swing: sw,
        }
    }

    /// The energy (J) of the state with input `u` (see the module docs).
    pub fn energy_at<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> T {
        let k = self.kin(x, u);
        let g = self.point.gravity;
        (dot(&k.v_hip, &k.v_hip) * (0.5 * self.point.mass)
            + dot(&k.v_swing, &k.v_swing) * (0.5 * self.foot_mass))
            + k.z_hip * (self.point.mass * g)
            + k.z_swing * (self.foot_mass * g)
    }

    /// The ground reaction on the stance foot (N) at `x` with input `u`.
    pub fn ground_reaction(&self, x: &[f64; 7], u: &[f64; 2]) -> [f64; 3] {
        let k = self.kin(x, u);
        let qdd = accelerations(&k.masses, self.point.gravity, [0.0, 0.0]);
        ground_force(&k.masses, self.point.gravity, qdd)
    }

    /// The impact in detail: push-off rate, heel-strike rate and the post-impact state.
    pub fn impact<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> crate::walker::ImpactDetail<T> {
        self.impact_full(x, u).0
    }

    /// The impact with the kinetic energies before the push-off, after it and after the heel
    /// strike (J).
    fn impact_full<T: Real>(
        &self,
        x: &[T; 7],
        u: &[T; 2],
    ) -> (crate::walker::ImpactDetail<T>, [T; 3]) {
        self.impact_with(x, u, T::cst(0.0))
    }

    /// [`Self::impact_full`] whose balanced (or scaled) push-off also adds `extra` J (the
    /// energy a knee strike took during the step).
    pub(crate) fn impact_with<T: Real>(
        &self,
        x: &[T; 7],
        u: &[T; 2],
        extra: T,
    ) -> (crate::walker::ImpactDetail<T>, [T; 3]) {
        let l = self.point.leg_length;
        let mu = self.mass_ratio();
        let k = self.kin(x, u);
        let a_land = k.swing.a;
        let e_old = leg_frame(x[0], x[2]).e;
        let d = swing_dir(a_land[0], a_land[1]);
        let e_new = scale(&d, T::cst(-1.0));
        let v = k.v_hip;
        let vf = k.v_swing;
        let a = dot(&e_old, &e_new);
        let b = dot(&v, &e_new);
        let vv = dot(&v, &v);
        let ke_before = vv * (0.5 * self.point.mass) + dot(&vf, &vf) * (0.5 * self.foot_mass);
        let l_dot_minus = match self.point.push_off {
            PushOff::Balanced | PushOff::Scaled(_) => {
                // |P (v + ldot e_old)|^2 = gamma + 2 beta ldot + alpha ldot^2 = c2, the root that
                // pushes, in the form without cancellation.
                let alpha = -(a * a) + 1.0;
                let beta = dot(&v, &e_old) - a * b;
                let gamma = vv - b * b;
                let c2 = (vv + dot(&vf, &vf) * mu + extra * (2.0 / self.point.mass)) * (1.0 + mu);
                let disc = beta * beta + alpha * (c2 - gamma);
                let k = match self.point.push_off {
                    PushOff::Scaled(k) => k,
                    _ => 1.0,
                };
                (c2 - gamma) / (beta + disc.sqrt()) * k
            }
            PushOff::Rate(r) => T::cst(r),
            PushOff::Impulse(p) => T::cst(p / (self.point.mass + self.foot_mass)),
        };
        let v_pre = add(&v, &scale(&e_old, l_dot_minus));
        let vf_pre = add(&vf, &scale(&e_old, l_dot_minus));
        let ke_pushed = dot(&v_pre, &v_pre) * (0.5 * self.point.mass)
            + dot(&vf_pre, &vf_pre) * (0.5 * self.foot_mass);
        let l_dot_plus = dot(&v_pre, &e_new);
        let v_post = scale(
            &sub(&v_pre, &scale(&e_new, l_dot_plus)),
            T::cst(1.0 / (1.0 + mu)),
        );
        // Hip and lifted foot move together after the strike.
        let ke_after = dot(&v_post, &v_post) * (0.5 * (self.point.mass + self.foot_mass));
        let w = mirror(&v_post);
        let f = leg_frame(a_land[0], a_land[1]);
        let hd = dot(&w, &f.e_h) / (dot(&f.e_h, &f.e_h) * l);
        let sd = dot(&w, &f.e_s) / (dot(&f.e_s, &f.e_s) * l);
        (
            crate::walker::ImpactDetail {
                l_dot_minus,
                l_dot_plus,
                x_plus: [a_land[0], hd, a_land[1], sd],
            },
            [ke_before, ke_pushed, ke_after],
        )
    }

    fn fall_values(&self, x: &[f64; 7], u: &[f64; 2], out: &mut [f64]) {
        let wt = (self.point.mass + self.foot_mass) * self.point.gravity;
        crate::walker::contact_fall_values(
            x,
            self.ground_reaction(x, u),
            wt,
            self.point.friction,
            out,
        );
    }
}

impl HybridModel<7, 2> for MassiveFeet {
    type Fall = SimpleFall;

    fn flow<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> [T; 7] {
        let k = self.kin(x, u);
        let qdd = accelerations(&k.masses, self.point.gravity, [T::cst(0.0), T::cst(0.0)]);
        let z = T::cst(0.0);
        [x[1], qdd[0], x[3], qdd[1], z, z, z]
    }

    fn flow_uses_input(&self) -> bool {
        true
    }

    fn guard<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> T {
        let k = self.kin(x, u);
        // Armed once the swing leg has arrived (scuffing before that is ignored).
        k.z_swing - self.point.floor_offset + (-k.swing.progress + 1.0) * self.point.leg_length
    }

    fn guard_direction(&self) -> Direction {
        Direction::Falling
    }

    fn reset<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> [T; 7] {
        let d = self.impact(x, u);
        let p = d.x_plus;
        [p[0], p[1], p[2], p[3], x[0], x[2], p[0]]
    }

    fn check_impact(&self, x: &[f64; 7], u: &[f64; 2]) -> Result<(), SimpleFall> {
        if self.knee_flexion > 0.0 && self.swing(x, u).progress < 1.0 {
            return Err(SimpleFall::EarlyLanding);
        }
        crate::walker::check_pull(&self.impact(x, u))
    }

    fn fall_event_count(&self) -> usize {
        crate::walker::fall_count(self.point.friction)
    }

    fn fall_events(&self, x: &[f64; 7], u: &[f64; 2], out: &mut [f64]) {
        self.fall_values(x, u, out);
    }

    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        crate::walker::point_fall_event(i)
    }
}

impl Walker<7, 2> for MassiveFeet {
    fn model_name(&self) -> &'static str {
        "massive-feet"
    }
    fn state_names(&self) -> [&'static str; 7] {
        crate::model::leg_states_then(&[
            "swing phi_hip at lift-off (rad)",
            "swing phi_splay at lift-off (rad)",
            "phi_hip at the step's start (rad)",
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
            "foot mass",
            self.foot_mass,
            |v| v >= 0.0,
            "a finite mass >= 0 kg",
        )?;
        check(
            "swing reach",
            self.reach,
            |v| v > 0.0 && v < 1.0,
            "a fraction in (0, 1) of |u1| past mid-stance",
        )?;
        check(
            "thigh fraction",
            self.thigh_fraction,
            |v| v > 0.0 && v < 1.0,
            "a fraction in (0, 1) of the leg length",
        )?;
        check(
            "knee flexion",
            self.knee_flexion,
            |v| (0.0..std::f64::consts::PI).contains(&v),
            "a peak flexion in [0, pi) rad",
        )?;
        Ok(self)
    }
    fn energy<T: Real>(&self, x: &[T; 7], u: &[T; 2]) -> T {
        self.energy_at(x, u)
    }
    fn has_family(&self) -> bool {
        matches!(self.point.push_off, PushOff::Balanced)
    }
    fn impact_energy(&self, x_minus: &[f64; 7], u: &[f64; 2]) -> ImpactEnergy {
        let (d, [ke0, ke1, ke2]) = self.impact_full(x_minus, u);
        ImpactEnergy {
            pushoff_rate: d.l_dot_minus,
            energy_added: ke1 - ke0,
            energy_lost: ke1 - ke2,
        }
    }
    fn leg_force(&self, x: &[f64; 7], u: &[f64; 2]) -> f64 {
        dot(&self.ground_reaction(x, u), &leg_frame(x[0], x[2]).e)
    }
    fn hip_position(&self, x: &[f64; 7]) -> [f64; 3] {
        scale(&leg_frame(x[0], x[2]).e, self.point.leg_length)
    }
    fn next_foot(&self, x_minus: &[f64; 7], u: &[f64; 2]) -> [f64; 3] {
        let a = self.swing(x_minus, u).a;
        add(
            &self.hip_position(x_minus),
            &scale(&swing_dir(a[0], a[1]), self.point.leg_length),
        )
    }
    fn push(&self, x: &[f64; 7], u: &[f64; 2], dv: f64) -> [f64; 7] {
        // An impulse m dv e_y on the hip: M dq_dot = J_hip^T (m dv e_y).
        let k = self.kin(x, u);
        let mm = |i: usize, j: usize| {
            k.masses
                .iter()
                .map(|p| p.m * dot(&p.j[i], &p.j[j]))
                .sum::<f64>()
        };
        let hip = &k.masses[0];
        let dq = solve_spd(
            &[[mm(0, 0), mm(0, 1)], [mm(0, 1), mm(1, 1)]],
            &[
                self.point.mass * dv * hip.j[0][1],
                self.point.mass * dv * hip.j[1][1],
            ],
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
        MassiveFeet {
            foot_mass: self.foot_mass * t,
            ..*self
        }
    }
    fn lift(&self, x_minus: &[f64; 4], x_plus: &[f64; 4], _u: &[f64; 2]) -> [f64; 7] {
        [
            x_plus[0], x_plus[1], x_plus[2], x_plus[3], x_minus[0], x_minus[2], x_plus[0],
        ]
    }
    fn cycle_unknowns(&self) -> [bool; 7] {
        let hd_free = !self.has_family();
        [false, hd_free, false, true, true, true, false]
    }
    fn cycle_extras(&self, x_star: &[f64; 7], u: &[f64; 2]) -> Vec<(String, f64)> {
        let mut v = vec![
            ("foot mass ratio m_f/m".into(), self.mass_ratio()),
            ("swing reach fraction".into(), self.reach),
            ("peak swing-knee flexion (rad)".into(), self.knee_flexion),
        ];
        let opts = strider_hybrid::StrideOptions::with_tolerances(1e-10, 1e-12);
        if let Some(z) = self.midstance_foot_height(x_star, u, &opts) {
            v.push(("swing-foot height at mid-stance (m)".into(), z));
        }
        v
    }
}
