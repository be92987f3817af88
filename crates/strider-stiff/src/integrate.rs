//! The entry point: checks the arguments and runs the method's driver.

use std::ops::ControlFlow;

use nalgebra::DVector;

use crate::options::{Options, OptionsError};
use crate::outcome::{first_non_finite, Integration, StepView};
use crate::radau::Radau5;
use crate::rosenbrock::Driver;
use crate::step::drive;
use crate::system::StiffSystem;
use crate::tableau::Tableau;

/// Integrates `system` from `(t0, y0)` towards `t_end`, stopping early at the first
/// event (see [`Stop`]).
///
/// `observer` is called once per accepted step, in order, with the step's dense output
/// (cut at the event time when an event ends the step); returning
/// `ControlFlow::Break(())` stops with [`Stop::Interrupted`]. Nothing of the trajectory is
/// stored by the integrator.
///
/// Sign changes of the event functions are checked between consecutive step ends (an
/// event function that is exactly zero at `t0` does not fire on leaving zero; two
/// crossings inside one step cancel — bound `max_step` if that matters), then the
/// earliest matching root is located on the dense output by Brent's method to
/// `options.event_tol`.
///
/// Errors: invalid options, `t_end < t0` or non-finite times, `y0` of the wrong length or
/// non-finite. Numerical trouble is not an error but [`Stop::Failure`].
pub fn integrate<S, O>(
    system: &mut S,
    t0: f64,
    y0: &DVector<f64>,
    t_end: f64,
    options: &Options,
    mut observer: O,
) -> Result<Integration, OptionsError>
where
    S: StiffSystem + ?Sized,
    O: FnMut(&StepView<'_>) -> ControlFlow<()>,
{
    let n = system.dim();
    options.validate(n)?;
    if !t0.is_finite() {
        return Err(OptionsError::OutOfRange {
            name: "t0",
            value: t0,
            expected: "a finite value",
        });
    }
    if !(t_end.is_finite() && t_end >= t0) {
        return Err(OptionsError::OutOfRange {
            name: "t_end",
            value: t_end,
            expected: "a finite value >= t0",
        });
    }
    if let Some(h) = options.fixed_step {
        // Bounded work: a tiny fixed step over a long span would run for days.
        if (t_end - t0) / h > strider_numerics::limits::MAX_FIXED_STEPS {
            return Err(OptionsError::OutOfRange {
                name: "fixed_step",
                value: h,
                expected: "at least (t_end - t0) / 1e7 (strider_numerics::limits::MAX_FIXED_STEPS)",
            });
        }
    }
    if y0.len() != n {
        return Err(OptionsError::WrongLength {
            name: "y0",
            got: y0.len(),
            expected: n,
        });
    }
    if let Some(index) = first_non_finite(y0) {
        return Err(OptionsError::BadComponent {
            name: "y0",
            index,
            value: y0[index],
            expected: "a finite value",
        });
    }
    Ok(match Tableau::new(options.method) {
        Some(tab) => drive(
            Driver::new(system, n, options, tab),
            t0,
            y0,
            t_end,
            &mut observer,
        ),
        None => drive(
            Radau5::new(system, n, options),
            t0,
            y0,
            t_end,
            &mut observer,
        ),
    })
}
