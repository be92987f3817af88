//! What every variant of the very simple walker gives the generic analyses (limit cycles,
//! families, walks, controllers, sweeps): the [`Walker`] trait.
//!
//! # Layout shared by every variant
//! - The first four state components are always the stance leg's
//!   `(phi_hip, phi_hip_dot, phi_splay, phi_splay_dot)` with the conventions of
//!   [`crate::walker`] (`phi_hip > 0`: foot behind the hip; `phi_splay > 0`: leg outward;
//!   stance-left frame, `y` mirrored at every impact). A variant's own components follow
//!   ([`Walker::state_names`]).
//! - The first two inputs are the foot placement `(u1, u2)`: the swing leg's
//!   `(phi_hip, phi_splay)` at the impact that ends the step. A further input is a command
//!   (the yaw of a turn, [`crate::turning`]).
//! - Mid-stance is `phi_hip` rising through 0: the section the symmetry controllers measure.
//! - The flow before mid-stance never depends on the input (a model contract the sims rely
//!   on: a controller that decides at mid-stance cannot have acted earlier).
//!
//! The point walker ([`crate::SimpleWalker`]) is one implementation; each variant also
//! names the point walker it reduces to ([`Walker::point_limit`]) and a homotopy towards it
//! ([`Walker::homotopy`]), which is how its cycles are found (continuation from the point
//! walker's cycle) and how the limit tests compare it with today's walker.

use std::fmt::Debug;

use strider_hybrid::{
    linearize, stride, stride_observed, Advance, Fall, FallCause, HybridModel, Impact,
    Linearization, LinearizeError, Real, StrideOptions,
};

use crate::error::SimpleError;
use crate::walker::{PushOff, SimpleFall, SimpleWalker};

/// Push-off numbers of one impact.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImpactEnergy {
    /// Extension rate of the old stance leg at impact (m/s); > 0 pushes.
    pub pushoff_rate: f64,
    /// Energy added by the push-off (J).
    pub energy_added: f64,
    /// Energy lost at the heel strike (J).
    pub energy_lost: f64,
}

