//! The limits on every size a user sets (sample interval, steps, grid points, family
//! points, run time), stated once so that every spec checks its values against the same
//! numbers before any work starts. Each check returns a [`LimitError`] naming the option,
//! its value and the accepted range; the spec types turn it into their own error.
//!
//! Why these numbers: they keep one run within a few GB of disk and memory on a shared
//! machine (a trajectory row of the biped is ~60 values, ~1 kB of CSV) while leaving every
//! documented run an order of magnitude of headroom.

/// Smallest sample interval of a recorded trajectory (s): 10 µs, ten times finer than the
/// biped's fastest contact transients are resolved by its default 1 ms.
pub const MIN_SAMPLE_DT: f64 = 1e-5;

/// Most trajectory rows one run may project (its time bound / sample interval).
pub const MAX_SAMPLES: f64 = 2e6;

/// Most steps (strides) of one walk.
pub const MAX_STEPS: usize = 100_000;

/// Most cells of one sweep (a region map's grid squared, a family table's rows).
pub const MAX_CELLS: usize = 1_000_000;

/// Longest simulated time of one run (s).
pub const MAX_DURATION: f64 = 1e5;

/// Most integration steps one fixed-step run may take (its time bound / the fixed step):
/// fixed-step mode is for measuring a method's observed order, where 1e4 steps over a
/// smooth stretch are plenty; 1e7 biped steps are already minutes of work.
pub const MAX_FIXED_STEPS: f64 = 1e7;

/// A value outside its accepted range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{option} = {value}; accepted: {accepted}")]
pub struct LimitError {
    /// The option (or spec field) as the user wrote it.
    pub option: String,
    /// Its value.
    pub value: String,
    /// The accepted range, in words.
    pub accepted: String,
}

impl LimitError {
    /// `option = value; accepted: accepted`.
    pub fn new(option: &str, value: impl std::fmt::Display, accepted: impl Into<String>) -> Self {
        LimitError {
            option: option.to_string(),
            value: value.to_string(),
            accepted: accepted.into(),
        }
    }
}

/// Checks a sample interval `dt` (s) over a run of at most `horizon` seconds: `dt` is
/// `inf` (no samples) or at least [`MIN_SAMPLE_DT`], and `horizon / dt` at most
/// [`MAX_SAMPLES`] rows.
pub fn sample_dt(option: &str, dt: f64, horizon: f64) -> Result<(), LimitError> {
    if dt == f64::INFINITY {
        return Ok(());
    }
    if !(dt.is_finite() && dt >= MIN_SAMPLE_DT) {
        return Err(LimitError::new(
            option,
            format!("{dt:e}"),
            format!(">= {MIN_SAMPLE_DT:e} s (inf: no samples)"),
        ));
    }
    let rows = horizon / dt;
    if rows > MAX_SAMPLES {
        return Err(LimitError::new(
            option,
            format!("{dt:e}"),
            format!(
                ">= {:.3e} s for this run: {horizon} s of simulated time would give {rows:.3e} \
                 trajectory rows, more than the limit of {MAX_SAMPLES:.0}",
                horizon / MAX_SAMPLES
            ),
        ));
    }
    Ok(())
}

/// Checks a fixed integration step `h` (s) over a run of at most `horizon` seconds: `h`
/// finite and > 0, and `horizon / h` at most [`MAX_FIXED_STEPS`] steps.
pub fn fixed_step(option: &str, h: f64, horizon: f64) -> Result<(), LimitError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(LimitError::new(
            option,
            format!("{h:e}"),
            "finite and > 0 s",
        ));
    }
    let n = horizon / h;
    if n > MAX_FIXED_STEPS {
        return Err(LimitError::new(
            option,
            format!("{h:e}"),
            format!(
                ">= {:.3e} s for this run: {horizon} s of simulated time would take {n:.3e} \
                 fixed steps, more than the limit of {MAX_FIXED_STEPS:.0}",
                horizon / MAX_FIXED_STEPS
            ),
        ));
    }
    Ok(())
}

