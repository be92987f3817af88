//! One row per walk: the cell's inputs and what happened.

use nalgebra::Vector3;
use strider_biped::{torso_orientation, FallReason, FallReport};
use strider_sweep::Cell;
use strider_walk::WalkReport;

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

/// Which way the walker fell, from the torso's tilt at the fall in the frame of its
/// heading (x forward along the torso's own x axis projected on the floor, y to its
/// left). `Down` when the torso stayed within [`Row::UPRIGHT`] of vertical (the legs
/// gave way under it); `None` for a walk that did not fall by tipping (it walked,
/// stalled, or failed numerically).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FallDirection {
    /// Not a tipping fall.
    None,
    /// Tipped forward.
    Forward,
    /// Tipped backward.
    Backward,
    /// Tipped to its left.
    Left,
    /// Tipped to its right.
    Right,
    /// Sank with the torso upright.
    Down,
}

impl FallDirection {
    /// Every direction, in the order of the summaries' columns.
    pub const ALL: [FallDirection; 6] = [
        FallDirection::None,
        FallDirection::Forward,
        FallDirection::Backward,
        FallDirection::Left,
        FallDirection::Right,
        FallDirection::Down,
    ];

    /// The CSV word.
    pub fn as_str(self) -> &'static str {
        match self {
            FallDirection::None => "-",
            FallDirection::Forward => "forward",
            FallDirection::Backward => "backward",
            FallDirection::Left => "left",
            FallDirection::Right => "right",
            FallDirection::Down => "down",
        }
    }

    fn parse(s: &str) -> Option<FallDirection> {
        FallDirection::ALL.into_iter().find(|d| d.as_str() == s)
    }

    /// The direction of the torso's tilt in the final state `y = [q; v]`.
    pub fn of_state(y: &[f64]) -> (FallDirection, f64) {
        if y.len() < 7 {
            return (FallDirection::None, 0.0);
        }
        let r = torso_orientation(&y[..7]);
        let up = r * Vector3::new(0.0, 0.0, 1.0);
        let fwd = r * Vector3::new(1.0, 0.0, 0.0);
        let tilt = up.z.clamp(-1.0, 1.0).acos();
        // The heading: the torso's x axis on the floor (the walker's forward).
        let h = (fwd.x.hypot(fwd.y)).max(1e-12);
        let (hx, hy) = (fwd.x / h, fwd.y / h);
        let along = up.x * hx + up.y * hy;
        let left = -up.x * hy + up.y * hx;
        let d = if tilt < Row::UPRIGHT {
            FallDirection::Down
        } else if along.abs() >= left.abs() {
            if along > 0.0 {
                FallDirection::Forward
            } else {
                FallDirection::Backward
            }
        } else if left > 0.0 {
            FallDirection::Left
        } else {
            FallDirection::Right
        };
        (d, tilt)
    }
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
    /// A torso within this tilt of vertical (rad, ~11 degrees) counts as upright: a fall
    /// with it is [`FallDirection::Down`].
    pub const UPRIGHT: f64 = 0.2;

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
                let (d, tilt) = FallDirection::of_state(&r.final_state);
                self.tilt = tilt;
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
                        let (outcome, word, tips) = match reason {
                            FallReason::TorsoLow { .. } => (Outcome::Fell, "torso_low", true),
                            FallReason::TorsoTilted { .. } => (Outcome::Fell, "torso_tilted", true),
                            FallReason::Stalled { .. } => (Outcome::Fell, "stalled", false),
                            FallReason::NoTouchdown => (Outcome::Fell, "no_touchdown", false),
                        };
                        self.outcome = outcome;
                        self.fall_reason = word.into();
                        self.fall_direction = if tips { d } else { FallDirection::None };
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
