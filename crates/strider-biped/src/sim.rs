//! Time simulation of the biped: the stiff integrator between discrete changes, located
//! events for contact make/break, deferred floor switch-on, knee-lock engagement and falls.
//!
//! The discrete state ([`Mode`]) only changes at located events or between calls, so every
//! integration segment is smooth apart from the floor's kinks, which are events too.
//!
//! Integration: the options' method ([`MethodChoice`]: RODAS4, or Radau5 at
//! tight tolerances, where RODAS4 loses its order on the stiff holds and contacts) with
//! the analytic Jacobian ([`crate::jacobian`]) and the stage systems solved on the 14
//! velocities ([`crate::jacobian::ShiftedSolver`], real and complex shifts). In walking the
//! step size is set by accuracy, not stability: the stiff joint holds and knee locks
//! (kp 1e4), the aligner and the stance foot's friction ring down after every controller
//! event and are resolved to `atol` in the velocities. The W-method ROS34PW2 reuses its
//! Jacobian across steps, which went stale at every contact change (18% of its steps were
//! rejected); RODAS4 needs an exact Jacobian at every step, which differences (29 right-hand
//! sides) made too dear and the analytic one does not. A segment after an event starts
//! with the step size the integrator would have tried next.

use std::ops::ControlFlow;

use nalgebra::{Complex, DMatrix, DVector};
pub use strider_stiff::Crossing;
use strider_stiff::{integrate, IntegrationFailure, Method, Options, StiffSystem, Stop};

use crate::dynamics::Energy;
use crate::jacobian::JacobianWorkspace;
use crate::model::{Biped, Joint, Side, NQ, NV};
use crate::submodels::Mode;
pub use crate::supervisor::{FootReport, NoSupervisor, Probe, Supervisor};
use crate::{BipedError, Workspace};
use strider_contact::{rigid as rigid_floor, ContactMode};

pub use crate::layout::NY;

/// Event indices of [`BipedOde`].
const EV_FOOT: usize = 0; // + side: lowest point height above the floor
const EV_KNEE: usize = 2; // + side: knee angle while a lock waits to engage
const EV_FALL: usize = 4; // torso centre height above the fall threshold
const EV_LIFT: usize = 5; // + side: rigid/hybrid normal force of a foot in contact
const EV_SLIP: usize = 7; // + side: rigid stick: cone margin; rigid slide: slip along its start
const N_EVENTS: usize = 9;

/// How the integrator gets the Jacobian `∂f/∂y` of the biped's right-hand side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JacobianKind {
    /// [`Biped::analytic_jacobian`]: exact up to the differenced force laws, for a few
    /// right-hand sides' cost. The default.
    #[default]
    Analytic,
    /// Forward differences by the integrator (29 right-hand sides), kept for cross-checks.
    FiniteDifference,
}

/// The biped as a [`StiffSystem`] under a fixed mode.
pub(crate) struct BipedOde<'a> {
    pub(crate) biped: &'a Biped,
    pub(crate) ws: &'a mut Workspace,
    /// `None`: finite differences.
    pub(crate) jw: Option<&'a mut JacobianWorkspace>,
    pub(crate) mode: &'a Mode,
    pub(crate) fall_height: f64,
    pub(crate) sup: &'a dyn Supervisor,
    /// Rigid and hybrid floors: the feet's contact modes (`None`: compliant floor).
    pub(crate) contacts: Option<&'a [ContactMode; 2]>,
    /// The first evaluation that failed inside the integrator's callbacks (which cannot
    /// return errors); the segment's result is that error.
    pub(crate) error: Option<BipedError>,
}

