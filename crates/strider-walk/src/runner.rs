//! Walking runs: start-up, the controller step by step, the foot-placement hook,
//! disturbances, and gait metrics per step (thesis Table 2.3's quantities).
//! [`walk_with`] is the engine; [`crate::run_walk`] runs a whole [`crate::WalkSpec`].

use std::ops::ControlFlow;

use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use strider_biped::sim::{Sample, SimStats};
use strider_biped::{
    torso_orientation, AlignerParams, Biped, FallReason, FallReport, Joint, Mode, NumericalFailure,
    Side, Simulation, SimulationOptions, NQ, NY,
};

use crate::controller::{Phase, WalkingController};
use crate::events::{Footfall, PlacementDecision, Transition, WalkEvent};
use crate::params::WalkParams;
use crate::placement::Placement;
use crate::policy::PlacementHook;
use crate::section::{GaitState, SectionEvent};
use crate::WalkError;

/// A sideways (or any) push: a change of the torso's velocity at a chosen moment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsoPush {
    /// The step during which it comes (0 = the first).
    pub step: usize,
    /// When, as a fraction of the previous step's duration after the step's touchdown.
    pub phase: f64,
    /// Change of the torso's world velocity (m/s).
    pub delta_v: [f64; 3],
}

impl TorsoPush {
    /// The latest phase a push may come at (the fraction of the previous step's duration
    /// after the step's touchdown; a step may last longer than the previous one).
    pub const MAX_PHASE: f64 = 1.5;

    /// A sideways push of `dvy` (m/s, world y) at `phase` of step `step`.
    pub fn sideways(step: usize, phase: f64, dvy: f64) -> Self {
        TorsoPush {
            step,
            phase,
            delta_v: [0.0, dvy, 0.0],
        }
    }

    /// Checks the push; the error names the bad value and its range.
    pub fn validate(&self) -> Result<(), WalkError> {
        if !(0.0..=Self::MAX_PHASE).contains(&self.phase) {
            return Err(WalkError::Params(format!(
                "disturbances.push.phase = {}; accepted: 0 ..= {}",
                self.phase,
                Self::MAX_PHASE
            )));
        }
        if self.delta_v.iter().any(|v| !v.is_finite()) {
            return Err(WalkError::Params(format!(
                "disturbances.push.delta_v = {:?}; accepted: finite (m/s)",
                self.delta_v
            )));
        }
        Ok(())
    }
}

/// Disturbances of a walk.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkDisturbances {
    /// Standard deviation of a random torso velocity kick at every touchdown, forward and
    /// sideways alike (m/s); 0 = none.
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// One push, if any.
    pub push: Option<TorsoPush>,
}

impl WalkDisturbances {
    /// Noise of standard deviation `sigma` (m/s) from `seed`, and no push.
    pub fn noise(sigma: f64, seed: u64) -> Self {
        WalkDisturbances {
            noise: sigma,
            seed,
            push: None,
        }
    }

    /// One push changing the torso's velocity by `delta_v` (m/s, world) at `phase` of step
    /// `step`, and no noise.
    pub fn push(step: usize, phase: f64, delta_v: [f64; 3]) -> Self {
        WalkDisturbances {
            push: Some(TorsoPush {
                step,
                phase,
                delta_v,
            }),
            ..Default::default()
        }
    }
}

/// Options of one run of the walking controller ([`walk_with`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunOptions {
    /// Steps to walk.
    pub steps: usize,
    /// Initial forward speed of the push start (m/s).
    pub v0: f64,
    /// Initial half angle between the legs (rad).
    pub start_angle: f64,
    /// Disturbances.
    pub disturbances: WalkDisturbances,
    /// Ramp the speed controller's `v_ref` linearly from the first to the second value over
    /// the walk (needs speed control on).
    pub v_ramp: Option<(f64, f64)>,
    /// How the biped is integrated and sampled.
    pub simulation: SimulationOptions,
    /// Longest step (s) before the walker counts as stalled.
    pub max_step_time: f64,
    /// Weaken the aligner step by step: over the first `steps` steps its gains go linearly
    /// from the controller's to `(kp, kd)`, then stay there.
    pub aligner_ramp: Option<AlignerRamp>,
}

impl RunOptions {
    /// Longest `max_step_time` accepted (s).
    pub const MAX_STEP_TIME: f64 = 60.0;