/// A variant of the very simple walker on the generic hybrid layer. See the module docs for
/// the state and input layout every implementation follows.
pub trait Walker<const N: usize, const M: usize>:
    HybridModel<N, M, Fall = SimpleFall> + Clone + Debug + PartialEq + Send + Sync
{
    /// The CLI name of the model (`point`, `massive-feet`, ...).
    fn model_name(&self) -> &'static str;

    /// Names of the state components (units in brackets).
    fn state_names(&self) -> [&'static str; N];

    /// Names of the input components.
    fn input_names(&self) -> [&'static str; M];

    /// The parameters every variant shares with the point walker (leg length, gravity, hip
    /// mass, push-off, friction, floor offset), embedded in each variant: the point walker it
    /// reduces to in its limit ([`Self::point_limit`]).
    fn point_params(&self) -> &SimpleWalker;

    /// The shared parameters, to change one ([`Self::with_gravity`], ...).
    fn point_params_mut(&mut self) -> &mut SimpleWalker;

    /// Leg length `l` (m): with [`Self::gravity`] the pendulum time scale `sqrt(l / g)`.
    fn leg_length(&self) -> f64 {
        self.point_params().leg_length
    }

    /// Gravitational acceleration `g` (m/s^2).
    fn gravity(&self) -> f64 {
        self.point_params().gravity
    }

    /// Checks every parameter; returns the model unchanged when all are valid.
    fn validated(self) -> Result<Self, SimpleError>;

    /// Mechanical energy (J) of the state of a step with input `u` (a swing leg with mass
    /// moves toward the placement after mid-stance), potential measured from the stance
    /// contact.
    fn energy<T: Real>(&self, x: &[T; N], u: &[T; M]) -> T;

    /// Whether a step-to-step invariant makes the cycles a one-parameter family (the
    /// balanced push-off): then [`Self::family_invariant`] is kept by every stride.
    fn has_family(&self) -> bool;

    /// The quantity every stride keeps when [`Self::has_family`]: the energy for a flow that
    /// conserves it, the remembered start-of-step energy for one that does not.
    fn family_invariant<T: Real>(&self, x: &[T; N], u: &[T; M]) -> T {
        self.energy(x, u)
    }

    /// Push-off and heel-strike energies of the impact at `x_minus` with input `u`.
    fn impact_energy(&self, x_minus: &[f64; N], u: &[f64; M]) -> ImpactEnergy;

    /// Force along the stance leg (N, > 0 pushes) at `x` in a step with input `u`.
    fn leg_force(&self, x: &[f64; N], u: &[f64; M]) -> f64;

    /// Hip position (m) relative to where the stance contact was at the start of the step,
    /// in the stance-left frame.
    fn hip_position(&self, x: &[f64; N]) -> [f64; 3];

    /// The new stance contact (m) relative to where the old one was at the start of the step,
    /// in the old stance-left frame, for the impact at `x_minus` with input `u`.
    fn next_foot(&self, x_minus: &[f64; N], u: &[f64; M]) -> [f64; 3];

    /// Step length and width (m) of the step ending at `x_minus` with input `u`: the forward
    /// and sideways distances between the old and the new stance contact.
    fn step_geometry(&self, x_minus: &[f64; N], u: &[f64; M]) -> (f64, f64) {
        let d = self.next_foot(x_minus, u);
        (d[0], d[1].abs())
    }

    /// Heading change (rad, about +z in the stance-left frame) of the new stance frame.
    fn yaw(&self, _u: &[f64; M]) -> f64 {
        0.0
    }

    /// The state after a horizontal hip velocity impulse `dv` (m/s) along the stance frame's
    /// `y` (> 0 toward the stance foot's side) in a step with input `u`; the stance contact
    /// takes what it can.
    fn push(&self, x: &[f64; N], u: &[f64; M], dv: f64) -> [f64; N];

    /// The same model with the floor under the next foot `dz` (m) higher than under the
    /// stance foot.
    fn with_floor_offset(&self, dz: f64) -> Self {
        let mut w = self.clone();
        w.point_params_mut().floor_offset = dz;
        w
    }

    /// The same model under gravity `g` (a controller's mismatched model).
    fn with_gravity(&self, g: f64) -> Self {
        let mut w = self.clone();
        w.point_params_mut().gravity = g;
        w
    }

    /// The same model with leg length `l` (m; a controller's mismatched model).
    fn with_leg_length(&self, l: f64) -> Self {
        let mut w = self.clone();
        w.point_params_mut().leg_length = l;
        w
    }

    /// The full input from a foot placement and a yaw command (ignored by models without a
    /// yaw input).
    fn input(&self, placement: [f64; 2], yaw: f64) -> [f64; M];

    /// The point walker this model reduces to in its limit (`m_f -> 0`, `r -> 0`, stiff
    /// knee, massless torso): its shared parameters.
    fn point_limit(&self) -> SimpleWalker {
        *self.point_params()
    }

    /// The model a fraction `t` of the way from its point limit (`t = 0`) to itself (`t = 1`).
    fn homotopy(&self, t: f64) -> Self;

    /// The post-impact state of this model that corresponds to a point-walker stride ending
    /// at `(x_minus, x_plus)` with placement `u`: the guess continuation starts from.
    fn lift(&self, x_minus: &[f64; 4], x_plus: &[f64; 4], u: &[f64; M]) -> [f64; N];

    /// Which components are unknowns when a family member is sought at a given
    /// `phi_hip_dot*` (or every non-structural one for an isolated cycle).
    fn cycle_unknowns(&self) -> [bool; N];

    /// Model-specific numbers of a cycle for reports (name, value).
    fn cycle_extras(&self, _x_star: &[f64; N], _u: &[f64; M]) -> Vec<(String, f64)> {
        Vec::new()
    }

    /// One stride `S(x, u)`.
    fn step(
        &self,
        x: &[f64; N],
        u: &[f64; M],
        opts: &StrideOptions,
    ) -> Result<Impact<N>, Fall<N, SimpleFall>> {
        stride(self, x, u, opts)
    }

    /// One stride with trajectory samples every `dt` s to `obs(t, x)`.
    fn step_observed(
        &self,
        x: &[f64; N],
        u: &[f64; M],
        opts: &StrideOptions,
        dt: f64,
        obs: &mut dyn FnMut(f64, &[f64; N]),
    ) -> Result<Impact<N>, Fall<N, SimpleFall>> {
        stride_observed(self, x, u, opts, Some((dt, obs)))
    }

    /// The stride and its exact Jacobians.
    fn step_linearized(
        &self,
        x: &[f64; N],
        u: &[f64; M],
        opts: &StrideOptions,
    ) -> Result<Linearization<N, M>, LinearizeError<N, SimpleFall>> {
        linearize(self, x, u, opts)
    }
}

/// Names of the stance leg's four states every variant starts with.
pub const LEG_STATE_NAMES: [&str; 4] = [
    "phi_hip (rad)",
    "phi_hip_dot (rad/s)",
    "phi_splay (rad)",
    "phi_splay_dot (rad/s)",
];

/// Names of the foot placement inputs.
pub const PLACEMENT_NAMES: [&str; 2] = ["u1 (swing phi_hip, rad)", "u2 (swing phi_splay, rad)"];

/// The state names of a variant: [`LEG_STATE_NAMES`], then its own (`N - 4` of them).
pub(crate) fn leg_states_then<const N: usize>(own: &[&'static str]) -> [&'static str; N] {
    debug_assert_eq!(own.len() + 4, N);
    std::array::from_fn(|i| {
        if i < 4 {
            LEG_STATE_NAMES[i]
        } else {
            own[i - 4]
        }
    })
}

/// The stance phase of any walker with its impact guard replaced (falls and internal events
/// are the walker's own, the reset is the identity).
struct Stance<'a, W> {
    walker: &'a W,
    end: StanceEnd,
}

/// Where [`Stance`] ends.
#[derive(Clone, Copy, PartialEq, Eq)]
enum StanceEnd {
    /// At mid-stance: the guard is `phi_hip`, rising through 0.
    MidStance,
    /// Never in an impact: integrating to a time (used to split a step at a push).
    Disarmed,
}

impl<W: Walker<N, M>, const N: usize, const M: usize> HybridModel<N, M> for Stance<'_, W> {
    type Fall = SimpleFall;
    fn flow<T: Real>(&self, x: &[T; N], u: &[T; M]) -> [T; N] {
        self.walker.flow(x, u)
    }
    fn flow_uses_input(&self) -> bool {
        self.walker.flow_uses_input()
    }
    fn guard<T: Real>(&self, x: &[T; N], _u: &[T; M]) -> T {
        match self.end {
            StanceEnd::MidStance => x[0],
            // Never strictly positive: the guard is never armed, so it never fires.
            StanceEnd::Disarmed => T::cst(-1.0),
        }
    }
    fn guard_direction(&self) -> strider_hybrid::Direction {
        match self.end {
            StanceEnd::MidStance => strider_hybrid::Direction::Rising,
            StanceEnd::Disarmed => strider_hybrid::Direction::Falling,
        }
    }
    fn reset<T: Real>(&self, x: &[T; N], _u: &[T; M]) -> [T; N] {
        *x
    }
    fn fall_event_count(&self) -> usize {
        self.walker.fall_event_count()
    }
    fn fall_events(&self, x: &[f64; N], u: &[f64; M], out: &mut [f64]) {
        self.walker.fall_events(x, u, out)
    }
    fn fall_event(&self, i: usize) -> (strider_hybrid::Direction, SimpleFall) {
        self.walker.fall_event(i)
    }
    fn internal_event_count(&self) -> usize {
        self.walker.internal_event_count()
    }
    fn internal_guard<T: Real>(&self, i: usize, x: &[T; N], u: &[T; M]) -> T {
        self.walker.internal_guard(i, x, u)
    }
    fn internal_direction(&self, i: usize) -> strider_hybrid::Direction {
        self.walker.internal_direction(i)
    }
    fn internal_reset<T: Real>(&self, i: usize, x: &[T; N], u: &[T; M]) -> [T; N] {
        self.walker.internal_reset(i, x, u)
    }
}

/// The state at mid-stance (`phi_hip = 0`) of the step starting at `x0`, and its time. The
/// swing foot is ignored (`u` only feeds a flow that, by contract, does not use it before
/// mid-stance): call it for a step that reaches mid-stance before impact.
pub fn midstance_of<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x0: &[f64; N],
    u: &[f64; M],
    opts: &StrideOptions,
) -> Result<(f64, [f64; N]), Fall<N, SimpleFall>> {
    let imp = stride(
        &Stance {
            walker: w,
            end: StanceEnd::MidStance,
        },
        x0,
        u,
        opts,
    )?;
    Ok((imp.t, imp.x_minus))
}

