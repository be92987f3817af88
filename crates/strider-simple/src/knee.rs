//! The kneed walker (thesis §4.2.4, "knees, as the 8-DOF biped"): the walker with point-mass
//! feet ([`MassiveFeet`]) whose swing leg has a **passive knee** that locks at full extension
//! on knee strike, a second hybrid event inside each step.
//!
//! # Model (conventions of [`crate::walker`]; layout of [`crate::model`])
//! - Hip point mass `m`, massless legs of length `l` with a knee at `thigh_fraction l` from
//!   the hip, a point mass `m_f` at each foot (the shank's mass). The stance knee is locked
//!   straight (the stance force runs along the straight leg: the lock carries no torque).
//! - The swing hip follows the massive-feet walker's virtual constraint `a(phi_hip)` (the
//!   thigh is driven, see [`crate::massive_feet`]); the swing knee is **free**: the shank
//!   swings from the knee as a pendulum driven by the thigh, with an optional rotational
//!   spring `k_knee` about full extension. `kappa >= 0` is the knee flexion (the foot behind
//!   the thigh's line); the shank's direction is the thigh's turned by `kappa` about the
//!   knee's hinge (the leg's lateral axis).
//! - State `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot, a0_hip, a0_splay, h0,
//!   kappa, kappa_dot, mode, E_knee)`: the massive-feet walker's seven, the swing knee's
//!   angle and rate, the knee's mode ([`KneeMode`]: 0 free, 1 locked, 2 straight against its
//!   stop before release) and the energy the knee strike of this step took (J, 0 until it
//!   happens). Input `u = (u1, u2)`.
//! - **Lift-off and release**: the new swing leg leaves the floor straight. Its knee is a
//!   unilateral stop: while the free knee would hyperextend (gravity and the hip's
//!   deceleration swing the shank forward early in the step) the stop holds it straight and
//!   the leg moves as the massive-feet walker's; the knee releases when the free knee's
//!   acceleration at the stop turns positive (the stop's torque passes through zero, so the
//!   vector field is continuous there: an internal event with no jump but the mode).
//! - Free-knee phase: Lagrange's equations of the two point masses on `q = (phi_hip,
//!   phi_splay, kappa)`, `M(q) q_ddot = -sum_i m_i J_i^T (J_i_dot q_dot + g e_z) - k_knee
//!   kappa e_3`. The foot's Jacobian columns and its velocity-product acceleration come from
//!   second-order jets of the swing kinematics (along `q_dot`, along each coordinate). The
//!   virtual constraint does not depend on time and the knee is passive, so the energy
//!   `E = 1/2 m |v_hip|^2 + 1/2 m_f |v_foot|^2 + m g z_hip + m_f g z_foot + 1/2 k_knee
//!   kappa^2` is conserved.
//! - **Knee strike** (internal event: `kappa` falling through 0 after the knee has flexed):
//!   the lock's impulse acts on `kappa` only, so the generalized momenta of `phi_hip` and
//!   `phi_splay` are kept and `kappa_dot` stops: `q_dot+ = q_dot- + M_rr^-1 M_rk
//!   kappa_dot-` (`r` = the two stance angles). The kinetic energy lost is stored in
//!   `E_knee`. The lock latches until the heel strike (the 8-DOF biped's knee lock).
//! - Locked phase: the massive-feet walker's equations with a straight swing leg, its heel
//!   strike guard (armed once the thigh has reached `u`, scuffing before ignored as in
//!   Garcia et al.) and its impact; the guard is disarmed while the knee is free (a foot on
//!   a bent knee does not land).
//! - **Impact**: the massive-feet walker's (push-off, then heel strike exchanging momentum);
//!   the balanced push-off also returns the knee strike's loss, so `E(x+) = E(x0)`: the
//!   energy plus `E_knee` is invariant through the whole stride and the cycles form
//!   one-parameter families. The new swing leg leaves the floor straight and free.
//! - A foot that reaches the floor (after the thigh has arrived) before its knee has locked
//!   is a fall, [`SimpleFall::EarlyLanding`].
//! - Limits: a knee locked from lift-off is the massive-feet walker exactly; a stiff knee
//!   (`k_knee -> infinity`) tends to it (the knee strikes at once); a massless shank
//!   (`m_f = 0`) carries no dynamics (the knee is held) and is today's point walker. The
//!   limit `m_f -> 0` is not continuous: the shank's pendulum keeps its timing whatever its
//!   mass, so the knee still has to swing through before the foot may land.