impl StiffSystem for BipedOde<'_> {
    fn dim(&self) -> usize {
        NY
    }

    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        if let Some(contacts) = self.contacts {
            return self.biped.rhs_constrained(
                self.ws,
                self.mode,
                contacts,
                y.as_slice(),
                dy.as_mut_slice(),
                Some((self.sup, t)),
            );
        }
        self.biped.rhs(
            self.ws,
            self.mode,
            y.as_slice(),
            dy.as_mut_slice(),
            Some((self.sup, t)),
        );
    }

    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        f: &DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> bool {
        match self.jw.as_deref_mut() {
            // A failure (wrong lengths cannot happen here) falls back on differences.
            Some(jw) => self
                .biped
                .analytic_jacobian(
                    self.ws,
                    jw,
                    self.mode,
                    y.as_slice(),
                    f.as_slice(),
                    Some((self.sup, t)),
                    j,
                )
                .is_ok(),
            None => false,
        }
    }

    fn time_derivative(
        &mut self,
        t: f64,
        _y: &DVector<f64>,
        _f: &DVector<f64>,
        ft: &mut DVector<f64>,
    ) -> bool {
        // Only after an analytic Jacobian at the same state (the integrator's order).
        match self.jw.as_deref() {
            Some(jw) => self.biped.analytic_time_derivative(
                self.ws,
                jw,
                Some((self.sup, t)),
                ft.as_mut_slice(),
            ),
            None => false,
        }
    }

    fn factor_shifted(&mut self, c: f64, jac: &DMatrix<f64>) -> Option<bool> {
        // The structure is that of the analytic Jacobian; after differences (or a failed
        // analytic Jacobian) the integrator's dense LU is used.
        self.jw
            .as_deref_mut()
            .filter(|jw| jw.valid)
            .map(|jw| jw.solver.factor(c, jac))
    }

    fn solve_shifted(&mut self, b: &mut DVector<f64>) -> bool {
        match self.jw.as_deref() {
            Some(jw) => jw.solver.solve(b.as_mut_slice()),
            None => false,
        }
    }

    fn factor_shifted_complex(&mut self, c: Complex<f64>, jac: &DMatrix<f64>) -> Option<bool> {
        // Radau5's complex block, the same structured elimination.
        self.jw
            .as_deref_mut()
            .filter(|jw| jw.valid)
            .map(|jw| jw.solver_complex.factor(c, jac))
    }

    fn solve_shifted_complex(&mut self, b: &mut [Complex<f64>]) -> bool {
        match self.jw.as_deref() {
            Some(jw) => jw.solver_complex.solve(b),
            None => false,
        }
    }

    fn n_events(&self) -> usize {
        N_EVENTS + self.sup.n_events()
    }

    fn events(&mut self, t: f64, y: &DVector<f64>, out: &mut [f64]) {
        let (q, v) = y.as_slice().split_at(NQ);
        // Events need the kinematics and the floor's reports, not the accelerations (but a
        // rigid or hybrid floor's forces are the constraint solve's).
        let ok = match self.contacts {
            Some(c) => {
                self.biped
                    .evaluate_constrained(self.ws, self.mode, c, q, v, Some((self.sup, t)))
            }
            None => self
                .biped
                .prepare_forces(self.ws, self.mode, q, v, Some((self.sup, t))),
        };
        let feet = match ok {
            Ok(()) => self.ws.feet,
            Err(e) => {
                self.error.get_or_insert(e);
                [FootReport::default(); 2]
            }
        };
        {
            let probe = Probe {
                biped: self.biped,
                t,
                q: self.ws.q_normalised(),
                v,
                data: &self.ws.data,
                feet: &feet,
            };
            self.sup.events(&probe, &mut out[N_EVENTS..]);
        }
        for side in Side::BOTH {
            let s = side.index();
            let sw = self.mode.floors[s];
            let in_contact = self.contacts.is_some_and(|c| c[s].in_contact());
            // A constrained floor's foot in flight may start at h = 0 up to rounding (it
            // just lifted off): the touchdown is located half the touch tolerance below, so
            // a foot that never rose still makes its crossing.
            let offset = if self.contacts.is_some() && sw.active {
                0.5 * crate::constrained::TOUCH_HEIGHT
            } else {
                0.0
            };
            out[EV_FOOT + s] = match feet[s].contact {
                Some(c) if (sw.active || sw.armed) && !in_contact => offset - c.penetration,
                _ => 1.0,
            };
            out[EV_LIFT + s] = 1.0;
            out[EV_SLIP + s] = 1.0;
            if let Some(contacts) = self.contacts {
                let rep = &self.ws.constraints;
                let p = &self.biped.config.floor;
                if contacts[s].in_contact() {
                    out[EV_LIFT + s] = rep.lambda[s][0];
                }
                match contacts[s] {
                    ContactMode::Stick => {
                        out[EV_SLIP + s] = rigid_floor::cone_margin(p, rep.lambda[s].as_slice())
                    }
                    ContactMode::Slide { direction } => {
                        out[EV_SLIP + s] =
                            crate::constrained::slide_event(rep.u[s].as_slice(), &direction);
                    }
                    _ => {}
                }
            }
            let lock = self.mode.knee_locks[s];
            out[EV_KNEE + s] = if lock.locked && !lock.engaged {
                q[Biped::q_index(Joint::Knee.of(side))]
            } else {
                1.0
            };
        }
        out[EV_FALL] = q[2] - self.fall_height;
    }

    fn event_direction(&self, index: usize) -> Crossing {
        match index {
            EV_FOOT | 1 => Crossing::Both,
            i if i >= N_EVENTS => self.sup.event_direction(i - N_EVENTS),
            _ => Crossing::Falling,
        }
    }
}

/// Something that happened at a located instant. (The walking controller's *touchdown*,
/// the swing foot's load reaching a threshold, is its own event, not this contact.)
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SimEvent {
    /// The foot's lowest point entered the floor (contact made).
    Contact {
        /// Which foot.
        side: Side,
        /// When (s).
        t: f64,
    },
    /// The foot's lowest point left the floor.
    Liftoff {
        /// Which foot.
        side: Side,
        /// When (s).
        t: f64,
    },
    /// An armed floor switch-on took effect.
    FloorOn {
        /// Which foot.
        side: Side,
        /// When (s).
        t: f64,
    },
    /// A knee lock engaged at full extension.
    KneeLocked {
        /// Which knee.
        side: Side,
        /// When (s).
        t: f64,
    },
}

