//! `dexplan.trajectory`: grasp trajectory optimisation (GTO, thesis ch. 6, eq. 6.14-6.17) from a
//! pre-grasp to each grasp of a `PlanResult` or grasps file, returned as numpy arrays.

use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::GraspFile;
use dexplan_grasp::gto::{GtoSettings, Trajectory, TrajectoryOptimizer};
use dexplan_grasp::precision::Ground;
use nalgebra::{Point3, Vector3};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{FileError, guard, invalid};
use crate::plan::{PyPlanResult, cloud_arg};
use crate::quality::grasp_err;
use crate::sim::hand_arg;

const GTO_KEYS: &str = "d_check, d_safe, samples, delta_q, delta_delta_q, delta_delta_q_shared, max_iterations, \
c0, mu, points_per_box, lift, canonical_orientation, open_fraction, collision_tolerance";

fn gto_setting(s: &mut GtoSettings, key: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    let bad = |_| invalid(format!("setting {key}: wrong type"));
    match key {
        "d_check" => s.d_check = v.extract().map_err(bad)?,
        "d_safe" => s.d_safe = v.extract().map_err(bad)?,
        "samples" => s.samples = v.extract().map_err(bad)?,
        "delta_q" => s.delta_q = v.extract().map_err(bad)?,
        "delta_delta_q" => s.delta_delta_q = v.extract().map_err(bad)?,
        "delta_delta_q_shared" => s.delta_delta_q_shared = v.extract().map_err(bad)?,
        "max_iterations" => s.max_iterations = v.extract().map_err(bad)?,
        "c0" => s.c0 = v.extract().map_err(bad)?,
        "mu" => s.mu = v.extract().map_err(bad)?,
        "points_per_box" => s.points_per_box = v.extract().map_err(bad)?,
        "lift" => s.lift = v.extract().map_err(bad)?,
        "canonical_orientation" => s.canonical_orientation = v.extract().map_err(bad)?,
        "open_fraction" => s.open_fraction = v.extract().map_err(bad)?,
        "collision_tolerance" => s.collision_tolerance = v.extract().map_err(bad)?,
        _ => return Ok(false),
    }
    Ok(true)
}

fn to_dict<'py>(py: Python<'py>, index: usize, t: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let s = t.palm.len();
    let n = t.q.first().map_or(0, |q| q.len());
    let palm =
        numpy::ndarray::Array3::from_shape_fn((s, 4, 4), |(k, r, c)| t.palm[k].to_homogeneous()[(r, c)]);
    let rows = |qs: &[nalgebra::DVector<f64>]| {
        numpy::ndarray::Array2::from_shape_fn((qs.len(), n), |(k, d)| qs[k][d])
    };
    let d = PyDict::new(py);
    d.set_item("grasp", index)?;
    d.set_item("palm", PyArray3::from_owned_array(py, palm))?;
    d.set_item("q", PyArray2::from_owned_array(py, rows(&t.q)))?;
    d.set_item("naive_q", PyArray2::from_owned_array(py, rows(&t.naive_q)))?;
    d.set_item("penetration", PyArray1::from_slice(py, &t.penetration))?;
    d.set_item("naive_penetration", PyArray1::from_slice(py, &t.naive_penetration))?;
    d.set_item("collision_free", t.collision_free)?;
    d.set_item("naive_collision_free", t.naive_collision_free)?;
    d.set_item("iterations", t.iterations)?;
    d.set_item("lift", t.lift)?;
    d.set_item("rise", t.rise)?;
    d.set_item("seconds", t.seconds)?;
    Ok(d)
}