use strider_hybrid::{Direction, HybridModel, Real};

use crate::error::{check, SimpleError};
use crate::kin::{add, dot, leg_frame, scale, solve_spd, Jet2, V3};
use crate::massive_feet::MassiveFeet;
use crate::model::{ImpactEnergy, Walker};
use crate::walker::{PushOff, SimpleFall, SimpleWalker};

/// The kneed walker with a passive swing knee. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KneedWalker {
    /// Legs, feet, swing law and impact: the massive-feet walker's (its `knee_flexion`, the
    /// prescribed profile, must be 0: this knee is free).
    pub legs: MassiveFeet,
    /// Rotational stiffness of the knee about full extension (N m/rad); 0 is a free knee.
    pub knee_stiffness: f64,
}

impl Default for KneedWalker {
    fn default() -> Self {
        KneedWalker {
            legs: MassiveFeet::default(),
            knee_stiffness: 0.0,
        }
    }
}

/// State index of the knee flexion `kappa`.
pub const KNEE: usize = 7;
/// State index of the knee rate.
pub const KNEE_RATE: usize = 8;
/// State index of the knee's mode ([`KneeMode`] as 0, 1, 2).
pub const MODE: usize = 9;

/// The swing knee's mode, stored as a number in the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KneeMode {
    /// Swinging free.
    Free,
    /// Locked straight after its knee strike, until the heel strike.
    Locked,
    /// Straight against its stop (pushed toward hyperextension), before release.
    AtStop,
}

impl KneeMode {
    /// The mode stored in state component [`MODE`].
    pub fn of(v: f64) -> Self {
        if v < 0.5 {
            KneeMode::Free
        } else if v < 1.5 {
            KneeMode::Locked
        } else {
            KneeMode::AtStop
        }
    }

    /// The value stored.
    pub fn value(self) -> f64 {
        match self {
            KneeMode::Free => 0.0,
            KneeMode::Locked => 1.0,
            KneeMode::AtStop => 2.0,
        }
    }
}
/// State index of the energy the knee strike took (J).
pub const KNEE_LOSS: usize = 10;

/// The generalized quantities of the free-knee phase at one state.
struct Free<T> {
    /// `M(q)` on `(phi_hip, phi_splay, kappa)`.
    mass: [[T; 3]; 3],
    /// The generalized forces but inertia: `-sum m J^T (c + g e_z) - k kappa e_3`.
    force: [T; 3],
    /// Columns `dr/dq` of hip and foot.
    j: [[V3<T>; 3]; 2],
    /// Velocity-product accelerations of hip and foot.
    c: [V3<T>; 2],
    v_hip: V3<T>,
    v_foot: V3<T>,
    z_hip: T,
    z_foot: T,
}

fn first7<T: Copy>(x: &[T; 11]) -> [T; 7] {
    std::array::from_fn(|i| x[i])
}

impl KneedWalker {
    /// Whether the knee is held straight at `x`: locked or at its stop, or a massless shank.
    fn held<T: Real>(&self, x: &[T; 11]) -> bool {
        KneeMode::of(x[MODE].re()) != KneeMode::Free || self.legs.foot_mass == 0.0
    }

