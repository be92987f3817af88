//! # strider-control
//!
//! Controllers and their analyses for the very simple 3D walker ([`strider_simple`]), generic
//! over its variants ([`strider_simple::Walker`]: the state and input dimensions, the cycle,
//! `A`/`B`, the mid-stance section); the point walker is one implementation.
//!
//! Conventions are those of [`strider_simple::walker`] (stated once there): state
//! `x = (phi_hip, phi_hip_dot, phi_splay, phi_splay_dot)` of the stance leg just after impact,
//! foot placement `u = (u1, u2)` = the swing leg's `(phi_hip, phi_splay)` at the impact that
//! ends the step; `phi_hip > 0` foot behind the hip, `phi_splay > 0` leg outward; world x
//! forward, y left, z up; SI units.
//!
//! - [`design`]: linear designs about one limit cycle: Kalman controllability
//!   decomposition, multi-input pole placement and discrete LQR on the controllable part
//!   (the energy eigenvalue 1 is uncontrollable and reported, not an error);
//! - [`controller`]: the [`Controller`] trait (what a real walker measures -> next foot
//!   placement) with open loop, state feedback and the symmetry controller (model-predictive
//!   and linear forms);
//! - [`sim`]: a controlled walk with disturbances (initial perturbation, sideways push at a
//!   phase, seeded noise on state and placement, uneven floor, model mismatch);
//! - [`sweep`]: parallel, deterministic, resumable analyses (stability region, push
//!   survival vs phase, range of cycles, noise robustness);
//! - [`study`]: the controller catalogue and the studies as one call each (a controlled
//!   walk, a region map, the spectral radius along the family, the comparison report of
//!   every controller on any variant);
//! - [`turn`]: a controlled turn by a commanded angle on the walker with a yaw input, and
//!   the circle gaits;
//! - [`stand`]: the slowest gait and a controlled slow-down to standing still over one foot.
//!
//! The library never prints: progress goes through callbacks.
#![warn(missing_docs)]

pub mod controller;
pub mod design;
pub mod sim;
pub mod stand;
pub mod study;
pub mod sweep;
pub mod turn;

pub use controller::{
    AnyController, Controller, Measurement, OpenLoop, StateFeedback, Symmetry, SymmetryMode,
    DEFAULT_LINEAR_GAIN,
};
pub use design::{design_lqr, design_poles, Design, Uncontrollable};
pub use sim::{
    closed_loop_jacobian, closed_loop_step, simulate, simulate_commanded,
    spectral_radius_off_family, Disturbances, FellInfo, Push, RunOutcome, SimOptions, StepInfo,
    YawCommand,
};

/// Errors of the control layer: bad input (named, with the accepted range) or a design that
/// cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A value outside its accepted range.
    #[error("invalid {name} = {value}: expected {range}")]
    InvalidParameter {
        /// Which value.
        name: String,
        /// The value given (formatted).
        value: String,
        /// The accepted range, in words.
        range: String,
    },
    /// The design cannot be made (e.g. no well-conditioned input direction).
    #[error("design failed: {0}")]
    Design(String),
    /// A limit cycle needed by the analysis does not exist.
    #[error(transparent)]
    Simple(#[from] strider_simple::SimpleError),
    /// The sweep engine refused a results file, a shard or a map (results of a different
    /// run, a bad shard, too many cells), or could not write it.
    #[error(transparent)]
    Sweep(#[from] strider_sweep::SweepError),
    /// Reading or writing a results file.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl ControlError {
    /// Whether the error is the caller's input (a value out of range, a cycle that does not
    /// exist, a results file of another run) rather than a failure of the machinery.
    pub fn is_bad_input(&self) -> bool {
        match self {
            ControlError::InvalidParameter { .. } | ControlError::Simple(_) => true,
            ControlError::Sweep(e) => e.is_bad_input(),
            ControlError::Design(_) | ControlError::Io { .. } => false,
        }
    }
}

impl From<strider_numerics::limits::LimitError> for ControlError {
    fn from(e: strider_numerics::limits::LimitError) -> Self {
        ControlError::InvalidParameter {
            name: e.option,
            value: e.value,
            range: e.accepted,
        }
    }
}

pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, range: &str) -> ControlError {
    ControlError::InvalidParameter {
        name: name.to_string(),
        value: value.to_string(),
        range: range.to_string(),
    }
}
