//! NumPy in and out: fixed-size vectors with a clear error, matrices, complex eigenvalues.

use nalgebra::SMatrix;
use numpy::{Complex64, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::errors::invalid;

/// Reads a vector of any length from a NumPy array (no copy of the buffer when it is a
/// contiguous float64 array) or any sequence of numbers.
pub fn vector(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        if let Ok(s) = a.as_slice() {
            return Ok(s.to_vec());
        }
        return Ok(a.as_array().iter().copied().collect());
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        invalid(format!(
            "{name} is not a vector of numbers; accepted: a 1-D float array or a sequence of floats"
        ))
    })
}

/// Reads exactly `N` numbers (finite or not: range checks belong to the library).
pub fn fixed<const N: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        if let Ok(s) = a.as_slice() {
            if let Ok(v) = <[f64; N]>::try_from(s) {
                return Ok(v);
            }
        }
    }
    let v = vector(name, obj)?;
    <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
        invalid(format!(
            "{name} has {} entries; accepted: exactly {N}",
            v.len()
        ))
    })
}

/// A new float64 vector.
pub fn vec1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A new float64 `R x C` array from a nalgebra matrix.
pub fn mat<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..R)
        .map(|i| (0..C).map(|j| m[(i, j)]).collect())
        .collect();
    PyArray2::from_vec2(py, &rows).expect("rows of equal length")
}

/// A new float64 array from rows of equal length.
pub fn rows<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray2::from_vec2(py, rows).map_err(|e| invalid(e.to_string()))
}

/// Complex eigenvalues `(re, im)` as a complex128 vector.
pub fn complex<'py>(py: Python<'py>, ev: &[(f64, f64)]) -> Bound<'py, PyArray1<Complex64>> {
    let v: Vec<Complex64> = ev.iter().map(|&(r, i)| Complex64::new(r, i)).collect();
    PyArray1::from_vec(py, v)
}

/// A serde value as a Python object by way of JSON (`json.loads` reads the shortest
/// round-trip form `serde_json` writes, so every float comes back bit for bit).
pub fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| crate::errors::failure(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (dict, list, numbers) as a serde value, by way of JSON.
pub fn from_py<T: serde::de::DeserializeOwned>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<T> {
    let py = obj.py();
    let text: String = py
        .import("json")?
        .call_method1("dumps", (obj,))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| invalid(format!("{name}: {e}")))
}