    fn free<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> Free<T> {
        let l = self.legs.point.leg_length;
        let (h, hd, s, sd, k, kd) = (x[0], x[1], x[2], x[3], x[KNEE], x[KNEE_RATE]);
        let z = T::cst(0.0);
        let f = leg_frame(h, s);
        let lt = T::cst(l);
        let c_hip = scale(
            &add(
                &add(&scale(&f.e_hh, hd * hd), &scale(&f.e_hs, hd * sd * 2.0)),
                &scale(&f.e_ss, sd * sd),
            ),
            lt,
        );
        let x7 = first7(x);
        // The foot relative to the hip along q_dot (velocity, velocity-product acceleration)
        // and along each coordinate (Jacobian columns); it does not depend on phi_splay.
        let jet = |d: T, dd: T| Jet2 { v: h, d, dd };
        let along = self
            .legs
            .swing_along(&x7, u, jet(hd, z), Some(Jet2 { v: k, d: kd, dd: z }));
        let by_h = self
            .legs
            .swing_along(&x7, u, jet(T::cst(1.0), z), Some(Jet2::of(k)));
        let by_k = self
            .legs
            .swing_along(&x7, u, Jet2::of(h), Some(Jet2::var(k)));
        let col = |sw: &crate::massive_feet::Swing<T>| [sw.rel[0].d, sw.rel[1].d, sw.rel[2].d];
        let j_hip = [scale(&f.e_h, lt), scale(&f.e_s, lt), [z, z, z]];
        let j_foot = [add(&j_hip[0], &col(&by_h)), j_hip[1], col(&by_k)];
        let c_foot = add(&c_hip, &[along.rel[0].dd, along.rel[1].dd, along.rel[2].dd]);
        let v_hip = add(&scale(&j_hip[0], hd), &scale(&j_hip[1], sd));
        let v_foot = add(&v_hip, &col(&along));
        let (m, mf, g) = (
            self.legs.point.mass,
            self.legs.foot_mass,
            self.legs.point.gravity,
        );
        let mut mass = [[z; 3]; 3];
        let mut force = [z, z, -(k * self.knee_stiffness)];
        for (mi, j, c) in [(m, &j_hip, &c_hip), (mf, &j_foot, &c_foot)] {
            let rhs = [c[0], c[1], c[2] + g];
            for a in 0..3 {
                for b in 0..3 {
                    mass[a][b] = mass[a][b] + dot(&j[a], &j[b]) * mi;
                }
                force[a] = force[a] - dot(&j[a], &rhs) * mi;
            }
        }
        let z_hip = f.e[2] * l;
        Free {
            mass,
            force,
            j: [j_hip, j_foot],
            c: [c_hip, c_foot],
            v_hip,
            v_foot,
            z_hip,
            z_foot: z_hip + along.rel[2].v,
        }
    }

    /// The energy (J) of the state with input `u` (see the module docs).
    pub fn energy_at<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> T {
        if self.held(x) {
            return self.legs.energy_at(&first7(x), u);
        }
        let fr = self.free(x, u);
        let (m, mf, g) = (
            self.legs.point.mass,
            self.legs.foot_mass,
            self.legs.point.gravity,
        );
        dot(&fr.v_hip, &fr.v_hip) * (0.5 * m)
            + dot(&fr.v_foot, &fr.v_foot) * (0.5 * mf)
            + fr.z_hip * (m * g)
            + fr.z_foot * (mf * g)
            + x[KNEE] * x[KNEE] * (0.5 * self.knee_stiffness)
    }

    /// The ground reaction on the stance foot (N) at `x` with input `u`.
    pub fn ground_reaction(&self, x: &[f64; 11], u: &[f64; 2]) -> [f64; 3] {
        if self.held(x) {
            return self.legs.ground_reaction(&first7(x), u);
        }
        let fr = self.free(x, u);
        let qdd = solve_spd(&fr.mass, &fr.force);
        let g = self.legs.point.gravity;
        let mut out = [0.0; 3];
        for (i, mi) in [self.legs.point.mass, self.legs.foot_mass]
            .into_iter()
            .enumerate()
        {
            for (k, o) in out.iter_mut().enumerate() {
                let a: f64 = (0..3).map(|q| fr.j[i][q][k] * qdd[q]).sum::<f64>() + fr.c[i][k];
                *o += mi * (a + if k == 2 { g } else { 0.0 });
            }
        }
        out
    }

    /// The knee strike's jump (see the module docs): the stance rates keep their generalized
    /// momenta, the knee stops and locks, its kinetic-energy loss is stored.
    fn knee_strike<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> [T; 11] {
        let fr = self.free(x, u);
        let m = &fr.mass;
        let kd = x[KNEE_RATE];
        let d = solve_spd(
            &[[m[0][0], m[0][1]], [m[1][0], m[1][1]]],
            &[m[0][2], m[1][2]],
        );
        let mut y = *x;
        y[1] = x[1] + d[0] * kd;
        y[3] = x[3] + d[1] * kd;
        // T- - T+ = 1/2 kd^2 (M_kk - M_kr M_rr^-1 M_rk) >= 0: the Schur complement.
        let loss = kd * kd * (m[2][2] - m[2][0] * d[0] - m[2][1] * d[1]) * 0.5;
        y[KNEE] = T::cst(0.0);
        y[KNEE_RATE] = T::cst(0.0);
        y[MODE] = T::cst(KneeMode::Locked.value());
        y[KNEE_LOSS] = x[KNEE_LOSS] + loss;
        y
    }

