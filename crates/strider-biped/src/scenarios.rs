//! The CLI's ready-made scenarios and their summary (`strider biped simulate`).
//!
//! - `drop`: the upright biped, every joint held (stiff PD at its start angle), released with
//!   its soles 5 cm above the floor. It lands, bounces on the Hunt–Crossley springs and
//!   comes to rest with each foot's penetration `(m g / 2k)^(1/n)`.
//! - `stand`: standing on both feet at the static penetration with a 0.02 rad forward lean;
//!   hips and splays PD-held at zero, knees locked, the aligner at its 2D setting holding
//!   roll and yaw, and the ankles balancing the torso's pitch (the curved soles make a held
//!   biped an inverted pendulum that topples otherwise).
//! - `slide`: the `stand` scenario's pose and control on level feet (no lean) with the whole
//!   biped moving forward at [`SLIDE_SPEED`]: the feet slide and friction stops them (on the
//!   rigid floor: Coulomb sliding, then stick).
//! - `passive-fall`: knees locked, every other joint passive, aligner off, a 0.05 rad
//!   forward lean: the biped folds at the hips and falls; the run ends when the torso's
//!   centre drops below half the standing hip height.

use std::ops::ControlFlow;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use crate::model::{Biped, Joint, Side};
use crate::sim::{FallReport, Sample, SimEnd, SimEvent, SimStats, Simulation, SimulationOptions};
use crate::submodels::{Drive, KneeLock, Mode};
use crate::{AlignerParams, BipedError, Gains};

/// A ready-made scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scenario {
    /// Dropped from 5 cm with all joints held.
    Drop,
    /// Balancing on both feet.
    Stand,
    /// Collapsing with passive hips.
    PassiveFall,
    /// Standing, launched forward: the feet slide and stop.
    Slide,
}

impl Scenario {
    /// Default simulated duration (s).
    pub fn default_duration(self) -> f64 {
        match self {
            Scenario::Drop => 1.5,
            Scenario::Stand => 10.0,
            Scenario::PassiveFall => 3.0,
            Scenario::Slide => 2.0,
        }
    }

    /// The scenario's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Drop => "drop",
            Scenario::Stand => "stand",
            Scenario::PassiveFall => "passive-fall",
            Scenario::Slide => "slide",
        }
    }
}

/// Ankle balance gains of the `stand` scenario: well above the toppling stiffness
/// `m g h ≈ 50 N m/rad` shared by two ankles, damped near critical.
pub const STAND_BALANCE: Gains = Gains { kp: 80.0, kd: 12.0 };

/// Initial forward speed of every body in the `slide` scenario (m/s).
pub const SLIDE_SPEED: f64 = 0.2;

/// Upright biped leaning forward by `lean` (rad) as one rigid body about its ankles, with
/// the feet level on a flat floor at penetration `penetration` (m).
fn leaned(biped: &Biped, penetration: f64, lean: f64) -> Vec<f64> {
    let c = &biped.config;
    let legs = c.upper_leg_length + c.lower_leg_length;
    let mut q = biped.standing_q(penetration);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), lean);
    // Ankles (the feet's centres) sit at the sole's semi-axis above the floor.
    let hip = Vector3::new(0.0, 0.0, c.foot.semi_axes[2] - penetration)
        + rot * Vector3::new(0.0, 0.0, legs);
    q[0] = hip.x;
    q[2] = hip.z;
    let quat = rot.coords;
    q[3] = quat.x;
    q[4] = quat.y;
    q[5] = quat.z;
    q[6] = quat.w;
    // Ankles turned back so the feet stay level: all the pitch rotations are about y.
    q[Biped::q_index(Joint::Ankle.of(Side::Left))] = -lean;
    q[Biped::q_index(Joint::Ankle.of(Side::Right))] = -lean;
    q.as_slice().to_vec()
}

impl Biped {
    /// Initial state and mode of `scenario`.
    pub fn scenario(&self, scenario: Scenario) -> (Vec<f64>, Vec<f64>, Mode) {
        let c = &self.config;
        let v = vec![0.0; crate::NV];
        let mut mode = Mode::default();
        let weight = c.total_mass() * c.gravity;
        // A rigid or hybrid floor is not penetrated: the feet start on it.
        let rest = |w: f64| {
            if c.floor.model.is_constrained() {
                0.0
            } else {
                c.floor.static_penetration(w)
            }
        };
        match scenario {
            Scenario::Drop => {
                let q = self.standing_q(-0.05).as_slice().to_vec();
                for j in 0..8 {
                    mode.drives[j] = Drive::Hold {
                        angle: q[Biped::q_index(j)],
                        gains: c.joints.hold,
                    };
                }
                (q, v, mode)
            }
            Scenario::Stand | Scenario::Slide => {
                let d = rest(weight / 2.0);
                let lean = if scenario == Scenario::Slide {
                    0.0
                } else {
                    0.02
                };
                let q = leaned(self, d, lean);
                let mut v = v;
                if scenario == Scenario::Slide {
                    // Torso-frame forward velocity; the torso is upright.
                    v[crate::layout::v::TORSO_LINEAR.start] = SLIDE_SPEED;
                }
                for side in Side::BOTH {
                    mode.drives[Joint::Hip.of(side)] = Drive::Pd {
                        setpoint: 0.0,
                        gains: c.joints.hip,
                    };
                    mode.drives[Joint::Splay.of(side)] = Drive::Pd {
                        setpoint: 0.0,
                        gains: c.joints.splay,
                    };
                    mode.drives[Joint::Ankle.of(side)] = Drive::Balance {
                        setpoint: 0.0,
                        gains: STAND_BALANCE,
                    };
                    mode.knee_locks[side.index()] = KneeLock {
                        locked: true,
                        engaged: true,
                    };
                }
                mode.aligner = AlignerParams::WALK_2D;
                (q, v, mode)
            }
            Scenario::PassiveFall => {
                let d = rest(weight / 2.0);
                let q = leaned(self, d, 0.05);
                for side in Side::BOTH {
                    mode.knee_locks[side.index()] = KneeLock {
                        locked: true,
                        engaged: true,
                    };
                }
                (q, v, mode)
            }
        }
    }
}

