//! The pieces both drivers (Rosenbrock and Radau IIA) share: the start, the step bounds,
//! the first step size, the Jacobian and the error norm.

use nalgebra::{DMatrix, DVector};

use crate::events::EventState;
use crate::options::Options;
use crate::outcome::{first_non_finite, Dense, Integration, IntegrationFailure, Stats, Stop};
use crate::system::{fd_jacobian_into, StiffSystem};

/// Weighted RMS norm of `v` with scale `atol + rtol·max(|a|, |b|)`.
pub(crate) fn weighted_rms(
    v: &DVector<f64>,
    a: &DVector<f64>,
    b: &DVector<f64>,
    atol: &DVector<f64>,
    rtol: f64,
) -> f64 {
    let n = v.len();
    let mut s = 0.0;
    for i in 0..n {
        let sc = atol[i] + rtol * a[i].abs().max(b[i].abs());
        let r = v[i] / sc;
        s += r * r;
    }
    (s / n.max(1) as f64).sqrt()
}

/// The first step size: `options.h0`, or Hairer's estimate (Solving ODEs I, §II.4):
/// `h ≈ 0.01 ‖y‖/‖f‖`, refined by a second-derivative estimate from one explicit Euler
/// step (one RHS evaluation), for a method whose error behaves like `h^err_exp`.
pub(crate) fn initial_step<S: StiffSystem + ?Sized>(
    sys: &mut S,
    opt: &Options,
    atol: &DVector<f64>,
    stats: &mut Stats,
    (t0, y, f): (f64, &DVector<f64>, &DVector<f64>),
    t_end: f64,
    err_exp: f64,
) -> f64 {
    // A warm start below the step floor (a segment whose last step was clipped to a
    // hair's breadth of its end proposes a step as small) would stop the run at once as
    // an underflow; estimate afresh instead.
    let floor = opt.min_step.max(16.0 * f64::EPSILON * t0.abs()).max(1e-300);
    if let Some(h0) = opt.h0.filter(|h| *h >= floor) {
        return h0.min(opt.max_step).min(t_end - t0);
    }
    let n = y.len();
    let zero = DVector::zeros(n);
    let norm = |v: &DVector<f64>| weighted_rms(v, y, &zero, atol, opt.rtol);
    let d0 = norm(y);
    let d1 = norm(f);
    let mut h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h = h.min(opt.max_step).min(t_end - t0);
    let mut y1 = y.clone();
    y1.axpy(h, f, 1.0);
    let mut f1 = DVector::zeros(n);
    stats.rhs_evals += 1;
    sys.rhs(t0 + h, &y1, &mut f1);
    let d2 = if first_non_finite(&f1).is_none() {
        norm(&(&f1 - f)) / h
    } else {
        f64::INFINITY
    };
    let big = d1.max(d2);
    let h1 = if big <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / big).powf(1.0 / err_exp)
    };
    (100.0 * h).min(h1).min(opt.max_step).min(t_end - t0)
}

/// Forms `J = ∂f/∂y` at `(t, y)` with `f = f(t, y)`: the system's own, or forward
/// differences (`scratch`: two state-sized buffers). Counts the work in `stats`.
pub(crate) fn jacobian_at<S: StiffSystem + ?Sized>(
    sys: &mut S,
    opt: &Options,
    stats: &mut Stats,
    (t, y, f): (f64, &DVector<f64>, &DVector<f64>),
    jac: &mut DMatrix<f64>,
    (ytmp, ftmp): (&mut DVector<f64>, &mut DVector<f64>),
) -> Result<(), IntegrationFailure> {
    let n = y.len();
    stats.jac_evals += 1;
    if !sys.jacobian(t, y, f, jac) {
        stats.fd_jacobians += 1;
        stats.rhs_evals += n;
        ytmp.copy_from(y);
        fd_jacobian_into(sys, t, ytmp, f, opt.fd_scale, jac, ftmp);
    }
    if let Some(k) = jac.iter().position(|x| !x.is_finite()) {
        return Err(IntegrationFailure::NonFiniteJacobian {
            t,
            row: k % n,
            col: k / n,
        });
    }
    Ok(())
}

/// The start shared by the drivers: `y0` and `f(t0, y0)` into `dense.y1`/`dense.f1` and
/// the event functions at `t0`; `Some(result)` if the run ends there (non-finite `f`, or
/// `t_end == t0`).
pub(crate) fn begin<S: StiffSystem + ?Sized>(
    sys: &mut S,
    dense: &mut Dense,
    events: &mut EventState,
    stats: &mut Stats,
    (t0, y0): (f64, &DVector<f64>),
    t_end: f64,
) -> Option<Integration> {
    dense.y1.copy_from(y0);
    stats.rhs_evals += 1;
    sys.rhs(t0, y0, &mut dense.f1);
    let stop = if let Some(index) = first_non_finite(&dense.f1) {
        Stop::Failure {
            reason: IntegrationFailure::NonFiniteRhs { t: t0, index },
            t: t0,
            y: dense.y1.clone(),
        }
    } else {
        events.start(sys, t0, &dense.y1, stats);
        if t_end > t0 {
            return None;
        }
        Stop::End {
            t: t0,
            y: dense.y1.clone(),
        }
    };
    Some(Integration {
        stop,
        stats: *stats,
        h_next: 0.0,
    })
}

