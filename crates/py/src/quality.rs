//! Grasp-quality metrics over contacts given as numpy arrays.

use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::GraspError;
use dexplan_grasp::quality::{
    Contact, ContactModel, EvaluatorSettings, GraspEvaluator, GraspMetrics, RobustMetrics, RobustSettings,
    WrenchSettings, characteristic_length, contact_centroid,
};
use nalgebra::Point3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

use crate::arrays::{points_from_py, vectors_from_py};
use crate::cloud::PyPointCloud;
use crate::errors::{InternalError, guard, invalid};

/// The metrics of one grasp as the dict `grasp_quality` and `evaluate_grasps` return.
fn metrics_dict<'py>(
    py: Python<'py>,
    m: &GraspMetrics,
    robust: Option<RobustMetrics>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("contacts", m.contacts)?;
    d.set_item("epsilon", m.epsilon)?;
    d.set_item("epsilon_inf", m.epsilon_inf)?;
    d.set_item("volume", m.volume)?;
    d.set_item("force_closure", m.force_closure)?;
    d.set_item("force_closure_lp", m.force_closure_lp)?;
    d.set_item("force_closure_exact", m.force_closure_exact)?;
    d.set_item("exact_cone_margin", m.exact_cone_margin)?;
    d.set_item("q_vol", m.q_vol)?;
    d.set_item("isotropy", m.isotropy)?;
    d.set_item("q_o", m.q_o)?;
    d.set_item("q_gsp", m.gsp.q_gsp)?;
    d.set_item("q_cond", m.gsp.q_cond)?;
    d.set_item("q_in", m.gsp.q_in)?;
    if let Some(r) = robust {
        d.set_item("robust_epsilon", r.epsilon)?;
        d.set_item("robust_q_gsp", r.q_gsp)?;
    }
    Ok(d)
}

/// Every quality metric of planned grasps of `hand` on the object `cloud` (a `PointCloud`; normals
/// are estimated, outward, when it has none), as `dexplan quality` computes them: contacts are
/// extracted as in thesis ch. 6 (hand-surface points within `contact_distance` of the object, normal
/// alignment filter, one k-means contact per touching link) with `model` ("soft" by default, "pcwf",
/// "frictionless"); torques about the cloud centroid, scaled by its characteristic length.
/// `grasps` is a `PlanResult` or a sequence of `Grasp`s (anything with `palm` and `q`). Returns one
/// dict per grasp with the keys of `grasp_quality` plus `contacts`; with `robust` = N_t > 0 also
/// `robust_epsilon` and `robust_q_gsp`, means over N_t configurations perturbed as in ch. 6
/// (seeded by `robust_seed`). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (hand, grasps, cloud, model="soft", mu=0.5, torsional_mu=0.005, cone_edges=8, contact_distance=0.005, robust=0, robust_seed=0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate_grasps<'py>(
    py: Python<'py>,
    hand: &Bound<'py, PyAny>,
    grasps: &Bound<'py, PyAny>,
    cloud: &Bound<'py, PyAny>,
    model: &str,
    mu: f64,
    torsional_mu: f64,
    cone_edges: usize,
    contact_distance: f64,
    robust: usize,
    robust_seed: u64,
) -> PyResult<Bound<'py, PyList>> {
    let hand = crate::sim::hand_arg(hand)?;
    let grasps = if grasps.hasattr("grasps")? { grasps.getattr("grasps")? } else { grasps.clone() };
    let configs = grasps
        .try_iter()
        .map_err(|_| invalid("grasps: a PlanResult or a sequence of Grasp objects"))?
        .map(|g| crate::sim::config_arg(&hand, &g?, None))
        .collect::<PyResult<Vec<_>>>()?;
    let cloud = cloud.cast::<PyPointCloud>().map_err(|_| invalid("cloud: a PointCloud"))?.get().inner.clone();
    let settings =
        EvaluatorSettings { model: contact_model(model, mu, torsional_mu)?, cone_edges, contact_distance };
    let robust =
        (robust > 0).then(|| RobustSettings { samples: robust, seed: robust_seed, ..Default::default() });
    let rows = guard(|| {
        py.detach(|| -> Result<Vec<_>, GraspError> {
            let cloud = if cloud.has_normals() {
                cloud
            } else {
                estimate_normals(&cloud, 15, NormalOrientation::Outward)?
            };
            let normals = cloud.normals().unwrap_or_default();
            let evaluator = GraspEvaluator::new(&hand, cloud.points(), normals, &settings)?;
            // Grasps are independent: evaluated in parallel, collected in order.
            configs
                .par_iter()
                .map_init(
                    || evaluator.posed_buffers(),
                    |posed, c| {
                        let m = evaluator.evaluate(c, posed)?;
                        let r = robust.as_ref().map(|r| evaluator.robust(c, r, posed)).transpose()?;
                        Ok((m, r))
                    },
                )
                .collect()
        })
        .map_err(grasp_err)
    })?;
    let list = PyList::empty(py);
    for (m, r) in &rows {
        list.append(metrics_dict(py, m, *r)?)?;
    }
    Ok(list)
}