/// Why the biped counts as fallen: the simulation's own reasons and the walk runner's.
/// Serialised (and displayed) as the sentence that says it.
#[derive(Clone, Debug, PartialEq)]
pub enum FallReason {
    /// The torso's centre went below the fall height (m).
    TorsoLow {
        /// The fall height (m).
        height: f64,
    },
    /// No walking-controller touchdown within the longest step allowed (s).
    Stalled {
        /// The longest step (s).
        max_step_time: f64,
    },
    /// The walking controller stopped the simulation without a touchdown.
    NoTouchdown,
    /// The torso's z axis tilted more than `limit` from vertical at a touchdown (rad).
    TorsoTilted {
        /// The limit (rad).
        limit: f64,
    },
}

impl std::fmt::Display for FallReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FallReason::TorsoLow { height } => write!(f, "torso centre below {height:.3} m"),
            FallReason::Stalled { max_step_time } => {
                write!(f, "no touchdown within {max_step_time} s (stalled)")
            }
            FallReason::NoTouchdown => write!(f, "controller stopped without a touchdown"),
            FallReason::TorsoTilted { limit } => write!(f, "torso tilted more than {limit} rad"),
        }
    }
}

impl serde::Serialize for FallReason {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

/// A fall: why and when. Falling is an outcome, not an error.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FallReport {
    /// Why.
    pub reason: FallReason,
    /// When (s).
    pub t: f64,
}

/// Integrator counters accumulated over a simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SimStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations by the integrator (including finite-difference Jacobians).
    pub rhs_evaluations: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// Integration segments (restarts after events).
    pub segments: usize,
    /// Rigid and hybrid floors: contact-space constraint solves (right-hand sides,
    /// events and samples with a foot in contact).
    pub constraint_solves: u64,
    /// Rigid and hybrid floors: impacts applied at touchdowns.
    pub impacts: usize,
    /// Rigid and hybrid floors: largest |h| (m) removed by the projection at an event.
    pub max_projection: f64,
}

/// One output sample: the state and what the floor and joints do at that instant.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Configuration (15).
    pub q: DVector<f64>,
    /// Velocity (14).
    pub v: DVector<f64>,
    /// Floor reports, left then right.
    pub feet: [FootReport; 2],
    /// Joint torques of the submodels (N m), in joint order.
    pub joint_torques: [f64; 8],
    /// The actuators' share of `joint_torques` (see [`Workspace::actuator_torques`]).
    pub actuator_torques: [f64; 8],
    /// The aligner's torque on the torso (world frame, N m).
    pub aligner_torque: nalgebra::Vector3<f64>,
}

/// The stiff integrator's method (`SimulationOptions::method`, CLI `--method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodChoice {
    /// Chosen by the tolerance, as measured on the biped's scenarios and walks
    /// (`docs/decisions.md`, "Stiff integration at tight tolerances"): RODAS4 for
    /// `rtol` above [`MethodChoice::RADAU5_BELOW`], Radau5 at and below it.
    #[default]
    Auto,
    /// RODAS4 (order 4, Jacobian at every step).
    Rodas4,
    /// The W-method ROS34PW2 (order 3, Jacobian reused across steps).
    Ros34pw2,
    /// Radau IIA (order 5, simplified Newton, Jacobian reused while Newton converges fast).
    Radau5,
}

impl MethodChoice {
    /// `Auto` picks Radau5 for `rtol` at or below this.
    pub const RADAU5_BELOW: f64 = 1e-7;

    /// The method used at relative tolerance `rtol`.
    pub fn resolve(self, rtol: f64) -> Method {
        match self {
            MethodChoice::Auto if rtol <= Self::RADAU5_BELOW => Method::Radau5,
            MethodChoice::Auto | MethodChoice::Rodas4 => Method::Rodas4,
            MethodChoice::Ros34pw2 => Method::Ros34pw2,
            MethodChoice::Radau5 => Method::Radau5,
        }
    }
}

impl From<Method> for MethodChoice {
    fn from(m: Method) -> Self {
        match m {
            Method::Rodas4 => MethodChoice::Rodas4,
            Method::Ros34pw2 => MethodChoice::Ros34pw2,
            Method::Radau5 => MethodChoice::Radau5,
        }
    }
}

