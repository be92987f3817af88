//! # strider-gait
//!
//! Gait analysis of the 8-DOF biped under the walking controller of [`strider_walk`]:
//!
//! - [`step_map`]: one step as a map between sections ([`StepMap`]), and its pieces;
//! - [`finder`]: periodic gaits as fixed points of the step map by Newton's method, and
//!   their Floquet multipliers ([`find_gait`], [`PeriodicGait`]);
//! - [`design`]: gait families by continuation in the aligner's gains with the
//!   step-to-step LQR at each, and the orbits' periodic LQR ([`compute_family`]);
//! - [`orbit`]: the periodic gait cut into pieces and linearised for that design.
//!
//! What it computes ([`strider_walk::GaitFamily`] and its gaits) the walk layer's policies
//! walk with. The library never prints; progress goes through callbacks.
#![warn(missing_docs)]

pub mod design;
pub mod finder;
pub mod orbit;
pub mod step_map;

pub use design::{
    compute_family, compute_family_resumable, FamilyOptions, FamilyProgress, FamilySpec,
};
pub use finder::{
    find_gait, find_gait_with_progress, find_periodic_gait, find_periodic_gait_with_progress,
    FinderProgress, FinderStage, GaitOptions, PeriodicGait, PeriodicGaitSpec, PeriodicGaitSummary,
};
pub use step_map::{StepMap, SubMapEnd, SubMapResult};

/// Errors of gait analysis, typed where a caller may branch on them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// An option or input is out of range (the message names it and the accepted range).
    #[error("gait analysis: {0}")]
    Params(String),
    /// The step map is undefined at this state: the step fell, stalled or missed its
    /// section.
    #[error("step map: {0}")]
    StepUndefined(String),
    /// Newton's method found no step that decreases the residual.
    #[error("gait Newton: no decrease from residual {residual:.3e} (iteration {iteration})")]
    NewtonStalled {
        /// The residual `|mirror(P(x)) - x|_inf` it stalled at.
        residual: f64,
        /// The iteration it stalled in.
        iteration: usize,
    },
    /// Newton's method used all its iterations and the residual is still above the
    /// tolerance: the last iterate is not returned as a gait.
    #[error("gait Newton: residual {residual:.3e} after {iterations} iterations; accepted: <= tol = {tol:.1e} (raise max_iter or give a better guess)")]
    NotConverged {
        /// The residual `|mirror(P(x)) - x|_inf` of the last iterate.
        residual: f64,
        /// The tolerance it had to reach.
        tol: f64,
        /// The iterations taken (`GaitOptions::max_iter`).
        iterations: usize,
    },
    /// A member of a gait family failed.
    #[error("gait family at aligner kp = {kp}, kd = {kd}: {source}")]
    AtLevel {
        /// The level's aligner stiffness (N m/rad).
        kp: f64,
        /// Its damping (N m s/rad).
        kd: f64,
        /// What failed there.
        source: Box<GaitError>,
    },
    /// The walk layer refused something.
    #[error(transparent)]
    Walk(#[from] strider_walk::WalkError),
    /// The biped layer refused something.
    #[error(transparent)]
    Biped(#[from] strider_biped::BipedError),
}

impl GaitError {
    /// Whether the error is the caller's input (a value out of range, a gait that does not
    /// exist where it was looked for) rather than a failure of the machinery.
    pub fn is_bad_input(&self) -> bool {
        match self {
            GaitError::Params(_)
            | GaitError::StepUndefined(_)
            | GaitError::NewtonStalled { .. }
            | GaitError::NotConverged { .. }
            | GaitError::Biped(_) => true,
            GaitError::Walk(e) => e.is_bad_input(),
            GaitError::AtLevel { source, .. } => source.is_bad_input(),
        }
    }
}
