//! The discrete-time LQR: the algebraic Riccati equation, and its periodic counterpart.
//!
//! For `x' = A x + B u` and the cost `sum x'Q x + u'R u` (`Q` symmetric positive
//! semi-definite, `R` symmetric positive definite), the optimal feedback is `u = -K x` with
//! `K = (R + B'P B)^-1 B'P A` and `P` the stabilising solution of
//! `P = Q + A'P A - A'P B (R + B'P B)^-1 B'P A`.

use nalgebra::DMatrix;

/// Why a Riccati equation was not solved.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RiccatiError {
    /// A matrix that must be inverted is singular.
    #[error("Riccati: {0} is singular")]
    Singular(&'static str),
    /// The iteration did not converge (or diverged to non-finite values): the pair (A, B)
    /// is not stabilisable with this cost.
    #[error("Riccati: the iteration did not converge (not stabilisable with these weights)")]
    NotConverged,
    /// The matrices do not fit together.
    #[error("Riccati: {0}")]
    Shape(String),
}

fn check_shapes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(), RiccatiError> {
    let (n, m) = (a.nrows(), b.ncols());
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(RiccatiError::Shape(format!(
            "A {:?}, B {:?}, Q {:?}, R {:?}; accepted: A n x n, B n x m, Q n x n, R m x m",
            a.shape(),
            b.shape(),
            q.shape(),
            r.shape()
        )));
    }
    Ok(())
}

/// The discrete LQR gain `K` (m x n) of `(A, B, Q, R)`, with `P` from the
/// structure-preserving doubling algorithm (Chu et al. 2004): quadratic convergence, and no
/// inverse of `A`, which is singular when a symmetry is quotiented out of a step map.
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<DMatrix<f64>, RiccatiError> {
    check_shapes(a, b, q, r)?;
    let n = a.nrows();
    let r_inv = r
        .clone()
        .try_inverse()
        .ok_or(RiccatiError::Singular("the input weight R"))?;
    let mut ak = a.clone();
    let mut gk = b * &r_inv * b.transpose();
    let mut hk = q.clone();
    let eye = DMatrix::<f64>::identity(n, n);
    for _ in 0..60 {
        let w = (&eye + &gk * &hk)
            .try_inverse()
            .ok_or(RiccatiError::Singular("a doubling step's I + G H"))?;
        let a_next = &ak * &w * &ak;
        let g_next = &gk + &ak * &w * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &w * &ak;
        // An unstabilisable pair makes H overflow: inf - inf would pass the test below.
        if !h_next.iter().all(|v| v.is_finite()) {
            break;
        }
        let change = (&h_next - &hk).amax() / h_next.amax().max(1e-300);
        ak = a_next;
        gk = g_next;
        hk = h_next;
        if change < 1e-13 {
            let p = (&hk + hk.transpose()) * 0.5;
            let s = r + b.transpose() * &p * b;
            let k =
                s.try_inverse().ok_or(RiccatiError::Singular("R + B'PB"))? * b.transpose() * &p * a;
            return Ok(k);
        }
    }
    Err(RiccatiError::NotConverged)
}

/// The gains of a periodic LQR and the closed loop over one period.
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicLqr {
    /// `K_k` (m x n) for `u_k = -K_k x_k`, one per map.
    pub gains: Vec<DMatrix<f64>>,
    /// `prod (A_k - B_k K_k)` over one period, the first map rightmost.
    pub closed_loop: DMatrix<f64>,
}

