//! `dexplan.register`: rigid point-to-plane ICP (thesis eqs. 2.3-2.5, the ISF
//! machinery of [`dexplan_grasp::isf::register`]) from Python.

use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::isf::{RegisterSettings, register as icp};
use nalgebra::Isometry3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, invalid};
use crate::plan::cloud_arg;
use crate::pose::{isometry_from_py, isometry_to_py};
use crate::quality::grasp_err;

/// Neighbours used when the target's normals must be estimated.
const NORMAL_K: usize = 15;

/// Aligns `source` to `target` (each a `PointCloud` or an (N, 3) array; the target's normals are
/// estimated when it has none) by point-to-plane ICP starting from `init` (4x4, default identity).
///
/// Returns a dict: `transform` (4x4 `target_from_source`, including `init`), `rmse` (m, RMS
/// point-to-plane distance of the final correspondences), `pairs`, `iterations`, `converged`
/// (the last step moved the source by less than `tolerance`). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (source, target, max_distance=0.05, max_iterations=100, tolerance=1e-7, init=None))]
pub(crate) fn register<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    target: &Bound<'py, PyAny>,
    max_distance: f64,
    max_iterations: usize,
    tolerance: f64,
    init: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    if !(max_distance.is_finite() && max_distance > 0.0) {
        return Err(invalid(format!("max_distance must be finite and > 0, got {max_distance}")));
    }
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(invalid(format!("tolerance must be finite and >= 0, got {tolerance}")));
    }
    if max_iterations == 0 {
        return Err(invalid("max_iterations must be at least 1"));
    }
    let init = match init.filter(|i| !i.is_none()) {
        Some(m) => isometry_from_py(m, "init")?,
        None => Isometry3::identity(),
    };
    let source = cloud_arg(source)?;
    let mut target = cloud_arg(target)?;
    for (what, cloud) in [("source", &source), ("target", &target)] {
        if cloud.len() < 3 {
            return Err(invalid(format!(
                "{what}: registration needs at least 3 points, got {}",
                cloud.len()
            )));
        }
    }
    let settings = RegisterSettings { max_distance, max_iterations, tolerance };
    let reg = guard(|| {
        py.detach(|| {
            if !target.has_normals() {
                target = estimate_normals(&target, NORMAL_K, NormalOrientation::Outward)?;
            }
            icp(&source.transformed(&init), &target, &settings)
        })
        .map_err(grasp_err)
    })?;
    let d = PyDict::new(py);
    d.set_item("transform", isometry_to_py(py, &(reg.transform * init)))?;
    d.set_item("rmse", reg.rmse)?;
    d.set_item("pairs", reg.pairs)?;
    d.set_item("iterations", reg.iterations)?;
    d.set_item("converged", reg.converged)?;
    Ok(d)
}