    /// The free knee's acceleration (rad/s^2) at `x`: at the stop, its sign says whether the
    /// stop is still pushing.
    fn free_knee_acceleration<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> T {
        let fr = self.free(x, u);
        solve_spd(&fr.mass, &fr.force)[2]
    }

    /// The knee's mode at the start of a step from `x` (knee straight and at rest): at its
    /// stop if the free knee would hyperextend, else free.
    fn start_mode<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> KneeMode {
        let mut y = *x;
        y[MODE] = T::cst(KneeMode::Free.value());
        if self.legs.foot_mass > 0.0 && self.free_knee_acceleration(&y, u).re() > 0.0 {
            KneeMode::Free
        } else {
            KneeMode::AtStop
        }
    }

    /// The heel strike of the massive-feet walker, its balanced push-off also returning the
    /// knee strike's loss.
    fn heel_strike<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> crate::walker::ImpactDetail<T> {
        self.legs.impact_with(&first7(x), u, x[KNEE_LOSS]).0
    }
}

impl HybridModel<11, 2> for KneedWalker {
    type Fall = SimpleFall;

    fn flow<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> [T; 11] {
        let z = T::cst(0.0);
        if self.held(x) {
            let f = self.legs.flow(&first7(x), u);
            return [f[0], f[1], f[2], f[3], z, z, z, z, z, z, z];
        }
        let fr = self.free(x, u);
        let qdd = solve_spd(&fr.mass, &fr.force);
        [
            x[1],
            qdd[0],
            x[3],
            qdd[1],
            z,
            z,
            z,
            x[KNEE_RATE],
            qdd[2],
            z,
            z,
        ]
    }

    fn flow_uses_input(&self) -> bool {
        true
    }

    fn guard<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> T {
        if self.held(x) {
            self.legs.guard(&first7(x), u)
        } else {
            // Disarmed while the knee is free; the integration restarts at the lock.
            T::cst(self.legs.point.leg_length)
        }
    }

    fn reset<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> [T; 11] {
        let p = self.heel_strike(x, u).x_plus;
        let z = T::cst(0.0);
        let mut y = [p[0], p[1], p[2], p[3], x[0], x[2], p[0], z, z, z, z];
        y[MODE] = T::cst(self.start_mode(&y, u).value());
        y
    }

    fn check_impact(&self, x: &[f64; 11], u: &[f64; 2]) -> Result<(), SimpleFall> {
        crate::walker::check_pull(&self.heel_strike(x, u))
    }

    /// The point walker's contact falls, then the foot reaching the floor before its knee
    /// has locked (once the thigh has arrived; scuffing before is ignored as for the
    /// straight leg): [`SimpleFall::EarlyLanding`].
    fn fall_event_count(&self) -> usize {
        crate::walker::fall_count(self.legs.point.friction) + 1
    }

    fn fall_events(&self, x: &[f64; 11], u: &[f64; 2], out: &mut [f64]) {
        let wt = (self.legs.point.mass + self.legs.foot_mass) * self.legs.point.gravity;
        let f = self.ground_reaction(x, u);
        crate::walker::contact_fall_values(&first7(x), f, wt, self.legs.point.friction, out);
        let n = crate::walker::fall_count(self.legs.point.friction);
        out[n] = if KneeMode::of(x[MODE]) == KneeMode::Locked {
            1.0
        } else {
            let l = self.legs.point.leg_length;
            let sw = self
                .legs
                .swing_along(&first7(x), u, Jet2::var(x[0]), Some(Jet2::of(x[KNEE])));
            let z_foot = leg_frame(x[0], x[2]).e[2] * l + sw.rel[2].v;
            z_foot - self.legs.point.floor_offset + (1.0 - sw.progress) * l
        };
    }

    fn fall_event(&self, i: usize) -> (Direction, SimpleFall) {
        if i == crate::walker::fall_count(self.legs.point.friction) {
            (Direction::Falling, SimpleFall::EarlyLanding)
        } else {
            crate::walker::point_fall_event(i)
        }
    }

