//! `dexplan.PointCloud` and `dexplan.Mesh`: numpy faces of the geometry types.

use dexplan_geometry::{Mesh, PointCloud};
use numpy::{PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{cast_2d, points_from_py, points_to_py, vectors_from_py, vectors_to_py};
use crate::errors::{geometry_err, invalid};

/// A point cloud: `points` (N, 3) float64 in metres and optional unit `normals` (N, 3).
///
/// Arrays are copied in and out; the object is immutable.
#[pyclass(name = "PointCloud", module = "dexplan", frozen)]
#[derive(Clone)]
pub(crate) struct PyPointCloud {
    pub(crate) inner: PointCloud,
}

#[pymethods]
impl PyPointCloud {
    /// Builds a cloud from `points` (N, 3) and optional `normals` (N, 3); normals are normalised.
    #[new]
    #[pyo3(signature = (points, normals=None))]
    fn new(points: &Bound<'_, PyAny>, normals: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let pts = points_from_py(points, "points")?;
        let inner = match normals {
            Some(n) if !n.is_none() => PointCloud::with_normals(pts, vectors_from_py(n, "normals")?),
            _ => PointCloud::new(pts),
        }
        .map_err(geometry_err)?;
        Ok(Self { inner })
    }

    /// Positions, shape (N, 3).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_py(py, self.inner.points())
    }

    /// Unit normals, shape (N, 3), or None.
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.inner.normals().map(|n| vectors_to_py(py, n))
    }

    /// Whether the cloud carries normals.
    #[getter]
    fn has_normals(&self) -> bool {
        self.inner.has_normals()
    }

    /// Axis-aligned bounds as a (2, 3) array [min, max].
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let b = self.inner.aabb().ok_or_else(|| invalid("bounds of an empty cloud"))?;
        Ok(points_to_py(py, &[b.min, b.max]))
    }

    /// A new cloud moved by the 4x4 homogeneous rigid transform `matrix`.
    fn transformed(&self, matrix: &Bound<'_, PyAny>) -> PyResult<Self> {
        let iso = crate::pose::isometry_from_py(matrix, "matrix")?;
        Ok(Self { inner: self.inner.transformed(&iso) })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "PointCloud(n={}, normals={})",
            self.inner.len(),
            if self.inner.has_normals() { "True" } else { "False" }
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.points(py), me.normals(py)).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }
}

/// A triangle mesh: `vertices` (V, 3) float64 and `triangles` (T, 3) int64 (counter-clockwise from outside).
#[pyclass(name = "Mesh", module = "dexplan", frozen)]
#[derive(Clone)]
pub(crate) struct PyMesh {
    pub(crate) inner: Mesh,
}

#[pymethods]
impl PyMesh {
    /// Builds a mesh; triangle indices must refer to existing vertices.
    #[new]
    fn new(vertices: &Bound<'_, PyAny>, triangles: &Bound<'_, PyAny>) -> PyResult<Self> {
        let vertices = points_from_py(vertices, "vertices")?;
        let triangles = triangles_from_py(triangles)?;
        Ok(Self { inner: Mesh::new(vertices, triangles).map_err(geometry_err)? })
    }

    /// Vertex positions, shape (V, 3).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_to_py(py, self.inner.vertices())
    }

    /// Triangles as vertex indices, shape (T, 3), int64.
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let flat: Vec<i64> = self.inner.triangles().iter().flat_map(|t| t.map(i64::from)).collect();
        let array = numpy::ndarray::Array2::from_shape_vec((self.inner.num_triangles(), 3), flat)
            .expect("length is 3 * T by construction");
        PyArray2::from_owned_array(py, array)
    }

    /// Total surface area in m^2.
    #[getter]
    fn area(&self) -> f64 {
        self.inner.surface_area()
    }

    /// Enclosed volume in m^3 (meaningful for closed meshes).
    #[getter]
    fn volume(&self) -> f64 {
        self.inner.signed_volume()
    }

    /// Samples `n` points uniformly by area with face normals; deterministic for `seed`.
    #[pyo3(signature = (n, seed=0))]
    fn sample(&self, py: Python<'_>, n: usize, seed: u64) -> PyResult<PyPointCloud> {
        let mesh = &self.inner;
        let cloud = py.detach(|| mesh.sample_surface(n, seed)).map_err(geometry_err)?;
        Ok(PyPointCloud { inner: cloud })
    }

    fn __repr__(&self) -> String {
        format!("Mesh(vertices={}, triangles={})", self.inner.num_vertices(), self.inner.num_triangles())
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.vertices(py), me.triangles(py)).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args))
    }
}

fn triangles_from_py(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    let array = cast_2d::<i64>(obj, "int64", "triangles")?;
    if array.shape()[1] != 3 {
        return Err(invalid(format!("triangles: expected shape (T, 3), got {:?}", array.shape())));
    }
    let view = array.readonly();
    view.as_array()
        .rows()
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            let idx =
                |v: i64| u32::try_from(v).map_err(|_| invalid(format!("triangles: row {i} has index {v}")));
            Ok([idx(r[0])?, idx(r[1])?, idx(r[2])?])
        })
        .collect()
}
