//! A controlled turn by a commanded angle (thesis §4.2.6) on the walker with a yaw input
//! ([`strider_simple::TurningWalker`]).
//!
//! The heading command is spread over `turn_steps` steps with a smooth ramp: the world yaw of
//! step `k` is `angle (S((k - k0 + 1) / n) - S((k - k0) / n))`, `S` the quintic smoothstep, so the
//! yaws sum to the angle exactly and start and end gently. A foot-placement controller (any
//! [`Controller`], typically the symmetry controller, which sees the yaw in its
//! [`crate::Measurement`]) keeps the walker balanced; the turn succeeds when the walker keeps
//! walking and its direction of travel (the line through successive same-side footprints)
//! has turned by the commanded angle.

use strider_simple::{
    circle_gait, find_cycle, CircleGait, CycleOptions, LimitCycle, SimpleWalker, SpeedSpec,
    TurningWalker, Walker, World,
};

use crate::controller::{Controller, Symmetry};
use crate::sim::{simulate_commanded, Disturbances, RunOutcome, SimOptions};
use crate::{invalid, ControlError, DEFAULT_LINEAR_GAIN};

/// Largest number of steps a turn may span (each step is a stride to integrate).
pub const MAX_TURN_STEPS: usize = 10_000;

/// What to turn and how.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TurnSpec {
    /// Heading change (rad, > 0 turns left), `|angle| <= 2 pi`.
    pub angle: f64,
    /// Steps the yaw is spread over.
    pub turn_steps: usize,
    /// Straight steps before the turn.
    pub before: usize,
    /// Straight steps after it.
    pub after: usize,
}

impl TurnSpec {
    /// Checks the spec: a finite angle within a full turn, step counts within the limits.
    pub fn validated(self) -> Result<Self, ControlError> {
        if !(self.angle.is_finite() && self.angle.abs() <= std::f64::consts::TAU) {
            return Err(invalid("turn angle", self.angle, "|angle| <= 2 pi rad"));
        }
        if !(1..=MAX_TURN_STEPS).contains(&self.turn_steps) {
            return Err(invalid(
                "turn steps",
                self.turn_steps,
                &format!("1..={MAX_TURN_STEPS} steps"),
            ));
        }
        for (name, v) in [("steps before", self.before), ("steps after", self.after)] {
            if !(2..=MAX_TURN_STEPS).contains(&v) {
                return Err(invalid(name, v, &format!("2..={MAX_TURN_STEPS} steps")));
            }
        }
        Ok(self)
    }

    /// Total steps of the walk.
    pub fn steps(&self) -> usize {
        self.before + self.turn_steps + self.after
    }

    /// The world yaw (rad) commanded at step `k`.
    pub fn yaw(&self, k: usize) -> f64 {
        let s = |j: f64| {
            let t = (j / self.turn_steps as f64).clamp(0.0, 1.0);
            t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
        };
        let j = k as f64 - self.before as f64;
        self.angle * (s(j + 1.0) - s(j))
    }
}

impl Default for TurnSpec {
    /// The documented turn: 90 degrees left over 8 steps, 4 straight steps before, 30 after.
    fn default() -> Self {
        TurnSpec {
            angle: std::f64::consts::FRAC_PI_2,
            turn_steps: 8,
            before: 4,
            after: 30,
        }
    }
}

/// Which controller keeps the walker balanced through a turn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurnController {
    /// The model-predictive symmetry controller (it sees the yaw).
    #[default]
    Symmetry,
    /// The linear symmetry rule (with [`DEFAULT_LINEAR_GAIN`]).
    SymmetryLinear,
}

/// Trajectory sample interval of a turn's hip path (s).
pub const TURN_SAMPLE_DT: f64 = 0.02;

/// A controlled turn from a straight cycle of the point walker with a yaw input: what
/// `strider simple turn` runs. `Default` is the documented one (reference cycle
/// `u* = (-0.3, 0.05)` rad, `phi_hip_dot* = 1.2` rad/s, [`TurnSpec::default`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurnStudySpec {
    /// The walker.
    pub walker: SimpleWalker,
    /// The straight cycle's foot placement (rad).
    pub u: [f64; 2],
    /// The straight cycle's post-impact hip rate (rad/s).
    pub hip_rate: f64,
    /// The turn.
    pub turn: TurnSpec,
    /// The balancing controller.
    pub controller: TurnController,
    /// Hip path sample interval (s), if the path is wanted.
    pub sample_dt: Option<f64>,
}

