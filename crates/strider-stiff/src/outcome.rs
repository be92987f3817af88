//! What an integration reports: its work counters, how it stopped, the dense output of
//! each accepted step as the observer sees it.

use std::ops::ControlFlow;

use nalgebra::DVector;

use crate::system::Crossing;
use crate::tableau::DenseKind;

/// Work counters of one [`crate::integrate`] call.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (error too large, non-finite stage, singular matrix).
    pub rejected: usize,
    /// Right-hand-side evaluations, including those of finite-difference Jacobians,
    /// `∂f/∂t` differences and event location (event functions are not counted).
    pub rhs_evals: usize,
    /// Jacobians formed (analytic or finite-difference).
    pub jac_evals: usize,
    /// Of those, formed by finite differences.
    pub fd_jacobians: usize,
    /// LU factorizations of `I/(γh) − J`.
    pub lu_factorizations: usize,
    /// Linear solves with those factors (one per stage).
    pub lin_solves: usize,
    /// Event-function evaluations (each evaluates all event functions).
    pub event_evals: usize,
}

/// Why the integrator gave up. The state in [`Stop::Failure`] is the last accepted one.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationFailure {
    /// The step size fell below its floor (error test failing, or no progress in t).
    #[error("step size {h:e} fell below the floor {h_min:e} at t = {t}")]
    StepSizeUnderflow {
        /// Time of the last accepted state.
        t: f64,
        /// The step size that was to be tried.
        h: f64,
        /// The floor `max(min_step, 16 ε |t|, 1e-300)`.
        h_min: f64,
    },
    /// Every trial step produced a non-finite stage value, down to the step-size floor.
    #[error(
        "the right-hand side was non-finite on every trial step from t = {t} down to h = {h:e}"
    )]
    NonFiniteStages {
        /// Time of the last accepted state.
        t: f64,
        /// The last step size tried.
        h: f64,
    },
    /// `f(t, y)` is non-finite at an accepted (or the initial) state.
    #[error("f(t, y) is non-finite at t = {t} (component {index})")]
    NonFiniteRhs {
        /// Time of the state.
        t: f64,
        /// First non-finite component.
        index: usize,
    },
    /// The Jacobian is non-finite at an accepted state.
    #[error("the Jacobian is non-finite at t = {t} (entry ({row}, {col}))")]
    NonFiniteJacobian {
        /// Time of the state.
        t: f64,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
    },
    /// `I/(γh) − J` stayed singular down to the step-size floor.
    #[error("I/(γh) - J was singular for every step size from t = {t} down to h = {h:e}")]
    SingularMatrix {
        /// Time of the last accepted state.
        t: f64,
        /// The last step size tried.
        h: f64,
    },
    /// Fixed-step mode: Newton's iteration for the implicit stages did not converge at
    /// the fixed step size, even with a fresh Jacobian.
    #[error("Newton's iteration did not converge at the fixed step h = {h:e} from t = {t}")]
    NewtonFailed {
        /// Time of the last accepted state.
        t: f64,
        /// The step size.
        h: f64,
    },
    /// `max_steps` accepted steps were taken before `t_end`.
    #[error("max_steps = {max_steps} reached at t = {t}")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// The limit.
        max_steps: usize,
    },
}

/// How an [`integrate`] call ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// `t_end` reached.
    End {
        /// `t_end`.
        t: f64,
        /// State at `t_end`.
        y: DVector<f64>,
    },
    /// The earliest event of the step: event function `index` crossed zero at `t`
    /// (ties: lowest index). `t` is within `event_tol` of the root and on its far side
    /// (the event function already has its new sign there), so a restart from `(t, y)`
    /// does not report the same crossing again.
    Event {
        /// Index of the event function.
        index: usize,
        /// The crossing's direction (`Rising` or `Falling`).
        direction: Crossing,
        /// Located time.
        t: f64,
        /// State at `t` from the dense output.
        y: DVector<f64>,
    },
    /// The observer returned `ControlFlow::Break`.
    Interrupted {
        /// End of the step just reported.
        t: f64,
        /// State there.
        y: DVector<f64>,
    },
    /// The integration failed; `(t, y)` is the last accepted state.
    Failure {
        /// Why.
        reason: IntegrationFailure,
        /// Time of the last accepted state.
        t: f64,
        /// The last accepted state.
        y: DVector<f64>,
    },
}

/// The result of an [`integrate`] call.
#[derive(Clone, Debug, PartialEq)]
pub struct Integration {
    /// How and where it stopped.
    pub stop: Stop,
    /// Work counters.
    pub stats: Stats,
    /// The step size the controller would try next: pass it as `Options::h0` when
    /// restarting after an event to skip the initial-step estimate.
    pub h_next: f64,
}

impl Integration {
    /// Time where the integration stopped.
    pub fn t(&self) -> f64 {
        match &self.stop {
            Stop::End { t, .. }
            | Stop::Event { t, .. }
            | Stop::Interrupted { t, .. }
            | Stop::Failure { t, .. } => *t,
        }
    }

