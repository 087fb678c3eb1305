//! Module-level functions over clouds and meshes: file I/O, processing,
//! clustering, procedural objects and simulated scans.

use std::path::PathBuf;

use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at};
use dexplan_geometry::cluster::{KMeansSettings, dbscan as dbscan_rs, kmeans as kmeans_rs};
use dexplan_geometry::io;
use dexplan_geometry::process::{self, NormalOrientation, RansacSettings};
use dexplan_geometry::shapes::ShapeSpec;
use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::points_to_py;
use crate::cloud::{PyMesh, PyPointCloud};
use crate::errors::{geometry_err, guard, invalid};

fn point_arg(values: Option<[f64; 3]>, what: &str) -> PyResult<Option<Point3<f64>>> {
    match values {
        Some(v) if v.iter().all(|x| x.is_finite()) => Ok(Some(Point3::from(v))),
        Some(v) => Err(invalid(format!("{what}: non-finite coordinates {v:?}"))),
        None => Ok(None),
    }
}

/// Reads a point cloud (PLY, PCD, XYZ, CSV; OBJ/STL/PLY meshes give their vertices); format by extension.
#[pyfunction]
pub(crate) fn read_cloud(py: Python<'_>, path: PathBuf) -> PyResult<PyPointCloud> {
    guard(|| py.detach(|| io::read_cloud(&path)).map(|inner| PyPointCloud { inner }).map_err(geometry_err))
}

/// Writes a point cloud; format by extension (binary PLY/PCD by default). Overwrites `path`.
#[pyfunction]
pub(crate) fn write_cloud(py: Python<'_>, path: PathBuf, cloud: &PyPointCloud) -> PyResult<()> {
    guard(|| py.detach(|| io::write_cloud(&path, &cloud.inner)).map_err(geometry_err))
}

/// Reads a triangle mesh (OBJ, STL, PLY with faces); format by extension.
#[pyfunction]
pub(crate) fn read_mesh(py: Python<'_>, path: PathBuf) -> PyResult<PyMesh> {
    guard(|| py.detach(|| io::read_mesh(&path)).map(|inner| PyMesh { inner }).map_err(geometry_err))
}

/// Writes a triangle mesh; format by extension. Overwrites `path`.
#[pyfunction]
pub(crate) fn write_mesh(py: Python<'_>, path: PathBuf, mesh: &PyMesh) -> PyResult<()> {
    guard(|| py.detach(|| io::write_mesh(&path, &mesh.inner)).map_err(geometry_err))
}

/// Estimates normals by k-nearest-neighbour PCA.
///
/// `orient` is "outward" (closed objects), "none", or a viewpoint given as `viewpoint=(x, y, z)`.
#[pyfunction]
#[pyo3(signature = (cloud, k=15, orient="outward", viewpoint=None))]
pub(crate) fn estimate_normals(
    py: Python<'_>,
    cloud: &PyPointCloud,
    k: usize,
    orient: &str,
    viewpoint: Option<[f64; 3]>,
) -> PyResult<PyPointCloud> {
    let orientation = match (orient, point_arg(viewpoint, "viewpoint")?) {
        (_, Some(v)) => NormalOrientation::TowardViewpoint(v),
        ("outward", None) => NormalOrientation::Outward,
        ("none", None) => NormalOrientation::None,
        (other, None) => {
            return Err(invalid(format!(
                "orient must be 'outward' or 'none' (or give viewpoint), got {other:?}"
            )));
        }
    };
    guard(|| {
        py.detach(|| process::estimate_normals(&cloud.inner, k, orientation))
            .map(|inner| PyPointCloud { inner })
            .map_err(geometry_err)
    })
}

/// Voxel-grid downsampling: one averaged point per occupied voxel of edge `voxel` (m).
#[pyfunction]
pub(crate) fn voxel_downsample(py: Python<'_>, cloud: &PyPointCloud, voxel: f64) -> PyResult<PyPointCloud> {
    guard(|| {
        py.detach(|| process::voxel_downsample(&cloud.inner, voxel))
            .map(|inner| PyPointCloud { inner })
            .map_err(geometry_err)
    })
}

/// Statistical outlier removal; returns (clean cloud, indices kept).
#[pyfunction]
#[pyo3(signature = (cloud, k=20, std_ratio=2.0))]
pub(crate) fn remove_outliers<'py>(
    py: Python<'py>,
    cloud: &PyPointCloud,
    k: usize,
    std_ratio: f64,
) -> PyResult<(PyPointCloud, Bound<'py, PyArray1<i64>>)> {
    let (inner, kept) = guard(|| {
        py.detach(|| process::statistical_outlier_removal(&cloud.inner, k, std_ratio)).map_err(geometry_err)
    })?;
    Ok((PyPointCloud { inner }, indices_to_py(py, &kept)))
}

fn indices_to_py<'py>(py: Python<'py>, indices: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, indices.iter().map(|&i| i as i64).collect())
}