    /// Checks the sizes (steps, the longest step, the projected trajectory rows), the
    /// start and the push; the error names the bad value and its range.
    pub fn validate(&self) -> Result<(), WalkError> {
        use strider_numerics::limits;
        let lim = |e: limits::LimitError| WalkError::Params(e.to_string());
        limits::steps("run.steps", self.steps, 1).map_err(lim)?;
        limits::within(
            "run.max_step_time",
            self.max_step_time,
            f64::MIN_POSITIVE,
            Self::MAX_STEP_TIME,
            " s",
        )
        .map_err(lim)?;
        self.simulation.validate()?;
        // The walk ends after `steps` steps of at most `max_step_time` each.
        let horizon = self.steps as f64 * self.max_step_time;
        limits::sample_dt("simulation.sample_dt", self.simulation.sample_dt, horizon)
            .map_err(lim)?;
        self.simulation.validate_fixed_step(horizon)?;
        if !(self.v0.is_finite() && self.v0 >= 0.0) {
            return Err(WalkError::Params(format!(
                "v0 = {}; accepted: >= 0 m/s",
                self.v0
            )));
        }
        if let Some(p) = &self.disturbances.push {
            p.validate()?;
            if p.step >= self.steps {
                return Err(WalkError::Params(format!(
                    "disturbances.push.step = {}; accepted: 0 ..= {} (a step of the {}-step walk)",
                    p.step,
                    self.steps - 1,
                    self.steps
                )));
            }
        }
        Ok(())
    }
}

/// A step-by-step change of the aligner's gains (see [`RunOptions::aligner_ramp`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignerRamp {
    /// Steps over which the gains change.
    pub steps: usize,
    /// Final stiffness (N m/rad).
    pub kp: f64,
    /// Final damping (N m s/rad).
    pub kd: f64,
}

impl AlignerRamp {
    /// The gains during step `step_index` (0-based) of a walk whose controller starts at
    /// `start`: linear from `start` to `(kp, kd)` over `steps` steps, then constant.
    pub fn gains_at(&self, start: AlignerParams, step_index: usize) -> AlignerParams {
        let f = if self.steps == 0 {
            1.0
        } else {
            (step_index as f64 / self.steps as f64).min(1.0)
        };
        AlignerParams {
            kp: start.kp + (self.kp - start.kp) * f,
            kd: start.kd + (self.kd - start.kd) * f,
        }
    }

    /// The aligner's gains a ramp starts from unless told (N m/rad, N m s/rad): stiffer
    /// than the thesis' 2D setting, so the push start settles before the ramp weakens it.
    pub const DEFAULT_START: AlignerParams = AlignerParams {
        kp: 500.0,
        kd: 50.0,
    };
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            steps: 20,
            // From the same search as `WalkParams::two_d`.
            v0: 0.533,
            start_angle: 0.189,
            disturbances: WalkDisturbances::default(),
            v_ramp: None,
            simulation: SimulationOptions::default().with_sample_dt(2e-3),
            max_step_time: 3.0,
            aligner_ramp: None,
        }
    }
}

/// Metrics of one step (touchdown to touchdown).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct StepMetrics {
    /// Step number (1 = the first completed step).
    pub step: usize,
    /// The stance side during the step.
    pub stance: Option<Side>,
    /// Touchdown time that started the step (s).
    pub t_start: f64,
    /// Duration (s).
    pub step_time: f64,
    /// Distance along x between the two ankles' touchdown positions (m).
    pub step_length: f64,
    /// Torso's forward displacement over the step divided by its duration (m/s).
    pub speed: f64,
    /// Lowest height of the swing foot's sole while passing the stance foot (m; negative
    /// = through a switched-off floor).
    pub clearance: f64,
    /// Mean actuator power `sum |tau omega|` (W).
    pub mean_power: f64,
    /// Mean positive actuator power `sum max(tau omega, 0)` (W).
    pub positive_power: f64,
    /// Peak of `sum |tau omega|` (W).
    pub peak_power: f64,
    /// `mean_power / (m g speed)`.
    pub specific_resistance: f64,
    /// Energy dissipated in the floor over the step (J, >= 0 for a dissipative floor).
    pub floor_dissipation: f64,
    /// Largest stance-foot penetration (m).
    pub penetration: f64,
    /// Distance the loaded stance foot's support point slipped over the floor during the
    /// step: its slip speed integrated over the output samples (m).
    pub slip: f64,
    /// Largest height difference between the two hip joints (torso roll) (m).
    pub hip_drop: f64,
    /// Torso world y at the step's touchdown (m).
    pub torso_y: f64,
    /// Torso world sideways velocity at the step's touchdown (m/s).
    pub torso_vy: f64,
    /// Speed reference during the step (m/s), if speed control is on.
    pub v_ref: Option<f64>,
    /// Aligner stiffness during the step (N m/rad).
    pub aligner_kp: f64,
    /// Stance-foot slip episodes in the step: the slip speed of the stance foot, while it
    /// carries at least [`crate::LOADED_TOUCHDOWN`] of the weight, rising above
    /// [`SLIP_SPEED`] (counted on the output samples; a landing's first skid does not
    /// count).
    pub slips: usize,
    /// Time in the step with both feet's normal forces zero (s; on the output samples): a
    /// flight the gait should not have.
    pub unloaded_time: f64,
}

/// The stance foot's slip speed that counts as a slip (m/s): above the friction law's
/// creep of a loaded foot (millimetres a second) and well below walking speed.
pub const SLIP_SPEED: f64 = 0.05;

