//! A controlled slow-down to standing (thesis §4.2.6) for the point walker.
//!
//! From a walking cycle: every step the push-off is the balanced one times a factor below 1
//! ([`strider_simple::PushOff::Scaled`]), so the walker loses energy, while the predictive
//! symmetry controller (its model has the same push-off) keeps it balanced sideways. After
//! each step the capture step of [`strider_simple::capture_step`] is tried; once it exists,
//! the walker takes it and comes to rest over its new foot (the state after the impact lies
//! on the stable manifold of the upright equilibrium). The stance phase is then followed for
//! `hold` seconds with the impact disarmed: the report says how long the hip stayed within
//! 1 cm/s of rest and 0.05 rad of upright before the unstable top let it go.

use strider_hybrid::{stride_observed, Direction, FallCause, HybridModel, Real, StrideOptions};
use strider_simple::{
    capture_step, find_cycle, slowest_gait, Capture, CycleOptions, LimitCycle, PushOff, SimpleFall,
    SimpleWalker, SlowestGait, SpeedSpec, Walker,
};

use crate::controller::{Controller, Measurement, Symmetry};
use crate::{invalid, ControlError};

/// How to slow down.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StandSpec {
    /// Push-off factor of the slowing steps, in (0, 1).
    pub push_off_factor: f64,
    /// Most slowing steps before giving up (<= 1000).
    pub max_steps: usize,
    /// How long to follow the standing walker (s, <= 60).
    pub hold: f64,
}

impl StandSpec {
    /// Checks the spec.
    pub fn validated(self) -> Result<Self, ControlError> {
        if !(self.push_off_factor > 0.0 && self.push_off_factor < 1.0) {
            return Err(invalid(
                "push-off factor",
                self.push_off_factor,
                "a factor in (0, 1) of the balanced push-off",
            ));
        }
        if !(1..=1000).contains(&self.max_steps) {
            return Err(invalid("slowing steps", self.max_steps, "1..=1000 steps"));
        }
        if !(self.hold > 0.0 && self.hold <= 60.0) {
            return Err(invalid("hold time", self.hold, "a time in (0, 60] s"));
        }
        Ok(self)
    }
}

impl Default for StandSpec {
    /// The documented slow-down: push-off at 0.9 of the balanced one, at most 40 slowing
    /// steps, the standing walker followed for 10 s.
    fn default() -> Self {
        StandSpec {
            push_off_factor: 0.9,
            max_steps: 40,
            hold: 10.0,
        }
    }
}

/// The slowest gait of a family and a controlled slow-down to standing from one of its
/// cycles: what `strider simple stand` runs. `Default` is the documented one (the
/// reference cycle `u* = (-0.3, 0.05)` rad, `phi_hip_dot* = 1.2` rad/s).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StandStudySpec {
    /// The walker.
    pub walker: SimpleWalker,
    /// The cycle's foot placement (rad).
    pub u: [f64; 2],
    /// The cycle's post-impact hip rate (rad/s).
    pub hip_rate: f64,
    /// The slow-down.
    pub stand: StandSpec,
    /// Bisection tolerance of the slowest gait's hip rate (rad/s).
    pub slowest_tol: f64,
}

impl Default for StandStudySpec {
    fn default() -> Self {
        StandStudySpec {
            walker: SimpleWalker::default(),
            u: [-0.3, 0.05],
            hip_rate: 1.2,
            stand: StandSpec::default(),
            slowest_tol: 1e-7,
        }
    }
}

/// What [`stand_study`] found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StandStudy {
    /// The slowest gait of the cycle's family and what limits it.
    pub slowest_gait: SlowestGait,
    /// The slow-down from the cycle to standing.
    pub slow_down: StandReport,
}

/// Runs `spec`: the slowest gait of the family of `(u, hip_rate)` and the slow-down from that
/// cycle ([`slow_down_to_standing`]).
pub fn stand_study(spec: &StandStudySpec) -> Result<StandStudy, ControlError> {
    let w = spec.walker.validated()?;
    let opts = CycleOptions::default();
    let c = find_cycle(&w, spec.u, SpeedSpec::HipRate(spec.hip_rate), &opts)?;
    let slowest = slowest_gait(&w, c.u_star, c.x_star[1], spec.slowest_tol, &opts)?;
    Ok(StandStudy {
        slowest_gait: slowest,
        slow_down: slow_down_to_standing(&w, &c, &spec.stand)?,
    })
}

/// One slowing step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SlowStep {
    /// Step index.
    pub k: usize,
    /// Energy at its start (J).
    pub energy: f64,
    /// Its duration (s).
    pub step_time: f64,
    /// Its mean forward speed: the forward distance between the feet over the time (m/s).
    pub speed: f64,
}

/// One sample of the standing phase.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StandSample {
    /// Time since the capture impact (s).
    pub t: f64,
    /// Hip speed (m/s).
    pub speed: f64,
    /// Leg tilt from vertical (rad): the angle whose sine is the hip's horizontal offset over `l`.
    pub tilt: f64,
}