impl Default for TurnStudySpec {
    fn default() -> Self {
        TurnStudySpec {
            walker: SimpleWalker::default(),
            u: [-0.3, 0.05],
            hip_rate: 1.2,
            turn: TurnSpec::default(),
            controller: TurnController::default(),
            sample_dt: None,
        }
    }
}

/// The straight cycle `(u, hip_rate)` of `walker`, validated.
fn straight_cycle(
    walker: &SimpleWalker,
    u: [f64; 2],
    hip_rate: f64,
) -> Result<(SimpleWalker, LimitCycle), ControlError> {
    let w = walker.validated()?;
    let c = find_cycle(
        &w,
        u,
        SpeedSpec::HipRate(hip_rate),
        &CycleOptions::default(),
    )?;
    Ok((w, c))
}

/// Runs the turn of `spec` (see [`controlled_turn`]).
pub fn turn_study(spec: &TurnStudySpec) -> Result<TurnReport, ControlError> {
    let (w, c) = straight_cycle(&spec.walker, spec.u, spec.hip_rate)?;
    let tw = TurningWalker { walker: w };
    let mut ctrl: Box<dyn Controller<4>> = match spec.controller {
        TurnController::Symmetry => Box::new(Symmetry::predictive(
            tw,
            c.u_star[0],
            crate::sweep::sweep_stride_options(),
        )),
        TurnController::SymmetryLinear => {
            Box::new(Symmetry::linear(tw, c.u_star[0], DEFAULT_LINEAR_GAIN))
        }
    };
    controlled_turn(&tw, &c, ctrl.as_mut(), &spec.turn, spec.sample_dt)
}

/// Most circle gaits of one [`circle_gaits`] call.
pub const MAX_CIRCLE_GAITS: usize = 200;

/// Circle gaits (two-step fixed points turning a constant yaw per step) of the straight
/// cycle's placement and hip rate: what `strider simple turn --circle` lists.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// The walker.
    pub walker: SimpleWalker,
    /// The placement both steps use (rad).
    pub u: [f64; 2],
    /// The post-impact hip rate the search starts from (rad/s).
    pub hip_rate: f64,
    /// World yaw per step of each gait (rad, at most [`MAX_CIRCLE_GAITS`]).
    pub yaws: Vec<f64>,
}

impl CircleSpec {
    /// The circle gaits of `yaws` about the documented straight cycle.
    pub fn about_reference(yaws: Vec<f64>) -> Self {
        let d = TurnStudySpec::default();
        CircleSpec {
            walker: d.walker,
            u: d.u,
            hip_rate: d.hip_rate,
            yaws,
        }
    }
}

/// The circle gait of every yaw of `spec`, reporting `progress(done, total)`.
pub fn circle_gaits(
    spec: &CircleSpec,
    progress: &dyn Fn(usize, usize),
) -> Result<Vec<CircleGait>, ControlError> {
    let n = spec.yaws.len();
    if !(1..=MAX_CIRCLE_GAITS).contains(&n) {
        return Err(invalid(
            "yaws (count)",
            n,
            &format!("1..={MAX_CIRCLE_GAITS} yaws"),
        ));
    }
    let w = spec.walker.validated()?;
    let opts = CycleOptions::default();
    let mut out = Vec::with_capacity(n);
    for (i, &y) in spec.yaws.iter().enumerate() {
        out.push(circle_gait(&w, spec.u, y, spec.hip_rate, &opts)?);
        progress(i + 1, n);
    }
    Ok(out)
}