/// How a biped is simulated: the integrator, its tolerances and the output sampling. One
/// validated struct, apart from the model, so changing a tolerance rebuilds nothing.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationOptions {
    /// The integration method (default: chosen by `rtol`, see [`MethodChoice::Auto`]).
    pub method: MethodChoice,
    /// How the integrator gets the Jacobian.
    pub jacobian: JacobianKind,
    /// Relative tolerance, `0 < rtol < 1`.
    pub rtol: f64,
    /// Absolute tolerance (m, rad, m/s, rad/s alike), > 0.
    pub atol: f64,
    /// Largest step (s), > 0.
    pub max_step: f64,
    /// Spacing of output samples (s), >= [`strider_numerics::limits::MIN_SAMPLE_DT`]; `inf`
    /// for none but the first.
    pub sample_dt: f64,
    /// A segment after an event starts with the step size the integrator would have tried
    /// next (`true`) or with a fresh initial-step estimate.
    pub restart_with_h_next: bool,
    /// Fixed-step integration with this step (s), for measuring a method's observed
    /// order; `None` (the default): adaptive. The tolerances then only scale Radau5's
    /// Newton test.
    pub fixed_step: Option<f64>,
    /// The velocities' absolute tolerance as a multiple of `atol` (the positions' and
    /// angles'), in `[1, 1e4]`; 1 (the default) weighs every component alike. A ratio
    /// `s` is the time scale `atol / atol_v = 1/s` (s) over which a velocity error may act
    /// before it is a position error of `atol`: `s = 1 / max_step` (100 at the default
    /// 10 ms) asks no more of a velocity than its effect on the positions over one of the
    /// longest steps.
    pub velocity_atol_scale: f64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        SimulationOptions {
            method: MethodChoice::Auto,
            jacobian: JacobianKind::Analytic,
            rtol: 1e-6,
            atol: 1e-8,
            max_step: 0.01,
            sample_dt: 1e-3,
            restart_with_h_next: true,
            fixed_step: None,
            velocity_atol_scale: 1.0,
        }
    }
}

impl SimulationOptions {
    /// These options with `rtol` and `atol = rtol / 100`, the pairing of the gait finders.
    pub fn with_rtol(self, rtol: f64) -> Self {
        SimulationOptions {
            rtol,
            atol: rtol * 1e-2,
            ..self
        }
    }

    /// These options with samples every `sample_dt` seconds.
    pub fn with_sample_dt(self, sample_dt: f64) -> Self {
        SimulationOptions { sample_dt, ..self }
    }

    /// Checks every value; the error names the first bad one and its accepted range.
    pub fn validate(&self) -> Result<(), BipedError> {
        let bad = |name: &str, v: f64, range: &str| {
            Err(BipedError::Config(format!(
                "simulation.{name} = {v}; accepted: {range}"
            )))
        };
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            return bad("rtol", self.rtol, "0 < rtol < 1");
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol", self.atol, "finite and > 0");
        }
        if !(self.max_step.is_finite() && self.max_step > 0.0) {
            return bad("max_step", self.max_step, "finite and > 0 s");
        }
        strider_numerics::limits::sample_dt("simulation.sample_dt", self.sample_dt, 0.0)
            .map_err(|e| BipedError::Config(e.to_string()))?;
        if !(1.0..=1e4).contains(&self.velocity_atol_scale) {
            return bad(
                "velocity_atol_scale",
                self.velocity_atol_scale,
                "in [1, 1e4] (a multiple of atol)",
            );
        }
        if let Some(h) = self.fixed_step {
            if !(h.is_finite() && h > 0.0 && h <= self.max_step) {
                return bad("fixed_step", h, "finite, > 0 and <= max_step");
            }
        }
        Ok(())
    }

    /// [`SimulationOptions::validate`], and that a run of at most `horizon` seconds stays
    /// within [`strider_numerics::limits::MAX_SAMPLES`] samples and, with a fixed step,
    /// [`strider_numerics::limits::MAX_FIXED_STEPS`] steps.
    pub fn validate_for(&self, horizon: f64) -> Result<(), BipedError> {
        self.validate()?;
        strider_numerics::limits::sample_dt("simulation.sample_dt", self.sample_dt, horizon)
            .map_err(|e| BipedError::Config(e.to_string()))?;
        self.validate_fixed_step(horizon)
    }

    /// With a fixed step: that a run of at most `horizon` seconds takes at most
    /// [`strider_numerics::limits::MAX_FIXED_STEPS`] steps.
    pub fn validate_fixed_step(&self, horizon: f64) -> Result<(), BipedError> {
        match self.fixed_step {
            Some(h) => strider_numerics::limits::fixed_step("simulation.fixed_step", h, horizon)
                .map_err(|e| BipedError::Config(e.to_string())),
            None => Ok(()),
        }
    }
}

/// A running simulation: the biped, its discrete mode, its state and counters.
pub struct Simulation {
    /// The biped.
    pub biped: Biped,
    /// The current discrete state; a controller may change it between calls to
    /// [`Simulation::advance`].
    pub mode: Mode,
    /// Time (s).
    pub t: f64,
    /// State `[q; v]` (29).
    pub y: DVector<f64>,
    /// Counters so far.
    pub stats: SimStats,
    /// Events so far, in order.
    pub events: Vec<SimEvent>,
    /// The torso centre's height below which the biped counts as fallen (m).
    pub fall_height: f64,
    /// How it is integrated and sampled (samples come from the dense output).
    settings: SimulationOptions,
    options: Options,
    h_next: Option<f64>,
    ws: Workspace,
    jac_ws: JacobianWorkspace,
    obs_ws: Workspace,
    next_sample: f64,
    touching: [bool; 2],
    /// Rigid and hybrid floors: each foot's contact mode, left then right (always
    /// [`ContactMode::Flight`] on the compliant floor).
    pub contacts: [ContactMode; 2],
}