/// A trajectory observer: the sample interval (s) and `f(t, x)`.
pub type StateObserver<'a, const N: usize> = Option<(f64, &'a mut dyn FnMut(f64, &[f64; N]))>;

/// Integrates the stance phase from `x0` for `duration` s with the impact disarmed (the
/// state then), optionally sampling the trajectory. Falls are outcomes.
pub fn advance_disarmed<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x0: &[f64; N],
    u: &[f64; M],
    duration: f64,
    opts: &StrideOptions,
    obs: StateObserver<'_, N>,
) -> Result<Advance<N>, Fall<N, SimpleFall>> {
    let o = StrideOptions {
        t_max: duration,
        ..*opts
    };
    match stride_observed(
        &Stance {
            walker: w,
            end: StanceEnd::Disarmed,
        },
        x0,
        u,
        &o,
        obs,
    ) {
        Ok(imp) => Ok(Advance::Impact(imp)),
        Err(Fall {
            cause: FallCause::NoImpact,
            x,
            ..
        }) => Ok(Advance::Reached(x)),
        Err(f) => Err(f),
    }
}

/// Gradient in `x` of the family invariant at `(x, u)` (exact, dual numbers).
pub fn invariant_gradient<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x: &[f64; N],
    u: &[f64; M],
) -> [f64; N] {
    w.family_invariant(&strider_hybrid::seed(x), &strider_hybrid::lift(u))
        .du
}

