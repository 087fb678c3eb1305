//! `dexplan.split` and `dexplan.plan(method="split")`: finger splitting (thesis ch. 4) of parallel
//! grasps into precision grasps of a multi-fingered hand.

use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::splitting::{SplitSettings, Splitter, parallel_from_grasp};
use dexplan_grasp::{GraspError, GraspFile, Planner};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{FileError, guard, invalid};
use crate::hand::PyHand;
use crate::plan::{PyPlanResult, cloud_arg};
use crate::quality::grasp_err;

const SPLIT_KEYS: &str = "t_s, w1, w2, max_inner, gamma, m, k_cpo, k_ppo, sigma_cpo, sigma_ppo, delta_c, delta_p, \
line_search, max_outer";

/// Sets one `SplitSettings` field from a keyword; `false` when `key` is not one.
fn split_setting(s: &mut SplitSettings, key: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
    let bad = |_| invalid(format!("setting {key}: wrong type"));
    match key {
        "t_s" => s.t_s = v.extract().map_err(bad)?,
        "w1" => s.w1 = v.extract().map_err(bad)?,
        "w2" => s.w2 = v.extract().map_err(bad)?,
        "max_inner" => s.max_inner = v.extract().map_err(bad)?,
        "gamma" => s.gamma = v.extract().map_err(bad)?,
        "m" => s.m = v.extract().map_err(bad)?,
        "k_cpo" => s.k_cpo = v.extract().map_err(bad)?,
        "k_ppo" => s.k_ppo = v.extract().map_err(bad)?,
        "sigma_cpo" => s.sigma_cpo = v.extract().map_err(bad)?,
        "sigma_ppo" => s.sigma_ppo = v.extract().map_err(bad)?,
        "delta_c" => s.delta_c = v.extract().map_err(bad)?,
        "delta_p" => s.delta_p = v.extract().map_err(bad)?,
        "line_search" => s.line_search = v.extract().map_err(bad)?,
        "max_outer" => s.max_outer = v.extract().map_err(bad)?,
        _ => return Ok(false),
    }
    Ok(true)
}

fn hand_arg(hand: &Bound<'_, PyAny>, what: &str) -> PyResult<HandModel> {
    match hand.cast::<PyHand>() {
        Ok(h) => Ok(h.get().inner.clone()),
        Err(_) => PyHand::load(
            &hand.extract::<String>().map_err(|_| invalid(format!("{what}: a Hand or a name/path")))?,
        ),
    }
}

/// Splits the valid grasps of `file` (a two-finger gripper's, `label` names it in errors) for
/// `hand` on `object`. Runs without the GIL.
fn run_split(
    py: Python<'_>,
    mut object: PointCloud,
    hand: HandModel,
    file: GraspFile,
    gripper: HandModel,
    s: SplitSettings,
    label: String,
) -> PyResult<PyPlanResult> {
    if gripper.fingers().len() != 2 {
        return Err(invalid(format!(
            "{label}: its grasps are for hand '{}' with {} fingers; splitting starts from two-finger grasps",
            gripper.name(),
            gripper.fingers().len()
        )));
    }
    let (grasps, stats) = guard(|| {
        py.detach(|| {
            let parallel = file
                .grasps
                .iter()
                .enumerate()
                .filter(|(_, g)| g.is_valid())
                .map(|(i, g)| parallel_from_grasp(g, &gripper, i, &label))
                .collect::<Result<Vec<_>, _>>()?;
            if parallel.is_empty() {
                return Err(GraspError::invalid(format!("{label}: no valid parallel grasp to split")));
            }
            if !object.has_normals() {
                object = estimate_normals(&object, 15, NormalOrientation::Outward)?;
            }
            let t0 = std::time::Instant::now();
            let splitter = Splitter::new(&hand, &object, &s)?;
            let outcomes = splitter.split_all(&parallel).into_iter().collect::<Result<Vec<_>, _>>()?;
            let n = outcomes.len() as f64;
            let before = outcomes.iter().map(|o| o.start_fitting_error).sum::<f64>() / n;
            let after = outcomes.iter().map(|o| o.grasp.fitting_error).sum::<f64>() / n;
            let mut grasps: Vec<(bool, f64, dexplan_grasp::Grasp)> =
                outcomes.into_iter().map(|o| (!o.grasp.is_valid(), -o.after.q, o.grasp)).collect();
            grasps.sort_by(|a, b| (a.0, a.1).partial_cmp(&(b.0, b.1)).unwrap_or(std::cmp::Ordering::Equal));
            let valid = grasps.iter().filter(|g| !g.0).count();
            let grasps: Vec<_> = grasps.into_iter().map(|g| g.2).collect();
            Ok::<_, GraspError>((grasps, (parallel.len(), valid, t0.elapsed().as_secs_f64(), before, after)))
        })
        .map_err(grasp_err)
    })?;
    let out = GraspFile {
        hand: hand.name().to_string(),
        object: "<python>".into(),
        settings: file.settings,
        grasps,
    };
    Ok(PyPlanResult::new(out, stats))
}

