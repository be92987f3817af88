//! Radau IIA of order 5 (Hairer & Wanner, Solving ODEs II, 2nd ed., §IV.8): the
//! three-stage collocation method at the Radau points `c = ((4 − √6)/10, (4 + √6)/10, 1)`,
//! solved by simplified Newton iterations on the transformed stage system.
//!
//! With stage increments `Z_i = Y_i − y0` the collocation system is
//! `Z = h (A ⊗ I) F(Z)`. Newton with the Jacobian `J` (kept across steps) solves
//! `(h⁻¹ A⁻¹ ⊗ I − I ⊗ J) ΔZ = F(Z) − h⁻¹ (A⁻¹ ⊗ I) Z`. `A⁻¹` has one real eigenvalue `γ`
//! and a complex pair `λ, λ̄`; in the eigenbasis (`W = T⁻¹ Z`, real form
//! `T = [v_γ | 2 Re v_λ | −2 Im v_λ]`) the system splits into one real `n × n` system
//! `(γ/h − J) ΔW₁ = …` and one complex one `(λ/h − J) (ΔW₂ + i ΔW₃) = …` (the third is its
//! conjugate), each factorized once per step size.
//!
//! Error: the embedded order-3 formula with a free parameter at `t0`, filtered through
//! `(γ/h − J)⁻¹` (H&W (8.19)–(8.20)), re-evaluated once ("stabilized") after a rejection.
//! Step size: H&W's classical controller with a safety factor that falls with the Newton
//! iterations used, Gustafsson's predictive controller, and step-size holding to reuse
//! the factors. Jacobian: kept while Newton contracts by at most
//! [`Options::jacobian_reuse_rate`] per iteration. Newton starts from the previous step's
//! collocation polynomial, extrapolated; that cubic is also the dense output.
//!
//! Every coefficient is derived at start-up from the nodes `c` (collocation conditions,
//! eigenvectors of `A⁻¹`, order conditions of the embedded formula, Lagrange basis), and
//! checked against the published closed forms in the tests.

use nalgebra::{Complex, DMatrix, DVector, Matrix3, Vector3};

use crate::events::EventState;
use crate::linalg::DenseLu;
use crate::options::Options;
use crate::outcome::{first_non_finite, Dense, IntegrationFailure, Stats};
use crate::step::{initial_step, jacobian_at, weighted_rms, OneStep, Parts, StepTry};
use crate::system::StiffSystem;
use crate::tableau::DenseKind;

/// The method's constants, derived from its nodes.
#[derive(Clone, Debug)]
pub(crate) struct Coefficients {
    /// Nodes.
    pub c: [f64; 3],
    /// Butcher matrix `A` (only read by the coefficient test; the driver uses its
    /// eigenbasis).
    #[allow(dead_code)]
    pub a: Matrix3<f64>,
    /// Real eigenvalue of `A⁻¹`.
    pub gamma: f64,
    /// Complex eigenvalue `α + iβ` of `A⁻¹` (β > 0).
    pub lambda: Complex<f64>,
    /// `Z = T W` (real form of the eigenbasis).
    pub t: Matrix3<f64>,
    /// `W = T⁻¹ Z`.
    pub ti: Matrix3<f64>,
    /// Error estimate `(γ/h − J)⁻¹ (f0 + h⁻¹ Σ e_j Z_j)`.
    pub e: [f64; 3],
    /// Dense output `u(θ) = y0 + Σ_k θ^(k+1) Σ_i p[(i, k)] Z_i`.
    pub p: Matrix3<f64>,
}

/// Eigenvector of `m` for eigenvalue `mu`, scaled so that its last component is `last`.
fn eigenvector(m: &Matrix3<f64>, mu: Complex<f64>, last: f64) -> [Complex<f64>; 3] {
    let r =
        |i: usize, j: usize| Complex::new(m[(i, j)], 0.0) - if i == j { mu } else { 0.0.into() };
    // First two rows of (m − μI) v = 0 with v₂ = last, by Cramer's rule.
    let (a, b, c, d) = (r(0, 0), r(0, 1), r(1, 0), r(1, 1));
    let (e, f) = (-r(0, 2) * last, -r(1, 2) * last);
    let det = a * d - b * c;
    [(e * d - b * f) / det, (a * f - e * c) / det, last.into()]
}

