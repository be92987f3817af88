//! # strider-hybrid
//!
//! The hybrid machinery every Strider walker stands on, generic over a [`HybridModel`]
//! (continuous flow + impact guard + reset + fall events):
//!
//! - [`Dop853`]: an 8th-order explicit Runge–Kutta integrator with dense output;
//! - [`stride`]: the stride (Poincaré) map, with the impact located on the dense output by
//!   Brent's method to a few ulp of time, never by step size, through any internal events
//!   (jumps inside a stride, e.g. a knee strike: [`HybridModel::internal_event_count`]);
//! - [`linearize`]: exact `A = dS/dx`, `B = dS/du` by variational equations + saltation,
//!   with [`finite_difference_jacobians`] as the independent cross-check;
//! - [`fixed_point`]: Newton on `S(x) - x` over chosen free components.
//!
//! Models are written once over [`Real`]; [`Dual`] numbers give their exact derivatives.
//! Falls are outcomes ([`Fall`]), never panics; numerical breakdown is reported as
//! [`FallCause::Numerical`], never passed on as NaN.
#![warn(missing_docs)]
// Butcher-tableau and small-matrix loops read best with explicit indices.
#![allow(clippy::needless_range_loop)]

mod dop853;
mod fixed_point;
mod model;
mod real;
mod state;
mod stride;
mod tableau;
mod variational;

pub use dop853::{Counters, Dop853, StepFailure, Tolerances};
pub use fixed_point::{fixed_point, fixed_point_by, FixedPoint, FixedPointError, NewtonOptions};
pub use model::{Direction, EventValues, HybridModel, MAX_FALL_EVENTS, MAX_INTERNAL_EVENTS};
pub use real::{lift, seed, Dual, Real};
pub use state::{InputTangent, OdeState, Tangent};
pub use stride::{
    advance, jacobian, stride, stride_observed, Advance, Fall, FallCause, Impact, Observer,
    StrideOptions,
};
pub use variational::{
    eigenvalues, finite_difference_jacobians, linearize, Linearization, LinearizeError,
};
