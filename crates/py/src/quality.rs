//! Grasp-quality metrics over contacts given as numpy arrays.

use dexplan_grasp::GraspError;
use dexplan_grasp::quality::exact_cone::DEFAULT_SOCP_DELTA;
use dexplan_grasp::quality::force_closure::DEFAULT_LP_DELTA;
use dexplan_grasp::quality::{
    Contact, ContactModel, GraspMap, GspQuality, WrenchSettings, WrenchSpace, characteristic_length,
    contact_centroid, contact_polygon_quality, ferrari_canny_epsilon_inf, force_closure_exact,
    force_closure_lp,
};
use nalgebra::Point3;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{points_from_py, vectors_from_py};
use crate::errors::{InternalError, guard, invalid};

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
    let d = PyDict::new(py);
    guard(|| {
        let (space, lp, exact, map, gsp, epsilon_inf) = py
            .detach(|| -> Result<_, GraspError> {
                let space = WrenchSpace::new(&contacts, &settings)?;
                let lp = force_closure_lp(space.wrenches(), DEFAULT_LP_DELTA)?;
                let exact = force_closure_exact(&contacts, &settings, DEFAULT_SOCP_DELTA)?;
                let map = GraspMap::new(&contacts, &settings)?;
                let gsp = GspQuality::of_space(&space, contacts.len());
                let epsilon_inf = ferrari_canny_epsilon_inf(&contacts, &settings).ok();
                Ok((space, lp, exact, map, gsp, epsilon_inf))
            })
            .map_err(grasp_err)?;
        d.set_item("epsilon", space.epsilon())?;
        d.set_item("epsilon_inf", epsilon_inf)?;
        d.set_item("volume", space.volume())?;
        d.set_item("force_closure", space.epsilon() > 0.0)?;
        d.set_item("force_closure_lp", lp.force_closure)?;
        d.set_item("force_closure_exact", exact.force_closure)?;
        d.set_item("exact_cone_margin", exact.margin.is_finite().then_some(exact.margin))?;
        d.set_item("q_vol", map.q_vol())?;
        d.set_item("isotropy", map.isotropy())?;
        d.set_item("q_o", contact_polygon_quality(&positions))?;
        d.set_item("q_gsp", gsp.q_gsp)?;
        d.set_item("q_cond", gsp.q_cond)?;
        d.set_item("q_in", gsp.q_in)?;
        d.set_item("torque_scale", scale)?;
        Ok(())
    })?;
    Ok(d)
}
