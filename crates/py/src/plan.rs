//! `dexplan.plan`: grasp planning from Python, returning picklable result objects.

use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};
use dexplan_grasp::{Grasp, GraspFile, Planner};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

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

/// Result of `plan`: ranked `grasps` (valid first, then by fitting error) and `stats`.
#[pyclass(name = "PlanResult", module = "dexplan", frozen)]
pub(crate) struct PyPlanResult {
    grasps: Vec<PyGrasp>,
    json: String,
    stats: (usize, usize, f64, f64, f64),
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
/// `method="isf"` (thesis ch. 2, 1-DOF grippers). Settings: samples (K_s, 60), clusters (K, 6),
/// seed, batch_size, alpha, levels, max_iterations, gamma. `scene` is an optional cloud (e.g. the
/// table) used for collision checks only. `quality=True` also evaluates every valid grasp's ch. 6
/// quality (`Grasp.quality`, as `dexplan plan --quality`: soft contacts, the defaults of
/// `evaluate_grasps`). Releases the GIL while planning.
#[pyfunction]
#[pyo3(signature = (cloud, hand, method="isf", scene=None, quality=false, **settings))]
pub(crate) fn plan(
    py: Python<'_>,
    cloud: &Bound<'_, PyAny>,
    hand: &Bound<'_, PyAny>,
    method: &str,
    scene: Option<&Bound<'_, PyAny>>,
    quality: bool,
    settings: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPlanResult> {
    if method != "isf" {
        return Err(invalid(format!("method {method:?} is not available; available: isf")));
    }
    let hand_model = match hand.cast::<PyHand>() {
        Ok(h) => h.get().inner.clone(),
        Err(_) => {
            PyHand::load(&hand.extract::<String>().map_err(|_| invalid("hand: a Hand or a name/path"))?)?
        }
    };
    let mut object = cloud_arg(cloud)?;
    let scene = scene.filter(|s| !s.is_none()).map(cloud_arg).transpose()?;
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
            let mut result = Planner::new(&hand_model, &object, scene.as_ref(), &s)?.plan()?;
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