/// Checks a count `n` against `lo ..= hi`.
pub fn count(option: &str, n: usize, lo: usize, hi: usize) -> Result<(), LimitError> {
    if (lo..=hi).contains(&n) {
        Ok(())
    } else {
        Err(LimitError::new(option, n, format!("{lo} ..= {hi}")))
    }
}

/// Checks a number of steps: `lo ..= MAX_STEPS`.
pub fn steps(option: &str, n: usize, lo: usize) -> Result<(), LimitError> {
    count(option, n, lo, MAX_STEPS)
}

/// Checks a simulated duration (s): finite, `> 0` and at most [`MAX_DURATION`].
pub fn duration(option: &str, t: f64) -> Result<(), LimitError> {
    if t.is_finite() && t > 0.0 && t <= MAX_DURATION {
        Ok(())
    } else {
        Err(LimitError::new(
            option,
            t,
            format!("0 < duration <= {MAX_DURATION} s"),
        ))
    }
}

/// Checks that `x` is finite and within `lo ..= hi` (`unit` is appended to the range).
pub fn within(option: &str, x: f64, lo: f64, hi: f64, unit: &str) -> Result<(), LimitError> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(LimitError::new(option, x, format!("{lo} ..= {hi}{unit}")))
    }
}

/// Checks every value of a list is finite.
pub fn finite_values(option: &str, xs: &[f64]) -> Result<(), LimitError> {
    match xs.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(LimitError::new(option, x, "finite numbers")),
        None => Ok(()),
    }
}

/// Checks a sweep of `cells` cells (products of axis counts, saturating) against
/// [`MAX_CELLS`].
pub fn cells(option: &str, cells: usize) -> Result<(), LimitError> {
    if cells <= MAX_CELLS {
        Ok(())
    } else {
        Err(LimitError::new(
            option,
            cells,
            format!("at most {MAX_CELLS} cells"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_dt_bounds() {
        assert!(sample_dt("dt", 1e-3, 10.0).is_ok());
        assert!(sample_dt("dt", f64::INFINITY, 1e9).is_ok());
        for bad in [0.0, -1.0, f64::NAN, 1e-12] {
            let e = sample_dt("dt", bad, 1.0).unwrap_err();
            assert_eq!(e.option, "dt");
        }
        // 1e-5 is allowed per se but not over a year of simulated time.
        let e = sample_dt("dt", 1e-5, 1e3).unwrap_err();
        assert!(e.accepted.contains("trajectory rows"), "{e}");
    }

    #[test]
    fn fixed_step_bounds() {
        assert!(fixed_step("h", 1e-4, 1.0).is_ok());
        // Exactly at the limit, then one step over it.
        assert!(fixed_step("h", 1e-6, 10.0).is_ok());
        let e = fixed_step("h", 1e-12, 10.0).unwrap_err();
        assert!(e.accepted.contains("fixed steps"), "{e}");
        assert!(e.accepted.contains("1.000e-6"), "{e}");
        for bad in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(fixed_step("h", bad, 1.0).unwrap_err().option, "h");
        }
    }

    #[test]
    fn counts_and_ranges() {
        assert!(count("n", 0, 1, 5).is_err());
        assert!(count("n", 5, 1, 5).is_ok());
        assert!(steps("steps", MAX_STEPS + 1, 1).is_err());
        assert!(duration("d", -1.0).is_err());
        assert!(duration("d", 10.0).is_ok());
        assert!(within("x", f64::NAN, 0.0, 1.0, "").is_err());
        assert!(finite_values("v", &[0.0, f64::NAN]).is_err());
        assert!(cells("grid", MAX_CELLS + 1).is_err());
        assert_eq!(
            count("n", 0, 1, 5).unwrap_err().to_string(),
            "n = 0; accepted: 1 ..= 5"
        );
    }
}
