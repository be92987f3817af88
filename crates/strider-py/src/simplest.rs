//! Garcia et al.'s simplest walking model (1998): the period-one gait and its stability.
//!
//! Dimensionless (l = g = 1, time in units of sqrt(l/g)); state `(theta, theta_dot, phi,
//! phi_dot)` just after heel strike, `theta` the stance leg from the slope normal, `phi`
//! the angle between the legs (see `strider_simplest`).

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use strider_hybrid::StrideOptions;

use crate::arrays::{complex, to_py, vec1};
use crate::errors;

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SimplestGait>()?;
    m.add_function(wrap_pyfunction!(simplest_cycle, m)?)?;
    Ok(())
}

/// The stable period-one gait of the simplest walker on a slope.
///
/// ``x_star`` ``(theta, theta_dot, phi, phi_dot)`` just after heel strike (rad,
/// dimensionless rates), ``step_time`` (units of sqrt(l/g)), ``eigenvalues`` of ``A``
/// (complex, by decreasing modulus; stable when all are inside the unit circle), ``A`` the
/// exact Jacobian of the stride map, ``residual``, ``iterations``. :meth:`to_dict` is
/// ``strider simplest cycle --json``.
#[pyclass(module = "strider._strider", frozen)]
pub struct SimplestGait {
    slope: f64,
    g: strider_simplest::SimplestGait,
}

#[pymethods]
impl SimplestGait {
    #[getter]
    fn slope(&self) -> f64 {
        self.slope
    }
    #[getter]
    fn x_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec1(py, &self.g.x_star)
    }
    #[getter]
    fn step_time(&self) -> f64 {
        self.g.step_time
    }
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex(py, &self.g.eigenvalues)
    }
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = self.g.a.iter().map(|r| r.to_vec()).collect();
        PyArray2::from_vec2(py, &rows).expect("4 x 4")
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.g.residual
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.g.iterations
    }
    /// As ``strider simplest cycle --slope S --json``.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.g.report(self.slope))
    }
    fn __repr__(&self) -> String {
        format!(
            "SimplestGait(slope={}, x_star={:?}, step_time={}, eigenvalues={:?})",
            self.slope, self.g.x_star, self.g.step_time, self.g.eigenvalues
        )
    }
}

/// The period-one gait of Garcia et al.'s simplest walker at ``slope`` gamma (rad, in (0,
/// 0.05)), by Newton from the stable long-period gait (or ``guess``), at the CLI's
/// tolerances (rtol 1e-12). Raises ``InvalidInput`` for a bad slope, ``NoCycle`` if Newton
/// finds no gait.
#[pyfunction]
#[pyo3(signature = (slope=0.009, guess=None))]
fn simplest_cycle(py: Python<'_>, slope: f64, guess: Option<[f64; 4]>) -> PyResult<SimplestGait> {
    let w = strider_simplest::SimplestWalker::new(slope).map_err(errors::simplest)?;
    let opts = StrideOptions::with_tolerances(1e-12, 1e-14);
    let g = py
        .detach(|| strider_simplest::find_gait(&w, guess, &opts))
        .map_err(errors::simplest)?;
    Ok(SimplestGait { slope, g })
}
