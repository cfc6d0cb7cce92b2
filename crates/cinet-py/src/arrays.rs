//! Rust vectors as numpy arrays of the right shape, also when a side is 0.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

/// `rows` (each of `cols` numbers) as a `len(rows) x cols` float64 array.
pub fn matrix<'py>(
    py: Python<'py>,
    rows: Vec<Vec<f64>>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    let a = Array2::from_shape_vec((n, cols), flat)
        .map_err(|e| crate::errors::refused(format!("a {n} x {cols} matrix: {e}")))?;
    Ok(a.into_pyarray(py))
}

/// `v` as a float64 vector.
pub fn vector(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    v.into_pyarray(py)
}