/// The periodic LQR of `x_{k+1} = A_k x_k + B_k u_k` (indices mod n) with one cost
/// `(Q, R)` at every stage, by cyclic backward Riccati sweeps
/// `P <- Q + A_j'P (A_j - B_j K_j)`, `K_j = (R + B_j'P B_j)^-1 B_j'P A_j` until `P` repeats
/// over a period to a relative 1e-12 (at most 20 000 periods).
pub fn periodic_dare(
    a: &[DMatrix<f64>],
    b: &[DMatrix<f64>],
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<PeriodicLqr, RiccatiError> {
    if a.is_empty() || a.len() != b.len() {
        return Err(RiccatiError::Shape(format!(
            "{} A and {} B matrices; accepted: as many of each, at least one",
            a.len(),
            b.len()
        )));
    }
    for (aj, bj) in a.iter().zip(b) {
        check_shapes(aj, bj, q, r)?;
    }
    let n = a.len();
    let dim = a[0].nrows();
    let mut p = q.clone();
    let mut k: Vec<DMatrix<f64>> = vec![DMatrix::zeros(b[0].ncols(), dim); n];
    let mut converged = false;
    for _ in 0..20_000 {
        let p0 = p.clone();
        for j in (0..n).rev() {
            let s = r + b[j].transpose() * &p * &b[j];
            let s_inv = s.try_inverse().ok_or(RiccatiError::Singular("R + B'PB"))?;
            k[j] = s_inv * b[j].transpose() * &p * &a[j];
            let next = q + a[j].transpose() * &p * (&a[j] - &b[j] * &k[j]);
            p = (&next + next.transpose()) * 0.5;
        }
        if !p.iter().all(|v| v.is_finite()) {
            break;
        }
        if (&p - &p0).amax() <= 1e-12 * p.amax() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(RiccatiError::NotConverged);
    }
    let mut closed = DMatrix::identity(dim, dim);
    for j in 0..n {
        closed = (&a[j] - &b[j] * &k[j]) * closed;
    }
    Ok(PeriodicLqr {
        gains: k,
        closed_loop: closed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `Q + A'PA - A'PB (R + B'PB)^-1 B'PA - P` for the `P` behind `K`, recovered by value
    /// iteration of the closed loop (an independent method): its norm.
    fn riccati_residual(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        k: &DMatrix<f64>,
    ) -> f64 {
        // P = sum (A-BK)'^j (Q + K'RK) (A-BK)^j, the cost of the closed loop.
        let acl = a - b * k;
        let stage = q + k.transpose() * r * k;
        let mut p = stage.clone();
        for _ in 0..2000 {
            p = &stage + acl.transpose() * &p * &acl;
        }
        let s = r + b.transpose() * &p * b;
        let res = q + a.transpose() * &p * a
            - a.transpose() * &p * b * s.try_inverse().unwrap() * b.transpose() * &p * a
            - &p;
        res.norm() / p.norm()
    }

    #[test]
    fn scalar_dare_matches_its_closed_form() {
        // x' = a x + u, q = r = 1: p = q + a^2 p - a^2 p^2 / (r + p) is the quadratic
        // p^2 - a^2 p - 1 = 0, and k = a p / (1 + p).
        let a: f64 = 1.7;
        let p = (a * a + (a.powi(4) + 4.0).sqrt()) / 2.0;
        let k_exact = p * a / (1.0 + p);
        let m = |v: f64| DMatrix::from_element(1, 1, v);
        let k = dare(&m(a), &m(1.0), &m(1.0), &m(1.0)).unwrap();
        assert!(
            (k[(0, 0)] - k_exact).abs() < 1e-13,
            "{} vs {k_exact}",
            k[(0, 0)]
        );
    }

    #[test]
    fn dare_solves_the_riccati_equation_with_a_singular_a() {
        // An unstable 3-state, 1-input chain whose A has a zero column (a quotiented symmetry).
        let a = DMatrix::from_row_slice(3, 3, &[1.2, 0.3, 0.0, 0.0, 0.9, 0.0, 0.5, -0.4, 0.0]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 1.0, 0.2]);
        let q = DMatrix::identity(3, 3);
        let r = DMatrix::from_element(1, 1, 0.5);
        let k = dare(&a, &b, &q, &r).unwrap();
        assert!(riccati_residual(&a, &b, &q, &r, &k) < 1e-10);
        let rho = crate::spectral_radius(&crate::sorted_eigenvalues(&(&a - &b * &k)));
        assert!(rho < 1.0, "{rho}");
    }

    #[test]
    fn periodic_dare_of_one_map_is_the_dare_and_of_two_stabilises_the_product() {
        let a = DMatrix::from_row_slice(2, 2, &[1.1, 0.4, -0.2, 0.95]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::from_element(1, 1, 1.0);
        let k = dare(&a, &b, &q, &r).unwrap();
        let p1 = periodic_dare(std::slice::from_ref(&a), std::slice::from_ref(&b), &q, &r).unwrap();
        assert!((&p1.gains[0] - &k).amax() < 1e-10);
        let a2 = DMatrix::from_row_slice(2, 2, &[0.9, -0.5, 0.6, 1.3]);
        let p2 = periodic_dare(&[a.clone(), a2.clone()], &[b.clone(), b.clone()], &q, &r).unwrap();
        let manual = (&a2 - &b * &p2.gains[1]) * (&a - &b * &p2.gains[0]);
        assert!((&manual - &p2.closed_loop).amax() < 1e-14);
        let rho = crate::spectral_radius(&crate::sorted_eigenvalues(&p2.closed_loop));
        assert!(rho < 1.0, "{rho}");
    }

    #[test]
    fn bad_shapes_and_an_unstabilisable_pair_are_errors() {
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 0.5]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]); // the unstable mode is not reached
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::from_element(1, 1, 1.0);
        assert_eq!(dare(&a, &b, &q, &r), Err(RiccatiError::NotConverged));
        assert!(matches!(
            dare(&a, &b, &DMatrix::identity(3, 3), &r),
            Err(RiccatiError::Shape(_))
        ));
        assert!(matches!(
            periodic_dare(std::slice::from_ref(&a), &[], &q, &r),
            Err(RiccatiError::Shape(_))
        ));
    }
}
