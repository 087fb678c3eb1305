//! `dexplan.plan`: grasp planning from Python, returning picklable result objects.

use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};
use dexplan_grasp::ranking::{RankingSettings, rank_grasps};
use dexplan_grasp::{Grasp, GraspFile, Planner};
use numpy::PyArray2;
use pyo3::exceptions::{PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice, PyTuple};

use crate::cloud::PyPointCloud;
use crate::errors::{geometry_err, guard, invalid};
use crate::hand::PyHand;
use crate::pose::isometry_to_py;
use crate::quality::grasp_err;

/// Neighbours used when normals must be estimated for a raw array.
const NORMAL_K: usize = 15;

/// One planned grasp: `palm` (4x4 pose), `q` (actuated joints), `width` (m), `fitting_error` (m),
/// `collision`, `valid` (collision-free with every finger touching), per-finger `contacts`.
#[pyclass(name = "Grasp", module = "dexplan", frozen)]
#[derive(Clone)]
pub(crate) struct PyGrasp {
    pub(crate) inner: Grasp,
}

#[pymethods]
impl PyGrasp {
    /// Palm pose in the cloud's frame, 4x4.
    #[getter]
    fn palm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        isometry_to_py(py, &self.inner.config.palm)
    }
    /// Actuated joint values.
    #[getter]
    fn q(&self) -> Vec<f64> {
        self.inner.config.q.as_slice().to_vec()
    }
    /// Jaw width (m).
    #[getter]
    fn width(&self) -> f64 {
        self.inner.width
    }
    /// Mean point-to-plane distance of the final correspondences (m).
    #[getter]
    fn fitting_error(&self) -> f64 {
        self.inner.fitting_error
    }
    /// Whether the gripper penetrates the object or scene.
    #[getter]
    fn collision(&self) -> bool {
        self.inner.collision
    }
    /// Collision-free with every finger touching the object.
    #[getter]
    fn valid(&self) -> bool {
        self.inner.is_valid()
    }
    /// Its ch. 6 quality (a dict: contacts, epsilon, volume, force_closure, force_closure_exact,
    /// q_vol, isotropy, q_gsp) when planned with `quality=True` and valid, else `None`; the
    /// `quality` entry of `to_dict()`.
    #[getter]
    fn quality<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        if self.inner.quality.is_none() {
            return Ok(None);
        }
        Ok(Some(self.to_dict(py)?.get_item("quality")?))
    }
    /// Its physical ranking score (a dict: gravity, epsilon, com_offset, score; see `rank_grasps`)
    /// when `plan` ordered the grasps by it (`order="physical"`) and it is valid, else `None`.
    #[getter]
    fn ranking<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        if self.inner.ranking.is_none() {
            return Ok(None);
        }
        Ok(Some(self.to_dict(py)?.get_item("ranking")?))
    }
    /// Contact points (M, 3) on the object, one array per finger.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray2<f64>>> {
        self.inner
            .contacts
            .iter()
            .map(|c| crate::arrays::array_from_rows(py, c.points.iter().copied()))
            .collect()
    }
    /// The grasp as a plain dict (JSON-compatible, the `dexplan.grasps/1` entry).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let file = py.import("json")?.call_method1("loads", (single_grasp_json(&self.inner),))?;
        file.get_item("grasps")?.get_item(0)
    }
    fn __repr__(&self) -> String {
        format!(
            "Grasp(width={:.4}, fitting_error={:.5}, collision={}, valid={})",
            self.inner.width,
            self.inner.fitting_error,
            if self.inner.collision { "True" } else { "False" },
            if self.inner.is_valid() { "True" } else { "False" }
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let text = single_grasp_json(&slf.get().inner);
        let ctor = py.import("dexplan._dexplan")?.getattr("_grasp_from_json")?;
        Ok((ctor, (text,).into_pyobject(py)?))
    }
}

/// One grasp as a `dexplan.grasps/1` document (the schema's serialisation is the one source of truth).
fn single_grasp_json(grasp: &Grasp) -> String {
    GraspFile {
        hand: String::new(),
        object: String::new(),
        settings: IsfSettings::default(),
        grasps: vec![grasp.clone()],
    }
    .to_json()
}

