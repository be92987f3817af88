//! Integration options and their validation.

use crate::tableau::Method;

/// Options of [`integrate`](crate::integrate). `Options::default()` is the W-method
/// ROS34PW2 with `rtol = 1e-6`, `atol = 1e-8`: with the default finite-difference
/// Jacobian it was the cheapest of the two on the 29-dim contact benchmark (the Jacobian
/// is reused across steps); choose [`Method::Rodas4`] when an exact Jacobian is cheap.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Options {
    /// The method.
    pub method: Method,
    /// Relative tolerance, > 0.
    pub rtol: f64,
    /// Absolute tolerance (all components), > 0. Overridden by `atol_vec` if set.
    pub atol: f64,
    /// Per-component absolute tolerances (length `dim`, each > 0), e.g. to weigh
    /// positions and velocities differently.
    pub atol_vec: Option<Vec<f64>>,
    /// Initial step size; `None` (or a size below the step floor, see `min_step`)
    /// estimates it from `f(t0, y0)` (one extra RHS evaluation).
    pub h0: Option<f64>,
    /// Largest step size, > 0 (default `f64::INFINITY`).
    pub max_step: f64,
    /// Smallest step size before giving up, ≥ 0. The effective floor is
    /// `max(min_step, 16 ε |t|, 1e-300)`.
    pub min_step: f64,
    /// Largest number of accepted steps in one call, ≥ 1.
    pub max_steps: usize,
    /// Safety factor of the step-size controller, in (0, 1].
    pub safety: f64,
    /// Smallest step-size ratio per step, in (0, 1].
    pub min_factor: f64,
    /// Largest step-size ratio per step, ≥ 1.
    pub max_factor: f64,
    /// W-method only: the Jacobian is re-formed after this many accepted steps (≥ 1; 1 =
    /// every step), and at once after a rejected step if it is older than the current
    /// state. Ignored by [`Method::Rodas4`], which forms it at every step.
    pub jacobian_max_age: usize,
    /// W-method and Radau5: when the controller proposes a step-size ratio in
    /// `[1, hold_ratio]` the step size is kept, so the LU factors of `I/(γh) − J`
    /// can be reused (Radau5: only while the Jacobian is kept too). ≥ 1 (1 disables).
    pub hold_ratio: f64,
    /// Floor of the finite-difference increment scale: `δ_j = sqrt(ε)·max(|y_j|, fd_scale)`.
    /// > 0. The default 1 suits SI-unit mechanical states.
    pub fd_scale: f64,
    /// Absolute accuracy of located event times, > 0 (default 1e-12 s).
    pub event_tol: f64,
    /// Fixed-step mode (for measuring a method's order): every step has this size (the
    /// last one shortened to `t_end`), the error estimate neither rejects nor adapts;
    /// `rtol`/`atol` still scale Radau5's Newton test. `None` (the default): adaptive.
    pub fixed_step: Option<f64>,
    /// Radau5: largest number of Newton iterations per step, ≥ 1 (Hairer's 7).
    pub newton_max_iter: usize,
    /// Radau5: Newton stops when the predicted remaining error of the stage values, in
    /// the error norm, is below this, in (0, 1). `None`: Hairer's
    /// `max(10 ε / rtol, min(0.03, sqrt(rtol)))`.
    pub newton_tol: Option<f64>,
    /// Radau5: the Jacobian is kept for the next step when Newton's observed contraction
    /// rate was at most this (Hairer's `thet`, 0.001); < 1. A negative value forms it at
    /// every step.
    pub jacobian_reuse_rate: f64,
    /// Radau5: Gustafsson's predictive step-size controller after accepted steps (Hairer
    /// and Wanner II, §IV.8, (8.25)); `false` uses the classical controller alone.
    pub predictive: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Ros34pw2,
            rtol: 1e-6,
            atol: 1e-8,
            atol_vec: None,
            h0: None,
            max_step: f64::INFINITY,
            min_step: 0.0,
            max_steps: 1_000_000,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 6.0,
            jacobian_max_age: 20,
            hold_ratio: 1.2,
            fd_scale: 1.0,
            event_tol: 1e-12,
            fixed_step: None,
            newton_max_iter: 7,
            newton_tol: None,
            jacobian_reuse_rate: 0.001,
            predictive: true,
        }
    }
}

