//! Spatial (screw) algebra: twists ([`Motion`]), wrenches ([`Force`]), rigid
//! transforms ([`SE3`]) and rigid-body inertias ([`Inertia`]).
//!
//! All are small `Copy` value types with named fields. When flattened to a
//! 6-vector the order is Pinocchio's: **linear part first, angular part
//! second**, for motions and forces alike. Each type states its frame
//! convention once, in its own doc comment.

mod force;
mod inertia;
mod motion;
mod se3;
mod serde_impl;

pub use force::Force;
pub use inertia::Inertia;
pub use motion::Motion;
pub(crate) use se3::axis_rotation;
pub use se3::SE3;

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix `[w]x` with `[w]x * u == w.cross(&u)`.
#[inline]
pub fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

#[cfg(test)]
mod tests;