impl Coefficients {
    pub(crate) fn new() -> Self {
        let s6 = 6f64.sqrt();
        let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
        // Collocation: Σ_j a_ij c_j^(k−1) = c_i^k / k, k = 1..3, i.e. A V = R.
        let v = Matrix3::from_fn(|j, k| c[j].powi(k as i32));
        let rk = Matrix3::from_fn(|i, k| c[i].powi(k as i32 + 1) / (k as f64 + 1.0));
        let v_inv = v.try_inverse().expect("Vandermonde of distinct nodes");
        let a = rk * v_inv;
        let a_inv = a.try_inverse().expect("Radau IIA matrix is invertible");
        // Eigenvalues of A⁻¹ in closed form (H&W IV.8).
        let (c13, c23) = (3f64.powf(1.0 / 3.0), 3f64.powf(2.0 / 3.0));
        let gamma = 3.0 + c23 - c13;
        let lambda = Complex::new(
            3.0 + 0.5 * (c13 - c23),
            0.5 * (3f64.powf(5.0 / 6.0) + 3f64.powf(7.0 / 6.0)),
        );
        let v1 = eigenvector(&a_inv, gamma.into(), 1.0);
        let v2 = eigenvector(&a_inv, lambda, 0.5);
        let t = Matrix3::from_fn(|i, k| match k {
            0 => v1[i].re,
            1 => 2.0 * v2[i].re,
            _ => -2.0 * v2[i].im,
        });
        let ti = t.try_inverse().expect("eigenbasis of A⁻¹");
        // Embedded order-3 formula: b̂₀ = 1/γ at t0 and b̂ on the nodes with
        // b̂₀·0^(k−1) + Σ b̂_i c_i^(k−1) = 1/k (k = 1..3); then
        // ŷ − y1 = h b̂₀ f0 + Σ_j ((b̂ − b)ᵀ A⁻¹)_j Z_j, filtered by (I − h b̂₀ J)⁻¹.
        let g0 = 1.0 / gamma;
        let rhs = Vector3::new(1.0 - g0, 0.5, 1.0 / 3.0);
        let b_hat = v.transpose().try_inverse().expect("Vandermonde") * rhs;
        let b = Vector3::new(a[(2, 0)], a[(2, 1)], a[(2, 2)]);
        let e_hat = a_inv.transpose() * (b_hat - b);
        let e = [gamma * e_hat[0], gamma * e_hat[1], gamma * e_hat[2]];
        // Lagrange basis on {0, c1, c2, c3} vanishing at 0: Σ_k p_ik c_j^(k+1) = δ_ij.
        let w = Matrix3::from_fn(|j, k| c[j].powi(k as i32 + 1));
        let p = w
            .try_inverse()
            .expect("nodes are distinct and non-zero")
            .transpose();
        Coefficients {
            c,
            a,
            gamma,
            lambda,
            t,
            ti,
            e,
            p,
        }
    }
}

/// How one Newton solve of the stage system ended.
enum Newton {
    /// Converged after this many iterations.
    Converged(usize),
    /// Predicted not to converge within the iteration limit: retry with `h` times this.
    Slow(f64),
    /// Diverged, hit the iteration limit, or met a non-finite stage or solve.
    Failed,
}