/// The integrator gave up: a numerical breakdown (step size below its floor, a non-finite
/// right-hand side, ...), reported as its own outcome with its time rather than as a fall
/// or a NaN passed on. It says the model or its parameters left what the integrator can
/// follow (a floor stiffness of 1e12 N/m, a 1 km step), not what the walker did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct NumericalFailure {
    /// What failed.
    #[serde(serialize_with = "display")]
    pub reason: IntegrationFailure,
    /// Simulated time of the last good state (s).
    pub t: f64,
}

fn display<S: serde::Serializer>(r: &IntegrationFailure, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(r)
}

impl std::fmt::Display for NumericalFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "numerical failure at {:.3} s: {}", self.t, self.reason)
    }
}

/// How a call to [`Simulation::advance`] ended.
#[derive(Clone, Debug, PartialEq)]
pub enum SimEnd {
    /// The end time was reached.
    Reached,
    /// The biped fell.
    Fell(FallReport),
    /// The integrator failed (not a fall).
    NumericalFailure(NumericalFailure),
    /// The observer asked to stop.
    Interrupted,
    /// The supervisor asked to stop at its event `event` (its own index, from 0).
    Stopped {
        /// Which of the supervisor's events.
        event: usize,
    },
}

/// The stiff integrator's options for `settings`.
pub(crate) fn integrator_options(settings: &SimulationOptions) -> Options {
    Options {
        method: settings.method.resolve(settings.rtol),
        rtol: settings.rtol,
        atol: settings.atol,
        max_step: settings.max_step,
        fixed_step: settings.fixed_step,
        // Positions and angles first, then the velocities (`layout`'s y = [q; v]).
        atol_vec: (settings.velocity_atol_scale != 1.0).then(|| {
            (0..NY)
                .map(|i| match i < NQ {
                    true => settings.atol,
                    false => settings.atol * settings.velocity_atol_scale,
                })
                .collect()
        }),
        ..Options::default()
    }
}

fn check_finite(name: &str, x: &[f64], len: usize) -> Result<(), BipedError> {
    if x.len() != len {
        return Err(BipedError::State(format!(
            "{name} has {} entries; accepted: exactly {len}",
            x.len()
        )));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(BipedError::State(format!(
            "{name}[{i}] = {}; accepted: finite",
            x[i]
        )));
    }
    Ok(())
}

impl Biped {
    /// Floor reports at `(q, v)` under `mode` without the dynamics (for events and output).
    pub fn feet_now(
        &self,
        ws: &mut Workspace,
        mode: &Mode,
        q: &[f64],
        v: &[f64],
    ) -> [FootReport; 2] {
        match self.evaluate(ws, mode, q, v) {
            Ok(e) => *e.feet,
            Err(_) => [FootReport::default(); 2],
        }
    }

    /// Checks a state's lengths, finiteness and quaternion.
    pub fn check_state(q: &[f64], v: &[f64]) -> Result<(), BipedError> {
        check_finite("q", q, NQ)?;
        check_finite("v", v, NV)?;
        let n = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
        if (n - 1.0).abs() > 1e-6 {
            return Err(BipedError::State(format!(
                "torso quaternion (q[3..7]) has norm {n}; accepted: 1 within 1e-6"
            )));
        }
        Ok(())
    }
}

impl Simulation {
    /// A simulation from `(q, v)` at `t = 0` under `mode`, integrated and sampled as
    /// `settings` says. Floor switches armed in `mode` are completed at once if the foot is
    /// already out of the floor.
    pub fn new(
        biped: Biped,
        q: &[f64],
        v: &[f64],
        mode: Mode,
        settings: &SimulationOptions,
    ) -> Result<Self, BipedError> {
        Biped::check_state(q, v)?;
        settings.validate()?;
        let options = integrator_options(settings);
        let mut y = DVector::zeros(NY);
        y.as_mut_slice()[..NQ].copy_from_slice(q);
        y.as_mut_slice()[NQ..].copy_from_slice(v);
        let ws = Workspace::new(&biped);
        let jac_ws = JacobianWorkspace::new(&biped);
        let obs_ws = Workspace::new(&biped);
        let fall_height = 0.5 * biped.config.standing_hip_height();
        let mut sim = Simulation {
            biped,
            mode,
            t: 0.0,
            y,
            stats: SimStats::default(),
            events: Vec::new(),
            fall_height,
            settings: *settings,
            options,
            h_next: None,
            ws,
            jac_ws,
            obs_ws,
            next_sample: 0.0,
            touching: [false; 2],
            contacts: [ContactMode::Flight; 2],
        };
        sim.settle_switches();
        // Feet already in the floor at the start are not touchdowns.
        sim.events.clear();
        Ok(sim)
    }