    /// 0: the knee strike (`kappa` falling through 0 while free); 1: the release from the
    /// stop (the free knee's acceleration rising through 0 while at the stop).
    fn internal_event_count(&self) -> usize {
        2
    }

    fn internal_guard<T: Real>(&self, i: usize, x: &[T; 11], u: &[T; 2]) -> T {
        let mode = KneeMode::of(x[MODE].re());
        match (i, mode) {
            (0, KneeMode::Free) => x[KNEE],
            (1, KneeMode::AtStop) if self.legs.foot_mass > 0.0 => {
                let mut y = *x;
                y[MODE] = T::cst(KneeMode::Free.value());
                self.free_knee_acceleration(&y, u)
            }
            // Not this event's phase: stays on its starting side.
            (0, _) => T::cst(1.0),
            _ => T::cst(-1.0),
        }
    }

    fn internal_direction(&self, i: usize) -> Direction {
        if i == 0 {
            Direction::Falling
        } else {
            Direction::Rising
        }
    }

    fn internal_reset<T: Real>(&self, i: usize, x: &[T; 11], u: &[T; 2]) -> [T; 11] {
        if i == 0 {
            self.knee_strike(x, u)
        } else {
            let mut y = *x;
            y[MODE] = T::cst(KneeMode::Free.value());
            y
        }
    }
}

impl Walker<11, 2> for KneedWalker {
    fn model_name(&self) -> &'static str {
        "kneed"
    }
    fn state_names(&self) -> [&'static str; 11] {
        crate::model::leg_states_then(&[
            "swing phi_hip at lift-off (rad)",
            "swing phi_splay at lift-off (rad)",
            "phi_hip at the step's start (rad)",
            "swing knee flexion (rad)",
            "swing knee rate (rad/s)",
            "swing knee mode (0 free, 1 locked, 2 at its stop)",
            "energy taken by the knee strike (J)",
        ])
    }
    fn input_names(&self) -> [&'static str; 2] {
        crate::model::PLACEMENT_NAMES
    }
    fn point_params(&self) -> &SimpleWalker {
        &self.legs.point
    }
    fn point_params_mut(&mut self) -> &mut SimpleWalker {
        &mut self.legs.point
    }
    fn validated(self) -> Result<Self, SimpleError> {
        let legs = self.legs.validated()?;
        check(
            "knee flexion",
            legs.knee_flexion,
            |v| v == 0.0,
            "0 for the passive knee (a prescribed flexion is the massive-feet walker's)",
        )?;
        check(
            "knee stiffness",
            self.knee_stiffness,
            |v| v >= 0.0,
            "a finite stiffness >= 0 N m/rad",
        )?;
        Ok(self)
    }
    fn energy<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> T {
        self.energy_at(x, u)
    }
    fn has_family(&self) -> bool {
        matches!(self.legs.point.push_off, PushOff::Balanced)
    }
    fn family_invariant<T: Real>(&self, x: &[T; 11], u: &[T; 2]) -> T {
        // What the knee took comes back at the push-off.
        self.energy_at(x, u) + x[KNEE_LOSS]
    }
    fn impact_energy(&self, x_minus: &[f64; 11], u: &[f64; 2]) -> ImpactEnergy {
        let (d, [ke0, ke1, ke2]) = self
            .legs
            .impact_with(&first7(x_minus), u, x_minus[KNEE_LOSS]);
        ImpactEnergy {
            pushoff_rate: d.l_dot_minus,
            energy_added: ke1 - ke0,
            energy_lost: ke1 - ke2,
        }
    }
    fn leg_force(&self, x: &[f64; 11], u: &[f64; 2]) -> f64 {
        dot(&self.ground_reaction(x, u), &leg_frame(x[0], x[2]).e)
    }
    fn hip_position(&self, x: &[f64; 11]) -> [f64; 3] {
        self.legs.hip_position(&first7(x))
    }
    fn next_foot(&self, x_minus: &[f64; 11], u: &[f64; 2]) -> [f64; 3] {
        self.legs.next_foot(&first7(x_minus), u)
    }
    fn push(&self, x: &[f64; 11], u: &[f64; 2], dv: f64) -> [f64; 11] {
        if self.held(x) {
            let p = self.legs.push(&first7(x), u, dv);
            let mut y = *x;
            y[..7].copy_from_slice(&p);
            return y;
        }
        // An impulse m dv e_y on the hip: M dq_dot = J_hip^T (m dv e_y).
        let fr = self.free(x, u);
        let j = &fr.j[0];
        let p = self.legs.point.mass * dv;
        let dq = solve_spd(&fr.mass, &[p * j[0][1], p * j[1][1], p * j[2][1]]);
        let mut y = *x;
        y[1] += dq[0];
        y[3] += dq[1];
        y[KNEE_RATE] += dq[2];
        y
    }
    fn input(&self, placement: [f64; 2], _yaw: f64) -> [f64; 2] {
        placement
    }
    fn homotopy(&self, t: f64) -> Self {
        KneedWalker {
            legs: self.legs.homotopy(t),
            ..*self
        }
    }
    fn lift(&self, x_minus: &[f64; 4], x_plus: &[f64; 4], u: &[f64; 2]) -> [f64; 11] {
        let m = self.legs.lift(x_minus, x_plus, u);
        let mut y = [m[0], m[1], m[2], m[3], m[4], m[5], m[6], 0.0, 0.0, 0.0, 0.0];
        y[MODE] = self.start_mode(&y, u).value();
        y
    }
    fn cycle_unknowns(&self) -> [bool; 11] {
        let hd_free = !self.has_family();
        [
            false, hd_free, false, true, true, true, false, false, false, false, false,
        ]
    }
    fn cycle_extras(&self, x_star: &[f64; 11], u: &[f64; 2]) -> Vec<(String, f64)> {
        let mut v = vec![
            ("foot mass ratio m_f/m".into(), self.legs.mass_ratio()),
            ("swing reach fraction".into(), self.legs.reach),
            ("thigh fraction".into(), self.legs.thigh_fraction),
            ("knee stiffness (N m/rad)".into(), self.knee_stiffness),
        ];
        if let Some(k) = self.knee_swing(x_star, u) {
            v.push(("peak swing-knee flexion (rad)".into(), k.peak_flexion));
            v.push((
                "knee release at (fraction of the step)".into(),
                k.release_fraction,
            ));
            v.push((
                "knee strike at (fraction of the step)".into(),
                k.lock_fraction,
            ));
            v.push(("energy taken by the knee strike (J)".into(), k.loss));
        }
        v
    }
}