/// Converts a grasp error to the matching Python exception (same message as the CLI).
pub(crate) fn grasp_err(err: GraspError) -> PyErr {
    match err {
        GraspError::Geometry(g) => crate::errors::geometry_err(g),
        GraspError::Parse { .. } => crate::errors::ParseError::new_err(err.to_string()),
        e if e.is_input_error() => invalid(e.to_string()),
        e => InternalError::new_err(e.to_string()),
    }
}

fn contact_model(model: &str, mu: f64, torsional_mu: f64) -> PyResult<ContactModel> {
    Ok(match model {
        "frictionless" => ContactModel::Frictionless,
        "pcwf" | "point" => ContactModel::PointWithFriction { mu },
        "soft" | "soft_finger" => ContactModel::SoftFinger { mu, torsional_mu },
        other => {
            return Err(invalid(format!("model must be 'frictionless', 'pcwf' or 'soft', got {other:?}")));
        }
    })
}

/// Every quality metric of a grasp given by contact `points` (N, 3) and `normals` (N, 3) pointing
/// INTO the object.
///
/// `model` is "frictionless", "pcwf" (point contact with friction `mu`) or "soft" (plus torsional
/// friction `torsional_mu`, metres). Torques are taken about `center` (default: contact centroid) and
/// divided by `torque_scale` (default: the largest contact distance from the centre). The linearised
/// friction cones start at `tangents` (N, 3) when given, so that they move with the grasp. Returns a dict:
/// epsilon (Ferrari-Canny, L1), epsilon_inf (L-infinity; None when its hull fails on a grasp too large
/// for the explicit fallback), volume, force_closure (hull), force_closure_lp (clarabel cross-check),
/// force_closure_exact / exact_cone_margin (exact Coulomb cones, soft fingers with the torsion bound
/// |tau| <= gamma f_n; clarabel SOCP; the margin is None when no balancing force exists),
/// q_vol = sqrt(det G G^T), isotropy = sigma_min / sigma_max, q_o (contact polygon area),
/// q_gsp / q_cond / q_in (thesis eq. 6.13).
#[pyfunction]
#[pyo3(signature = (points, normals, model="pcwf", mu=0.5, torsional_mu=0.005, cone_edges=8, torque_scale=None, center=None, tangents=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn grasp_quality<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    model: &str,
    mu: f64,
    torsional_mu: f64,
    cone_edges: usize,
    torque_scale: Option<f64>,
    center: Option<[f64; 3]>,
    tangents: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let positions = points_from_py(points, "points")?;
    let normals = vectors_from_py(normals, "normals")?;
    if positions.len() != normals.len() {
        return Err(invalid(format!("{} points but {} normals", positions.len(), normals.len())));
    }
    let model = contact_model(model, mu, torsional_mu)?;
    let mut contacts = positions
        .iter()
        .zip(&normals)
        .map(|(p, n)| Contact::new(*p, *n, model))
        .collect::<Result<Vec<_>, _>>()
        .map_err(grasp_err)?;
    if let Some(t) = tangents.filter(|t| !t.is_none()) {
        let tangents = vectors_from_py(t, "tangents")?;
        if tangents.len() != contacts.len() {
            return Err(invalid(format!("{} tangents for {} contacts", tangents.len(), contacts.len())));
        }
        contacts = contacts.into_iter().zip(tangents).map(|(c, t)| c.with_tangent(t)).collect();
    }
    let center = match center {
        Some(c) if c.iter().all(|v| v.is_finite()) => Point3::from(c),
        Some(c) => return Err(invalid(format!("center: non-finite {c:?}"))),
        None => contact_centroid(&contacts),
    };
    let scale = torque_scale.unwrap_or_else(|| characteristic_length(&positions, &center));
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let settings = WrenchSettings { cone_edges, torque_scale: scale, center };
    let metrics = guard(|| py.detach(|| GraspMetrics::of_contacts(&contacts, &settings)).map_err(grasp_err))?;
    let d = metrics_dict(py, &metrics, None)?;
    d.set_item("torque_scale", scale)?;
    Ok(d)
}