    /// Adds `dv` (world frame, m/s) to the torso's velocity: a push or a kick. The state
    /// stores the torso's linear velocity in the torso frame, so `dv` is rotated into it.
    pub fn kick_torso(&mut self, dv: nalgebra::Vector3<f64>) {
        let body = crate::model::torso_orientation(self.q()).inverse() * dv;
        for k in 0..3 {
            self.y[NQ + k] += body[k];
        }
    }

    /// The integration and sampling settings in use.
    pub fn options(&self) -> &SimulationOptions {
        &self.settings
    }

    /// The integration method in use (the options' [`MethodChoice`] resolved at their
    /// `rtol`).
    pub fn method(&self) -> Method {
        self.options.method
    }

    /// Uses `settings` for the following segments (validated first).
    pub fn set_options(&mut self, settings: &SimulationOptions) -> Result<(), BipedError> {
        settings.validate()?;
        self.settings = *settings;
        self.options = integrator_options(settings);
        if !settings.restart_with_h_next {
            self.h_next = None;
        }
        Ok(())
    }

    /// Configuration now.
    pub fn q(&self) -> &[f64] {
        &self.y.as_slice()[..NQ]
    }

    /// Velocity now.
    pub fn v(&self) -> &[f64] {
        &self.y.as_slice()[NQ..]
    }

    /// Floor reports now.
    pub fn feet(&mut self) -> [FootReport; 2] {
        let (q, v) = self.y.as_slice().split_at(NQ);
        if self.biped.config.floor.model.is_constrained() {
            let r = self.biped.evaluate_constrained(
                &mut self.ws,
                &self.mode,
                &self.contacts,
                q,
                v,
                None,
            );
            return match r {
                Ok(()) => self.ws.feet,
                Err(_) => [FootReport::default(); 2],
            };
        }
        self.biped.feet_now(&mut self.ws, &self.mode, q, v)
    }

    /// Rigid and hybrid floors: the constraint report now (forces, row velocities,
    /// heights), after [`Simulation::feet`].
    pub fn constraints(&mut self) -> crate::supervisor::ConstraintReport {
        let _ = self.feet();
        self.ws.constraints
    }

    /// Hands the supervisor its event `index` at time `t` (the floor's forces evaluated by
    /// the floor model in use), then settles the switches its mode change asks for.
    fn fire_supervisor_event(
        &mut self,
        sup: &mut dyn Supervisor,
        index: usize,
        t: f64,
    ) -> Result<ControlFlow<()>, BipedError> {
        let (q, v) = self.y.as_slice().split_at(NQ);
        if self.biped.config.floor.model.is_constrained() {
            self.biped.evaluate_constrained(
                &mut self.ws,
                &self.mode,
                &self.contacts,
                q,
                v,
                Some((&*sup, t)),
            )?;
        } else {
            self.biped
                .evaluate_controlled(&mut self.ws, &self.mode, q, v, Some((&*sup, t)))?;
        }
        let probe = Probe {
            biped: &self.biped,
            t,
            q: self.ws.q_normalised(),
            v,
            data: &self.ws.data,
            feet: &self.ws.feet,
        };
        let flow = sup.on_event(index, &probe, &mut self.mode);
        self.settle_switches();
        Ok(flow)
    }

    /// A supervisor's event functions now, on a rigid or hybrid floor with a supervisor
    /// that has events (`None` otherwise).
    fn supervisor_events(&mut self, sup: &dyn Supervisor, t: f64) -> Option<Vec<f64>> {
        if !self.biped.config.floor.model.is_constrained() || sup.n_events() == 0 {
            return None;
        }
        let (q, v) = self.y.as_slice().split_at(NQ);
        self.biped
            .evaluate_constrained(
                &mut self.ws,
                &self.mode,
                &self.contacts,
                q,
                v,
                Some((sup, t)),
            )
            .ok()?;
        let probe = Probe {
            biped: &self.biped,
            t,
            q: self.ws.q_normalised(),
            v,
            data: &self.ws.data,
            feet: &self.ws.feet,
        };
        let mut out = vec![0.0; sup.n_events()];
        sup.events(&probe, &mut out);
        Some(out)
    }