/// The step to try from `t` after `steps` accepted steps: `h` (or the fixed step) capped
/// by `max_step` and stretched to `t_end` rather than leave a sliver. Returns whether it
/// is the last step and the step-size floor, or why the run must stop.
pub(crate) fn bound_step(
    opt: &Options,
    steps: usize,
    t: f64,
    h: &mut f64,
    t_end: f64,
) -> Result<(bool, f64), IntegrationFailure> {
    if steps >= opt.max_steps {
        return Err(IntegrationFailure::MaxSteps {
            t,
            max_steps: opt.max_steps,
        });
    }
    if let Some(hf) = opt.fixed_step {
        *h = hf;
    }
    *h = h.min(opt.max_step);
    let remaining = t_end - t;
    let last = *h >= remaining * (1.0 - 1e-10) || t + *h >= t_end;
    if last {
        *h = remaining;
    }
    // Relative to |t| only: a long span (Robertson to 1e11) must not forbid small steps early.
    let h_min = opt.min_step.max(16.0 * f64::EPSILON * t.abs()).max(1e-300);
    if *h < h_min && !last {
        // Steps this small no longer advance t (t + h == t): give up.
        return Err(IntegrationFailure::StepSizeUnderflow { t, h: *h, h_min });
    }
    Ok((last, h_min))
}

/// What one try of a method's step `[t, t + h]` came to.
pub(crate) enum StepTry {
    /// Accepted: the dense output holds the step (its end state in `dense.y1`), and the
    /// controller proposes `h_next` for the next one.
    Accepted { h_next: f64 },
    /// Rejected: try again from `t` with this step size.
    Retry { h: f64 },
    /// Give up here.
    Fail(IntegrationFailure),
}

/// What the shared driver ([`drive`]) needs of a method.
pub(crate) struct Parts<'a, S: StiffSystem + ?Sized> {
    pub(crate) sys: &'a mut S,
    pub(crate) opt: &'a Options,
    pub(crate) dense: &'a mut Dense,
    pub(crate) events: &'a mut EventState,
    pub(crate) stats: &'a mut Stats,
}

/// A one-step method (RODAS4 / ROS34PW2, Radau IIA) as [`drive`] runs it: the method owns
/// its step (stages, error estimate, step-size proposal); the driver owns the run (start,
/// step bounds, events, observer, failures).
pub(crate) trait OneStep {
    type Sys: StiffSystem + ?Sized;
    fn parts(&mut self) -> Parts<'_, Self::Sys>;
    /// The first step size, from the start state in `dense.y1` / `dense.f1` at `t0`.
    fn first_step(&mut self, t0: f64, t_end: f64) -> f64;
    /// One try of the step from `t` to `t_new` (`t + h`, or exactly `t_end` for the last
    /// step) with the step-size floor `h_min`.
    fn try_step(&mut self, t: f64, h: f64, t_new: f64, h_min: f64) -> StepTry;
}

/// Runs `method` from `(t0, y0)` to `t_end` (or an event, a failure, the observer's stop).
pub(crate) fn drive<M, O>(
    mut method: M,
    t0: f64,
    y0: &DVector<f64>,
    t_end: f64,
    observer: &mut O,
) -> Integration
where
    M: OneStep,
    O: FnMut(&crate::outcome::StepView<'_>) -> std::ops::ControlFlow<()>,
{
    let fail = |method: &mut M, reason: IntegrationFailure, t: f64, h: f64| {
        let p = method.parts();
        Integration {
            stop: Stop::Failure {
                reason,
                t,
                y: p.dense.y1.clone(),
            },
            stats: *p.stats,
            h_next: h,
        }
    };
    {
        let p = method.parts();
        if let Some(done) = begin(p.sys, p.dense, p.events, p.stats, (t0, y0), t_end) {
            return done;
        }
    }
    let mut t = t0;
    let mut h = method.first_step(t0, t_end);
    loop {
        let p = method.parts();
        let (last, h_min) = match bound_step(p.opt, p.stats.steps, t, &mut h, t_end) {
            Ok(b) => b,
            Err(reason) => return fail(&mut method, reason, t, h),
        };
        let t_new = if last { t_end } else { t + h };
        let h_next = match method.try_step(t, h, t_new, h_min) {
            StepTry::Accepted { h_next } => h_next,
            StepTry::Retry { h: retry } => {
                h = retry;
                continue;
            }
            StepTry::Fail(reason) => return fail(&mut method, reason, t, h),
        };
        let p = method.parts();
        let event = p
            .events
            .check(p.sys, p.dense, t, t_new, p.opt.event_tol, p.stats);
        if let Some(stop) = crate::outcome::report_step(observer, p.dense, event, t_new, last) {
            // Restarting after an event: a step no larger than the one just taken.
            let h_next = match &stop {
                Stop::Event { t: te, .. } => h_next.min(h.max(te - t)),
                _ => h_next,
            };
            return Integration {
                stop,
                stats: *p.stats,
                h_next,
            };
        }
        t = t_new;
        h = h_next;
    }
}