/// The outcome of a slow-down to standing.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StandReport {
    /// The spec.
    pub spec: StandSpec,
    /// The slowing steps.
    pub slow_steps: Vec<SlowStep>,
    /// The capture step.
    pub capture: Capture,
    /// The standing phase, every 0.01 s.
    pub standing: Vec<StandSample>,
    /// The longest time the hip stayed within 1 cm/s of rest and 0.05 rad of upright (s).
    pub time_still: f64,
    /// The smallest hip speed reached (m/s).
    pub min_speed: f64,
}

/// The stance phase with no impact and no fall but the hip reaching the floor.
struct Standing<'a>(&'a SimpleWalker);

impl HybridModel<4, 2> for Standing<'_> {
    type Fall = SimpleFall;
    fn flow<T: Real>(&self, x: &[T; 4], u: &[T; 2]) -> [T; 4] {
        self.0.flow(x, u)
    }
    fn guard<T: Real>(&self, _x: &[T; 4], _u: &[T; 2]) -> T {
        T::cst(-1.0)
    }
    fn reset<T: Real>(&self, x: &[T; 4], _u: &[T; 2]) -> [T; 4] {
        *x
    }
    fn fall_event_count(&self) -> usize {
        1
    }
    fn fall_events(&self, x: &[f64; 4], _u: &[f64; 2], out: &mut [f64]) {
        out[0] = x[0].cos() * x[2].cos();
    }
    fn fall_event(&self, _i: usize) -> (Direction, SimpleFall) {
        (Direction::Falling, SimpleFall::HipAtGround)
    }
}

/// Slows the walker down from cycle `c` and brings it to rest (see the module docs).
pub fn slow_down_to_standing(
    w: &SimpleWalker,
    c: &LimitCycle,
    spec: &StandSpec,
) -> Result<StandReport, ControlError> {
    let spec = spec.validated()?;
    let w = w.validated()?;
    let opts = StrideOptions::with_tolerances(1e-12, 1e-14);
    let slow = SimpleWalker {
        push_off: PushOff::Scaled(spec.push_off_factor),
        ..w
    };
    let mut ctrl = Symmetry::predictive(slow, c.u_star[0], opts);
    let mut x = c.x_star;
    let mut slow_steps = Vec::new();
    let mut guess = [c.u_star[1], 0.0];
    for k in 0..=spec.max_steps {
        if let Ok(cap) = capture_step(&w, &x, c.u_star[0], guess, &opts) {
            let mut standing = Vec::new();
            let mut obs = |t: f64, s: &[f64; 4]| {
                let v = w.hip_velocity(s);
                standing.push(StandSample {
                    t,
                    speed: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                    // The hip's horizontal offset over l, as an angle (exact near upright).
                    tilt: (s[0].sin() * s[2].cos()).hypot(s[2].sin()).min(1.0).asin(),
                });
            };
            let o = StrideOptions {
                t_max: spec.hold,
                ..opts
            };
            let res = stride_observed(
                &Standing(&w),
                &cap.x_plus,
                &[0.0, 0.0],
                &o,
                Some((0.01, &mut obs)),
            );
            if let Err(f) = &res {
                if !matches!(f.cause, FallCause::NoImpact | FallCause::Model(_)) {
                    return Err(ControlError::Design(format!(
                        "the standing phase broke down numerically ({:?})",
                        f.cause
                    )));
                }
            }
            let (mut best, mut run, mut last) = (0.0_f64, 0.0_f64, None::<f64>);
            for s in &standing {
                if s.speed < 0.01 && s.tilt < 0.05 {
                    if let Some(t0) = last {
                        run += s.t - t0;
                    }
                    last = Some(s.t);
                    best = best.max(run);
                } else {
                    run = 0.0;
                    last = None;
                }
            }
            let min_speed = standing
                .iter()
                .map(|s| s.speed)
                .fold(f64::INFINITY, f64::min);
            return Ok(StandReport {
                spec,
                slow_steps,
                capture: cap,
                standing,
                time_still: best,
                min_speed,
            });
        }
        if k == spec.max_steps {
            break;
        }
        let p = ctrl.foot_placement(&Measurement::at_start(k, x));
        let imp = slow.step(&x, &p, &opts).map_err(|f| {
            ControlError::Design(format!(
                "the walker fell while slowing down in step {k}: {}",
                strider_simple::describe_fall(&f.cause)
            ))
        })?;
        let d = slow.next_foot(&imp.x_minus, &p);
        slow_steps.push(SlowStep {
            k,
            energy: w.energy(&x),
            step_time: imp.t,
            speed: d[0] / imp.t,
        });
        guess = [p[1], 0.0];
        x = imp.x_plus;
    }
    Err(ControlError::Design(format!(
        "no capture step within {} slowing steps at push-off factor {}",
        spec.max_steps, spec.push_off_factor
    )))
}