pub(crate) struct Radau5<'s, S: StiffSystem + ?Sized> {
    sys: &'s mut S,
    opt: &'s Options,
    co: Coefficients,
    n: usize,
    stats: Stats,
    atol: DVector<f64>,
    jac: DMatrix<f64>,
    have_jac: bool,
    /// The Jacobian was formed at the current state.
    jac_fresh: bool,
    lu_r: DenseLu<f64>,
    lu_c: DenseLu<Complex<f64>>,
    own_r: bool,
    own_c: bool,
    /// Factors valid for `lu_h` and the current Jacobian.
    lu_ok: bool,
    lu_h: f64,
    z: [DVector<f64>; 3],
    w: [DVector<f64>; 3],
    f: [DVector<f64>; 3],
    scale: DVector<f64>,
    ytmp: DVector<f64>,
    ftmp: DVector<f64>,
    dw_r: DVector<f64>,
    dw_c: Vec<Complex<f64>>,
    err_v: DVector<f64>,
    ynew: DVector<f64>,
    fnew: DVector<f64>,
    dense: Dense,
    /// `dense` holds the collocation polynomial of the previous step (Newton start).
    have_poly: bool,
    events: EventState,
    /// Newton's convergence factor carried over from the previous step (H&W's `faccon`).
    faccon: f64,
    /// Contraction rate of the last Newton solve.
    theta: f64,
    newton_tol: f64,
    /// No step accepted yet (a failed first step shrinks by 10).
    first: bool,
    /// The last try was rejected.
    rejected: bool,
    /// The next step wants a fresh Jacobian (unless the current one is fresh).
    need_jac: bool,
    /// Step size and error of the last accepted step (Gustafsson's predictive controller).
    prev_acc: Option<(f64, f64)>,
    /// Newton failures in a row at a fixed step.
    newton_fails_fixed: usize,
}

impl<'s, S: StiffSystem + ?Sized> Radau5<'s, S> {
    pub(crate) fn new(sys: &'s mut S, n: usize, opt: &'s Options) -> Self {
        let ne = sys.n_events();
        let z = || DVector::<f64>::zeros(n);
        let atol = match &opt.atol_vec {
            Some(v) => DVector::from_column_slice(v),
            None => DVector::from_element(n, opt.atol),
        };
        let newton_tol = opt
            .newton_tol
            .unwrap_or_else(|| (10.0 * f64::EPSILON / opt.rtol).max(0.03f64.min(opt.rtol.sqrt())));
        Radau5 {
            sys,
            opt,
            co: Coefficients::new(),
            n,
            stats: Stats::default(),
            atol,
            jac: DMatrix::zeros(n, n),
            have_jac: false,
            jac_fresh: false,
            lu_r: DenseLu::new(n),
            lu_c: DenseLu::new(n),
            own_r: false,
            own_c: false,
            lu_ok: false,
            lu_h: f64::NAN,
            z: [z(), z(), z()],
            w: [z(), z(), z()],
            f: [z(), z(), z()],
            scale: z(),
            ytmp: z(),
            ftmp: z(),
            dw_r: z(),
            dw_c: vec![Complex::new(0.0, 0.0); n],
            err_v: z(),
            ynew: z(),
            fnew: z(),
            dense: Dense::new(DenseKind::Collocation, n),
            have_poly: false,
            events: EventState::new(ne, n),
            faccon: 1.0,
            theta: opt.jacobian_reuse_rate.abs(),
            newton_tol,
            first: true,
            rejected: false,
            need_jac: true,
            prev_acc: None,
            newton_fails_fixed: 0,
        }
    }

    fn form_jacobian(&mut self, t: f64) -> Result<(), IntegrationFailure> {
        jacobian_at(
            &mut *self.sys,
            self.opt,
            &mut self.stats,
            (t, &self.dense.y1, &self.dense.f1),
            &mut self.jac,
            (&mut self.ytmp, &mut self.ftmp),
        )?;
        self.have_jac = true;
        self.jac_fresh = true;
        self.lu_ok = false;
        Ok(())
    }

