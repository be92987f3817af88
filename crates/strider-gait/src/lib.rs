//! Walking for the 8-DOF biped: the thesis' four-state controller (§2.5), ankle speed
//! control (§2.5.2), sideways foot placement for 3D walking (§2.6 and beyond), gait metrics
//! per step, the periodic-gait finder, and the step-to-step LQR that walks 3D without the
//! aligner.
#![warn(missing_docs)]

pub mod controller;
pub mod gait;
pub mod orbit_lqr;
pub mod params;
pub mod placement;
pub mod search;
pub mod step_lqr;
pub mod tuning;
pub mod walk;

pub use controller::{
    Footfall, Phase, PlacementDecision, Transition, WalkEvent, WalkingController,
};
pub use params::{SpeedControl, WalkMode, WalkParams};
pub use placement::Placement;
pub use walk::{
    walk, walk_with, AlignerRamp, Disturbances, StepMetrics, StepPolicy, WalkOptions, WalkResult,
};

/// Errors of the gait layer: bad parameters or bad input, naming the value and its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// A controller or walk parameter is out of range.
    #[error("walk parameters: {0}")]
    Params(String),
    /// A stored gait family does not fit the model or the walk parameters in use, or does
    /// not parse.
    #[error("gait family: {0}")]
    Family(String),
    /// The biped layer refused something.
    #[error(transparent)]
    Biped(#[from] strider_biped::BipedError),
}
