//! Step-to-step LQR controllers of 3D walking down to no aligner, as [`StepPolicy`]
//! hooks of a walk, and the gait families they are scheduled over:
//!
//! - [`LqrWeights`] (`weights`): the cost;
//! - [`LqrGait`], [`StepLqr`] (`step`): one decision a step, at the touchdown (or pass);
//! - [`OrbitLqr`], [`OrbitPolicy`] (`orbit`): the periodic LQR deciding several times a step;
//! - [`GaitFamily`], [`LqrPolicy`] (`family`): a family as a product (model, parameters,
//!   gaits, orbits), the embedded default, and the controller it gives;
//! - `law`: the feedback law they share.
//!
//! The families are computed (periodic gaits by continuation, their linearisations and
//! designs) by `strider_gait::design`.
//!
//! [`StepPolicy`]: crate::StepPolicy

pub mod family;
pub mod law;
pub mod orbit;
pub mod step;
pub mod weights;

pub use family::{FamilySummary, GaitFamily, LevelSummary, LqrPolicy};
pub use orbit::{periodic_lqr, OrbitLqr, OrbitPolicy, OrbitSection};
pub use step::{LqrGait, StepLqr};
pub use weights::{lqr_design, weight_matrices, LqrWeights, ORBIT_SPLAY_RANGE};