/// One step of the turn.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TurnStep {
    /// Step index.
    pub k: usize,
    /// Heading of the stance frame during the step (rad).
    pub heading: f64,
    /// The world yaw commanded at its impact (rad).
    pub yaw: f64,
    /// Stance foot (m, world).
    pub stance_foot: [f64; 3],
    /// The placement `(u1, u2)` applied (rad).
    pub placement: [f64; 2],
    /// `phi_splay_dot` at mid-stance (rad/s).
    pub midstance_splay_rate: f64,
}

/// The outcome of a controlled turn.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TurnReport {
    /// The spec.
    pub spec: TurnSpec,
    /// The balancing controller's name.
    pub controller: String,
    /// Every completed step.
    pub steps: Vec<TurnStep>,
    /// How the walk ended.
    pub outcome: RunOutcome,
    /// Direction of travel (rad) over the last two straight steps before the turn.
    pub travel_before: f64,
    /// Direction of travel (rad) over the last two steps of the walk.
    pub travel_after: f64,
    /// `travel_after - travel_before - angle` (rad), wrapped to `(-pi, pi]`.
    pub travel_error: f64,
    /// Heading change of the stance frame (rad): the sum of the commanded yaws.
    pub heading_change: f64,
    /// World hip path samples `(x, y)` (m), if asked for.
    pub hip_path: Vec<[f64; 2]>,
}

impl TurnReport {
    /// Whether the walker walked every step and turned its travel by the angle to `tol` rad.
    pub fn succeeded(&self, tol: f64) -> bool {
        self.outcome.fell.is_none() && self.travel_error.abs() <= tol
    }
}

fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let r = a.rem_euclid(t);
    if r > std::f64::consts::PI {
        r - t
    } else {
        r
    }
}

/// Walks `spec.steps()` steps from the straight cycle `c` (of `plant`'s walker, placement
/// first) under `ctrl` with the turn's yaw commands, recording the steps and, with
/// `sample_dt`, the hip path.
pub fn controlled_turn(
    plant: &TurningWalker,
    c: &LimitCycle,
    ctrl: &mut dyn Controller<4>,
    spec: &TurnSpec,
    sample_dt: Option<f64>,
) -> Result<TurnReport, ControlError> {
    let spec = spec.validated()?;
    let plant = plant.validated()?;
    if let Some(dt) = sample_dt {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(invalid("sample interval", dt, "a time > 0 s"));
        }
    }
    let opts = SimOptions {
        nominal_step_time: c.step_time,
        measure_midstance: true,
        ..Default::default()
    };
    let mut steps = Vec::new();
    let mut hip_path = Vec::new();
    let mut obs = |_t: f64, h: [f64; 3], _x: &[f64; 4]| hip_path.push([h[0], h[1]]);
    let traj: Option<(f64, crate::sim::HipObserver<'_, 4>)> =
        sample_dt.map(|dt| (dt, &mut obs as _));
    let yaw_cmd = |k: usize, _w: &World| spec.yaw(k);
    let outcome = simulate_commanded(
        &plant,
        &c.x_star,
        spec.steps(),
        ctrl,
        &yaw_cmd,
        &Disturbances::default(),
        &opts,
        &mut |s| {
            steps.push(TurnStep {
                k: s.k,
                heading: s.world.heading,
                yaw: spec.yaw(s.k),
                stance_foot: s.world.stance_foot,
                placement: [s.u[0], s.u[1]],
                midstance_splay_rate: s.midstance.map_or(f64::NAN, |m| m[3]),
            })
        },
        traj,
    );
    let travel = |k: usize| -> f64 {
        match (steps.get(k.wrapping_sub(2)), steps.get(k)) {
            (Some(a), Some(b)) => {
                (b.stance_foot[1] - a.stance_foot[1]).atan2(b.stance_foot[0] - a.stance_foot[0])
            }
            _ => f64::NAN,
        }
    };
    let travel_before = travel(spec.before.saturating_sub(1));
    let travel_after = travel(steps.len().saturating_sub(1));
    let heading_change = (0..spec.steps()).map(|k| spec.yaw(k)).sum::<f64>();
    Ok(TurnReport {
        spec,
        controller: ctrl.name(),
        travel_error: wrap(travel_after - travel_before - spec.angle),
        travel_before,
        travel_after,
        heading_change,
        steps,
        outcome,
        hip_path,
    })
}