/// Splits parallel grasps into precision grasps of `hand` (3 or more fingers) on `cloud` by the
/// iterative CPO-PPO of thesis ch. 4. `grasps` is a `PlanResult` of a two-finger gripper (e.g.
/// `plan(cloud, "parallel-jaw")`) or the path of a `dexplan.grasps/1` file; its valid grasps are
/// split. `gripper` (a `Hand` or name) is the grasps' gripper, by default the one they name.
/// Settings: t_s, w1, w2, max_inner (M), gamma, m, k_cpo, k_ppo, sigma_cpo, sigma_ppo, delta_c,
/// delta_p, line_search, max_outer (thesis defaults). Returns a `PlanResult` (valid first, then
/// by the optimised quality); `stats` counts the split grasps and gives the mean fingertip-to-
/// contact distance of the mapped starts and of the results. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (cloud, hand, grasps, gripper=None, **settings))]
pub(crate) fn split(
    py: Python<'_>,
    cloud: &Bound<'_, PyAny>,
    hand: &Bound<'_, PyAny>,
    grasps: &Bound<'_, PyAny>,
    gripper: Option<&Bound<'_, PyAny>>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    let hand = hand_arg(hand, "hand")?;
    let object = cloud_arg(cloud)?;
    let (file, label) = match grasps.cast::<PyPlanResult>() {
        Ok(r) => (
            GraspFile::from_json(r.get().json(), "<PlanResult>").map_err(grasp_err)?,
            "<PlanResult>".to_string(),
        ),
        Err(_) => {
            let path: String = grasps
                .extract::<std::path::PathBuf>()
                .map_err(|_| invalid("grasps: a PlanResult or the path of a grasps file"))?
                .display()
                .to_string();
            let text = std::fs::read_to_string(&path)
                .map_err(|e| FileError::new_err(format!("{path}: cannot read: {e}")))?;
            (GraspFile::from_json(&text, &path).map_err(grasp_err)?, path)
        }
    };
    let gripper = match gripper.filter(|g| !g.is_none()) {
        Some(g) => hand_arg(g, "gripper")?,
        None => PyHand::load(&file.hand)?,
    };
    let mut s = SplitSettings::default();
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if !split_setting(&mut s, &key, &v)? {
                return Err(invalid(format!("unknown setting {key:?}; known: {SPLIT_KEYS}")));
            }
        }
    }
    s.validate().map_err(grasp_err)?;
    run_split(py, object, hand, file, gripper, s, label)
}

/// `plan(..., method="split")`: ISF with the parallel gripper `gripper` (default `parallel-jaw`;
/// settings samples, clusters, seed), then splitting of its valid grasps (the split settings).
pub(crate) fn plan_split(
    py: Python<'_>,
    mut object: PointCloud,
    hand: HandModel,
    scene: Option<PointCloud>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    let mut isf = IsfSettings::default();
    let mut s = SplitSettings::default();
    let mut gripper_name = "parallel-jaw".to_string();
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| invalid(format!("setting {key}: wrong type"));
            match key.as_str() {
                "samples" => isf.samples = v.extract().map_err(bad)?,
                "clusters" => isf.clusters = v.extract().map_err(bad)?,
                "seed" => isf.seed = v.extract().map_err(bad)?,
                "gripper" => gripper_name = v.extract().map_err(bad)?,
                other => {
                    if !split_setting(&mut s, other, &v)? {
                        return Err(invalid(format!(
                            "unknown setting {other:?}; known for method=\"split\": samples, clusters, seed, gripper, {SPLIT_KEYS}"
                        )));
                    }
                }
            }
        }
    }
    s.validate().map_err(grasp_err)?;
    let gripper = PyHand::load(&gripper_name)?;
    let file = guard(|| {
        py.detach(|| {
            if !object.has_normals() {
                object = estimate_normals(&object, 15, NormalOrientation::Outward)?;
            }
            let result = Planner::new(&gripper, &object, scene.as_ref(), &isf)?.plan()?;
            Ok::<_, GraspError>(GraspFile {
                hand: gripper.name().to_string(),
                object: "<python>".into(),
                settings: isf,
                grasps: result.grasps,
            })
        })
        .map_err(grasp_err)
    })?;
    let label = format!("ISF with {gripper_name}");
    run_split(py, object, hand, file, gripper, s, label)
}