/// The swing knee over one step: what [`KneedWalker::knee_swing`] measures.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KneeSwing {
    /// Largest knee flexion (rad).
    pub peak_flexion: f64,
    /// When the knee left its stop, as a fraction of the step time (0: at lift-off; NaN:
    /// never).
    pub release_fraction: f64,
    /// When the knee struck its lock, as a fraction of the step time.
    pub lock_fraction: f64,
    /// Kinetic energy the knee strike took (J).
    pub loss: f64,
    /// Step time (s).
    pub step_time: f64,
}

impl KneedWalker {
    /// The swing knee over the step from `x0` with input `u` (sampled every 1 ms and at each
    /// event), or `None` if the step falls.
    pub fn knee_swing(&self, x0: &[f64; 11], u: &[f64; 2]) -> Option<KneeSwing> {
        let opts = strider_hybrid::StrideOptions::with_tolerances(1e-10, 1e-12);
        let (mut peak, mut lock_t, mut release_t) = (0.0_f64, f64::NAN, f64::NAN);
        let mut obs = |t: f64, x: &[f64; 11]| {
            peak = peak.max(x[KNEE]);
            let mode = KneeMode::of(x[MODE]);
            if mode == KneeMode::Locked && lock_t.is_nan() {
                lock_t = t;
            }
            if mode == KneeMode::Free && release_t.is_nan() {
                release_t = t;
            }
        };
        let imp =
            strider_hybrid::stride_observed(self, x0, u, &opts, Some((1e-3, &mut obs))).ok()?;
        Some(KneeSwing {
            peak_flexion: peak,
            lock_fraction: lock_t / imp.t,
            release_fraction: release_t / imp.t,
            loss: imp.x_minus[KNEE_LOSS],
            step_time: imp.t,
        })
    }
}