/// Which way a walker fell, named by what drove the fall, not by how it ended: on heels a
/// fall driven by a growing sideways sway ends as a knee fold at walking speed, which the
/// torso's velocity at the end would call "forward". See [`FallDrive`] for the measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FallDirection {
    /// Across the heading (to the walker's left or right: the sign of
    /// [`FallDrive::lateral`]).
    Sideways,
    /// Along its heading.
    Forward,
    /// Against its heading.
    Backward,
}

/// Where the torso's motion departed from the gait before a fall, in the heading frame of
/// the torso at the fall (x along its own x axis projected on the floor, y to its left).
///
/// A gait repeats every stride, so at a touchdown the torso's state relative to the new
/// stance ankle is the one it had a stride (two touchdowns) before. Per axis, the change of
/// that state between each touchdown and the one a stride before is measured in the
/// pendulum's phase plane, `d = sqrt(dp^2 + (dv/w)^2)` with `p` the torso centre minus the
/// stance ankle, `v` the torso's velocity and `w = sqrt(g/z)` at the torso's height `z`
/// (so a position and a velocity deviation weigh alike, and neither can cancel the
/// other), signed as the extrapolated centre of mass's change `dp + dv/w`. A touchdown
/// whose larger distance is at least [`FallDrive::STRIDE_DEVIATION`] is a departure from
/// the gait. `forward`/`lateral` (`stride = true`) are the largest mainly sideways
/// departure's if there is one, else the last departure's: a sideways departure is what
/// a walker without sideways placement cannot undo, and once it has shortened the steps
/// the later touchdowns deviate forward or backward too (the heel walker at 100/13 with
/// fixed splays: a forward departure as the steps shorten, then a sideways one, then, if
/// it takes one more step, the collapse). With no departure (fewer than three
/// touchdowns, or every step began as the gait does, e.g. a push in the last one) they
/// are the torso's displacement over the step it fell in (`stride = false`); with no
/// touchdown at all, from the start. The larger component names the direction.
///
/// Measured (`cargo run --release -p strider-research --bin fall_cause`): the fixed-splay
/// heel walker at 100/13 (seeds 1-5, noise 0.01), whose fall ends in a knee fold at walking
/// speed, deviates sideways (its sway speed at touchdown turned from +0.31 to -0.47 m/s); a
/// 3D walk pushed sideways by 0.8-1.2 m/s deviates sideways at the next touchdown; a 2D
/// walk pushed from behind (+1 m/s) forward; one pushed from the front (-1 m/s) falls
/// within the pushed step, its torso moving 0.73 m backward.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FallDrive {
    /// Along the heading (m; > 0 forward).
    pub forward: f64,
    /// Across it (m; > 0 to the walker's left).
    pub lateral: f64,
    /// Whether a stride-to-stride departure decided (else the last step's displacement).
    pub stride: bool,
}

impl FallDrive {
    /// The stride-to-stride deviation at a touchdown that counts as a departure from the
    /// gait (m, in the phase plane). Walks that go on stay below it: the largest over 40
    /// steps at noise 0.02 m/s, seeds 1-3, is 0.052 m (the 3D sole walker's start-up), 0.026
    /// (2D), 0.038 (the heel walker held in 2D); the smallest departure of the falls above
    /// is 0.12 m (`fall_cause`).
    pub const STRIDE_DEVIATION: f64 = 0.08;

    /// The (forward, lateral) deviation of touchdown `now` from `before` (a stride
    /// earlier) in the frame of heading `yaw`, under gravity `g` (see the type's doc).
    pub fn stride_deviation(now: &Footfall, before: &Footfall, yaw: f64, g: f64) -> (f64, f64) {
        let (c, s) = (yaw.cos(), yaw.sin());
        let heading = |x: f64, y: f64| (c * x + s * y, -s * x + c * y);
        let w = (g / now.torso[2].max(1e-3)).sqrt();
        let dp = heading(
            (now.torso[0] - now.ankle[0]) - (before.torso[0] - before.ankle[0]),
            (now.torso[1] - now.ankle[1]) - (before.torso[1] - before.ankle[1]),
        );
        let dv = heading(
            now.torso_velocity[0] - before.torso_velocity[0],
            now.torso_velocity[1] - before.torso_velocity[1],
        );
        let axis = |p: f64, v: f64| (p.hypot(v / w)).copysign(p + v / w);
        (axis(dp.0, dv.0), axis(dp.1, dv.1))
    }

    /// The drive of a fall that ends in state `y_end = [q; v]` after `footfalls`, from
    /// `torso_start` (the torso's centre at the start, world m), under gravity `g`.
    pub fn of(footfalls: &[Footfall], torso_start: [f64; 3], y_end: &[f64], g: f64) -> Self {
        let yaw = torso_orientation(y_end).euler_angles().2;
        let departures: Vec<(f64, f64)> = footfalls
            .windows(3)
            .map(|w| Self::stride_deviation(&w[2], &w[0], yaw, g))
            .filter(|(f, l)| f.abs().max(l.abs()) >= Self::STRIDE_DEVIATION)
            .collect();
        // A mainly sideways departure anywhere (the largest), else the last departure.
        let sideways = departures
            .iter()
            .filter(|(f, l)| l.abs() > f.abs())
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        if let Some(&(forward, lateral)) = sideways.or(departures.last()) {
            return FallDrive {
                forward,
                lateral,
                stride: true,
            };
        }
        let (c, s) = (yaw.cos(), yaw.sin());
        let from = footfalls.last().map_or(torso_start, |f| f.torso);
        let (dx, dy) = (y_end[0] - from[0], y_end[1] - from[1]);
        FallDrive {
            forward: c * dx + s * dy,
            lateral: -s * dx + c * dy,
            stride: false,
        }
    }

