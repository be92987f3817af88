//! Scalars that models are written over: `f64` for simulation, [`Dual`] for exact derivatives.
//!
//! A model writes its flow, guard and reset once, generic over [`Real`]. The hybrid layer
//! evaluates them with `f64` to simulate and with forward-mode dual numbers to get Jacobians
//! that are exact to round-off (no finite-difference step to choose).

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real scalar: `f64` or a dual number carrying `K` directional derivatives.
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (zero derivative).
    fn cst(v: f64) -> Self;
    /// The value part.
    fn re(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine together (one argument reduction).
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Square root (derivative undefined at 0).
    fn sqrt(self) -> Self;
    /// Two-argument arctangent `atan2(self, x)`.
    fn atan2(self, x: Self) -> Self;
    /// Arcsine.
    fn asin(self) -> Self;
    /// Exponential.
    fn exp(self) -> Self;
    /// `self * self`.
    fn sq(self) -> Self {
        self * self
    }
}

impl Real for f64 {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin(self) -> Self {
        libm::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        libm::cos(self)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        libm::sincos(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn asin(self) -> Self {
        f64::asin(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        libm::exp(self)
    }
}

/// Forward-mode dual number `re + sum_k du[k] eps_k` with `eps_j eps_k = 0`.
///
/// Seeding `du = e_k` on the k-th input makes `du` of any result its gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const K: usize> {
    /// Value.
    pub re: f64,
    /// Partial derivatives with respect to the K seeded inputs.
    pub du: [f64; K],
}

impl<const K: usize> Dual<K> {
    /// The k-th seeded variable with value `re`.
    #[inline(always)]
    pub fn var(re: f64, k: usize) -> Self {
        let mut du = [0.0; K];
        du[k] = 1.0;
        Dual { re, du }
    }
    /// Applies the chain rule for a scalar function with value `f` and derivative `df`.
    #[inline(always)]
    fn chain(self, f: f64, df: f64) -> Self {
        let mut du = self.du;
        for d in du.iter_mut() {
            *d *= df;
        }
        Dual { re: f, du }
    }
}

/// Seeds an array as the K = N independent variables.
pub fn seed<const N: usize>(x: &[f64; N]) -> [Dual<N>; N] {
    std::array::from_fn(|i| Dual::var(x[i], i))
}

/// Lifts an array of values to constants of a dual type.
pub fn lift<T: Real, const N: usize>(x: &[f64; N]) -> [T; N] {
    std::array::from_fn(|i| T::cst(x[i]))
}

impl<const K: usize> Add for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let mut du = self.du;
        for (d, e) in du.iter_mut().zip(o.du.iter()) {
            *d += e;
        }
        Dual {
            re: self.re + o.re,
            du,
        }
    }
}
impl<const K: usize> Sub for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let mut du = self.du;
        for (d, e) in du.iter_mut().zip(o.du.iter()) {
            *d -= e;
        }
        Dual {
            re: self.re - o.re,
            du,
        }
    }
}
impl<const K: usize> Mul for Dual<K> {
    type Output = Self;
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // the product rule adds
    fn mul(self, o: Self) -> Self {
        let du = std::array::from_fn(|k| self.du[k] * o.re + self.re * o.du[k]);
        Dual {
            re: self.re * o.re,
            du,
        }
    }
}
impl<const K: usize> Div for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let inv = 1.0 / o.re;
        let q = self.re * inv;
        let du = std::array::from_fn(|k| (self.du[k] - q * o.du[k]) * inv);
        Dual { re: q, du }
    }
}
impl<const K: usize> Neg for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.chain(-self.re, -1.0)
    }
}
impl<const K: usize> Add<f64> for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        Dual {
            re: self.re + o,
            du: self.du,
        }
    }
}
impl<const K: usize> Sub<f64> for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: f64) -> Self {
        Dual {
            re: self.re - o,
            du: self.du,
        }
    }
}
impl<const K: usize> Mul<f64> for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        self.chain(self.re * o, o)
    }
}
impl<const K: usize> Div<f64> for Dual<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        self.chain(self.re / o, 1.0 / o)
    }
}

impl<const K: usize> Real for Dual<K> {
    #[inline(always)]
    fn cst(v: f64) -> Self {
        Dual {
            re: v,
            du: [0.0; K],
        }
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self.re
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let (s, c) = libm::sincos(self.re);
        self.chain(s, c)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let (s, c) = libm::sincos(self.re);
        self.chain(c, -s)
    }
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (s, c) = libm::sincos(self.re);
        (self.chain(s, c), self.chain(c, -s))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, 0.5 / r)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        // d atan2(y, x) = (x dy - y dx) / (x^2 + y^2)
        let r2 = self.re * self.re + x.re * x.re;
        let du = std::array::from_fn(|k| (x.re * self.du[k] - self.re * x.du[k]) / r2);
        Dual {
            re: self.re.atan2(x.re),
            du,
        }
    }
    #[inline(always)]
    fn asin(self) -> Self {
        self.chain(self.re.asin(), 1.0 / (1.0 - self.re * self.re).sqrt())
    }
    #[inline(always)]
    fn exp(self) -> Self {
        let e = libm::exp(self.re);
        self.chain(e, e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f<T: Real>(x: T, y: T) -> T {
        (x.sin() * y + (x / y).cos()).sqrt() + y.atan2(x) + (x * 0.3).asin() * 2.0 - y
            + (x * y).exp()
    }

    /// Dual derivatives agree with central differences of the same function.
    #[test]
    fn dual_gradient_matches_central_differences() {
        let (x, y) = (0.7, 1.3);
        let d = f(Dual::<2>::var(x, 0), Dual::<2>::var(y, 1));
        let h = 1e-6;
        let fx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
        let fy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
        assert!((d.re - f(x, y)).abs() < 1e-15);
        assert!((d.du[0] - fx).abs() < 1e-9, "{} vs {}", d.du[0], fx);
        assert!((d.du[1] - fy).abs() < 1e-9, "{} vs {}", d.du[1], fy);
    }
}