    /// Factorizes `γ/h − J` and `λ/h − J`; `false` if either is singular.
    fn factorize(&mut self, h: f64) -> bool {
        let cr = self.co.gamma / h;
        let cc = self.co.lambda / h;
        self.stats.lu_factorizations += 2;
        let ok_r = match self.sys.factor_shifted(cr, &self.jac) {
            Some(ok) => {
                self.own_r = true;
                ok
            }
            None => {
                self.own_r = false;
                self.lu_r.factor_shifted(&self.jac, cr)
            }
        };
        let ok_c = ok_r
            && match self.sys.factor_shifted_complex(cc, &self.jac) {
                Some(ok) => {
                    self.own_c = true;
                    ok
                }
                None => {
                    self.own_c = false;
                    self.lu_c.factor_shifted(&self.jac, cc)
                }
            };
        self.lu_ok = ok_c;
        self.lu_h = h;
        self.lu_ok
    }

    fn solve_real(&mut self, b: &mut DVector<f64>) -> bool {
        self.stats.lin_solves += 1;
        if self.own_r {
            self.sys.solve_shifted(b)
        } else {
            self.lu_r.solve_mut(b.as_mut_slice())
        }
    }

    fn solve_complex(&mut self) -> bool {
        self.stats.lin_solves += 1;
        if self.own_c {
            self.sys.solve_shifted_complex(&mut self.dw_c)
        } else {
            self.lu_c.solve_mut(&mut self.dw_c)
        }
    }

