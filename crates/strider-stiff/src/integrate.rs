//! The step-by-step driver: Rosenbrock steps, error control, Jacobian policy, dense
//! output, event location.

use std::ops::ControlFlow;

use nalgebra::{DMatrix, DVector};

use crate::linalg::DenseLu;

use crate::options::{Options, OptionsError};
use crate::system::{fd_jacobian_into, Crossing, StiffSystem};
use crate::tableau::{DenseKind, Tableau};

/// Work counters of one [`integrate`] call.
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

/// Dense output of one accepted step.
struct Dense {
    kind: DenseKind,
    t0: f64,
    h: f64,
    y0: DVector<f64>,
    y1: DVector<f64>,
    f0: DVector<f64>,
    f1: DVector<f64>,
    q1: DVector<f64>,
    q2: DVector<f64>,
}

impl Dense {
    fn eval(&self, t: f64, out: &mut DVector<f64>) {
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

fn first_non_finite(v: &DVector<f64>) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

/// Outcome of one step attempt.
enum Attempt {
    /// Error norm (finite).
    Done(f64),
    NonFinite,
}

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
    Ok(Driver::new(system, n, options).run(t0, y0, t_end, &mut observer))
}

struct Driver<'s, S: StiffSystem + ?Sized> {
    sys: &'s mut S,
    opt: &'s Options,
    tab: Tableau,
    w_method: bool,
    n: usize,
    ne: usize,
    stats: Stats,
    atol: DVector<f64>,
    jac: DMatrix<f64>,
    ft: DVector<f64>,
    /// Accepted steps since the Jacobian was formed; `None` = no Jacobian yet.
    jac_age: Option<usize>,
    /// The Jacobian was formed at the current state.
    jac_fresh: bool,
    lu: DenseLu,
    /// `lu` (or the system's own solver) holds valid factors (for `lu_h`).
    lu_ok: bool,
    /// The system factorized the last matrix itself ([`StiffSystem::factor_shifted`]).
    own_solver: bool,
    lu_h: f64,
    u: Vec<DVector<f64>>,
    ytmp: DVector<f64>,
    ftmp: DVector<f64>,
    ynew: DVector<f64>,
    fnew: DVector<f64>,
    err: DVector<f64>,
    dense: Dense,
    g_prev: Vec<f64>,
    g_new: Vec<f64>,
    g_tmp: Vec<f64>,
    /// Scratch state for the event functions.
    ev_y: DVector<f64>,
}

impl<'s, S: StiffSystem + ?Sized> Driver<'s, S> {
    fn new(sys: &'s mut S, n: usize, opt: &'s Options) -> Self {
        let tab = Tableau::new(opt.method);
        let ne = sys.n_events();
        let z = || DVector::<f64>::zeros(n);
        let atol = match &opt.atol_vec {
            Some(v) => DVector::from_column_slice(v),
            None => DVector::from_element(n, opt.atol),
        };
        Driver {
            w_method: opt.method.is_w_method(),
            u: (0..tab.s).map(|_| z()).collect(),
            dense: Dense {
                kind: tab.dense.clone(),
                t0: 0.0,
                h: 0.0,
                y0: z(),
                y1: z(),
                f0: z(),
                f1: z(),
                q1: z(),
                q2: z(),
            },
            tab,
            sys,
            opt,
            n,
            ne,
            stats: Stats::default(),
            atol,
            jac: DMatrix::zeros(n, n),
            ft: z(),
            jac_age: None,
            jac_fresh: false,
            lu: DenseLu::new(n),
            lu_ok: false,
            own_solver: false,
            lu_h: f64::NAN,
            ytmp: z(),
            ftmp: z(),
            ynew: z(),
            fnew: z(),
            err: z(),
            g_prev: vec![0.0; ne],
            g_new: vec![0.0; ne],
            g_tmp: vec![0.0; ne],
            ev_y: z(),
        }
    }

    fn rhs(&mut self, t: f64, y: &DVector<f64>, out: &mut DVector<f64>) {
        self.stats.rhs_evals += 1;
        self.sys.rhs(t, y, out);
    }

