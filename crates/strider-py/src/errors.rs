//! Rust errors as the Python exceptions of `strider.errors`, with the CLI's messages.
//!
//! The exception classes are defined in Python (`python/strider/errors.py`) so that
//! `InvalidInput` can be both a `StriderError` and a `ValueError`; the messages are the
//! library errors' `Display`, which is what `strider` prints after `error: `.

use pyo3::PyErr;

pyo3::import_exception!(strider.errors, StriderError);
pyo3::import_exception!(strider.errors, InvalidInput);
pyo3::import_exception!(strider.errors, NoCycle);

/// Bad input: the message names the value and the accepted range.
pub fn invalid(msg: impl Into<String>) -> PyErr {
    InvalidInput::new_err(msg.into())
}

/// Any other failure of a library call.
pub fn failure(msg: impl Into<String>) -> PyErr {
    StriderError::new_err(msg.into())
}

/// The simple walker's errors: bad input, or a limit cycle that does not exist.
pub fn simple(e: strider_simple::SimpleError) -> PyErr {
    match e {
        strider_simple::SimpleError::NoCycle(_) => NoCycle::new_err(e.to_string()),
        _ => invalid(e.to_string()),
    }
}

/// The control layer's errors (as the CLI's exit-code policy sorts them).
pub fn control(e: strider_control::ControlError) -> PyErr {
    use strider_control::ControlError as E;
    match e {
        E::InvalidParameter { .. } | E::Sweep(strider_sweep::SweepError::StaleResults { .. }) => {
            invalid(e.to_string())
        }
        E::Simple(s) => simple(s),
        other => failure(other.to_string()),
    }
}

/// The simplest walker's errors: a bad slope or guess, or no gait.
pub fn simplest(e: strider_simplest::SimplestError) -> PyErr {
    use strider_simplest::SimplestError as E;
    match e {
        E::InvalidSlope { .. } | E::InvalidGuess { .. } => invalid(e.to_string()),
        _ => NoCycle::new_err(e.to_string()),
    }
}

/// The biped's errors are all bad configuration or bad input (exit code 2 in the CLI).
pub fn biped(e: strider_biped::BipedError) -> PyErr {
    invalid(e.to_string())
}

/// The walk layer's errors: bad parameters, family or model (exit code 2 in the CLI), or a
/// family file that cannot be read.
pub fn walk(e: strider_walk::WalkError) -> PyErr {
    if e.is_bad_input() {
        invalid(e.to_string())
    } else {
        failure(e.to_string())
    }
}

/// The gait-analysis layer's errors, sorted as the CLI's exit codes sort them.
pub fn gait(e: strider_gait::GaitError) -> PyErr {
    if e.is_bad_input() {
        invalid(e.to_string())
    } else {
        failure(e.to_string())
    }
}