    /// State where the integration stopped.
    pub fn y(&self) -> &DVector<f64> {
        match &self.stop {
            Stop::End { y, .. }
            | Stop::Event { y, .. }
            | Stop::Interrupted { y, .. }
            | Stop::Failure { y, .. } => y,
        }
    }
}

/// Dense output of one accepted step `[t0, t0 + h]`; `y1`/`f1` also hold the current
/// state between steps.
pub(crate) struct Dense {
    pub(crate) kind: DenseKind,
    pub(crate) t0: f64,
    pub(crate) h: f64,
    pub(crate) y0: DVector<f64>,
    pub(crate) y1: DVector<f64>,
    pub(crate) f0: DVector<f64>,
    pub(crate) f1: DVector<f64>,
    pub(crate) q1: DVector<f64>,
    pub(crate) q2: DVector<f64>,
    pub(crate) q3: DVector<f64>,
}

impl Dense {
    pub(crate) fn new(kind: DenseKind, n: usize) -> Self {
        let z = || DVector::<f64>::zeros(n);
        Dense {
            kind,
            t0: 0.0,
            h: 0.0,
            y0: z(),
            y1: z(),
            f0: z(),
            f1: z(),
            q1: z(),
            q2: z(),
            q3: z(),
        }
    }

    pub(crate) fn eval(&self, t: f64, out: &mut DVector<f64>) {
        let th = if self.h > 0.0 {
            (t - self.t0) / self.h
        } else {
            0.0
        };
        let n = self.y0.len();
        match &self.kind {
            DenseKind::Own { .. } => {
                for i in 0..n {
                    let (y0, y1) = (self.y0[i], self.y1[i]);
                    out[i] =
                        (1.0 - th) * y0 + th * (y1 + (1.0 - th) * (self.q1[i] + th * self.q2[i]));
                }
            }
            DenseKind::Collocation => {
                for i in 0..n {
                    out[i] = self.y0[i] + th * (self.q1[i] + th * (self.q2[i] + th * self.q3[i]));
                }
            }
            DenseKind::Hermite => {
                let h = self.h;
                for i in 0..n {
                    let dy = self.y1[i] - self.y0[i];
                    out[i] = self.y0[i]
                        + th * dy
                        + th * (th - 1.0)
                            * ((1.0 - 2.0 * th) * dy
                                + (th - 1.0) * h * self.f0[i]
                                + th * h * self.f1[i]);
                }
            }
        }
    }
}

/// One accepted step as shown to the observer.
pub struct StepView<'a> {
    dense: &'a Dense,
    t1: f64,
    y1: &'a DVector<f64>,
}

impl StepView<'_> {
    /// Start of the step.
    pub fn t0(&self) -> f64 {
        self.dense.t0
    }
    /// End of the reported interval (the step end, or the event time if an event cut it).
    pub fn t1(&self) -> f64 {
        self.t1
    }
    /// State at `t0`.
    pub fn y0(&self) -> &DVector<f64> {
        &self.dense.y0
    }
    /// State at `t1`.
    pub fn y1(&self) -> &DVector<f64> {
        self.y1
    }
    /// Dense output at `t` in `[t0, t1]` (order 3; extrapolates outside) into `out`
    /// (resized to `dim` if its length differs).
    pub fn eval(&self, t: f64, out: &mut DVector<f64>) {
        if out.len() != self.dense.y0.len() {
            *out = DVector::zeros(self.dense.y0.len());
        }
        self.dense.eval(t, out);
    }
}

/// An observer that asks for nothing (for `integrate(.., no_observer)`).
pub fn no_observer(_: &StepView<'_>) -> ControlFlow<()> {
    ControlFlow::Continue(())
}

pub(crate) fn first_non_finite(v: &DVector<f64>) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Hands an accepted step `[dense.t0, t_new]` to the observer, cut at `event`'s time if
/// there is one, and says whether the integration stops there (event, observer's break,
/// or `last` step).
pub(crate) fn report_step<O>(
    observer: &mut O,
    dense: &Dense,
    event: Option<(usize, Crossing, f64)>,
    t_new: f64,
    last: bool,
) -> Option<Stop>
where
    O: FnMut(&StepView<'_>) -> ControlFlow<()>,
{
    if let Some((index, direction, te)) = event {
        let mut y = DVector::zeros(dense.y1.len());
        dense.eval(te, &mut y);
        let _ = observer(&StepView {
            dense,
            t1: te,
            y1: &y,
        });
        return Some(Stop::Event {
            index,
            direction,
            t: te,
            y,
        });
    }
    let flow = observer(&StepView {
        dense,
        t1: t_new,
        y1: &dense.y1,
    });
    if flow.is_break() {
        return Some(Stop::Interrupted {
            t: t_new,
            y: dense.y1.clone(),
        });
    }
    if last {
        return Some(Stop::End {
            t: t_new,
            y: dense.y1.clone(),
        });
    }
    None
}