/// What `strider biped simulate` reports.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// Simulated time reached (s).
    pub duration: f64,
    /// Final penetration of each foot, left then right (m; negative = above the floor).
    pub penetration: [f64; 2],
    /// Final normal force on each foot (N).
    pub normal_force: [f64; 2],
    /// Largest slip speed of a loaded foot over the output samples (m/s).
    pub max_slip_speed: f64,
    /// Mechanical energy at the start: kinetic + gravitational + floor springs (J).
    pub energy_start: f64,
    /// Mechanical energy at the end (J).
    pub energy_end: f64,
    /// Accepted integrator steps.
    pub steps_taken: usize,
    /// Rejected integrator steps.
    pub steps_rejected: usize,
    /// Right-hand-side evaluations (including those of finite-difference Jacobians).
    pub rhs_evaluations: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// Integration segments (restarts at located events).
    pub segments: usize,
    /// The floor model (compliant, rigid, hybrid).
    pub floor: strider_contact::FloorModel,
    /// Rigid and hybrid floors: contact-space constraint solves.
    pub constraint_solves: u64,
    /// Rigid and hybrid floors: impacts applied at touchdowns.
    pub impacts: usize,
    /// Largest penetration of a loaded foot over the output samples (m): the spring's
    /// on the compliant floor, the constraint drift on the others.
    pub max_penetration: f64,
    /// Largest |support-point height| of a foot in contact over the output samples (m):
    /// the constraint drift of a rigid or hybrid floor (0 on the compliant floor).
    pub max_drift: f64,
    /// Forward (x) distance the feet's mean support point travelled from start to end
    /// (m): slip plus rolling.
    pub foot_travel: f64,
    /// Slip distance: the loaded feet's slip speed integrated over the output samples,
    /// averaged over the two feet (m).
    pub slip_distance: f64,
    /// `null`, or why and when the biped fell.
    pub fell: Option<FallReport>,
    /// Absent, or why and when the integration failed (not a fall; see
    /// [`crate::NumericalFailure`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numerical_failure: Option<crate::NumericalFailure>,
    /// Located events (touchdowns, lift-offs, knee locks, floor switch-ons).
    pub events: Vec<SimEvent>,
}

/// Runs `scenario` for `duration` seconds, integrated and sampled as `settings` says,
/// handing every output sample to `observer`.
pub fn run_scenario<O>(
    biped: Biped,
    scenario: Scenario,
    duration: f64,
    settings: &SimulationOptions,
    mut observer: O,
) -> Result<Summary, BipedError>
where
    O: FnMut(&Sample) -> ControlFlow<()>,
{
    strider_numerics::limits::duration("duration", duration)
        .map_err(|e| BipedError::State(e.to_string()))?;
    settings.validate_for(duration)?;
    let (q, v, mode) = biped.scenario(scenario);
    let floor = biped.config.floor.model;
    let sample_dt = settings.sample_dt;
    let mut sim = Simulation::new(biped, &q, &v, mode, settings)?;
    let energy_start = sim.energy().total();
    let feet_x = |f: &[crate::FootReport; 2]| {
        0.5 * f
            .iter()
            .map(|f| f.contact.map_or(0.0, |c| c.point.x))
            .sum::<f64>()
    };
    let x_start = feet_x(&sim.feet());
    let mut max_slip: f64 = 0.0;
    let mut max_pen: f64 = 0.0;
    let mut max_drift: f64 = 0.0;
    let mut slip_distance = 0.0;
    let outcome = sim.advance(duration, |s| {
        for f in &s.feet {
            if let (true, Some(c)) = (f.force.normal > 0.0, f.contact) {
                max_slip = max_slip.max(c.slip_velocity().norm());
                slip_distance += 0.5 * c.slip_velocity().norm() * sample_dt;
                max_pen = max_pen.max(c.penetration);
                if floor.is_constrained() {
                    max_drift = max_drift.max(c.penetration.abs());
                }
            }
        }
        observer(s)
    })?;
    let feet = sim.feet();
    let foot_travel = feet_x(&feet) - x_start;
    let energy_end = sim.energy().total();
    let stats: SimStats = sim.stats;
    Ok(Summary {
        scenario: scenario.name().into(),
        duration: sim.t,
        penetration: feet.map(|f| f.contact.map_or(0.0, |c| c.penetration)),
        normal_force: feet.map(|f| f.force.normal),
        max_slip_speed: max_slip,
        energy_start,
        energy_end,
        steps_taken: stats.steps,
        steps_rejected: stats.rejected,
        rhs_evaluations: stats.rhs_evaluations,
        jacobians: stats.jacobians,
        segments: stats.segments,
        floor,
        constraint_solves: stats.constraint_solves,
        impacts: stats.impacts,
        max_penetration: max_pen,
        max_drift,
        foot_travel,
        slip_distance,
        fell: match &outcome {
            SimEnd::Fell(f) => Some(f.clone()),
            _ => None,
        },
        numerical_failure: match outcome {
            SimEnd::NumericalFailure(f) => Some(f),
            _ => None,
        },
        events: sim.events.clone(),
    })
}
