//! Vector-space operations the integrator needs, for plain states and for states carrying
//! their sensitivity matrix (variational equations).

/// A state the explicit Runge–Kutta integrator can advance.
pub trait OdeState: Copy {
    /// The zero element.
    fn zero() -> Self;
    /// `self += a * other`.
    fn add_scaled(&mut self, a: f64, other: &Self);
    /// Sum over components of `(err_i / (atol + rtol * max(|y0_i|, |y1_i|)))^2`.
    fn err_sq_sum(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64;
    /// The sums of [`Self::err_sq_sum`] for two error estimates on the same scale (one
    /// scale computation, reciprocal multiplies).
    fn err_sq_sums(e1: &Self, e2: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, f64) {
        (
            Self::err_sq_sum(e1, y0, y1, atol, rtol),
            Self::err_sq_sum(e2, y0, y1, atol, rtol),
        )
    }
    /// Number of scalar components (for the RMS error norm).
    fn dim() -> usize;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
}

impl<const N: usize> OdeState for [f64; N] {
    #[inline(always)]
    fn zero() -> Self {
        [0.0; N]
    }
    #[inline(always)]
    fn add_scaled(&mut self, a: f64, other: &Self) {
        for i in 0..N {
            self[i] += a * other[i];
        }
    }
    #[inline(always)]
    fn err_sq_sum(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
            let e = err[i] / sc;
            s += e * e;
        }
        s
    }
    #[inline(always)]
    fn err_sq_sums(e1: &Self, e2: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, f64) {
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in 0..N {
            let inv = 1.0 / (atol + rtol * y0[i].abs().max(y1[i].abs()));
            let (a, b) = (e1[i] * inv, e2[i] * inv);
            s1 += a * a;
            s2 += b * b;
        }
        (s1, s2)
    }
    fn dim() -> usize {
        N
    }
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

/// A state together with its sensitivity `phi[i][j] = d x_i / d x0_j` (row-major).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangent<const N: usize> {
    /// The state.
    pub x: [f64; N],
    /// The state-transition (sensitivity) matrix, row-major.
    pub phi: [[f64; N]; N],
}

impl<const N: usize> Tangent<N> {
    /// The state `x` with `phi = I`.
    pub fn identity_at(x: [f64; N]) -> Self {
        let mut phi = [[0.0; N]; N];
        for (i, row) in phi.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        Tangent { x, phi }
    }
}

impl<const N: usize> Tangent<N> {
    /// All zeros.
    pub fn zero_like() -> Self {
        <Self as OdeState>::zero()
    }
}

impl<const N: usize> OdeState for Tangent<N> {
    #[inline(always)]
    fn zero() -> Self {
        Tangent {
            x: [0.0; N],
            phi: [[0.0; N]; N],
        }
    }
    #[inline(always)]
    fn add_scaled(&mut self, a: f64, other: &Self) {
        self.x.add_scaled(a, &other.x);
        for i in 0..N {
            self.phi[i].add_scaled(a, &other.phi[i]);
        }
    }
    /// Only the state is error-controlled: the sensitivities then ride on the same steps as
    /// a plain stride, so `phi` is the exact derivative of the numerical flow map (internal
    /// differentiation) and agrees with the true one to the integration tolerance.
    #[inline(always)]
    fn err_sq_sum(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        <[f64; N]>::err_sq_sum(&err.x, &y0.x, &y1.x, atol, rtol)
    }
    #[inline(always)]
    fn err_sq_sums(e1: &Self, e2: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, f64) {
        <[f64; N]>::err_sq_sums(&e1.x, &e2.x, &y0.x, &y1.x, atol, rtol)
    }
    fn dim() -> usize {
        N
    }
    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.phi.iter().all(|r| r.is_finite())
    }
}

/// A state with its sensitivities to the initial state (`phi[i][j] = d x_i / d x0_j`) and to a
/// constant input (`psi[i][k] = d x_i / d u_k`), for flows that depend on the input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputTangent<const N: usize, const M: usize> {
    /// The state.
    pub x: [f64; N],
    /// `dx/dx0`, row-major.
    pub phi: [[f64; N]; N],
    /// `dx/du`, row-major.
    pub psi: [[f64; M]; N],
}

impl<const N: usize, const M: usize> InputTangent<N, M> {
    /// The state `x` with `phi = I`, `psi = 0`.
    pub fn identity_at(x: [f64; N]) -> Self {
        let t = Tangent::identity_at(x);
        InputTangent {
            x,
            phi: t.phi,
            psi: [[0.0; M]; N],
        }
    }
}

impl<const N: usize, const M: usize> OdeState for InputTangent<N, M> {
    #[inline(always)]
    fn zero() -> Self {
        InputTangent {
            x: [0.0; N],
            phi: [[0.0; N]; N],
            psi: [[0.0; M]; N],
        }
    }
    #[inline(always)]
    fn add_scaled(&mut self, a: f64, other: &Self) {
        self.x.add_scaled(a, &other.x);
        for i in 0..N {
            self.phi[i].add_scaled(a, &other.phi[i]);
            self.psi[i].add_scaled(a, &other.psi[i]);
        }
    }
    /// Only the state is error-controlled (as for [`Tangent`]).
    #[inline(always)]
    fn err_sq_sum(err: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        <[f64; N]>::err_sq_sum(&err.x, &y0.x, &y1.x, atol, rtol)
    }
    #[inline(always)]
    fn err_sq_sums(e1: &Self, e2: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> (f64, f64) {
        <[f64; N]>::err_sq_sums(&e1.x, &e2.x, &y0.x, &y1.x, atol, rtol)
    }
    fn dim() -> usize {
        N
    }
    fn is_finite(&self) -> bool {
        self.x.is_finite()
            && self.phi.iter().all(|r| r.is_finite())
            && self.psi.iter().all(|r| r.is_finite())
    }
}
