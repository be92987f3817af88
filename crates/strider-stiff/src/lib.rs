//! Adaptive, error-controlled integration of stiff ODEs with event location, for
//! contact dynamics (compliant Hunt–Crossley floors, regularized friction, stiff PD
//! actuators).
//!
//! * [`StiffSystem`]: the system (`f`, optional analytic Jacobian — finite differences
//!   otherwise —, optional `∂f/∂t` and a structure-aware solver for the stage systems —
//!   a dense LU otherwise —, event functions).
//! * [`integrate`]: advances with a linearly implicit Rosenbrock-type method
//!   ([`Method::Rodas4`], order 4(3), or the W-method [`Method::Ros34pw2`], order 3(2),
//!   which reuses its Jacobian across steps) or the fully implicit Radau IIA
//!   ([`Method::Radau5`], order 5, error estimate of order 3), calls an observer per
//!   accepted step with the dense output, and stops at `t_end`, at the first event
//!   (located with Brent's method on the dense output), on request of the observer, or
//!   with a [`IntegrationFailure`] reason.
//!
//! A Rosenbrock step solves linear systems with `I/(γh) − J` only (no Newton
//! iterations): one Jacobian (or none, for the W-method), one LU and one RHS evaluation
//! per stage. Radau5 solves its collocation system by simplified Newton with one real
//! and one complex factorization, kept with the Jacobian across steps while Newton
//! converges fast; it keeps its order where the Rosenbrock methods lose theirs (stiff
//! components, see `docs/decisions.md`).
//!
//! ```
//! use std::ops::ControlFlow;
//! use nalgebra::DVector;
//! use strider_stiff::{integrate, Options, StiffSystem, Stop};
//!
//! /// A stiff linear decay y' = −1e4 (y − cos t) with one event: y crosses 0.5.
//! struct Decay;
//! impl StiffSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
//!         dy[0] = -1e4 * (y[0] - t.cos());
//!     }
//!     fn n_events(&self) -> usize { 1 }
//!     fn events(&mut self, _t: f64, y: &DVector<f64>, g: &mut [f64]) { g[0] = y[0] - 0.5; }
//! }
//!
//! let y0 = DVector::from_element(1, 1.0);
//! let mut steps = 0;
//! let res = integrate(&mut Decay, 0.0, &y0, 2.0, &Options::default(), |_step| {
//!     steps += 1;
//!     ControlFlow::Continue(())
//! })
//! .unwrap();
//! // y follows cos t closely, so it crosses 0.5 near t = π/3.
//! let Stop::Event { index: 0, t, .. } = res.stop else { panic!("{:?}", res.stop) };
//! assert!((t - std::f64::consts::FRAC_PI_3).abs() < 1e-3);
//! assert!(res.stats.steps < 200 && steps == res.stats.steps);
//! ```
#![warn(missing_docs)]

mod events;
mod integrate;
mod linalg;
mod options;
mod outcome;
mod radau;
mod rosenbrock;
mod step;
mod system;
mod tableau;

pub use integrate::integrate;
pub use options::{Options, OptionsError};
pub use outcome::{no_observer, Integration, IntegrationFailure, Stats, StepView, Stop};
pub use system::{finite_difference_jacobian, Crossing, StiffSystem};
pub use tableau::Method;
