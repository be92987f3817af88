//! The 8-DOF 3D biped of van Oort (2005), ch. 2, on a compliant floor.
//!
//! # Conventions (stated once, used everywhere)
//! - World frame: x forward, y left, z up; the floor is `z = 0` unless
//!   [`BipedConfig::floor_shape`] says otherwise. Gravity acts along -z.
//! - Torso frame: origin at the torso's centre, x forward, y left, z up when upright.
//! - Generalized coordinates (Pinocchio's free-flyer convention), `nq = 15`, `nv = 14`:
//!   `q = [torso position (world, m); torso orientation quaternion x, y, z, w;
//!   8 joint angles]`, `v = [torso linear velocity (torso frame); torso angular velocity
//!   (torso frame); 8 joint rates]`.
//! - Joint order ([`JOINT_NAMES`]): left hip, left splay, left knee, left ankle, right hip,
//!   right splay, right knee, right ankle (thesis Fig. 2.2, theta_1 … theta_8).
//! - Signs: hip > 0 swings the leg backward (foot behind the hip, as `phi_hip` in ch. 3);
//!   splay > 0 moves the leg outward on both sides (axis `side * x`); knee > 0 is flexion
//!   (lower leg backward), range `[0, 1.6]` rad; ankle > 0 points the toes down.
//! - Bodies ([`BODY_NAMES`]): torso, then per side hip, upper leg, lower leg, foot. A body's
//!   frame sits on its joint: the hip frame at the hip joint
//!   `(0, ±hip_width/2, 0)` of the torso, the upper-leg frame at the splay joint
//!   `splay_offset` further out along the hip body's y, lower leg at the knee, foot at the
//!   ankle (the ellipsoid's centre).
#![warn(missing_docs)]

pub mod config;
pub mod constrained;
pub mod dynamics;
pub mod export;
pub mod jacobian;
pub mod layout;
pub mod model;
pub mod output;
pub mod scenarios;
pub mod segments;
pub mod sim;
pub mod submodels;
pub mod supervisor;

pub use config::{AlignerParams, BipedConfig, BoxBody, FootBody, Gains, JointParams};
pub use dynamics::{Evaluation, FootReport, Workspace};
pub use layout::{torso_orientation, Joint, Side, BODY_NAMES, JOINT_NAMES, NQ, NV, NY};
pub use model::Biped;
pub use sim::{
    FallReason, FallReport, MethodChoice, NumericalFailure, SimEnd, Simulation, SimulationOptions,
};
pub use submodels::{Drive, KneeLock, Mode};

/// Errors of the biped layer: bad configuration or bad input, each message naming the value
/// and the accepted range. A biped that falls is an outcome, not an error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BipedError {
    /// A configuration value is out of range or the file does not parse.
    #[error("biped config: {0}")]
    Config(String),
    /// An input state (q, v, tau) has the wrong length or a non-finite entry.
    #[error("biped state: {0}")]
    State(String),
    /// The multibody model could not be built.
    #[error("biped model: {0}")]
    Model(String),
}
