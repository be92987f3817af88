//! Adaptive, error-controlled integration of stiff ODEs with event location, for
//! contact dynamics (compliant Hunt–Crossley floors, regularized friction, stiff PD
//! actuators).
//!
//! * [`StiffSystem`]: the system (`f`, optional analytic Jacobian — finite differences
//!   otherwise —, event functions).
//! * [`integrate`]: advances with a linearly implicit Rosenbrock-type method
//!   ([`Method::Rodas4`], order 4(3), or the W-method [`Method::Ros34pw2`], order 3(2),
//!   which reuses its Jacobian across steps), calls an observer per accepted step with
//!   the dense output, and stops at `t_end`, at the first event (located with Brent's
//!   method on the dense output), on request of the observer, or with a
//!   [`StepFailure`] reason.
//!
//! Each step solves linear systems with `I/(γh) − J` only (no Newton iterations), which
//! is why these methods suit mechanical systems whose stiffness comes from a few
//! dissipative contact terms: the cost per step is one Jacobian (or none, for the
//! W-method), one LU and one RHS evaluation per stage.
#![warn(missing_docs)]

mod integrate;
mod options;
mod system;
mod tableau;

pub use integrate::{integrate, no_observer, Integration, Stats, StepFailure, StepView, Stop};
pub use options::{Options, OptionsError};
pub use system::{finite_difference_jacobian, Direction, StiffSystem};
pub use tableau::Method;