    /// Floor-model dispatch at an event on a rigid or hybrid floor: projection, impacts
    /// and the choice of contact modes ([`crate::constrained::settle_contacts`]). A
    /// failure (a singular contact set) leaves the modes as they were; the next segment
    /// then reports the trouble as a numerical failure.
    fn settle_constrained(&mut self) {
        // A foot resting on a constrained floor sits at h = 0 up to rounding: an armed
        // switch-on completes within the touch tolerance (instead of waiting for a
        // penetration of 1e-17 m to change sign).
        let feet = self.feet();
        for side in Side::BOTH {
            if let Some(c) = feet[side.index()].contact {
                let t = self.t;
                let sw = &mut self.mode.floors[side.index()];
                if sw.update(c.penetration - crate::constrained::TOUCH_HEIGHT) {
                    self.events.push(SimEvent::FloorOn { side, t });
                }
            }
        }
        if let Ok(s) = crate::constrained::settle_contacts(
            &self.biped,
            &mut self.ws,
            &self.mode,
            &mut self.contacts,
            &mut self.y,
        ) {
            self.stats.impacts += s.impacts;
            self.stats.max_projection = self.stats.max_projection.max(s.projected);
        }
    }

    /// Mechanical energy now.
    pub fn energy(&mut self) -> Energy {
        let (q, v) = self.y.as_slice().split_at(NQ);
        // The state's lengths are fixed by construction, so this cannot fail.
        self.biped
            .energy(&mut self.ws, &self.mode, q, v)
            .unwrap_or_default()
    }

    /// Records touchdowns and lift-offs (several feet may cross at one located instant, so
    /// this compares every foot rather than trusting the event's index), completes armed
    /// floor switches and engages knee locks that are due.
    fn settle_switches(&mut self) {
        let constrained = self.biped.config.floor.model.is_constrained();
        if constrained {
            self.settle_constrained();
        }
        let feet = self.feet();
        for side in Side::BOTH {
            let s = side.index();
            let touching = if constrained {
                self.contacts[s].in_contact()
            } else {
                feet[s].floor_on && feet[s].contact.is_some_and(|c| c.penetration > 0.0)
            };
            if touching != self.touching[s] {
                self.touching[s] = touching;
                let t = self.t;
                self.events.push(if touching {
                    SimEvent::Contact { side, t }
                } else {
                    SimEvent::Liftoff { side, t }
                });
            }
            if let Some(c) = feet[s].contact {
                if self.mode.floors[s].update(c.penetration) {
                    self.events.push(SimEvent::FloorOn { side, t: self.t });
                }
            }
            let knee = self.y[Biped::q_index(Joint::Knee.of(side))];
            let lock = &mut self.mode.knee_locks[s];
            if lock.locked && !lock.engaged && knee <= 0.0 {
                lock.engaged = true;
                self.events.push(SimEvent::KneeLocked { side, t: self.t });
            }
        }
    }

    /// Integrates to `t_end`, handling the internal events, calling `observer` with a
    /// sample every [`SimulationOptions::sample_dt`] (and at `t = 0` on the first call).
    /// Returns early if the biped falls or the observer breaks.
    pub fn advance<O>(&mut self, t_end: f64, observer: O) -> Result<SimEnd, BipedError>
    where
        O: FnMut(&Sample) -> ControlFlow<()>,
    {
        self.advance_with(t_end, &mut NoSupervisor, observer)
    }