/// Rebuilds a grasp from a one-grasp `dexplan.grasps/1` document (used by pickling).
#[pyfunction]
pub(crate) fn _grasp_from_json(text: &str) -> PyResult<PyGrasp> {
    let mut file = GraspFile::from_json(text, "<pickle>").map_err(grasp_err)?;
    let inner = file.grasps.pop().ok_or_else(|| invalid("grasp JSON holds no grasp"))?;
    Ok(PyGrasp { inner })
}

/// Result of `plan`: a sequence of the ranked grasps (valid first, in the plan's order) with
/// `stats`. `result[i]` (negative `i` counts from the end) is a `Grasp`, `result[a:b]` a list of
/// them; `valid` lists the valid grasps and `best(k)` the best `k` valid ones.
#[pyclass(name = "PlanResult", module = "dexplan", frozen, sequence)]
pub(crate) struct PyPlanResult {
    pub(crate) grasps: Vec<PyGrasp>,
    json: String,
    stats: (usize, usize, f64, f64, f64),
}

impl PyPlanResult {
    /// A result from a grasps file and its stats (samples, valid, seconds, error before, after).
    pub(crate) fn new(file: GraspFile, stats: (usize, usize, f64, f64, f64)) -> Self {
        let json = file.to_json();
        let grasps = file.grasps.into_iter().map(|inner| PyGrasp { inner }).collect();
        Self { grasps, json, stats }
    }

    /// The `dexplan.grasps/1` JSON text.
    pub(crate) fn json(&self) -> &str {
        &self.json
    }
}

#[pymethods]
impl PyPlanResult {
    /// Ranked grasps.
    #[getter]
    fn grasps(&self) -> Vec<PyGrasp> {
        self.grasps.clone()
    }
    /// samples, valid (collision-free) count, seconds, mean error before and after ISF (m).
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("samples", self.stats.0)?;
        d.set_item("collision_free", self.stats.1)?;
        d.set_item("seconds", self.stats.2)?;
        d.set_item("mean_error_before", self.stats.3)?;
        d.set_item("mean_error_after", self.stats.4)?;
        Ok(d)
    }
    /// The whole result as a `dexplan.grasps/1` dict (what `dexplan plan --out` writes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.json.clone(),))
    }
    fn __len__(&self) -> usize {
        self.grasps.len()
    }
    /// `result[i]`: the grasp of rank `i` (negative from the end); `result[a:b:c]`: a list.
    fn __getitem__<'py>(&self, py: Python<'py>, key: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(slice) = key.cast::<PySlice>() {
            let ix = slice.indices(self.grasps.len() as isize)?;
            let picked: Vec<PyGrasp> = (0..ix.slicelength)
                .map(|k| self.grasps[(ix.start + k as isize * ix.step) as usize].clone())
                .collect();
            return Ok(picked.into_pyobject(py)?.into_any());
        }
        let i: isize = key.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "PlanResult indices must be integers or slices, not {}",
                key.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?;
        let n = self.grasps.len() as isize;
        let k = if i < 0 { i + n } else { i };
        if !(0..n).contains(&k) {
            return Err(PyIndexError::new_err(format!("grasp index {i} out of range for {n} grasps")));
        }
        Ok(Bound::new(py, self.grasps[k as usize].clone())?.into_any())
    }
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.grasps.clone().into_pyobject(py)?.into_any().try_iter()?.into_any())
    }
    /// The valid grasps (collision-free, every finger touching), best first.
    #[getter]
    fn valid(&self) -> Vec<PyGrasp> {
        self.grasps.iter().filter(|g| g.inner.is_valid()).cloned().collect()
    }
    /// The best `k` valid grasps (fewer if fewer are valid): in the plan's order (`by="rank"`:
    /// physical ranking or fitting error, as `plan(order=...)` chose), by fitting error, lowest
    /// first (`by="fitting_error"`), or by a ch. 6 quality, highest first (`by="epsilon"` or
    /// `"q_gsp"`; needs `plan(..., quality=True)`).
    #[pyo3(signature = (k=1, by="rank"))]
    fn best(&self, k: usize, by: &str) -> PyResult<Vec<PyGrasp>> {
        let mut valid = self.valid();
        let key = |g: &PyGrasp| -> PyResult<f64> {
            let q = g.inner.quality.ok_or_else(|| {
                invalid(format!("best(by={by:?}) needs the quality: plan(..., quality=True)"))
            })?;
            Ok(if by == "epsilon" { q.epsilon } else { q.q_gsp })
        };
        match by {
            "rank" => {}
            // Stable: ties keep the plan's order.
            "fitting_error" => valid.sort_by(|a, b| a.inner.fitting_error.total_cmp(&b.inner.fitting_error)),
            "epsilon" | "q_gsp" => {
                let keys = valid.iter().map(key).collect::<PyResult<Vec<f64>>>()?;
                let mut order: Vec<usize> = (0..valid.len()).collect();
                // Stable: ties keep the planner's order.
                order.sort_by(|&a, &b| keys[b].total_cmp(&keys[a]));
                valid = order.into_iter().map(|i| valid[i].clone()).collect();
            }
            other => {
                return Err(invalid(format!(
                    "best(by={other:?}): expected \"rank\", \"fitting_error\", \"epsilon\" or \"q_gsp\""
                )));
            }
        }
        valid.truncate(k);
        Ok(valid)
    }
    fn __repr__(&self) -> String {
        format!("PlanResult(grasps={}, collision_free={})", self.grasps.len(), self.stats.1)
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let ctor = py.import("dexplan._dexplan")?.getattr("_plan_result_from_json")?;
        Ok((ctor, (me.json.clone(), me.stats).into_pyobject(py)?))
    }
}