    /// The direction: the larger component's.
    pub fn direction(&self) -> FallDirection {
        if self.lateral.abs() > self.forward.abs() {
            FallDirection::Sideways
        } else if self.forward >= 0.0 {
            FallDirection::Forward
        } else {
            FallDirection::Backward
        }
    }
}

/// A walk's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct WalkResult {
    /// Completed steps.
    pub steps_taken: usize,
    /// `None`, or why and when it fell.
    pub fell: Option<FallReport>,
    /// `None`, or why and when the integration failed (not a fall: the walk ended because
    /// the integrator could not go on).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numerical_failure: Option<NumericalFailure>,
    /// Which way it fell, if it did ([`FallDrive::direction`] of `fall_drive`).
    pub fell_direction: Option<FallDirection>,
    /// What drove the fall, if it fell.
    pub fall_drive: Option<FallDrive>,
    /// Stance-foot slip episodes over the walk (the steps' and the unfinished step's).
    pub slips: usize,
    /// Metrics of every step.
    pub steps: Vec<StepMetrics>,
    /// Controller transitions in order.
    pub transitions: Vec<Transition>,
    /// Every touchdown's footfall (the footprints), in order.
    pub footfalls: Vec<Footfall>,
    /// The placement rule's mid-swing decisions.
    pub placements: Vec<PlacementDecision>,
    /// Integrator counters.
    pub stats: SimStats,
    /// Simulated time (s).
    pub duration: f64,
    /// Final state `[q; v]`.
    pub final_state: Vec<f64>,
}

/// Thesis Table 2.3's gait: step time (s), step length (m), forward velocity (m/s).
pub const TABLE_2_3: [(&str, f64); 3] =
    [("step time", 0.68), ("step length", 0.45), ("speed", 0.66)];

impl GaitSummary {
    /// Whether step time, step length and speed are each within `fraction` of
    /// [`TABLE_2_3`]; the error names every row that is not.
    pub fn near_table_2_3(&self, fraction: f64) -> Result<(), String> {
        let got = [self.step_time, self.step_length, self.speed];
        let off: Vec<String> = TABLE_2_3
            .iter()
            .zip(got)
            // A NaN is off the table too.
            .filter(|&(&(_, want), g)| {
                (g - want)
                    .abs()
                    .partial_cmp(&(fraction * want))
                    .is_none_or(|o| o != std::cmp::Ordering::Less)
            })
            .map(|(&(what, want), g)| format!("{what} {g} vs Table 2.3's {want}"))
            .collect();
        if off.is_empty() {
            Ok(())
        } else {
            Err(off.join(", "))
        }
    }
}

/// Averages over steps (skipping the first `skip`, the start-up transient).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize)]
pub struct GaitSummary {
    /// Steps averaged.
    pub averaged_steps: usize,
    /// Mean step time (s).
    pub step_time: f64,
    /// Mean step length (m).
    pub step_length: f64,
    /// Mean speed (m/s).
    pub speed: f64,
    /// Mean clearance (m).
    pub clearance: f64,
    /// Mean actuator power (W).
    pub mean_power: f64,
    /// Mean positive actuator power (W).
    pub positive_power: f64,
    /// Largest peak power (W).
    pub peak_power: f64,
    /// Mean power / (m g speed).
    pub specific_resistance: f64,
    /// Mean floor dissipation per step (J).
    pub floor_dissipation: f64,
    /// Largest stance penetration (m).
    pub penetration: f64,
    /// Mean stance-foot slip per step (m).
    pub slip: f64,
    /// Largest hip drop (m).
    pub hip_drop: f64,
}

impl WalkResult {
    /// The torso's yaw at the end of the walk (rad, ZYX Euler angles).
    pub fn final_heading(&self) -> f64 {
        torso_orientation(&self.final_state).euler_angles().2
    }

    /// The heading of travel (rad, from +x toward +y): the direction of the torso's
    /// displacement from touchdown `skip` to the last touchdown of the same stance side (so
    /// the side-to-side sway of a step cancels). Not the torso's yaw
    /// ([`WalkResult::final_heading`]): a walker can face one way and drift another. `None`
    /// with fewer than three touchdowns after `skip`.
    pub fn travel_heading(&self, skip: usize) -> Option<f64> {
        let n = self.footfalls.len();
        let from = skip.min(n.saturating_sub(3));
        if n < from + 3 {
            return None;
        }
        let last = if (n - 1 - from) % 2 == 0 {
            n - 1
        } else {
            n - 2
        };
        let (a, b) = (self.footfalls[from].torso, self.footfalls[last].torso);
        Some((b[1] - a[1]).atan2(b[0] - a[0]))
    }