/// A rejected input of [`integrate`](crate::integrate): which value, what it was, and what
/// is accepted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptionsError {
    /// A scalar option or argument outside its accepted range.
    #[error("{name} = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// Name of the option or argument.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A vector of the wrong length.
    #[error("{name} has length {got}, expected the system dimension {expected}")]
    WrongLength {
        /// Name of the argument.
        name: &'static str,
        /// Length given.
        got: usize,
        /// `StiffSystem::dim()`.
        expected: usize,
    },
    /// A component of the initial state or of `atol_vec` is invalid.
    #[error("{name}[{index}] = {value} is invalid: expected {expected}")]
    BadComponent {
        /// Name of the vector.
        name: &'static str,
        /// Index of the offending component.
        index: usize,
        /// Its value.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
}

fn check(
    ok: bool,
    name: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), OptionsError> {
    if ok {
        Ok(())
    } else {
        Err(OptionsError::OutOfRange {
            name,
            value,
            expected,
        })
    }
}

impl Options {
    /// Checks every option against its accepted range (and `atol_vec` against `dim`).
    pub fn validate(&self, dim: usize) -> Result<(), OptionsError> {
        check(
            self.rtol > 0.0 && self.rtol.is_finite(),
            "rtol",
            self.rtol,
            "a finite value > 0",
        )?;
        check(
            self.atol > 0.0 && self.atol.is_finite(),
            "atol",
            self.atol,
            "a finite value > 0",
        )?;
        if let Some(v) = &self.atol_vec {
            if v.len() != dim {
                return Err(OptionsError::WrongLength {
                    name: "atol_vec",
                    got: v.len(),
                    expected: dim,
                });
            }
            if let Some((index, &value)) = v
                .iter()
                .enumerate()
                .find(|(_, a)| !(**a > 0.0 && a.is_finite()))
            {
                return Err(OptionsError::BadComponent {
                    name: "atol_vec",
                    index,
                    value,
                    expected: "a finite value > 0",
                });
            }
        }
        if let Some(h0) = self.h0 {
            check(h0 > 0.0 && h0.is_finite(), "h0", h0, "a finite value > 0")?;
        }
        check(
            self.max_step > 0.0,
            "max_step",
            self.max_step,
            "a value > 0 (infinity allowed)",
        )?;
        check(
            self.min_step >= 0.0 && self.min_step.is_finite(),
            "min_step",
            self.min_step,
            "a finite value >= 0",
        )?;
        check(
            self.max_steps >= 1,
            "max_steps",
            self.max_steps as f64,
            "an integer >= 1",
        )?;
        check(
            self.safety > 0.0 && self.safety <= 1.0,
            "safety",
            self.safety,
            "a value in (0, 1]",
        )?;
        check(
            self.min_factor > 0.0 && self.min_factor <= 1.0,
            "min_factor",
            self.min_factor,
            "a value in (0, 1]",
        )?;
        check(
            self.max_factor >= 1.0 && self.max_factor.is_finite(),
            "max_factor",
            self.max_factor,
            "a finite value >= 1",
        )?;
        check(
            self.jacobian_max_age >= 1,
            "jacobian_max_age",
            self.jacobian_max_age as f64,
            "an integer >= 1",
        )?;
        check(
            self.hold_ratio >= 1.0 && self.hold_ratio.is_finite(),
            "hold_ratio",
            self.hold_ratio,
            "a finite value >= 1",
        )?;
        check(
            self.fd_scale > 0.0 && self.fd_scale.is_finite(),
            "fd_scale",
            self.fd_scale,
            "a finite value > 0",
        )?;
        check(
            self.event_tol > 0.0 && self.event_tol.is_finite(),
            "event_tol",
            self.event_tol,
            "a finite value > 0",
        )?;
        if let Some(h) = self.fixed_step {
            check(
                h > 0.0 && h.is_finite(),
                "fixed_step",
                h,
                "a finite value > 0",
            )?;
        }
        check(
            self.newton_max_iter >= 1,
            "newton_max_iter",
            self.newton_max_iter as f64,
            "an integer >= 1",
        )?;
        if let Some(tol) = self.newton_tol {
            check(
                tol > 0.0 && tol < 1.0,
                "newton_tol",
                tol,
                "a value in (0, 1)",
            )?;
        }
        check(
            self.jacobian_reuse_rate < 1.0 && !self.jacobian_reuse_rate.is_nan(),
            "jacobian_reuse_rate",
            self.jacobian_reuse_rate,
            "a value < 1",
        )?;
        Ok(())
    }
}
