//! The Rosenbrock driver (RODAS4, ROS34PW2): steps, error control, Jacobian policy,
//! dense output, event location.

use nalgebra::{DMatrix, DVector};

use crate::events::EventState;
use crate::linalg::DenseLu;
use crate::options::Options;
use crate::outcome::{first_non_finite, Dense, IntegrationFailure, Stats};
use crate::step::{initial_step, jacobian_at, weighted_rms, OneStep, Parts, StepTry};
use crate::system::StiffSystem;
use crate::tableau::{DenseKind, Tableau};

/// Outcome of one step attempt.
enum Attempt {
    /// Error norm (finite).
    Done(f64),
    NonFinite,
}

pub(crate) struct Driver<'s, S: StiffSystem + ?Sized> {
    sys: &'s mut S,
    opt: &'s Options,
    tab: Tableau,
    w_method: bool,
    n: usize,
    stats: Stats,
    atol: DVector<f64>,
    jac: DMatrix<f64>,
    ft: DVector<f64>,
    /// Accepted steps since the Jacobian was formed; `None` = no Jacobian yet.
    jac_age: Option<usize>,
    /// The Jacobian was formed at the current state.
    jac_fresh: bool,
    lu: DenseLu<f64>,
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
    events: EventState,
    /// The last try was rejected (no step-size growth right after a rejection).
    last_rejected: bool,
    /// Rejections in a row for non-finite stages.
    nonfinite_streak: usize,
}

impl<'s, S: StiffSystem + ?Sized> Driver<'s, S> {
    pub(crate) fn new(sys: &'s mut S, n: usize, opt: &'s Options, tab: Tableau) -> Self {
        let ne = sys.n_events();
        let z = || DVector::<f64>::zeros(n);
        let atol = match &opt.atol_vec {
            Some(v) => DVector::from_column_slice(v),
            None => DVector::from_element(n, opt.atol),
        };
        Driver {
            w_method: opt.method.is_w_method(),
            u: (0..tab.s).map(|_| z()).collect(),
            dense: Dense::new(tab.dense.clone(), n),
            tab,
            sys,
            opt,
            n,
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
            events: EventState::new(ne, n),
            last_rejected: false,
            nonfinite_streak: 0,
        }
    }

    fn rhs(&mut self, t: f64, y: &DVector<f64>, out: &mut DVector<f64>) {
        self.stats.rhs_evals += 1;
        self.sys.rhs(t, y, out);
    }

    fn norm(&self, v: &DVector<f64>, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
        weighted_rms(v, a, b, &self.atol, self.opt.rtol)
    }

    /// Forms J and ∂f/∂t at the current state `(t, y)` with `f = f(t, y)` (in dense.y1/f1).
    fn form_jacobian(&mut self, t: f64) -> Result<(), IntegrationFailure> {
        jacobian_at(
            &mut *self.sys,
            self.opt,
            &mut self.stats,
            (t, &self.dense.y1, &self.dense.f1),
            &mut self.jac,
            (&mut self.ytmp, &mut self.ftmp),
        )?;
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
                self.lu.solve_mut(ui.as_mut_slice())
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
        let y = self.dense.y1.clone();
        let f = self.dense.f1.clone();
        initial_step(
            &mut *self.sys,
            self.opt,
            &self.atol,
            &mut self.stats,
            (t0, &y, &f),
            t_end,
            self.tab.err_exp,
        )
    }
}

impl<S: StiffSystem + ?Sized> OneStep for Driver<'_, S> {
    type Sys = S;

    fn parts(&mut self) -> Parts<'_, S> {
        Parts {
            sys: &mut *self.sys,
            opt: self.opt,
            dense: &mut self.dense,
            events: &mut self.events,
            stats: &mut self.stats,
        }
    }

    fn first_step(&mut self, t0: f64, t_end: f64) -> f64 {
        self.initial_step(t0, t_end)
    }

    fn try_step(&mut self, t: f64, h: f64, t_new: f64, h_min: f64) -> StepTry {
        // Jacobian policy.
        let need_jac = match (self.w_method, self.jac_age) {
            (_, None) => true,
            (false, Some(_)) => !self.jac_fresh,
            (true, Some(age)) => {
                age >= self.opt.jacobian_max_age || (self.last_rejected && !self.jac_fresh)
            }
        };
        if need_jac {
            if let Err(reason) = self.form_jacobian(t) {
                return StepTry::Fail(reason);
            }
        }
        // The LU is kept while h is unchanged (W-method step holding, rejections).
        if (!self.lu_ok || self.lu_h != h) && !self.factorize(h) {
            self.stats.rejected += 1;
            self.last_rejected = true;
            let h = 0.5 * h;
            if h < h_min {
                return StepTry::Fail(IntegrationFailure::SingularMatrix { t, h });
            }
            return StepTry::Retry { h };
        }
        let err = match self.attempt(t, h) {
            Attempt::Done(e) => Some(e),
            Attempt::NonFinite => None,
        };
        let mut accepted = false;
        if let Some(e) = err {
            if e <= 1.0 || self.opt.fixed_step.is_some() {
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
            if self.opt.fixed_step.is_some() {
                // A fixed step cannot shrink: retrying it would repeat the same stage
                // values forever.
                return StepTry::Fail(IntegrationFailure::NonFiniteStages { t, h });
            }
            let fac = match err {
                Some(e) if e.is_finite() && e > 1.0 => {
                    self.nonfinite_streak = 0;
                    (self.opt.safety * e.powf(-1.0 / self.tab.err_exp))
                        .max(self.opt.min_factor)
                        .min(1.0)
                }
                _ => {
                    self.nonfinite_streak += 1;
                    0.25
                }
            };
            let h = h * fac;
            self.last_rejected = true;
            if h < h_min {
                return StepTry::Fail(if self.nonfinite_streak > 0 {
                    IntegrationFailure::NonFiniteStages { t, h }
                } else {
                    IntegrationFailure::StepSizeUnderflow { t, h, h_min }
                });
            }
            return StepTry::Retry { h };
        }
        let e = err.unwrap_or(0.0);
        self.nonfinite_streak = 0;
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
        if self.last_rejected {
            fac = fac.min(1.0);
        }
        if self.w_method && fac >= 1.0 && fac <= self.opt.hold_ratio {
            fac = 1.0;
        }
        self.last_rejected = false;
        StepTry::Accepted { h_next: h * fac }
    }
}
