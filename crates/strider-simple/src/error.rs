//! Errors: bad input, named with its value and the accepted range.

/// Bad input to the simple walker, or a limit cycle that does not exist.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimpleError {
    /// A parameter outside its accepted range (or not finite).
    #[error("invalid {name} = {value}: expected {range}")]
    InvalidParameter {
        /// Which parameter.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        range: &'static str,
    },
    /// A parameter set for a model it does not belong to.
    #[error("{name} does not apply to model {model}")]
    NotApplicable {
        /// The parameter.
        name: &'static str,
        /// The model.
        model: &'static str,
    },
    /// No limit cycle for the requested foot placement and speed.
    #[error("no limit cycle: {0}")]
    NoCycle(String),
}

/// Checks that `value` is finite and inside `(lo, hi)` (open) or `[lo, hi]`.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    range: &'static str,
) -> Result<f64, SimpleError> {
    if value.is_finite() && ok(value) {
        Ok(value)
    } else {
        Err(SimpleError::InvalidParameter { name, value, range })
    }
}
