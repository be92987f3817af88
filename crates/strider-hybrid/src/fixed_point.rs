//! Period-one fixed points `x* = S(x*, u)` by Newton's method on `S(x) - x`, with the exact
//! Jacobian from [`crate::linearize`].
//!
//! Only the `free` components of `x` are unknowns; the others stay at their guess. Each
//! Newton step solves the (possibly over-determined) system `(A - I)[:, free] dz = -r` in
//! the least-squares sense via an SVD, so a model with a conserved quantity (a family of
//! cycles, an eigenvalue 1) is handled by fixing the family parameter and freeing the rest.

use nalgebra::{DMatrix, DVector};

use crate::model::HybridModel;
use crate::stride::{stride, Fall, StrideOptions};
use crate::variational::{linearize, Linearization, LinearizeError};

/// Newton settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NewtonOptions {
    /// Converged when `max_i |S(x)_i - x_i| <` this.
    pub tol: f64,
    /// Iteration limit.
    pub max_iter: usize,
    /// A residual below this that Newton no longer reduces (by half per iteration) is
    /// accepted: it is the integration error's floor, which components that are not free
    /// (a conserved quantity) keep whatever Newton does. Set it to `tol` to disable.
    pub floor: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        NewtonOptions {
            tol: 1e-12,
            max_iter: 40,
            floor: 1e-11,
        }
    }
}

/// A converged fixed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedPoint<const N: usize, const M: usize> {
    /// `x*`.
    pub x: [f64; N],
    /// `max |S(x*) - x*|` from a plain stride.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// Exact linearization at `x*`.
    pub linearization: Linearization<N, M>,
}

/// Why no fixed point was found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixedPointError<const N: usize, F> {
    /// A stride from an iterate did not reach an impact.
    Fell(Fall<N, F>),
    /// The impact is tangential at an iterate.
    Grazing,
    /// Newton did not reach the tolerance.
    NotConverged {
        /// Best residual reached.
        residual: f64,
        /// Iterations used.
        iterations: usize,
    },
}

impl<const N: usize, F> From<LinearizeError<N, F>> for FixedPointError<N, F> {
    fn from(e: LinearizeError<N, F>) -> Self {
        match e {
            LinearizeError::Fell(f) => FixedPointError::Fell(f),
            LinearizeError::Grazing { .. } => FixedPointError::Grazing,
        }
    }
}

fn residual<const N: usize>(x: &[f64; N], sx: &[f64; N]) -> f64 {
    x.iter()
        .zip(sx)
        .map(|(a, b)| (b - a).abs())
        .fold(0.0, f64::max)
}

/// Newton's method for `S(x, u) = x` over the `free` components of `x`, from `guess`.
pub fn fixed_point<Mo, const N: usize, const M: usize>(
    model: &Mo,
    guess: &[f64; N],
    u: &[f64; M],
    free: &[bool; N],
    opts: &StrideOptions,
    newton: &NewtonOptions,
) -> Result<FixedPoint<N, M>, FixedPointError<N, Mo::Fall>>
where
    Mo: HybridModel<N, M>,
{
    fixed_point_by(
        |x| stride(model, x, u, opts).map(|i| i.x_plus),
        |x| linearize(model, x, u, opts),
        guess,
        free,
        newton,
    )
}

/// [`fixed_point`] for any stride map given as two functions: `step(x)` (the next state or
/// the fall) and `lin(x)` (the stride with its exact Jacobians), e.g. a step made of several
/// hybrid phases.
pub fn fixed_point_by<F, const N: usize, const M: usize>(
    mut step: impl FnMut(&[f64; N]) -> Result<[f64; N], Fall<N, F>>,
    mut lin: impl FnMut(&[f64; N]) -> Result<Linearization<N, M>, LinearizeError<N, F>>,
    guess: &[f64; N],
    free: &[bool; N],
    newton: &NewtonOptions,
) -> Result<FixedPoint<N, M>, FixedPointError<N, F>> {
    let idx: Vec<usize> = (0..N).filter(|&i| free[i]).collect();
    let mut x = *guess;
    let mut best = f64::INFINITY;
    for it in 0..=newton.max_iter {
        let sx = step(&x).map_err(FixedPointError::Fell)?;
        let r = residual(&x, &sx);
        let stalled = r < newton.floor && r > 0.5 * best;
        best = best.min(r);
        if r < newton.tol || stalled {
            let linearization = lin(&x)?;
            return Ok(FixedPoint {
                x,
                residual: r,
                iterations: it,
                linearization,
            });
        }
        if it == newton.max_iter {
            break;
        }
        let l = lin(&x)?;
        let jm = DMatrix::from_fn(N, idx.len(), |i, k| {
            l.a[(i, idx[k])] - if i == idx[k] { 1.0 } else { 0.0 }
        });
        let rv = DVector::from_fn(N, |i, _| sx[i] - x[i]);
        let svd = jm.svd(true, true);
        let dz = svd
            .solve(&(-rv), 1e-12 * svd.singular_values.max())
            .map_err(|_| FixedPointError::NotConverged {
                residual: best,
                iterations: it,
            })?;
        // Damped step: halve until the stride from the new point exists and the residual drops.
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..12 {
            let mut xn = x;
            for (k, &i) in idx.iter().enumerate() {
                xn[i] += lambda * dz[k];
            }
            if let Ok(sn) = step(&xn) {
                if residual(&xn, &sn) < r || lambda < 1e-3 {
                    x = xn;
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            return Err(FixedPointError::NotConverged {
                residual: best,
                iterations: it,
            });
        }
    }
    Err(FixedPointError::NotConverged {
        residual: best,
        iterations: newton.max_iter,
    })
}
