//! The system interface: right-hand side, optional Jacobian, event functions.

use nalgebra::{Complex, DMatrix, DVector};

/// Which sign changes of an event function count as an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Crossing {
    /// From negative to positive only.
    Rising,
    /// From positive to negative only.
    Falling,
    /// Either way.
    Both,
}

impl Crossing {
    /// Does a crossing from `g_start` to `g_end` (of opposite signs or `g_end == 0`) match?
    pub fn accepts(self, g_start: f64, g_end: f64) -> bool {
        let rising = g_end > g_start;
        match self {
            Crossing::Rising => rising,
            Crossing::Falling => !rising,
            Crossing::Both => true,
        }
    }
}

/// An ODE system `y' = f(t, y)` of fixed dimension, possibly stiff, with event functions.
///
/// Methods take `&mut self` so that an implementation can keep scratch buffers
/// (e.g. for articulated-body dynamics) without interior mutability.
///
/// Only [`dim`](StiffSystem::dim) and [`rhs`](StiffSystem::rhs) are required.
/// Everything else has a default:
/// * [`jacobian`](StiffSystem::jacobian) returns `false`, and the integrator then forms
///   `∂f/∂y` by forward differences, column `j` perturbed by
///   `δ_j = sqrt(ε)·max(|y_j|, fd_scale)` (`fd_scale` from [`Options`](crate::Options)),
///   which costs `dim()` right-hand-side evaluations.
/// * no events.
/// * not autonomous: `∂f/∂t` is formed by one forward difference in `t` each time the
///   Jacobian is formed. Return `true` from [`is_autonomous`](StiffSystem::is_autonomous)
///   to save that evaluation.
pub trait StiffSystem {
    /// Dimension of the state `y`. Must not change during an integration.
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dy` (length `dim()`).
    ///
    /// A non-finite value is allowed: the integrator treats it as "step too large" and
    /// shrinks the step, and stops with a [`IntegrationFailure`](crate::IntegrationFailure) if the
    /// accepted state itself has a non-finite derivative.
    fn rhs(&mut self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>);

    /// Writes `∂f/∂y (t, y)` into `jac` (`dim() × dim()`, arbitrary contents on entry) and
    /// returns `true`; or returns `false` (the default) to request finite differences.
    ///
    /// `f_y = f(t, y)` is passed so a finite-difference or partially analytic
    /// implementation need not re-evaluate it.
    ///
    /// With a W-method ([`Method::Ros34pw2`](crate::Method::Ros34pw2)) the matrix may be
    /// approximate (e.g. only the stiff contact terms `J_cᵀ (∂F/∂v_c) J_c` mapped through
    /// `M⁻¹`): order is kept, only the step size may suffer. With a classical Rosenbrock
    /// method ([`Method::Rodas4`](crate::Method::Rodas4)) it must be exact, or the order drops.
    fn jacobian(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        f_y: &DVector<f64>,
        jac: &mut DMatrix<f64>,
    ) -> bool {
        let _ = (t, y, f_y, jac);
        false
    }

    /// Writes `∂f/∂t (t, y)` into `ft` (length `dim()`) and returns `true`; or returns
    /// `false` (the default) to have it formed by one forward difference in `t`. Called
    /// right after [`jacobian`](StiffSystem::jacobian) at the same `(t, y)`, and only for a
    /// system that is not [autonomous](StiffSystem::is_autonomous).
    fn time_derivative(
        &mut self,
        t: f64,
        y: &DVector<f64>,
        f_y: &DVector<f64>,
        ft: &mut DVector<f64>,
    ) -> bool {
        let _ = (t, y, f_y, ft);
        false
    }

    /// Factorizes `c·I − jac` (`jac` as formed at the last Jacobian) with a solver that
    /// knows the system's structure, returning `Some(true)`, or `Some(false)` if the
    /// matrix is singular; `None` (the default) has the integrator use its dense LU.
    /// A mechanical system whose first rows are the kinematics `dq/dt = K(q) v` can
    /// eliminate them and factorize a matrix of the velocity dimension only.
    fn factor_shifted(&mut self, c: f64, jac: &DMatrix<f64>) -> Option<bool> {
        let _ = (c, jac);
        None
    }

    /// Solves `(c·I − jac) x = b` in place with the factors of the last
    /// [`factor_shifted`](StiffSystem::factor_shifted) that returned `Some(true)`;
    /// `false` if the result is not finite. Only called after such a factorization.
    fn solve_shifted(&mut self, b: &mut DVector<f64>) -> bool {
        let _ = b;
        false
    }

    /// Factorizes `c·I − jac` for a complex shift `c` (Radau5's complex-conjugate block)
    /// with the system's own solver, like [`factor_shifted`](StiffSystem::factor_shifted);
    /// `None` (the default) has the integrator use its dense complex LU. Its factors are
    /// kept apart from the real ones: Radau5 uses both in every Newton iteration.
    fn factor_shifted_complex(&mut self, c: Complex<f64>, jac: &DMatrix<f64>) -> Option<bool> {
        let _ = (c, jac);
        None
    }

    /// Solves `(c·I − jac) x = b` in place for the last
    /// [`factor_shifted_complex`](StiffSystem::factor_shifted_complex) that returned
    /// `Some(true)`; `false` if the result is not finite.
    fn solve_shifted_complex(&mut self, b: &mut [Complex<f64>]) -> bool {
        let _ = b;
        false
    }

    /// `true` if `f` does not depend on `t` explicitly (skips the `∂f/∂t` difference).
    fn is_autonomous(&self) -> bool {
        false
    }

    /// Number of event functions (default 0).
    fn n_events(&self) -> usize {
        0
    }

    /// Writes the event functions `g_i(t, y)` into `out` (length `n_events()`).
    /// An event is a sign change of `g_i` between step ends (see [`Crossing`]); it is
    /// located on the dense output, so `g_i` should be continuous in `t` and `y`.
    fn events(&mut self, t: f64, y: &DVector<f64>, out: &mut [f64]) {
        let _ = (t, y, out);
    }

    /// Which crossings of event `index` count (default [`Crossing::Both`]).
    fn event_direction(&self, index: usize) -> Crossing {
        let _ = index;
        Crossing::Both
    }
}

/// Forward-difference Jacobian of `system` at `(t, y)`, given `f_y = f(t, y)`.
///
/// Column `j` uses the increment `δ_j = sqrt(ε)·max(|y_j|, scale)`, rounded so that
/// `y_j + δ_j` is exactly representable (removes one source of rounding error).
/// Costs `dim` evaluations of the right-hand side. This is what the integrator uses
/// when [`StiffSystem::jacobian`] returns `false`; it is public so an implementation can
/// combine it with analytic blocks.
pub fn finite_difference_jacobian<S: StiffSystem + ?Sized>(
    system: &mut S,
    t: f64,
    y: &DVector<f64>,
    f_y: &DVector<f64>,
    scale: f64,
    jac: &mut DMatrix<f64>,
) {
    let n = y.len();
    let mut y_pert = y.clone();
    let mut f_pert = DVector::zeros(n);
    fd_jacobian_into(system, t, &mut y_pert, f_y, scale, jac, &mut f_pert);
}

/// Workspace version: `y_pert` must hold `y` on entry and holds it again on exit.
pub(crate) fn fd_jacobian_into<S: StiffSystem + ?Sized>(
    system: &mut S,
    t: f64,
    y_pert: &mut DVector<f64>,
    f_y: &DVector<f64>,
    scale: f64,
    jac: &mut DMatrix<f64>,
    f_pert: &mut DVector<f64>,
) {
    let n = y_pert.len();
    let sqrt_eps = f64::EPSILON.sqrt();
    for j in 0..n {
        let yj = y_pert[j];
        let mut delta = sqrt_eps * yj.abs().max(scale);
        // Exactly representable increment: (y + δ) − y.
        delta = (yj + delta) - yj;
        if delta == 0.0 {
            delta = sqrt_eps;
        }
        y_pert[j] = yj + delta;
        system.rhs(t, y_pert, f_pert);
        y_pert[j] = yj;
        let inv = 1.0 / delta;
        for i in 0..n {
            jac[(i, j)] = (f_pert[i] - f_y[i]) * inv;
        }
    }
}
