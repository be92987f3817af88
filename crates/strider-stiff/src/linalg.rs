//! Dense LU factorization with partial pivoting on a flat column-major buffer, for the
//! stage systems `(c I − J) u = b` with a real shift (Rosenbrock methods, the real block of
//! Radau IIA) or a complex one (the complex-conjugate block of Radau IIA).
//!
//! nalgebra's generic `LU` allocates its matrix on every factorization and its solves go
//! through generic triangular kernels; for the 10–50-dimensional systems of mechanical
//! contact models these dominated the step cost, so the driver keeps one buffer and
//! factorizes in place.

use nalgebra::{ComplexField, DMatrix};

/// LU factors `P A = L U` of an `n × n` matrix (unit-diagonal `L` below, `U` on and above
/// the diagonal), reused across factorizations. `T` is `f64` or `Complex<f64>`.
#[derive(Clone, Debug)]
pub(crate) struct DenseLu<T> {
    n: usize,
    /// Column-major factors.
    a: Vec<T>,
    /// Row swapped with row `k` at elimination step `k`.
    piv: Vec<usize>,
}

impl<T: ComplexField<RealField = f64> + Copy> DenseLu<T> {
    /// Buffers for dimension `n`.
    pub(crate) fn new(n: usize) -> Self {
        DenseLu {
            n,
            a: vec![T::zero(); n * n],
            piv: vec![0; n],
        }
    }

    /// Factorizes `diag·I − jac`; `false` if a pivot is zero or not finite (singular).
    pub(crate) fn factor_shifted(&mut self, jac: &DMatrix<f64>, diag: T) -> bool {
        let n = self.n;
        let src = jac.as_slice();
        for (d, s) in self.a.iter_mut().zip(src) {
            *d = T::from_real(-*s);
        }
        for i in 0..n {
            self.a[i * n + i] += diag;
        }
        let a = &mut self.a;
        for k in 0..n {
            // Pivot: largest |re| + |im| in column k at or below the diagonal (LAPACK's
            // choice for complex pivoting; plain |x| for real).
            let col = &a[k * n..(k + 1) * n];
            let mut p = k;
            let mut best = col[k].norm1();
            for (i, x) in col.iter().enumerate().skip(k + 1) {
                if x.norm1() > best {
                    best = x.norm1();
                    p = i;
                }
            }
            if !(best > 0.0 && best.is_finite()) {
                return false;
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(j * n + k, j * n + p);
                }
            }
            let inv = T::one() / a[k * n + k];
            for x in a[k * n + k + 1..(k + 1) * n].iter_mut() {
                *x *= inv;
            }
            // Right-looking update of the trailing columns, one contiguous column at a time.
            let (left, right) = a.split_at_mut((k + 1) * n);
            let lk = &left[k * n + k + 1..(k + 1) * n];
            for j in 0..n - k - 1 {
                let cj = &mut right[j * n..(j + 1) * n];
                let akj = cj[k];
                if akj != T::zero() {
                    for (x, l) in cj[k + 1..].iter_mut().zip(lk) {
                        *x -= *l * akj;
                    }
                }
            }
        }
        true
    }

    /// Solves in place with the factors; `false` if the result is not finite.
    pub(crate) fn solve_mut(&self, x: &mut [T]) -> bool {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            x.swap(k, self.piv[k]);
        }
        for k in 0..n {
            let xk = x[k];
            if xk != T::zero() {
                for (xi, l) in x[k + 1..].iter_mut().zip(&a[k * n + k + 1..(k + 1) * n]) {
                    *xi -= *l * xk;
                }
            }
        }
        for k in (0..n).rev() {
            x[k] /= a[k * n + k];
            let xk = x[k];
            if xk != T::zero() {
                for (xi, u) in x[..k].iter_mut().zip(&a[k * n..k * n + k]) {
                    *xi -= *u * xk;
                }
            }
        }
        x.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Complex, DVector};

    fn test_matrix(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| {
            (((i * 13 + j * 7) % 11) as f64 - 5.0) * if i == j { 0.0 } else { 1.0 }
        })
    }

    #[test]
    fn solves_a_pivoting_system_like_nalgebra() {
        let n = 7;
        let jac = test_matrix(n);
        let diag = 0.5;
        let mut lu = DenseLu::<f64>::new(n);
        assert!(lu.factor_shifted(&jac, diag));
        let b = DVector::from_fn(n, |i, _| i as f64 - 2.5);
        let mut x = b.clone();
        assert!(lu.solve_mut(x.as_mut_slice()));
        let m = DMatrix::identity(n, n) * diag - &jac;
        assert!((&m * &x - &b).amax() < 1e-12);
        let reference = m.lu().solve(&b).unwrap();
        assert!((x - reference).amax() < 1e-12);
    }

    #[test]
    fn solves_a_complex_shift_like_nalgebra() {
        let n = 7;
        let jac = test_matrix(n);
        let diag = Complex::new(0.5, -1.25);
        let mut lu = DenseLu::<Complex<f64>>::new(n);
        assert!(lu.factor_shifted(&jac, diag));
        let b: Vec<Complex<f64>> = (0..n)
            .map(|i| Complex::new(i as f64 - 2.5, 1.0 / (1.0 + i as f64)))
            .collect();
        let mut x = b.clone();
        assert!(lu.solve_mut(&mut x));
        let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
            (if i == j { diag } else { Complex::new(0.0, 0.0) }) - Complex::new(jac[(i, j)], 0.0)
        });
        let xv = nalgebra::DVector::from_vec(x);
        let bv = nalgebra::DVector::from_vec(b);
        assert!((&m * &xv - &bv).iter().all(|r| r.norm() < 1e-12));
    }

    #[test]
    fn reports_singular() {
        // 0·I − 0 is singular at the first pivot; a rank-one matrix at the second.
        let mut lu = DenseLu::<f64>::new(3);
        assert!(!lu.factor_shifted(&DMatrix::zeros(3, 3), 0.0));
        let ones = DMatrix::from_element(3, 3, -1.0);
        assert!(!lu.factor_shifted(&ones, 0.0));
    }
}
