//! numpy <-> nalgebra conversion: `(N, 3)` float64 arrays in and out.
//!
//! Input arrays may be any dtype numpy can cast safely to float64 (float32,
//! integers) and need not be contiguous; anything else, a wrong shape, or a
//! non-finite value raises `InvalidInputError` naming the argument.

use nalgebra::{Point3, Vector3};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::invalid;

/// Converts an array-like to a 2-D numpy array of `dtype` (safe casts only, so
/// e.g. floats are never truncated to integers); raises `InvalidInputError`
/// naming `what` otherwise.
pub(crate) fn cast_2d<'py, T: numpy::Element>(
    obj: &Bound<'py, PyAny>,
    dtype: &str,
    what: &str,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let py = obj.py();
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", dtype)?;
    kwargs.set_item("casting", "safe")?;
    let converted = py
        .import("numpy")?
        .getattr("asarray")?
        .call1((obj,))
        .and_then(|a| a.call_method("astype", (), Some(&kwargs)))
        .map_err(|e| invalid(format!("{what}: cannot be read as a {dtype} array ({})", e.value(py))))?;
    converted.cast_into::<PyArray2<T>>().map_err(|e| {
        invalid(format!("{what}: expected a 2-D array, got shape {}", shape_of(&e.into_inner())))
    })
}

/// Reads an `(N, 3)` array-like into rows of three finite floats.
pub(crate) fn rows3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; 3]>> {
    let array = cast_2d::<f64>(obj, "float64", what)?;
    let shape = array.shape();
    if shape[1] != 3 {
        return Err(invalid(format!("{what}: expected shape (N, 3), got ({}, {})", shape[0], shape[1])));
    }
    let view = array.readonly();
    let view = view.as_array();
    let mut rows = Vec::with_capacity(shape[0]);
    for (i, row) in view.rows().into_iter().enumerate() {
        let r = [row[0], row[1], row[2]];
        if !r.iter().all(|v| v.is_finite()) {
            return Err(invalid(format!("{what}: row {i} has a non-finite value {r:?}")));
        }
        rows.push(r);
    }
    Ok(rows)
}

fn shape_of(obj: &Bound<'_, PyAny>) -> String {
    obj.getattr("shape").and_then(|s| s.str()).map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

/// An `(N, 3)` array-like as points.
pub(crate) fn points_from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Point3<f64>>> {
    Ok(rows3(obj, what)?.into_iter().map(Point3::from).collect())
}

/// An `(N, 3)` array-like as vectors.
pub(crate) fn vectors_from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Vector3<f64>>> {
    Ok(rows3(obj, what)?.into_iter().map(Vector3::from).collect())
}

/// Rows of three as a new `(N, 3)` float64 array.
pub(crate) fn array_from_rows<'py>(
    py: Python<'py>,
    rows: impl ExactSizeIterator<Item = [f64; 3]>,
) -> Bound<'py, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.flat_map(|r| r.into_iter()).collect();
    let array =
        numpy::ndarray::Array2::from_shape_vec((n, 3), flat).expect("length is 3 * n by construction");
    PyArray2::from_owned_array(py, array)
}

/// Points as an `(N, 3)` array.
pub(crate) fn points_to_py<'py>(py: Python<'py>, points: &[Point3<f64>]) -> Bound<'py, PyArray2<f64>> {
    array_from_rows(py, points.iter().map(|p| [p.x, p.y, p.z]))
}

/// Vectors as an `(N, 3)` array.
pub(crate) fn vectors_to_py<'py>(py: Python<'py>, vectors: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    array_from_rows(py, vectors.iter().map(|v| [v.x, v.y, v.z]))
}