/// Rebuilds a plan result (used by pickling).
#[pyfunction]
pub(crate) fn _plan_result_from_json(
    json: &str,
    stats: (usize, usize, f64, f64, f64),
) -> PyResult<PyPlanResult> {
    let file = GraspFile::from_json(json, "<pickle>").map_err(grasp_err)?;
    let grasps = file.grasps.into_iter().map(|inner| PyGrasp { inner }).collect();
    Ok(PyPlanResult { grasps, json: json.to_string(), stats })
}

pub(crate) fn cloud_arg(cloud: &Bound<'_, PyAny>) -> PyResult<PointCloud> {
    if let Ok(c) = cloud.cast::<PyPointCloud>() {
        return Ok(c.get().inner.clone());
    }
    let raw = PointCloud::new(crate::arrays::points_from_py(cloud, "cloud")?).map_err(geometry_err)?;
    Ok(raw)
}

/// Plans grasps on `cloud` (a `PointCloud`, or an (N, 3) array whose normals are then estimated
/// outward) with `hand` (a `Hand`, built-in name or URDF path).
///
/// `method="split"` (thesis ch. 4: ISF with the parallel gripper `gripper`, default
/// `parallel-jaw`, then finger splitting of its valid grasps; see `split`).
/// `method="mdisf"` (thesis ch. 6, hands with 3 or more fingers: multi-dimensional iterative
/// surface fitting with the object on the ground z = its lowest point; settings mode ("power" or
/// "precision"), samples (10), clusters, seed, alpha (0.03), palm_regulation, volume_regulation
/// (0: off), ground (True)); every collision-free grasp carries its quality (force closure, Q_gsp),
/// ordered by epsilon, the top 3 by robust Q_gsp; without one in force closure the result's JSON
/// has a `diagnosis`.
/// `method="precision"` (thesis ch. 5, hands with 3 or more fingers: PPO-JPO with the object on
/// the ground z = its lowest point; settings samples (10), clusters, seed, t_max (40), beta,
/// w0, w_growth, ground (True)). `method="isf"` (thesis ch. 2, 1-DOF grippers). Settings: samples (K_s, 60), clusters (K, 6),
/// seed, batch_size, alpha, levels, max_iterations, gamma. `scene` is an optional cloud (e.g. the
/// table) used for collision checks only. `quality=True` also evaluates every valid grasp's ch. 6
/// quality (`Grasp.quality`, as `dexplan plan --quality`: soft contacts, the defaults of
/// `evaluate_grasps`). `explorer` (isf only): a learned explorer model (`dexplan explorer train`,
/// thesis ch. 3) whose region proposals and scores start the guided sampling (its proposals
/// replace `clusters`). `order` (isf): `"physical"` ranks the valid grasps by whether they hold
/// (`rank_grasps`, with `gravity` in the cloud's frame; each grasp's `ranking`), `"fit"` by
/// fitting error (thesis ch. 2). Releases the GIL while planning.
#[pyfunction]
#[pyo3(signature = (cloud, hand, method="isf", scene=None, quality=false, explorer=None, order="physical", gravity=(0.0, 0.0, -9.81), **settings))]
#[allow(clippy::too_many_arguments)] // Python's keyword signature, one Rust argument per keyword
pub(crate) fn plan(
    py: Python<'_>,
    cloud: &Bound<'_, PyAny>,
    hand: &Bound<'_, PyAny>,
    method: &str,
    scene: Option<&Bound<'_, PyAny>>,
    quality: bool,
    explorer: Option<std::path::PathBuf>,
    order: &str,
    gravity: (f64, f64, f64),
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    let ranking = match order {
        "physical" => {
            let g = [gravity.0, gravity.1, gravity.2];
            if !g.iter().all(|v| v.is_finite()) {
                return Err(invalid(format!("gravity {gravity:?}: expected three finite numbers")));
            }
            Some(RankingSettings { gravity: g, ..Default::default() })
        }
        "fit" => None,
        other => return Err(invalid(format!("order {other:?}: expected \"physical\" or \"fit\""))),
    };
    if explorer.is_some() && method != "isf" {
        return Err(invalid(format!("explorer= works with method=\"isf\", not {method:?}")));
    }
    if !["isf", "precision", "split", "mdisf"].contains(&method) {
        return Err(invalid(format!(
            "method {method:?} is not available; available: isf, precision, split, mdisf"
        )));
    }
    let hand_model = match hand.cast::<PyHand>() {
        Ok(h) => h.get().inner.clone(),
        Err(_) => {
            PyHand::load(&hand.extract::<String>().map_err(|_| invalid("hand: a Hand or a name/path"))?)?
        }
    };
    let mut object = cloud_arg(cloud)?;
    let scene = scene.filter(|s| !s.is_none()).map(cloud_arg).transpose()?;
    if method == "precision" {
        return plan_precision(py, cloud_arg(cloud)?, hand_model, scene, quality, settings);
    }
    if method == "split" {
        return crate::split::plan_split(py, cloud_arg(cloud)?, hand_model, scene, settings);
    }
    if method == "mdisf" {
        return plan_mdisf(py, cloud_arg(cloud)?, hand_model, scene, settings);
    }
    let mut s = IsfSettings::default();
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| invalid(format!("setting {key}: wrong type"));
            match key.as_str() {
                "samples" => s.samples = v.extract().map_err(bad)?,
                "clusters" => s.clusters = v.extract().map_err(bad)?,
                "seed" => s.seed = v.extract().map_err(bad)?,
                "batch_size" => s.batch_size = v.extract().map_err(bad)?,
                "alpha" => s.alpha = v.extract().map_err(bad)?,
                "levels" => s.levels = v.extract().map_err(bad)?,
                "max_iterations" => s.max_iterations = v.extract().map_err(bad)?,
                "gamma" => s.gamma = v.extract().map_err(bad)?,
                other => {
                    return Err(invalid(format!(
                        "unknown setting {other:?}; known: samples, clusters, seed, batch_size, alpha, levels, max_iterations, gamma"
                    )));
                }
            }
        }
    }
    let hand_name = hand_model.name().to_string();
    let (file, stats) = guard(|| {
        py.detach(|| {
            if !object.has_normals() {
                object = estimate_normals(&object, NORMAL_K, NormalOrientation::Outward)?;
            }
            let planner = match &explorer {
                Some(path) => {
                    let (p, used) =
                        crate::explorer::primed_planner(path, &hand_model, &object, scene.as_ref(), &s)?;
                    s = used;
                    p
                }
                None => Planner::new(&hand_model, &object, scene.as_ref(), &s)?,
            };
            let mut result = planner.plan()?;
            if let Some(r) = &ranking {
                rank_grasps(&mut result.grasps, &object, r)?;
            }
            if quality {
                let normals = object.normals().unwrap_or_default();
                GraspEvaluator::new(&hand_model, object.points(), normals, &EvaluatorSettings::default())?
                    .attach_quality(&mut result.grasps)?;
            }
            let st = &result.stats;
            let stats =
                (st.samples, st.collision_free, st.total_seconds, st.mean_error_before, st.mean_error_after);
            let file =
                GraspFile { hand: hand_name, object: "<python>".into(), settings: s, grasps: result.grasps };
            Ok::<_, dexplan_grasp::GraspError>((file, stats))
        })
        .map_err(grasp_err)
    })?;
    let json = file.to_json();
    let grasps = file.grasps.into_iter().map(|inner| PyGrasp { inner }).collect();
    Ok(PyPlanResult { grasps, json, stats })
}