    /// Averages over the steps after the first `skip`.
    pub fn summary(&self, skip: usize) -> GaitSummary {
        let s: Vec<&StepMetrics> = self.steps.iter().skip(skip).collect();
        let n = s.len();
        if n == 0 {
            return GaitSummary::default();
        }
        let mean = |f: &dyn Fn(&StepMetrics) -> f64| s.iter().map(|m| f(m)).sum::<f64>() / n as f64;
        let max = |f: &dyn Fn(&StepMetrics) -> f64| s.iter().map(|m| f(m)).fold(f64::MIN, f64::max);
        GaitSummary {
            averaged_steps: n,
            step_time: mean(&|m| m.step_time),
            step_length: mean(&|m| m.step_length),
            speed: mean(&|m| m.speed),
            clearance: mean(&|m| m.clearance),
            mean_power: mean(&|m| m.mean_power),
            positive_power: mean(&|m| m.positive_power),
            peak_power: max(&|m| m.peak_power),
            specific_resistance: mean(&|m| m.specific_resistance),
            floor_dissipation: mean(&|m| m.floor_dissipation),
            penetration: max(&|m| m.penetration),
            slip: mean(&|m| m.slip),
            hip_drop: max(&|m| m.hip_drop),
        }
    }
}

/// The push start, at the instant state 1 begins: the right foot has just touched down
/// ahead with its ankle at the stance setpoint (so it lands on its heel, tilted with the
/// leg), the left foot is behind with its ankle at the swing setpoint, both splays at
/// their setpoint; the torso is upright and moves forward at `v0` with the stance leg
/// rotating about its foot.
///
/// The stance foot's lowest point sits at the static penetration of the whole weight and
/// its material point does not move (vertical torso velocity and stance hip rate solved
/// for it), whatever the splay, hip, knee and ankle setpoints and the geometry: a start
/// above the floor would drop the walker, one below it would throw it up.
pub fn start_state(
    biped: &Biped,
    params: &WalkParams,
    v0: f64,
    half_angle: f64,
) -> Result<(Vec<f64>, Vec<f64>), WalkError> {
    let c = &biped.config;
    let d = c.floor.static_penetration(c.total_mass() * c.gravity);
    let mut q = biped.standing_q(0.0).as_slice().to_vec();
    q[2] = 0.0;
    let set = |q: &mut Vec<f64>, side: Side, j: Joint, a: f64| q[Biped::q_index(j.of(side))] = a;
    set(&mut q, Side::Right, Joint::Hip, -half_angle);
    set(
        &mut q,
        Side::Right,
        Joint::Ankle,
        params.stance_ankle_joint(),
    );
    set(&mut q, Side::Left, Joint::Hip, half_angle);
    set(&mut q, Side::Left, Joint::Ankle, params.swing_ankle_joint());
    // Splays start at their setpoint: a splay PD pulling a loaded stance leg at t = 0
    // would throw the torso sideways.
    set(&mut q, Side::Left, Joint::Splay, params.splay);
    set(&mut q, Side::Right, Joint::Splay, params.splay);
    let zero = vec![0.0; strider_biped::NV];
    let low = biped.foot_contact(&q, &zero, Side::Right)?.point;
    q[2] = c.floor_shape.height_at(low.x, low.y) - low.z - d;
    // The contact point's velocity is linear in v: solve for the torso's vz and the stance
    // hip's rate that keep it still in x and z given the forward speed v0.
    let hip = Biped::v_index(Joint::Hip.of(Side::Right));
    let velocity = |vz: f64, rate: f64| -> Result<Vector3<f64>, WalkError> {
        let mut v = zero.clone();
        v[0] = v0;
        v[2] = vz;
        v[hip] = rate;
        Ok(biped.foot_contact(&q, &v, Side::Right)?.velocity)
    };
    let base = velocity(0.0, 0.0)?;
    let dz = velocity(1.0, 0.0)? - base;
    let dr = velocity(0.0, 1.0)? - base;
    let det = dz.x * dr.z - dr.x * dz.z;
    if det.abs() < 1e-9 {
        return Err(WalkError::Params(format!(
            "start_angle = {half_angle}: the stance leg cannot carry the push start there              (its foot cannot be held still); accepted: a leg that is not horizontal"
        )));
    }
    let vz = (-base.x * dr.z + dr.x * base.z) / det;
    let rate = (-dz.x * base.z + base.x * dz.z) / det;
    let mut v = zero;
    v[0] = v0;
    v[2] = vz;
    v[hip] = rate;
    Ok((q, v))
}

/// The last output sample's time and powers (W: `sum |tau omega|`, `sum max(tau omega, 0)`,
/// the floor's), carried from one step's accumulator to the next so that the sample
/// interval spanning a touchdown (where the power peaks) is counted once rather than lost.
#[derive(Clone, Copy, Debug, Default)]
struct LastSample {
    t: f64,
    p_abs: f64,
    p_pos: f64,
    floor_p: f64,
}