    /// [`Simulation::advance`] under a controller: its torques act inside the dynamics, its
    /// events are located with the model's and handed to [`Supervisor::on_event`].
    pub fn advance_with<O>(
        &mut self,
        t_end: f64,
        sup: &mut dyn Supervisor,
        mut observer: O,
    ) -> Result<SimEnd, BipedError>
    where
        O: FnMut(&Sample) -> ControlFlow<()>,
    {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(BipedError::State(format!(
                "end time {t_end} s; accepted: finite and >= the current time {} s",
                self.t
            )));
        }
        loop {
            if self.t >= t_end {
                return Ok(SimEnd::Reached);
            }
            // The supervisor or the mode may have changed since the last segment.
            self.jac_ws.reset_supervisor_pattern();
            if self.biped.config.floor.model.is_constrained() {
                // A floor switched on or off between calls changes the constraints.
                self.settle_switches();
            }
            let integration = {
                let biped = &self.biped;
                let mode = self.mode;
                let obs_ws = &mut self.obs_ws;
                let next_sample = &mut self.next_sample;
                let dt = self.settings.sample_dt;
                let mut sample_error = None;
                let sup_ref: &dyn Supervisor = &*sup;
                let constrained = biped.config.floor.model.is_constrained();
                let contacts = self.contacts;
                let mut ode = BipedOde {
                    biped,
                    ws: &mut self.ws,
                    // The analytic Jacobian is the compliant floor's; a constrained floor's
                    // is differenced.
                    jw: match self.settings.jacobian {
                        JacobianKind::Analytic if !constrained => Some(&mut self.jac_ws),
                        _ => None,
                    },
                    mode: &mode,
                    fall_height: self.fall_height,
                    sup: sup_ref,
                    contacts: constrained.then_some(&contacts),
                    error: None,
                };
                let mut buf = DVector::zeros(NY);
                let mut options = self.options.clone();
                options.h0 = self.h_next.filter(|_| self.settings.restart_with_h_next);
                let integration = integrate(&mut ode, self.t, &self.y, t_end, &options, |step| {
                    while *next_sample <= step.t1() + 1e-12 {
                        let ts = *next_sample;
                        if ts < step.t0() - 1e-12 {
                            *next_sample += dt;
                            continue;
                        }
                        step.eval(ts.min(step.t1()), &mut buf);
                        let (q, v) = buf.as_slice().split_at(NQ);
                        // A sample reports forces and torques, not accelerations: no ABA (but
                        // a constrained floor's forces need the solve).
                        let evaluated = if constrained {
                            biped.evaluate_constrained(
                                obs_ws,
                                &mode,
                                &contacts,
                                q,
                                v,
                                Some((sup_ref, ts)),
                            )
                        } else {
                            biped.prepare_forces(obs_ws, &mode, q, v, Some((sup_ref, ts)))
                        };
                        if let Err(e) = evaluated {
                            sample_error = Some(e);
                            return ControlFlow::Break(());
                        }
                        let sample = Sample {
                            t: ts,
                            q: DVector::from_column_slice(q),
                            v: DVector::from_column_slice(v),
                            feet: obs_ws.feet,
                            joint_torques: obs_ws.joint_torques,
                            actuator_torques: obs_ws.actuator_torques,
                            aligner_torque: obs_ws.aligner_torque,
                        };
                        *next_sample = ts + dt;
                        if observer(&sample).is_break() {
                            return ControlFlow::Break(());
                        }
                    }
                    ControlFlow::Continue(())
                })
                .map_err(|e| BipedError::State(e.to_string()))?;
                if let Some(e) = sample_error.or(ode.error) {
                    return Err(e);
                }
                integration
            };
            // A research tool may be watching the segments (`crate::segments`); the
            // supervisor and the mode are still those the segment was integrated under.
            crate::segments::notify(&crate::segments::Segment {
                biped: &self.biped,
                mode: &self.mode,
                sup: &*sup,
                contacts: self
                    .biped
                    .config
                    .floor
                    .model
                    .is_constrained()
                    .then_some(&self.contacts),
                t0: self.t,
                y0: self.y.as_slice(),
                t1: integration.t(),
                y1: integration.y().as_slice(),
                stats: integration.stats,
            });
            self.h_next = Some(integration.h_next).filter(|h| *h > 0.0 && h.is_finite());
            let st = integration.stats;
            self.stats.steps += st.steps;
            self.stats.rejected += st.rejected;
            self.stats.rhs_evaluations += st.rhs_evals;
            self.stats.jacobians += st.jac_evals;
            self.stats.segments += 1;
            self.stats.constraint_solves =
                self.ws.constraint_solves + self.obs_ws.constraint_solves;
            match integration.stop {
                Stop::End { t, y } => {
                    self.t = t;
                    self.y = y;
                    return Ok(SimEnd::Reached);
                }
                Stop::Interrupted { t, y } => {
                    self.t = t;
                    self.y = y;
                    return Ok(SimEnd::Interrupted);
                }
                Stop::Failure { reason, t, y } => {
                    self.t = t;
                    self.y = y;
                    // A numerical breakdown of a physical simulation: report it as an
                    // outcome with its time rather than passing a NaN on, and not as a
                    // fall (the walker did not fall; the integration could not go on).
                    return Ok(SimEnd::NumericalFailure(NumericalFailure { reason, t }));
                }
                Stop::Event {
                    index,
                    direction,
                    t,
                    y,
                } => {
                    self.t = t;
                    self.y = y;
                    match index {
                        EV_FALL => {
                            return Ok(SimEnd::Fell(FallReport {
                                reason: FallReason::TorsoLow {
                                    height: self.fall_height,
                                },
                                t,
                            }))
                        }
                        i if i >= N_EVENTS => {
                            self.settle_switches();
                            if self.fire_supervisor_event(sup, i - N_EVENTS, t)?.is_break() {
                                return Ok(SimEnd::Stopped {
                                    event: i - N_EVENTS,
                                });
                            }
                            continue;
                        }
                        _ => {}
                    }
                    let _ = direction;
                    // Floor-model dispatch: an impact makes the contact forces jump, which
                    // a supervisor's events (say, a touchdown by normal force) cannot see
                    // by sign changes within a segment; fire those that jumped.
                    let before = self.supervisor_events(&*sup, t);
                    self.settle_switches();
                    if let Some(before) = before {
                        let after = self.supervisor_events(&*sup, t).unwrap_or_default();
                        let jumped = (0..before.len().min(after.len())).find(|&i| {
                            (before[i] < 0.0) != (after[i] < 0.0)
                                && sup.event_direction(i).accepts(before[i], after[i])
                        });
                        if let Some(i) = jumped {
                            if self.fire_supervisor_event(sup, i, t)?.is_break() {
                                return Ok(SimEnd::Stopped { event: i });
                            }
                        }
                    }
                }
            }
        }
    }
}