    /// Simplified Newton on the stage system of the step `[t, t + h]` from
    /// `y = dense.y1`; on success the stage increments are in `z`.
    fn newton(&mut self, t: f64, h: f64) -> Newton {
        let n = self.n;
        let co = &self.co;
        // Start: the last step's collocation polynomial, extrapolated; else zero.
        if self.have_poly && self.dense.h > 0.0 {
            let r = h / self.dense.h;
            for i in 0..3 {
                let th = 1.0 + co.c[i] * r;
                let (p1, p2, p3) = (th - 1.0, th * th - 1.0, th * th * th - 1.0);
                let zi = &mut self.z[i];
                for j in 0..n {
                    zi[j] = p1 * self.dense.q1[j] + p2 * self.dense.q2[j] + p3 * self.dense.q3[j];
                }
            }
        } else {
            for zi in self.z.iter_mut() {
                zi.fill(0.0);
            }
        }
        for k in 0..3 {
            for j in 0..n {
                self.w[k][j] = co.ti[(k, 0)] * self.z[0][j]
                    + co.ti[(k, 1)] * self.z[1][j]
                    + co.ti[(k, 2)] * self.z[2][j];
            }
        }
        for j in 0..n {
            self.scale[j] = self.atol[j] + self.opt.rtol * self.dense.y1[j].abs();
        }
        let max_iter = self.opt.newton_max_iter;
        let fixed = self.opt.fixed_step.is_some();
        self.faccon = self.faccon.max(f64::EPSILON).powf(0.8);
        self.theta = self.opt.jacobian_reuse_rate.abs();
        let (gh, lh) = (self.co.gamma / h, self.co.lambda / h);
        let (mut dyn_old, mut thq_old) = (0.0f64, 0.0f64);
        for nit in 1..=max_iter {
            for i in 0..3 {
                self.ytmp.copy_from(&self.dense.y1);
                self.ytmp += &self.z[i];
                self.stats.rhs_evals += 1;
                self.sys
                    .rhs(t + self.co.c[i] * h, &self.ytmp, &mut self.f[i]);
            }
            if self.f.iter().any(|f| first_non_finite(f).is_some()) {
                return Newton::Failed;
            }
            let ti = &self.co.ti;
            for j in 0..n {
                let (f0, f1, f2) = (self.f[0][j], self.f[1][j], self.f[2][j]);
                self.dw_r[j] =
                    ti[(0, 0)] * f0 + ti[(0, 1)] * f1 + ti[(0, 2)] * f2 - gh * self.w[0][j];
                let re = ti[(1, 0)] * f0 + ti[(1, 1)] * f1 + ti[(1, 2)] * f2;
                let im = ti[(2, 0)] * f0 + ti[(2, 1)] * f1 + ti[(2, 2)] * f2;
                self.dw_c[j] = Complex::new(re, im) - lh * Complex::new(self.w[1][j], self.w[2][j]);
            }
            let mut dw_r = std::mem::take(&mut self.dw_r);
            let ok = self.solve_real(&mut dw_r) && self.solve_complex();
            self.dw_r = dw_r;
            if !ok {
                return Newton::Failed;
            }
            let mut sum = 0.0;
            for j in 0..n {
                let s = self.scale[j];
                let (a, b, c) = (self.dw_r[j] / s, self.dw_c[j].re / s, self.dw_c[j].im / s);
                sum += a * a + b * b + c * c;
            }
            let dyno = (sum / (3 * n).max(1) as f64).sqrt();
            if nit >= 2 && nit < max_iter {
                let thq = dyno / dyn_old;
                self.theta = if nit == 2 {
                    thq
                } else {
                    (thq * thq_old).sqrt()
                };
                thq_old = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let remaining = (max_iter - 1 - nit) as i32;
                    let dyth = self.faccon * dyno * self.theta.powi(remaining) / self.newton_tol;
                    if dyth >= 1.0 && !fixed {
                        let qnewt = dyth.clamp(1e-4, 20.0);
                        return Newton::Slow(0.8 * qnewt.powf(-1.0 / (4.0 + remaining as f64)));
                    }
                } else if !fixed {
                    return Newton::Failed;
                }
            }
            dyn_old = dyno.max(f64::EPSILON);
            for j in 0..n {
                self.w[0][j] += self.dw_r[j];
                self.w[1][j] += self.dw_c[j].re;
                self.w[2][j] += self.dw_c[j].im;
            }
            let tm = &self.co.t;
            for i in 0..3 {
                for j in 0..n {
                    self.z[i][j] = tm[(i, 0)] * self.w[0][j]
                        + tm[(i, 1)] * self.w[1][j]
                        + tm[(i, 2)] * self.w[2][j];
                }
            }
            if self.faccon * dyno <= self.newton_tol {
                return Newton::Converged(nit);
            }
        }
        Newton::Failed
    }

    /// The error estimate of the converged step (stabilized by one more RHS evaluation
    /// when it fails after a rejection or on the first step).
    fn estimate(&mut self, t: f64, h: f64, stabilize: bool) -> f64 {
        let n = self.n;
        let e = self.co.e;
        // ẑ = h⁻¹ Σ e_j Z_j, kept in ftmp for the stabilized re-estimate.
        for j in 0..n {
            self.ftmp[j] = (e[0] * self.z[0][j] + e[1] * self.z[1][j] + e[2] * self.z[2][j]) / h;
        }
        self.err_v.copy_from(&self.ftmp);
        self.err_v += &self.dense.f1;
        let mut v = std::mem::take(&mut self.err_v);
        let ok = self.solve_real(&mut v);
        self.err_v = v;
        if !ok {
            return f64::INFINITY;
        }
        let mut err = weighted_rms(
            &self.err_v,
            &self.dense.y1,
            &self.ynew,
            &self.atol,
            self.opt.rtol,
        );
        if err >= 1.0 && stabilize {
            self.ytmp.copy_from(&self.dense.y1);
            self.ytmp += &self.err_v;
            let mut f = std::mem::take(&mut self.fnew);
            self.stats.rhs_evals += 1;
            self.sys.rhs(t, &self.ytmp, &mut f);
            self.err_v.copy_from(&f);
            self.fnew = f;
            self.err_v += &self.ftmp;
            let mut v = std::mem::take(&mut self.err_v);
            let ok = self.solve_real(&mut v);
            self.err_v = v;
            err = if ok {
                weighted_rms(
                    &self.err_v,
                    &self.dense.y1,
                    &self.ynew,
                    &self.atol,
                    self.opt.rtol,
                )
            } else {
                f64::INFINITY
            };
        }
        if err.is_finite() {
            err.max(1e-10)
        } else {
            f64::INFINITY
        }
    }
}