/// A step's metrics accumulated over its output samples; the works are trapezoid-rule
/// integrals of the sampled powers (issue 11: the rectangle rule that started each step
/// afresh dropped the touchdown's interval and read 3.6 % low at 2 ms samples).
#[derive(Default)]
struct Accumulator {
    last: Option<LastSample>,
    abs_work: f64,
    pos_work: f64,
    peak: f64,
    floor_work: f64,
    clearance: f64,
    penetration: f64,
    slip: f64,
    hip_drop: f64,
    slips: usize,
    slipping: bool,
    unloaded_time: f64,
    /// The normal force above which the stance foot counts as loaded (N).
    loaded: f64,
}

impl Accumulator {
    fn new(loaded: f64, last: Option<LastSample>) -> Self {
        Accumulator {
            clearance: f64::INFINITY,
            loaded,
            last,
            ..Default::default()
        }
    }

    fn add(&mut self, s: &Sample, stance: Side, hip_width: f64) {
        let mut p_abs = 0.0;
        let mut p_pos = 0.0;
        for j in 0..8 {
            let p = s.actuator_torques[j] * s.v[6 + j];
            p_abs += p.abs();
            p_pos += p.max(0.0);
        }
        let floor_p: f64 = s
            .feet
            .iter()
            .filter_map(|f| f.contact.map(|c| f.force.force().dot(&c.velocity)))
            .sum();
        let unloaded = s.feet.iter().all(|f| f.force.normal <= 0.0);
        let stance_foot = &s.feet[stance.index()];
        let slip_speed = match stance_foot.contact {
            Some(c) if stance_foot.force.normal > 0.0 => c.slip_velocity().norm(),
            _ => 0.0,
        };
        if let Some(l) = self.last {
            let dt = s.t - l.t;
            self.abs_work += 0.5 * (l.p_abs + p_abs) * dt;
            self.pos_work += 0.5 * (l.p_pos + p_pos) * dt;
            self.floor_work += 0.5 * (l.floor_p + floor_p) * dt;
            if unloaded {
                self.unloaded_time += dt;
            }
            self.slip += slip_speed * dt;
        }
        let slip = stance_foot.force.normal >= self.loaded && slip_speed > SLIP_SPEED;
        if slip && !self.slipping {
            self.slips += 1;
        }
        self.slipping = slip;
        self.last = Some(LastSample {
            t: s.t,
            p_abs,
            p_pos,
            floor_p,
        });
        self.peak = self.peak.max(p_abs);
        let swing = stance.other();
        if let (Some(cs), Some(cw)) = (
            s.feet[stance.index()].contact,
            s.feet[swing.index()].contact,
        ) {
            if (cw.point.x - cs.point.x).abs() < 0.05 {
                self.clearance = self.clearance.min(-cw.penetration);
            }
            self.penetration = self.penetration.max(cs.penetration);
        }
        let y_axis = torso_orientation(s.q.as_slice()) * Vector3::y();
        self.hip_drop = self.hip_drop.max((y_axis.z * hip_width).abs());
    }
}

/// Torso tilt (rad) beyond which a walker counts as fallen at a touchdown.
const TILT_LIMIT: f64 = 1.0;

/// Tilt of the torso's z axis from vertical (rad).
fn tilt(q: &[f64]) -> f64 {
    (torso_orientation(q) * Vector3::z())
        .z
        .clamp(-1.0, 1.0)
        .acos()
}

/// Walks `options.steps` steps under the walking controller from `start` (a state-1
/// touchdown or state-2 pass, e.g. of a periodic gait; `None` = the push start), the feet
/// placed sideways by `placement`, calling `observer` with every output sample. Starting
/// at a pass, the first step is the half step to the next touchdown. Falling is an outcome
/// (`fell`), not an error.
pub fn walk_with<O>(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    start: Option<(&GaitState, SectionEvent)>,
    placement: PlacementHook<'_>,
    observer: O,
) -> Result<WalkResult, WalkError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
{
    walk_with_progress(biped, params, options, start, placement, observer, |_| {})
}