/// Finds the dominant plane by RANSAC.
///
/// Returns a dict: `normal` (3,), `offset` (plane: normal . p + offset = 0), `inliers` and `outliers`
/// (index arrays), `plane` and `rest` (clouds).
#[pyfunction]
#[pyo3(signature = (cloud, distance=0.005, iterations=1000, seed=0))]
pub(crate) fn segment_plane<'py>(
    py: Python<'py>,
    cloud: &PyPointCloud,
    distance: f64,
    iterations: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let settings = RansacSettings {
        distance_threshold: distance,
        max_iterations: iterations,
        seed,
        ..Default::default()
    };
    let seg = guard(|| py.detach(|| process::segment_plane(&cloud.inner, &settings)).map_err(geometry_err))?;
    let d = PyDict::new(py);
    let n = seg.plane.normal;
    d.set_item("normal", PyArray1::from_vec(py, vec![n.x, n.y, n.z]))?;
    d.set_item("offset", seg.plane.offset)?;
    d.set_item("inliers", indices_to_py(py, &seg.inliers))?;
    d.set_item("outliers", indices_to_py(py, &seg.outliers))?;
    d.set_item("plane", PyPointCloud { inner: seg.plane_cloud })?;
    d.set_item("rest", PyPointCloud { inner: seg.rest })?;
    Ok(d)
}

/// k-means output: centres (k, 3) and labels (N,).
type CentresAndLabels<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<i64>>);

/// k-means++ clustering; returns (centres (k, 3), labels (N,)). Deterministic for `seed`.
#[pyfunction]
#[pyo3(signature = (cloud, k, seed=0, max_iterations=300))]
pub(crate) fn kmeans<'py>(
    py: Python<'py>,
    cloud: &PyPointCloud,
    k: usize,
    seed: u64,
    max_iterations: usize,
) -> PyResult<CentresAndLabels<'py>> {
    let settings = KMeansSettings { seed, max_iterations, ..Default::default() };
    let km = guard(|| py.detach(|| kmeans_rs(&cloud.inner, k, &settings)).map_err(geometry_err))?;
    Ok((points_to_py(py, &km.centres), indices_to_py(py, &km.labels)))
}

/// DBSCAN clustering; returns labels (N,) with -1 for noise.
#[pyfunction]
#[pyo3(signature = (cloud, eps, min_points=10))]
pub(crate) fn dbscan<'py>(
    py: Python<'py>,
    cloud: &PyPointCloud,
    eps: f64,
    min_points: usize,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let result = guard(|| py.detach(|| dbscan_rs(&cloud.inner, eps, min_points)).map_err(geometry_err))?;
    let labels = result.labels.iter().map(|l| l.map_or(-1, |c| c as i64)).collect();
    Ok(PyArray1::from_vec(py, labels))
}

/// Names of the procedural shapes `make_object` knows.
#[pyfunction]
pub(crate) fn object_names() -> Vec<&'static str> {
    ShapeSpec::names().to_vec()
}

/// A procedural object mesh, e.g. `make_object("mug", outer_radius=0.04)`; sizes in metres.
#[pyfunction]
#[pyo3(signature = (shape, **params))]
pub(crate) fn make_object(shape: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<PyMesh> {
    let mut list = Vec::new();
    if let Some(params) = params {
        for (k, v) in params.iter() {
            let name: String = k.extract()?;
            let value: f64 =
                v.extract().map_err(|_| invalid(format!("parameter {name} must be a number")))?;
            list.push((name, value));
        }
    }
    guard(|| {
        let spec = ShapeSpec::from_name_and_params(shape, &list).map_err(geometry_err)?;
        spec.mesh().map(|inner| PyMesh { inner }).map_err(geometry_err)
    })
}

/// Simulated depth scan of `mesh` from a pinhole camera at `eye` looking at `target` (z up).
///
/// Depth noise has sigma = noise[0] + noise[1] * z^2 (m). Returns the visible points (world frame)
/// with normals facing the camera.
#[pyfunction]
#[pyo3(signature = (mesh, eye, target, width=640, height=480, hfov_deg=60.0, noise=(0.0005, 0.001), seed=0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn scan(
    py: Python<'_>,
    mesh: &PyMesh,
    eye: [f64; 3],
    target: [f64; 3],
    width: u32,
    height: u32,
    hfov_deg: f64,
    noise: (f64, f64),
    seed: u64,
) -> PyResult<PyPointCloud> {
    let eye = point_arg(Some(eye), "eye")?.expect("given");
    let target = point_arg(Some(target), "target")?.expect("given");
    guard(|| {
        let camera = (|| {
            let pose = look_at(eye, target, Vector3::z())?;
            DepthCamera::new(Intrinsics::from_hfov(width, height, hfov_deg.to_radians())?, pose)
        })()
        .map_err(geometry_err)?;
        let noise = DepthNoise { sigma_base: noise.0, sigma_quadratic: noise.1 };
        py.detach(|| dexplan_geometry::camera::scan(&mesh.inner, &camera, &noise, seed))
            .map(|inner| PyPointCloud { inner })
            .map_err(geometry_err)
    })
}