impl<S: StiffSystem + ?Sized> OneStep for Radau5<'_, S> {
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
        match self.opt.fixed_step {
            Some(hf) => hf,
            None => {
                let (y, f) = (self.dense.y1.clone(), self.dense.f1.clone());
                initial_step(
                    &mut *self.sys,
                    self.opt,
                    &self.atol,
                    &mut self.stats,
                    (t0, &y, &f),
                    t_end,
                    4.0,
                )
            }
        }
    }

    fn try_step(&mut self, t: f64, h: f64, t_new: f64, h_min: f64) -> StepTry {
        let opt = self.opt;
        // 1/8 ≤ h_new/h ≤ 5 in Hairer's code; here the shared options' bounds.
        let (quot_min, quot_max) = (1.0 / opt.max_factor, 1.0 / opt.min_factor);
        let nmax = opt.newton_max_iter as f64;
        if !self.have_jac || (self.need_jac && !self.jac_fresh) {
            if let Err(reason) = self.form_jacobian(t) {
                return StepTry::Fail(reason);
            }
        }
        if (!self.lu_ok || self.lu_h != h) && !self.factorize(h) {
            self.stats.rejected += 1;
            self.rejected = true;
            self.need_jac = true;
            let h = 0.5 * h;
            if h < h_min {
                return StepTry::Fail(IntegrationFailure::SingularMatrix { t, h });
            }
            return StepTry::Retry { h };
        }
        let nit = match self.newton(t, h) {
            Newton::Converged(nit) => nit,
            outcome => {
                if opt.fixed_step.is_some() {
                    // Fixed step: retry once with a fresh Jacobian, then give up.
                    self.newton_fails_fixed += 1;
                    if self.jac_fresh || self.newton_fails_fixed > 1 {
                        return StepTry::Fail(IntegrationFailure::NewtonFailed { t, h });
                    }
                    self.need_jac = true;
                    return StepTry::Retry { h };
                }
                self.stats.rejected += 1;
                self.rejected = true;
                self.need_jac = true;
                let h = h * match outcome {
                    Newton::Slow(fac) => fac,
                    _ => 0.5,
                };
                if h < h_min {
                    return StepTry::Fail(IntegrationFailure::NonFiniteStages { t, h });
                }
                return StepTry::Retry { h };
            }
        };
        self.newton_fails_fixed = 0;
        self.ynew.copy_from(&self.dense.y1);
        self.ynew += &self.z[2];
        let err = self.estimate(t, h, self.first || self.rejected);
        let safety = opt.safety * (1.0 + 2.0 * nmax) / (nit as f64 + 2.0 * nmax);
        let safety = safety.min(opt.safety);
        let mut quot = (err.powf(0.25) / safety).clamp(quot_min, quot_max);
        let mut h_new = h / quot;
        let mut accepted = err < 1.0 || opt.fixed_step.is_some();
        if accepted {
            let mut fnew = std::mem::take(&mut self.fnew);
            self.stats.rhs_evals += 1;
            self.sys.rhs(t_new, &self.ynew, &mut fnew);
            self.fnew = fnew;
            accepted = first_non_finite(&self.fnew).is_none();
            if !accepted {
                h_new = 0.25 * h;
            }
        }
        if !accepted {
            self.stats.rejected += 1;
            if opt.fixed_step.is_some() {
                // Only a non-finite f(y_new) gets here at a fixed step, which cannot
                // shrink: retrying would repeat it forever.
                return StepTry::Fail(IntegrationFailure::NonFiniteStages { t, h });
            }
            let h = if self.first && err.is_finite() && err >= 1.0 {
                0.1 * h
            } else {
                h_new
            };
            self.rejected = true;
            self.need_jac = true;
            if h < h_min {
                return StepTry::Fail(IntegrationFailure::StepSizeUnderflow { t, h, h_min });
            }
            return StepTry::Retry { h };
        }
        self.first = false;
        self.stats.steps += 1;
        if opt.predictive {
            if let Some((h_acc, err_acc)) = self.prev_acc {
                let fac_g = ((h_acc / h) * (err * err / err_acc).powf(0.25) / opt.safety)
                    .clamp(quot_min, quot_max);
                quot = quot.max(fac_g);
                h_new = h / quot;
            }
            self.prev_acc = Some((h, err.max(1e-2)));
        }
        // Dense output of [t, t_new]: the collocation polynomial.
        std::mem::swap(&mut self.dense.y0, &mut self.dense.y1);
        std::mem::swap(&mut self.dense.f0, &mut self.dense.f1);
        std::mem::swap(&mut self.dense.y1, &mut self.ynew);
        std::mem::swap(&mut self.dense.f1, &mut self.fnew);
        self.dense.t0 = t;
        self.dense.h = t_new - t;
        let p = &self.co.p;
        for j in 0..self.n {
            let (z0, z1, z2) = (self.z[0][j], self.z[1][j], self.z[2][j]);
            self.dense.q1[j] = p[(0, 0)] * z0 + p[(1, 0)] * z1 + p[(2, 0)] * z2;
            self.dense.q2[j] = p[(0, 1)] * z0 + p[(1, 1)] * z1 + p[(2, 1)] * z2;
            self.dense.q3[j] = p[(0, 2)] * z0 + p[(1, 2)] * z1 + p[(2, 2)] * z2;
        }
        self.have_poly = true;
        self.jac_fresh = false;
        if self.rejected {
            h_new = h_new.min(h);
        }
        self.rejected = false;
        // Keep the Jacobian while Newton contracts fast, and the factors too while
        // the step size would change only a little.
        let keep_jac = self.theta <= opt.jacobian_reuse_rate;
        let ratio = h_new / h;
        if keep_jac && (1.0..=opt.hold_ratio).contains(&ratio) {
            h_new = h;
        }
        self.need_jac = !keep_jac;
        StepTry::Accepted { h_next: h_new }
    }
}

