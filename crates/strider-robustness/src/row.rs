//! One row per walk: the cell's inputs and what happened.

use nalgebra::Vector3;
use strider_biped::{torso_orientation, FallReason, FallReport};
use strider_sweep::Cell;
use strider_walk::{FallDirection as WalkFallDirection, FallDrive, WalkReport};

/// How a walk ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// It took every step.
    Walked,
    /// It fell (or stalled): a physical outcome.
    Fell,
    /// The integrator gave up: a numerical failure, counted apart from falls.
    Numerical,
    /// The walk layer refused the walk while walking (the message is in `fall_reason`).
    Error,
}

impl Outcome {
    /// The CSV word.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Walked => "walked",
            Outcome::Fell => "fell",
            Outcome::Numerical => "numerical",
            Outcome::Error => "error",
        }
    }

    fn parse(s: &str) -> Option<Outcome> {
        Some(match s {
            "walked" => Outcome::Walked,
            "fell" => Outcome::Fell,
            "numerical" => Outcome::Numerical,
            "error" => Outcome::Error,
            _ => return None,
        })
    }
}

/// Which way the walker fell: the walk's own classification
/// ([`strider_walk::FallDrive`], what drove the fall, in the torso's heading frame), with
/// a sideways fall split by the side it was driven to. `None` for a walk that did not fall
/// (it walked, failed numerically, or was refused).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FallDirection {
    /// Did not fall.
    None,
    /// Driven forward.
    Forward,
    /// Driven backward.
    Backward,
    /// Driven sideways to its left.
    Left,
    /// Driven sideways to its right.
    Right,
}

impl FallDirection {
    /// Every direction, in the order of the summaries' columns.
    pub const ALL: [FallDirection; 5] = [
        FallDirection::None,
        FallDirection::Forward,
        FallDirection::Backward,
        FallDirection::Left,
        FallDirection::Right,
    ];

    /// The CSV word.
    pub fn as_str(self) -> &'static str {
        match self {
            FallDirection::None => "-",
            FallDirection::Forward => "forward",
            FallDirection::Backward => "backward",
            FallDirection::Left => "left",
            FallDirection::Right => "right",
        }
    }

    fn parse(s: &str) -> Option<FallDirection> {
        FallDirection::ALL.into_iter().find(|d| d.as_str() == s)
    }

    /// The row's word for the walk's fall drive.
    pub fn of_drive(drive: &FallDrive) -> FallDirection {
        match drive.direction() {
            WalkFallDirection::Forward => FallDirection::Forward,
            WalkFallDirection::Backward => FallDirection::Backward,
            WalkFallDirection::Sideways if drive.lateral > 0.0 => FallDirection::Left,
            WalkFallDirection::Sideways => FallDirection::Right,
        }
    }
}

/// The torso's tilt from vertical in state `y = [q; ...]` (rad).
fn tilt_of(y: &[f64]) -> f64 {
    if y.len() < 7 {
        return 0.0;
    }
    (torso_orientation(&y[..7]) * Vector3::new(0.0, 0.0, 1.0))
        .z
        .clamp(-1.0, 1.0)
        .acos()
}

/// One walk of a map: its inputs (the axes' values) and its outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The cell's index.
    pub index: usize,
    /// Push magnitude (m/s; 0: no push).
    pub magnitude: f64,
    /// Push phase.
    pub phase: f64,
    /// Push direction (degrees from +x towards +y).
    pub direction: f64,
    /// Noise level (m/s).
    pub noise: f64,
    /// Step-down height (m).
    pub step_down: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Steps completed.
    pub steps_taken: usize,
    /// How it ended.
    pub outcome: Outcome,
    /// Why it fell (a short word: `torso_low`, `torso_tilted`, `stalled`,
    /// `no_touchdown`, `integration`; `-` if it walked).
    pub fall_reason: String,
    /// Which way it fell.
    pub fall_direction: FallDirection,
    /// The torso's tilt from vertical at the end (rad).
    pub tilt: f64,
    /// When it fell (s; `None` if it walked).
    pub fall_time: Option<f64>,
}

impl Row {
    /// Whether the walk took every step.
    pub fn survived(&self) -> bool {
        self.outcome == Outcome::Walked
    }

    /// The outcome part of a row from a walk's report (or the walk layer's refusal).
    pub fn fill(&mut self, walk: Result<&WalkReport, String>) {
        match walk {
            Err(message) => {
                self.outcome = Outcome::Error;
                // One CSV field: no separators, no line breaks.
                self.fall_reason = message.replace([',', '\n', '\r'], ";");
            }
            Ok(rep) => {
                let r = &rep.result;
                self.steps_taken = r.steps_taken;
                self.tilt = tilt_of(&r.final_state);
                match &r.fell {
                    None if r.numerical_failure.is_some() => {
                        let nf = r.numerical_failure.as_ref().expect("checked");
                        self.fall_time = Some(nf.t);
                        self.outcome = Outcome::Numerical;
                        self.fall_reason = "integration".into();
                        self.fall_direction = FallDirection::None;
                    }
                    None => self.outcome = Outcome::Walked,
                    Some(FallReport { reason, t }) => {
                        self.fall_time = Some(*t);
                        let word = match reason {
                            FallReason::TorsoLow { .. } => "torso_low",
                            FallReason::TorsoTilted { .. } => "torso_tilted",
                            FallReason::Stalled { .. } => "stalled",
                            FallReason::NoTouchdown => "no_touchdown",
                        };
                        self.outcome = Outcome::Fell;
                        self.fall_reason = word.into();
                        self.fall_direction = r
                            .fall_drive
                            .as_ref()
                            .map_or(FallDirection::None, FallDirection::of_drive);
                    }
                }
            }
        }
    }
}

impl Cell for Row {
    fn header() -> &'static str {
        "index,magnitude,phase,direction_deg,noise,step_down,seed,steps_taken,outcome,fall_reason,fall_direction,tilt,fall_time"
    }

    fn index(&self) -> usize {
        self.index
    }

    fn to_csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.index,
            self.magnitude,
            self.phase,
            self.direction,
            self.noise,
            self.step_down,
            self.seed,
            self.steps_taken,
            self.outcome.as_str(),
            self.fall_reason,
            self.fall_direction.as_str(),
            self.tilt,
            self.fall_time.map_or(String::new(), |t| t.to_string()),
        )
    }

    fn from_csv(line: &str) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 13 {
            return None;
        }
        Some(Row {
            index: f[0].parse().ok()?,
            magnitude: f[1].parse().ok()?,
            phase: f[2].parse().ok()?,
            direction: f[3].parse().ok()?,
            noise: f[4].parse().ok()?,
            step_down: f[5].parse().ok()?,
            seed: f[6].parse().ok()?,
            steps_taken: f[7].parse().ok()?,
            outcome: Outcome::parse(f[8])?,
            fall_reason: f[9].to_string(),
            fall_direction: FallDirection::parse(f[10])?,
            tilt: f[11].parse().ok()?,
            fall_time: match f[12] {
                "" => None,
                t => Some(t.parse().ok()?),
            },
        })
    }
}
