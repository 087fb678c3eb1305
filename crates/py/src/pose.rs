//! 4x4 homogeneous matrices <-> rigid transforms.

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::arrays::cast_2d;
use crate::errors::invalid;

/// Tolerance on the orthonormality of a given rotation block.
const ROTATION_TOLERANCE: f64 = 1e-6;

/// Reads a 4x4 rigid transform; the rotation block must be orthonormal with determinant +1.
pub(crate) fn isometry_from_py(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Isometry3<f64>> {
    let array = cast_2d::<f64>(obj, "float64", what)?;
    if array.shape() != [4, 4] {
        return Err(invalid(format!("{what}: expected a 4x4 matrix, got {:?}", array.shape())));
    }
    let view = array.readonly();
    let a = view.as_array();
    let m = Matrix4::from_fn(|r, c| a[[r, c]]);
    if !m.iter().all(|v| v.is_finite()) {
        return Err(invalid(format!("{what}: has non-finite entries")));
    }
    let r: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
    let orthonormal = (r.transpose() * r - Matrix3::identity()).abs().max() < ROTATION_TOLERANCE;
    if !orthonormal
        || r.determinant() < 0.0
        || (m.fixed_view::<1, 4>(3, 0) - nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0)).abs().max()
            > ROTATION_TOLERANCE
    {
        return Err(invalid(format!(
            "{what}: not a rigid transform (rotation must be orthonormal, det +1, last row 0 0 0 1)"
        )));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), rotation))
}

/// A rigid transform as a 4x4 homogeneous matrix.
pub(crate) fn isometry_to_py<'py>(py: Python<'py>, iso: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    let m = iso.to_homogeneous();
    let array = numpy::ndarray::Array2::from_shape_fn((4, 4), |(r, c)| m[(r, c)]);
    PyArray2::from_owned_array(py, array)
}
