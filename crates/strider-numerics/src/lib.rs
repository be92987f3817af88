//! # strider-numerics
//!
//! One home for each piece of numerics more than one Strider crate needs:
//!
//! - [`brent`]: Brent's bracketing root finder (event location in `strider-hybrid` and
//!   `strider-stiff`);
//! - [`sorted_eigenvalues`] and [`spectral_radius`]: eigenvalues `[re, im]` by decreasing
//!   modulus (conjugate pairs with the positive imaginary part first), and the largest
//!   modulus (Floquet multipliers, closed-loop poles);
//! - [`dare`] and [`periodic_dare`]: the discrete-time LQR gain from the algebraic Riccati
//!   equation, and the periodic gains of a cyclic sequence of linear maps.
//!
//! - [`limits`]: the limits on every size a user sets, and [`limits::LimitError`].
//!
//! Dense matrices are `nalgebra::DMatrix<f64>`; errors are [`RiccatiError`].
#![warn(missing_docs)]

mod brent;
mod eigen;
pub mod limits;
mod riccati;

pub use brent::brent;
pub use eigen::{sorted_eigenvalues, spectral_radius};
pub use riccati::{dare, periodic_dare, PeriodicLqr, RiccatiError};