/// [`walk_with`], calling `on_step` with each step's metrics as the step ends (a caller's
/// progress display counts steps with it; the walk itself is the same bit for bit).
pub fn walk_with_progress<O, P>(
    biped: &Biped,
    params: &WalkParams,
    options: &RunOptions,
    start: Option<(&GaitState, SectionEvent)>,
    placement: PlacementHook<'_>,
    mut observer: O,
    mut on_step: P,
) -> Result<WalkResult, WalkError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
    P: FnMut(&StepMetrics),
{
    params.validate()?;
    options.validate()?;
    if options.v_ramp.is_some() && params.speed.is_none() {
        return Err(WalkError::Params(
            "v_ramp needs speed control (params.speed) on".into(),
        ));
    }
    let (rule, mut policy) = match placement {
        PlacementHook::Rule(rule) => (rule, None),
        PlacementHook::Policy(p) => (Placement::Fixed, Some(p)),
    };
    let mut ctrl = WalkingController::new(*params, Phase::One, 0.0, rule);
    let mut sim = match start {
        None => {
            let (q, v) = start_state(biped, params, options.v0, options.start_angle)?;
            // The push start stands on the stance setpoint already: nothing to ramp.
            ctrl.ramp_from = params.stance_ankle_joint();
            Simulation::new(biped.clone(), &q, &v, Mode::default(), &options.simulation)?
        }
        Some((s, at)) => {
            if at == SectionEvent::Pass {
                ctrl.phase = Phase::Two;
            }
            if s.y.len() != NY {
                return Err(WalkError::Params(format!(
                    "start state has {} entries; accepted: {NY}",
                    s.y.len()
                )));
            }
            ctrl.splay_setpoints = s.splay;
            let (q, v) = s.y.split_at(NQ);
            Simulation::new(biped.clone(), q, v, s.mode, &options.simulation)?
        }
    };
    ctrl.stop_at_pass = policy.as_ref().is_some_and(|p| p.decides_at_pass());
    ctrl.apply_to(&mut sim)?;
    let m_g = biped.config.total_mass() * biped.config.gravity;
    let hip_width = biped.config.hip_width;
    let mut rng = ChaCha8Rng::seed_from_u64(options.disturbances.seed);
    let sigma = options.disturbances.noise;
    if !(sigma.is_finite() && sigma >= 0.0) {
        return Err(WalkError::Params(format!(
            "disturbances.noise = {sigma}; accepted: finite and >= 0 m/s"
        )));
    }
    let noise = Normal::new(0.0, sigma).map_err(|e| WalkError::Params(e.to_string()))?;
    let mut steps = Vec::new();
    let mut footfalls = Vec::new();
    let mut fell = None;
    let mut numerical_failure = None;
    let mut t_start = 0.0;
    let mut torso_x0 = sim.y[0];
    let torso_start = [sim.y[0], sim.y[1], sim.y[2]];
    let mut ankle_prev = sim.feet()[Side::Right.index()]
        .contact
        .map_or(0.0, |c| c.point.x);
    let mut last_step_time = 0.65;
    let mut pushed = false;
    let mut y_td = (sim.y[1], 0.0);
    let mut slips = 0;
    let mut last_sample = None;
    while steps.len() < options.steps {
        let stance = ctrl.phase.stance();
        let step_index = steps.len();
        if let Some((a, b)) = options.v_ramp {
            let f = if options.steps > 1 {
                step_index as f64 / (options.steps - 1) as f64
            } else {
                0.0
            };
            if let Some(s) = ctrl.params.speed.as_mut() {
                s.v_ref = a + (b - a) * f;
            }
        }
        if let Some(r) = options.aligner_ramp {
            ctrl.set_aligner(r.gains_at(params.aligner, step_index), &mut sim.mode);
        }
        if let Some(p) = policy.as_deref_mut() {
            p.at_touchdown(&sim, &mut ctrl);
            ctrl.apply_to(&mut sim)?;
        }
        let mut acc = Accumulator::new(crate::LOADED_TOUCHDOWN * m_g, last_sample);
        let deadline = t_start + options.max_step_time;
        let mut outcome;
        let mut next_decision = 0;
        loop {
            let mut until = deadline;
            let decision = policy
                .as_ref()
                .and_then(|p| p.decision_times().get(next_decision).copied())
                .map(|tau| t_start + tau);
            if let Some(td) = decision {
                until = until.min(td);
            }
            let due = options
                .disturbances
                .push
                .filter(|p| p.step == step_index && !pushed);
            if let Some(p) = due {
                until = until.min(t_start + p.phase * last_step_time);
            }
            outcome = ctrl.advance(&mut sim, until, |s| {
                acc.add(s, stance, hip_width);
                observer(s)
            })?;
            if let (Some(td), WalkEvent::Reached) = (decision, &outcome) {
                if sim.t >= td && sim.t < deadline {
                    if let Some(p) = policy.as_deref_mut() {
                        p.at_time(next_decision, &sim, &mut ctrl);
                        ctrl.apply_to(&mut sim)?;
                    }
                    next_decision += 1;
                    continue;
                }
            }
            if let WalkEvent::Pass = outcome {
                if let Some(p) = policy.as_deref_mut() {
                    p.at_pass(&sim, &mut ctrl);
                    ctrl.apply_to(&mut sim)?;
                }
                continue;
            }
            if let (Some(p), WalkEvent::Reached) = (due, &outcome) {
                if sim.t < deadline {
                    sim.kick_torso(Vector3::from(p.delta_v));
                    pushed = true;
                    continue;
                }
            }
            break;
        }
        slips += acc.slips;
        last_sample = acc.last;
        let td = match outcome {
            WalkEvent::Touchdown(td) => td,
            WalkEvent::Fell(f) => {
                fell = Some(f);
                break;
            }
            WalkEvent::NumericalFailure(f) => {
                numerical_failure = Some(f);
                break;
            }
            WalkEvent::Reached => {
                fell = Some(FallReport {
                    reason: FallReason::Stalled {
                        max_step_time: options.max_step_time,
                    },
                    t: sim.t,
                });
                break;
            }
            // A pass is handled inside the step's loop and never ends it.
            WalkEvent::Pass => {
                fell = Some(FallReport {
                    reason: FallReason::NoTouchdown,
                    t: sim.t,
                });
                break;
            }
            WalkEvent::Interrupted => break,
        };
        footfalls.push(td);
        let step_time = td.t - t_start;
        let speed = (td.torso[0] - torso_x0) / step_time;
        let mean_power = acc.abs_work / step_time;
        steps.push(StepMetrics {
            step: step_index + 1,
            stance: Some(stance),
            t_start,
            step_time,
            step_length: td.ankle[0] - ankle_prev,
            speed,
            clearance: if acc.clearance.is_finite() {
                acc.clearance
            } else {
                0.0
            },
            mean_power,
            positive_power: acc.pos_work / step_time,
            peak_power: acc.peak,
            specific_resistance: if speed > 0.0 {
                mean_power / (m_g * speed)
            } else {
                f64::INFINITY
            },
            floor_dissipation: -acc.floor_work,
            penetration: acc.penetration,
            slip: acc.slip,
            hip_drop: acc.hip_drop,
            torso_y: y_td.0,
            torso_vy: y_td.1,
            v_ref: ctrl.params.speed.map(|s| s.v_ref),
            aligner_kp: ctrl.params.aligner.kp,
            slips: acc.slips,
            unloaded_time: acc.unloaded_time,
        });
        if let Some(m) = steps.last() {
            on_step(m);
        }
        y_td = (td.torso[1], td.torso_velocity[1]);
        last_step_time = step_time;
        t_start = td.t;
        torso_x0 = td.torso[0];
        ankle_prev = td.ankle[0];
        if tilt(sim.q()) > TILT_LIMIT {
            fell = Some(FallReport {
                reason: FallReason::TorsoTilted { limit: TILT_LIMIT },
                t: sim.t,
            });
            break;
        }
        if options.disturbances.noise > 0.0 {
            sim.kick_torso(Vector3::new(
                noise.sample(&mut rng),
                noise.sample(&mut rng),
                0.0,
            ));
        }
    }
    let fall_drive = fell.as_ref().map(|_| {
        FallDrive::of(
            &footfalls,
            torso_start,
            sim.y.as_slice(),
            biped.config.gravity,
        )
    });
    Ok(WalkResult {
        steps_taken: steps.len(),
        fell_direction: fall_drive.map(|d| d.direction()),
        fall_drive,
        fell,
        numerical_failure,
        slips,
        steps,
        transitions: std::mem::take(&mut ctrl.transitions),
        placements: std::mem::take(&mut ctrl.placements),
        footfalls,
        stats: sim.stats,
        duration: sim.t,
        final_state: sim.y.as_slice().to_vec(),
    })
}