/// `plan(..., method="precision")`: PPO-JPO (thesis ch. 5) with the object resting on the plane
/// z = its lowest point (`ground=False`: no ground).
fn plan_precision(
    py: Python<'_>,
    mut object: PointCloud,
    hand_model: dexplan_geometry::robot::HandModel,
    scene: Option<PointCloud>,
    quality: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    use dexplan_grasp::precision::{Ground, PrecisionPlanner, PrecisionSettings};
    let mut s = PrecisionSettings::default();
    let mut ground = true;
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| invalid(format!("setting {key}: wrong type"));
            match key.as_str() {
                "samples" => s.samples = v.extract().map_err(bad)?,
                "clusters" => s.clusters = v.extract().map_err(bad)?,
                "seed" => s.seed = v.extract().map_err(bad)?,
                "t_max" => s.t_max = v.extract().map_err(bad)?,
                "beta" => s.beta = v.extract().map_err(bad)?,
                "w0" => s.w0 = v.extract().map_err(bad)?,
                "w_growth" => s.w_growth = v.extract().map_err(bad)?,
                "ground" => ground = v.extract().map_err(bad)?,
                other => {
                    return Err(invalid(format!(
                        "unknown setting {other:?}; known for method=\"precision\": samples, clusters, seed, t_max, beta, w0, w_growth, ground"
                    )));
                }
            }
        }
    }
    let hand_name = hand_model.name().to_string();
    let (file, stats) = guard(|| {
        py.detach(|| {
            if !object.has_normals() {
                object = estimate_normals(&object, NORMAL_K, NormalOrientation::Outward)?;
            }
            let lowest = object.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            let plane = ground.then(|| Ground {
                point: nalgebra::Point3::new(0.0, 0.0, lowest),
                normal: nalgebra::Vector3::z_axis(),
            });
            let mut result =
                PrecisionPlanner::new(&hand_model, &object, scene.as_ref(), plane, &s)?.plan()?;
            if quality {
                let normals = object.normals().unwrap_or_default();
                GraspEvaluator::new(&hand_model, object.points(), normals, &EvaluatorSettings::default())?
                    .attach_quality(&mut result.grasps)?;
            }
            let st = &result.stats;
            let stats =
                (st.samples, st.collision_free, st.total_seconds, st.mean_error_before, st.mean_error_after);
            let isf =
                IsfSettings { seed: s.seed, samples: s.samples, clusters: s.clusters, ..Default::default() };
            let file = GraspFile {
                hand: hand_name,
                object: "<python>".into(),
                settings: isf,
                grasps: result.grasps,
            };
            Ok::<_, dexplan_grasp::GraspError>((file, stats))
        })
        .map_err(grasp_err)
    })?;
    let json = file.to_json();
    let grasps = file.grasps.into_iter().map(|inner| PyGrasp { inner }).collect();
    Ok(PyPlanResult { grasps, json, stats })
}

