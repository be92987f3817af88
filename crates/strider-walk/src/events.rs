//! What the walking controller reports: its state transitions, the footfalls at
//! touchdowns, its placement rule's decisions, and what ended a run ([`WalkEvent`]).

use serde::Serialize;
use strider_biped::{FallReport, Side};

/// A located controller transition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Transition {
    /// Time (s).
    pub t: f64,
    /// State left.
    pub from: u8,
    /// State entered.
    pub to: u8,
}

/// Where and how the swing foot came down at a touchdown (the end of one step, the start
/// of the next): what the controller knows then.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Footfall {
    /// Time (s).
    pub t: f64,
    /// The new stance side (the foot that touched down).
    pub stance: Side,
    /// World position of the new stance ankle (m).
    pub ankle: [f64; 3],
    /// World position of the torso's centre (m).
    pub torso: [f64; 3],
    /// World velocity of the torso's centre (m/s).
    pub torso_velocity: [f64; 3],
}

/// One mid-swing foot-placement decision of a [`crate::Placement`] rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PlacementDecision {
    /// Time (s).
    pub t: f64,
    /// The swing leg placed.
    pub swing: Side,
    /// The chosen splay setpoint (rad).
    pub splay: f64,
    /// The predicted centre-of-mass y at the end of the step (m, world).
    pub predicted_y: f64,
}

/// What ended a run of the controller ([`crate::WalkingController::advance`]).
#[derive(Clone, Debug, PartialEq)]
pub enum WalkEvent {
    /// The swing foot touched down: a step ended and the next began (states 2→3, 4→1).
    Touchdown(Footfall),
    /// The swing ankle passed the stance ankle (1→2, 3→4); only with
    /// [`crate::WalkingController::stop_at_pass`].
    Pass,
    /// The end time came first.
    Reached,
    /// The biped fell.
    Fell(FallReport),
    /// The integrator failed (not a fall).
    NumericalFailure(strider_biped::NumericalFailure),
    /// The observer asked to stop.
    Interrupted,
}