    /// Weighted RMS norm of `v` with scale `atol + rtol·max(|a|, |b|)`.
    fn norm(&self, v: &DVector<f64>, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            let sc = self.atol[i] + self.opt.rtol * a[i].abs().max(b[i].abs());
            let r = v[i] / sc;
            s += r * r;
        }
        (s / self.n.max(1) as f64).sqrt()
    }

    /// Forms J and ∂f/∂t at the current state `(t, y)` with `f = f(t, y)` (in dense.y1/f1).
    fn form_jacobian(&mut self, t: f64) -> Result<(), IntegrationFailure> {
        let y = &self.dense.y1;
        let f = &self.dense.f1;
        self.stats.jac_evals += 1;
        if !self.sys.jacobian(t, y, f, &mut self.jac) {
            self.stats.fd_jacobians += 1;
            self.stats.rhs_evals += self.n;
            self.ytmp.copy_from(y);
            fd_jacobian_into(
                &mut *self.sys,
                t,
                &mut self.ytmp,
                f,
                self.opt.fd_scale,
                &mut self.jac,
                &mut self.ftmp,
            );
        }
        if let Some(k) = self.jac.iter().position(|x| !x.is_finite()) {
            return Err(IntegrationFailure::NonFiniteJacobian {
                t,
                row: k % self.n,
                col: k / self.n,
            });
        }
        if self.sys.is_autonomous() {
            self.ft.fill(0.0);
        } else if self
            .sys
            .time_derivative(t, &self.dense.y1, &self.dense.f1, &mut self.ft)
        {
            if !self.ft.iter().all(|x| x.is_finite()) {
                self.ft.fill(0.0);
            }
        } else {
            let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
            let dt = (t + dt) - t;
            self.stats.rhs_evals += 1;
            self.sys.rhs(t + dt, &self.dense.y1, &mut self.ftmp);
            for i in 0..self.n {
                self.ft[i] = (self.ftmp[i] - self.dense.f1[i]) / dt;
            }
            if !self.ft.iter().all(|x| x.is_finite()) {
                // A time derivative we cannot form is treated as zero rather than fatal:
                // it only enters the stages at order h.
                self.ft.fill(0.0);
            }
        }
        self.jac_age = Some(0);
        self.jac_fresh = true;
        self.lu_ok = false;
        Ok(())
    }

    /// Factorizes `I/(γh) − J`; `false` if singular.
    fn factorize(&mut self, h: f64) -> bool {
        let diag = 1.0 / (self.tab.gamma * h);
        self.stats.lu_factorizations += 1;
        let ok = match self.sys.factor_shifted(diag, &self.jac) {
            Some(ok) => {
                self.own_solver = true;
                ok
            }
            None => {
                self.own_solver = false;
                self.lu.factor_shifted(&self.jac, diag)
            }
        };
        self.lu_ok = ok;
        self.lu_h = h;
        ok
    }

    /// One Rosenbrock step of size `h` from `(t, y = dense.y1)`; result in `ynew`, `err`.
    fn attempt(&mut self, t: f64, h: f64) -> Attempt {
        let s = self.tab.s;
        for i in 0..s {
            // Stage argument and right-hand side.
            if i == 0 {
                self.ftmp.copy_from(&self.dense.f1);
            } else {
                self.ytmp.copy_from(&self.dense.y1);
                for j in 0..i {
                    let a = self.tab.a[i][j];
                    if a != 0.0 {
                        self.ytmp.axpy(a, &self.u[j], 1.0);
                    }
                }
                let ti = t + self.tab.c[i] * h;
                self.stats.rhs_evals += 1;
                self.sys.rhs(ti, &self.ytmp, &mut self.ftmp);
            }
            let (done, rest) = self.u.split_at_mut(i);
            let ui = &mut rest[0];
            ui.copy_from(&self.ftmp);
            for (j, uj) in done.iter().enumerate() {
                let cij = self.tab.cm[i][j];
                if cij != 0.0 {
                    ui.axpy(cij / h, uj, 1.0);
                }
            }
            let d = self.tab.d[i];
            if d != 0.0 {
                ui.axpy(h * d, &self.ft, 1.0);
            }
            self.stats.lin_solves += 1;
            // Factorized before the stages (the caller checks `lu_ok`).
            let solved = if self.own_solver {
                self.sys.solve_shifted(ui)
            } else {
                self.lu.solve_mut(ui)
            };
            if !self.lu_ok || !solved {
                return Attempt::NonFinite;
            }
        }
        self.ynew.copy_from(&self.dense.y1);
        self.err.fill(0.0);
        for j in 0..s {
            self.ynew.axpy(self.tab.m[j], &self.u[j], 1.0);
            if self.tab.e[j] != 0.0 {
                self.err.axpy(self.tab.e[j], &self.u[j], 1.0);
            }
        }
        let e = self.norm(&self.err, &self.dense.y1, &self.ynew);
        if e.is_finite() {
            Attempt::Done(e)
        } else {
            Attempt::NonFinite
        }
    }

    fn initial_step(&mut self, t0: f64, t_end: f64) -> f64 {
        if let Some(h0) = self.opt.h0 {
            return h0.min(self.opt.max_step).min(t_end - t0);
        }
        // Hairer's estimate (Solving ODEs I, §II.4): h ≈ 0.01 ‖y‖/‖f‖, refined by a
        // second-derivative estimate from one explicit Euler step.
        let zero = DVector::zeros(self.n);
        let y = self.dense.y1.clone();
        let f = self.dense.f1.clone();
        let d0 = self.norm(&y, &y, &zero);
        let d1 = self.norm(&f, &y, &zero);
        let mut h = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h = h.min(self.opt.max_step).min(t_end - t0);
        let mut y1 = y.clone();
        y1.axpy(h, &f, 1.0);
        let mut f1 = DVector::zeros(self.n);
        self.rhs(t0 + h, &y1, &mut f1);
        let d2 = if first_non_finite(&f1).is_none() {
            (self.norm(&(&f1 - &f), &y, &zero)) / h
        } else {
            f64::INFINITY
        };
        let p = (self.tab.err_exp) as i32;
        let big = d1.max(d2);
        let h1 = if big <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / big).powf(1.0 / p as f64)
        };
        (100.0 * h).min(h1).min(self.opt.max_step).min(t_end - t0)
    }

    fn events_at(&mut self, t: f64, y: &DVector<f64>, out: &mut [f64]) {
        self.stats.event_evals += 1;
        self.sys.events(t, y, out);
    }

    /// After an accepted step [t_a, t_b] with dense output set: the earliest event, if any.
    fn locate_events(&mut self, t_a: f64, t_b: f64) -> Option<(usize, Crossing, f64)> {
        let mut best: Option<(usize, Crossing, f64)> = None;
        let mut y = std::mem::take(&mut self.ev_y);
        let mut g = std::mem::take(&mut self.g_tmp);
        for i in 0..self.ne {
            let (ga, gb) = (self.g_prev[i], self.g_new[i]);
            let crossed = (ga < 0.0 && gb >= 0.0) || (ga > 0.0 && gb <= 0.0);
            if !crossed || !self.sys.event_direction(i).accepts(ga, gb) {
                continue;
            }
            let dir = if gb > ga {
                Crossing::Rising
            } else {
                Crossing::Falling
            };
            let tol = self.opt.event_tol;
            let mut root = {
                let this = &mut *self;
                let mut gfun = |t: f64| {
                    this.dense.eval(t, &mut y);
                    this.stats.event_evals += 1;
                    this.sys.events(t, &y, &mut g);
                    g[i]
                };
                strider_numerics::brent(&mut gfun, t_a, t_b, ga, gb, 4.0 * f64::EPSILON, tol)
            };
            // Move to the far side of the root (at most a few event_tol) so that a
            // restart from the returned state sees the new sign.
            let mut step = 0.5 * tol;
            for _ in 0..8 {
                if root >= t_b {
                    root = t_b;
                    break;
                }
                self.dense.eval(root, &mut y);
                self.events_at(root, &y, &mut g);
                let on_far_side = if ga < 0.0 { g[i] >= 0.0 } else { g[i] <= 0.0 };
                if on_far_side {
                    break;
                }
                root = (root + step).min(t_b);
                step *= 2.0;
            }
            if best.is_none_or(|(_, _, tb)| root < tb) {
                best = Some((i, dir, root));
            }
        }
        self.g_tmp = g;
        self.ev_y = y;
        best
    }

    fn run<O>(mut self, t0: f64, y0: &DVector<f64>, t_end: f64, observer: &mut O) -> Integration
    where
        O: FnMut(&StepView<'_>) -> ControlFlow<()>,
    {
        // The current state lives in dense.y1 / dense.f1 (end of the last step).
        let mut t = t0;
        self.dense.y1.copy_from(y0);
        let mut f = DVector::zeros(self.n);
        self.rhs(t, y0, &mut f);
        self.dense.f1 = f;
        let fail = |s: Self, reason: IntegrationFailure, t: f64, h: f64| Integration {
            stop: Stop::Failure {
                reason,
                t,
                y: s.dense.y1.clone(),
            },
            stats: s.stats,
            h_next: h,
        };
        if let Some(index) = first_non_finite(&self.dense.f1) {
            return fail(self, IntegrationFailure::NonFiniteRhs { t, index }, t, 0.0);
        }
        if self.ne > 0 {
            let y = self.dense.y1.clone();
            let mut g = std::mem::take(&mut self.g_prev);
            self.events_at(t, &y, &mut g);
            self.g_prev = g;
        }
        if t_end == t0 {
            let y = self.dense.y1.clone();
            return Integration {
                stop: Stop::End { t, y },
                stats: self.stats,
                h_next: 0.0,
            };
        }
        let mut h = self.initial_step(t0, t_end);
        let mut last_rejected = false;
        let mut nonfinite_streak = 0usize;
        loop {
            if self.stats.steps >= self.opt.max_steps {
                let max_steps = self.opt.max_steps;
                return fail(self, IntegrationFailure::MaxSteps { t, max_steps }, t, h);
            }
            h = h.min(self.opt.max_step);
            let remaining = t_end - t;
            // Stretch to t_end rather than leave a sliver.
            let last = h >= remaining * (1.0 - 1e-10) || t + h >= t_end;
            if last {
                h = remaining;
            }
            // Relative to |t| only: a long span (Robertson to 1e11) must not forbid small steps early.
            let h_min = self
                .opt
                .min_step
                .max(16.0 * f64::EPSILON * t.abs())
                .max(1e-300);
            if h < h_min && !last {
                // Steps this small no longer advance t (t + h == t): give up.
                return fail(
                    self,
                    IntegrationFailure::StepSizeUnderflow { t, h, h_min },
                    t,
                    h,
                );
            }
            // Jacobian policy.
            let need_jac = match (self.w_method, self.jac_age) {
                (_, None) => true,
                (false, Some(_)) => !self.jac_fresh,
                (true, Some(age)) => {
                    age >= self.opt.jacobian_max_age || (last_rejected && !self.jac_fresh)
                }
            };
            if need_jac {
                if let Err(reason) = self.form_jacobian(t) {
                    return fail(self, reason, t, h);
                }
            }
            // The LU is kept while h is unchanged (W-method step holding, rejections).
            if (!self.lu_ok || self.lu_h != h) && !self.factorize(h) {
                self.stats.rejected += 1;
                last_rejected = true;
                h *= 0.5;
                if h < h_min {
                    return fail(self, IntegrationFailure::SingularMatrix { t, h }, t, h);
                }
                continue;
            }
            let err = match self.attempt(t, h) {
                Attempt::Done(e) => Some(e),
                Attempt::NonFinite => None,
            };
            let t_new = if last { t_end } else { t + h };
            let mut accepted = false;
            if let Some(e) = err {
                if e <= 1.0 {
                    self.fnew.fill(0.0);
                    let ynew = std::mem::replace(&mut self.ynew, DVector::zeros(0));
                    let mut fnew = std::mem::replace(&mut self.fnew, DVector::zeros(0));
                    self.rhs(t_new, &ynew, &mut fnew);
                    self.ynew = ynew;
                    self.fnew = fnew;
                    accepted = first_non_finite(&self.fnew).is_none();
                }
            }
            if !accepted {
                self.stats.rejected += 1;
                let fac = match err {
                    Some(e) if e.is_finite() && e > 1.0 => {
                        nonfinite_streak = 0;
                        (self.opt.safety * e.powf(-1.0 / self.tab.err_exp))
                            .max(self.opt.min_factor)
                            .min(1.0)
                    }
                    _ => {
                        nonfinite_streak += 1;
                        0.25
                    }
                };
                h *= fac;
                last_rejected = true;
                if h < h_min {
                    let reason = if nonfinite_streak > 0 {
                        IntegrationFailure::NonFiniteStages { t, h }
                    } else {
                        IntegrationFailure::StepSizeUnderflow { t, h, h_min }
                    };
                    return fail(self, reason, t, h);
                }
                continue;
            }
            let e = err.unwrap_or(0.0);
            nonfinite_streak = 0;
            self.stats.steps += 1;
            // Dense output of [t, t_new]: shift the step end into the start.
            std::mem::swap(&mut self.dense.y0, &mut self.dense.y1);
            std::mem::swap(&mut self.dense.f0, &mut self.dense.f1);
            std::mem::swap(&mut self.dense.y1, &mut self.ynew);
            std::mem::swap(&mut self.dense.f1, &mut self.fnew);
            self.dense.t0 = t;
            self.dense.h = t_new - t;
            if let DenseKind::Own { h2, h3 } = &self.tab.dense {
                self.dense.q1.fill(0.0);
                self.dense.q2.fill(0.0);
                for j in 0..self.tab.s {
                    if h2[j] != 0.0 {
                        self.dense.q1.axpy(h2[j], &self.u[j], 1.0);
                    }
                    if h3[j] != 0.0 {
                        self.dense.q2.axpy(h3[j], &self.u[j], 1.0);
                    }
                }
            }
            self.jac_fresh = false;
            self.jac_age = self.jac_age.map(|a| a + 1);
            // Next step size.
            let mut fac = if e == 0.0 {
                self.opt.max_factor
            } else {
                (self.opt.safety * e.powf(-1.0 / self.tab.err_exp))
                    .clamp(self.opt.min_factor, self.opt.max_factor)
            };
            if last_rejected {
                fac = fac.min(1.0);
            }
            if self.w_method && fac >= 1.0 && fac <= self.opt.hold_ratio {
                fac = 1.0;
            }
            let h_used = h;
            h *= fac;
            last_rejected = false;
            // Events.
            let mut event = None;
            if self.ne > 0 {
                // Scratch copies, not allocations: this runs at every step.
                let mut y1 = std::mem::take(&mut self.ev_y);
                y1.copy_from(&self.dense.y1);
                let mut g = std::mem::take(&mut self.g_new);
                self.events_at(t_new, &y1, &mut g);
                self.g_new = g;
                self.ev_y = y1;
                event = self.locate_events(t, t_new);
                std::mem::swap(&mut self.g_prev, &mut self.g_new);
            }
            if let Some((index, direction, te)) = event {
                let mut y = DVector::zeros(self.n);
                self.dense.eval(te, &mut y);
                let _ = observer(&StepView {
                    dense: &self.dense,
                    t1: te,
                    y1: &y,
                });
                // Restarting after the event: a step no larger than the one just taken.
                let h_next = h.min(h_used.max(te - t));
                return Integration {
                    stop: Stop::Event {
                        index,
                        direction,
                        t: te,
                        y,
                    },
                    stats: self.stats,
                    h_next,
                };
            }
            let flow = observer(&StepView {
                dense: &self.dense,
                t1: t_new,
                y1: &self.dense.y1,
            });
            t = t_new;
            if flow.is_break() {
                let y = self.dense.y1.clone();
                return Integration {
                    stop: Stop::Interrupted { t, y },
                    stats: self.stats,
                    h_next: h,
                };
            }
            if last {
                let y = self.dense.y1.clone();
                return Integration {
                    stop: Stop::End { t, y },
                    stats: self.stats,
                    h_next: h,
                };
            }
        }
    }
}