/// The gait's own forward-velocity shape over a step (mean 1), from the last `average`
/// steps of a `steps`-step walk from the push start: the reference for
/// [`crate::params::SpeedControl::profile`].
pub fn velocity_profile(
    biped: &Biped,
    params: &WalkParams,
    steps: usize,
    average: usize,
) -> Result<crate::params::SpeedProfile, WalkError> {
    if average == 0 || average >= steps {
        return Err(WalkError::Params(format!(
            "velocity profile: average = {average} of steps = {steps}; accepted: 0 < average < steps"
        )));
    }
    let options = RunOptions {
        steps,
        simulation: SimulationOptions::default().with_sample_dt(1e-3),
        ..Default::default()
    };
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let r = walk_with(biped, params, &options, None, PlacementHook::none(), |s| {
        let q = torso_orientation(s.q.as_slice());
        samples.push((s.t, (q * Vector3::new(s.v[0], s.v[1], s.v[2])).x));
        ControlFlow::Continue(())
    })?;
    if let Some(f) = r.fell {
        return Err(WalkError::Params(format!(
            "velocity profile: the walk fell ({})",
            f.reason
        )));
    }
    let last = &r.steps[r.steps.len() - average..];
    let step_time = last.iter().map(|m| m.step_time).sum::<f64>() / average as f64;
    let n = 24;
    let mut shape = [0.0; 24];
    for m in last {
        for (k, v) in shape.iter_mut().enumerate() {
            let t = m.t_start + m.step_time * k as f64 / (n - 1) as f64;
            // Nearest sample (1 ms spacing).
            let i = samples.partition_point(|s| s.0 < t).min(samples.len() - 1);
            *v += samples[i].1 / average as f64;
        }
    }
    let mean = shape.iter().sum::<f64>() / n as f64;
    for v in shape.iter_mut() {
        *v /= mean;
    }
    Ok(crate::params::SpeedProfile { step_time, shape })
}