/// Gradient in `x` of the energy at `(x, u)` (exact, dual numbers).
pub fn energy_gradient_of<W: Walker<N, M>, const N: usize, const M: usize>(
    w: &W,
    x: &[f64; N],
    u: &[f64; M],
) -> [f64; N] {
    w.energy(&strider_hybrid::seed(x), &strider_hybrid::lift(u))
        .du
}

/// The point walker (ch. 3) as one variant: its own state and input, nothing to lift.
impl Walker<4, 2> for SimpleWalker {
    fn model_name(&self) -> &'static str {
        "point"
    }
    fn state_names(&self) -> [&'static str; 4] {
        LEG_STATE_NAMES
    }
    fn input_names(&self) -> [&'static str; 2] {
        PLACEMENT_NAMES
    }
    fn point_params(&self) -> &SimpleWalker {
        self
    }
    fn point_params_mut(&mut self) -> &mut SimpleWalker {
        self
    }
    fn validated(self) -> Result<Self, SimpleError> {
        SimpleWalker::validated(self)
    }
    fn energy<T: Real>(&self, x: &[T; 4], _u: &[T; 2]) -> T {
        let (l, m, g) = (self.leg_length, self.mass, self.gravity);
        let cs = x[2].cos();
        (x[3] * x[3] + x[1] * x[1] * cs * cs) * (0.5 * m * l * l) + x[0].cos() * (m * g * l) * cs
    }
    fn has_family(&self) -> bool {
        matches!(self.push_off, PushOff::Balanced)
    }
    fn impact_energy(&self, x_minus: &[f64; 4], u: &[f64; 2]) -> ImpactEnergy {
        let d = self.impact(x_minus, u);
        ImpactEnergy {
            pushoff_rate: d.l_dot_minus,
            energy_added: 0.5 * self.mass * d.l_dot_minus * d.l_dot_minus,
            energy_lost: 0.5 * self.mass * d.l_dot_plus * d.l_dot_plus,
        }
    }
    fn leg_force(&self, x: &[f64; 4], _u: &[f64; 2]) -> f64 {
        SimpleWalker::leg_force(self, x)
    }
    fn hip_position(&self, x: &[f64; 4]) -> [f64; 3] {
        SimpleWalker::hip_position(self, x)
    }
    fn next_foot(&self, x_minus: &[f64; 4], u: &[f64; 2]) -> [f64; 3] {
        let p = SimpleWalker::hip_position(self, x_minus);
        let l = self.leg_length;
        let e_new = [u[1].cos() * u[0].sin(), u[1].sin(), u[1].cos() * u[0].cos()];
        std::array::from_fn(|i| p[i] - l * e_new[i])
    }
    fn step_geometry(&self, _x_minus: &[f64; 4], u: &[f64; 2]) -> (f64, f64) {
        // The symmetric cycle's closed forms: `2 l cos u2 |sin u1|` and `2 l sin u2`.
        let l = self.leg_length;
        (
            2.0 * l * u[1].cos() * u[0].sin().abs(),
            2.0 * l * u[1].sin(),
        )
    }
    fn push(&self, x: &[f64; 4], _u: &[f64; 2], dv: f64) -> [f64; 4] {
        // The rigid leg takes the radial part: only phi_splay_dot changes.
        let mut y = *x;
        y[3] -= dv * x[2].cos() / self.leg_length;
        y
    }
    fn input(&self, placement: [f64; 2], _yaw: f64) -> [f64; 2] {
        placement
    }
    fn homotopy(&self, _t: f64) -> Self {
        *self
    }
    fn lift(&self, _x_minus: &[f64; 4], x_plus: &[f64; 4], _u: &[f64; 2]) -> [f64; 4] {
        *x_plus
    }
    fn cycle_unknowns(&self) -> [bool; 4] {
        // With a given push-off the energy is a real state: both rates are unknowns.
        match self.push_off {
            PushOff::Balanced => [false, false, false, true],
            _ => [false, true, false, true],
        }
    }
}