#[cfg(test)]
mod tests {
    // Index loops mirror the matrix formulas.
    #![allow(clippy::needless_range_loop)]
    use super::*;

    #[test]
    fn coefficients_match_the_published_closed_forms() {
        let co = Coefficients::new();
        let s6 = 6f64.sqrt();
        // A (H&W Table IV.5.6).
        let a = [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        for i in 0..3 {
            for j in 0..3 {
                assert!((co.a[(i, j)] - a[i][j]).abs() < 1e-14, "a[{i}][{j}]");
            }
        }
        // T⁻¹ A⁻¹ T = [[γ, 0, 0], [0, α, −β], [0, β, α]].
        let a_inv = co.a.try_inverse().unwrap();
        let d = co.ti * a_inv * co.t;
        let (al, be) = (co.lambda.re, co.lambda.im);
        let expect = Matrix3::new(co.gamma, 0.0, 0.0, 0.0, al, -be, 0.0, be, al);
        assert!((d - expect).amax() < 1e-12, "{d}");
        // Error weights (H&W (8.20)): (−13 − 7√6, −13 + 7√6, −1) / 3.
        let e = [
            (-13.0 - 7.0 * s6) / 3.0,
            (-13.0 + 7.0 * s6) / 3.0,
            -1.0 / 3.0,
        ];
        for k in 0..3 {
            assert!(
                (co.e[k] - e[k]).abs() < 1e-12,
                "e[{k}] = {} vs {}",
                co.e[k],
                e[k]
            );
        }
        // The dense polynomial interpolates Z at the nodes.
        for j in 0..3 {
            for i in 0..3 {
                let th = co.c[j];
                let l = co.p[(i, 0)] * th + co.p[(i, 1)] * th * th + co.p[(i, 2)] * th * th * th;
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((l - want).abs() < 1e-13);
            }
        }
        // Hairer's T: last row (1, 1, 0).
        assert!((co.t[(2, 0)] - 1.0).abs() < 1e-15 && (co.t[(2, 1)] - 1.0).abs() < 1e-15);
        assert!(co.t[(2, 2)].abs() < 1e-15);
    }
}