/// Plans finger trajectories from a pre-grasp to each valid grasp of `grasps` (a `PlanResult`
/// of `hand` or the path of its `dexplan.grasps/1` file) by grasp trajectory optimisation
/// (thesis ch. 6): the palm follows an interpolated path from the pre-grasp (lifted along the
/// approach axis, nearest canonical orientation, fingers half-closed), the fingers are optimised
/// against `cloud` and, with `ground` (default), the plane z = the cloud's lowest point. `all`
/// also plans to rejected grasps; `top` keeps the first N. Settings: d_check, d_safe, samples
/// (S), delta_q, delta_delta_q, delta_delta_q_shared, max_iterations, c0, mu, points_per_box,
/// lift, canonical_orientation, open_fraction, collision_tolerance (thesis defaults). Returns one
/// dict per trajectory: `grasp` (index), `palm` (S, 4, 4), `q` and `naive_q` (S, n_dofs),
/// `penetration` and `naive_penetration` (S,), `collision_free`, `naive_collision_free`,
/// `iterations`, `lift`, `rise`, `seconds`. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (cloud, hand, grasps, ground=true, all=false, top=None, **settings))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn trajectory<'py>(
    py: Python<'py>,
    cloud: &Bound<'py, PyAny>,
    hand: &Bound<'py, PyAny>,
    grasps: &Bound<'py, PyAny>,
    ground: bool,
    all: bool,
    top: Option<usize>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let hand = hand_arg(hand)?;
    let mut object = cloud_arg(cloud)?;
    let (file, label) = match grasps.cast::<PyPlanResult>() {
        Ok(r) => (
            GraspFile::from_json(r.get().json(), "<PlanResult>").map_err(grasp_err)?,
            "<PlanResult>".to_string(),
        ),
        Err(_) => {
            let path = grasps
                .extract::<std::path::PathBuf>()
                .map_err(|_| invalid("grasps: a PlanResult or the path of a grasps file"))?
                .display()
                .to_string();
            let text = std::fs::read_to_string(&path)
                .map_err(|e| FileError::new_err(format!("{path}: cannot read: {e}")))?;
            (GraspFile::from_json(&text, &path).map_err(grasp_err)?, path)
        }
    };
    if file.hand != hand.name() {
        return Err(invalid(format!(
            "{label}: its grasps are for hand '{}', not '{}'",
            file.hand,
            hand.name()
        )));
    }
    let mut s = GtoSettings::default();
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if !gto_setting(&mut s, &key, &v)? {
                return Err(invalid(format!("unknown setting {key:?}; known: {GTO_KEYS}")));
            }
        }
    }
    s.validate().map_err(grasp_err)?;
    if top == Some(0) {
        return Err(invalid("top must be at least 1"));
    }
    let chosen: Vec<(usize, dexplan_geometry::robot::HandConfig)> = file
        .grasps
        .iter()
        .enumerate()
        .take(top.unwrap_or(usize::MAX))
        .filter(|(_, g)| all || g.is_valid())
        .map(|(i, g)| (i, g.config.clone()))
        .collect();
    if chosen.is_empty() {
        return Err(invalid(format!("{label}: no valid grasp to plan a trajectory to")));
    }
    let results = guard(|| {
        py.detach(|| {
            if !object.has_normals() {
                object = estimate_normals(&object, 15, NormalOrientation::Outward)?;
            }
            let lowest = object.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            let plane = (ground && lowest.is_finite())
                .then(|| Ground { point: Point3::new(0.0, 0.0, lowest), normal: Vector3::z_axis() });
            let opt = TrajectoryOptimizer::new(&hand, &object, None, plane, &s)?;
            let configs: Vec<_> = chosen.iter().map(|(_, c)| c.clone()).collect();
            let mut out = Vec::with_capacity(configs.len());
            for ((i, _), r) in chosen.iter().zip(opt.plan_all(&configs)) {
                out.push(
                    r.map_err(|e| dexplan_grasp::GraspError::invalid(format!("{label}: grasp {i}: {e}")))?,
                );
            }
            Ok::<_, dexplan_grasp::GraspError>(out)
        })
        .map_err(grasp_err)
    })?;
    chosen.iter().zip(&results).map(|((i, _), t)| to_dict(py, *i, t)).collect()
}