/// `plan(..., method="mdisf")`: MDISF (thesis ch. 6) with the object resting on the plane
/// z = its lowest point (`ground=False`: no ground), ranked by `dexplan_grasp::mdisf::rank`.
fn plan_mdisf(
    py: Python<'_>,
    mut object: PointCloud,
    hand_model: dexplan_geometry::robot::HandModel,
    scene: Option<PointCloud>,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    use dexplan_grasp::mdisf::{GraspMode, MdisfPlanner, MdisfSettings, RankSettings, diagnose, rank};
    use dexplan_grasp::precision::Ground;
    let mut s = MdisfSettings::default();
    let mut ground = true;
    if let Some(kw) = settings {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            let bad = |_| invalid(format!("setting {key}: wrong type"));
            match key.as_str() {
                "mode" => {
                    s.mode = match v.extract::<String>().map_err(bad)?.as_str() {
                        "power" => GraspMode::Power,
                        "precision" => GraspMode::Precision,
                        m => return Err(invalid(format!("mode {m:?}: expected \"power\" or \"precision\""))),
                    }
                }
                "samples" => s.samples = v.extract().map_err(bad)?,
                "clusters" => s.clusters = v.extract().map_err(bad)?,
                "seed" => s.seed = v.extract().map_err(bad)?,
                "alpha" => s.alpha = v.extract().map_err(bad)?,
                "palm_regulation" => s.palm_regulation = v.extract().map_err(bad)?,
                "volume_regulation" => s.volume_regulation = v.extract().map_err(bad)?,
                "ground" => ground = v.extract().map_err(bad)?,
                other => {
                    return Err(invalid(format!(
                        "unknown setting {other:?}; known for method=\"mdisf\": mode, samples, clusters, seed, alpha, palm_regulation, volume_regulation, ground"
                    )));
                }
            }
        }
    }
    let hand_name = hand_model.name().to_string();
    let (file, stats, diagnosis) = guard(|| {
        py.detach(|| {
            if !object.has_normals() {
                object = estimate_normals(&object, NORMAL_K, NormalOrientation::Outward)?;
            }
            let lowest = object.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
            let plane = ground.then(|| Ground {
                point: nalgebra::Point3::new(0.0, 0.0, lowest),
                normal: nalgebra::Vector3::z_axis(),
            });
            let planner = MdisfPlanner::new(&hand_model, &object, scene.as_ref(), plane, &s)?;
            let mut result = planner.plan()?;
            let normals = object.normals().unwrap_or_default();
            let evaluator =
                GraspEvaluator::new(&hand_model, object.points(), normals, &EvaluatorSettings::default())?;
            let ranks = rank(&evaluator, &mut result.grasps, &RankSettings::default())?;
            let diagnosis = if !ranks.iter().any(|r| r.force_closure) {
                Some(diagnose(&planner, &result.grasps)?)
            } else {
                None
            };
            let st = &result.stats;
            let stats =
                (st.samples, st.collision_free, st.total_seconds, st.mean_error_before, st.mean_error_after);
            let isf =
                IsfSettings { seed: s.seed, samples: s.samples, clusters: s.clusters, ..Default::default() };
            let file = GraspFile {
                hand: hand_name,
                object: "<python>".into(),
                settings: isf,
                grasps: result.grasps,
            };
            Ok::<_, dexplan_grasp::GraspError>((file, stats, diagnosis))
        })
        .map_err(grasp_err)
    })?;
    let mut json = file.to_json();
    if let Some(why) = diagnosis {
        // No valid grasp: the file says why (as `dexplan plan` writes it).
        let module = py.import("json")?;
        let doc = module.call_method1("loads", (json,))?;
        doc.set_item("diagnosis", why)?;
        json = module.call_method1("dumps", (doc,))?.extract()?;
    }
    let grasps = file.grasps.into_iter().map(|inner| PyGrasp { inner }).collect();
    Ok(PyPlanResult { grasps, json, stats })
}
