//! Python binding of the ch. 9 finger-gait planner step (`dexplan.manip.gait_step`).

use dexplan_manip::gaits::{GaitSettings, TipContact, gait_step as step};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::{points_from_py, vectors_from_py};
use crate::errors::{guard, invalid};
use crate::sim::hand_arg;

/// One finger-gait planner step (thesis ch. 9), the same as `dexplan manip gait`: the quality
/// analysis (9.1) per finger, the free finger (never one whose release loses force closure) and
/// its LP (9.6) joint velocity and velocity-force (9.7) torques. `points` / `normals` (F, 3):
/// one contact per finger in the palm frame, normals into the object; `in_contact` (F,) marks
/// the touching fingertips (default all), `forces` (F,) their measured normal forces (N), `mu`
/// the friction coefficient of the force-closure check (default: the thesis planner's 0.5236).
/// Returns a dict: `quality`, `q_o`, `q_h`, `free_finger` (int or None), `free_dofs`,
/// `qdot_des` (numpy), `torque` (numpy, every DOF), `quality_rate`, `tangency_relaxed`, and
/// `fingers` (list of dicts: name, in_contact, manipulability, remaining_quality,
/// remaining_force_closure).
#[pyfunction]
#[pyo3(signature = (hand, q, points, normals, in_contact=None, forces=None, mu=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gait_step<'py>(
    py: Python<'py>,
    hand: &Bound<'py, PyAny>,
    q: Vec<f64>,
    points: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    in_contact: Option<Vec<bool>>,
    forces: Option<Vec<f64>>,
    mu: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = hand_arg(hand)?;
    let pts = points_from_py(points, "points")?;
    let nrm = vectors_from_py(normals, "normals")?;
    let f = pts.len();
    let in_contact = in_contact.unwrap_or_else(|| vec![true; f]);
    let forces = forces.unwrap_or_else(|| vec![0.0; f]);
    if nrm.len() != f || in_contact.len() != f || forces.len() != f {
        return Err(invalid(format!(
            "{f} points but {} normals, {} in_contact flags and {} forces",
            nrm.len(),
            in_contact.len(),
            forces.len()
        )));
    }
    let mut settings = GaitSettings::default();
    let mu = mu.unwrap_or(settings.quality.mu);
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(invalid(format!("mu {mu} must be finite and >= 0")));
    }
    let contacts: Vec<Option<TipContact>> = (0..f)
        .map(|i| {
            in_contact[i].then_some(TipContact { point: pts[i], normal: nrm[i], normal_force: forces[i] })
        })
        .collect();
    settings.quality.mu = mu;
    let r =
        guard(|| py.detach(|| step(&model, &q, &contacts, &settings)).map_err(|e| invalid(e.to_string())))?;
    let d = PyDict::new(py);
    d.set_item("quality", r.quality.total)?;
    d.set_item("q_o", r.quality.object)?;
    d.set_item("q_h", r.quality.hand)?;
    d.set_item("free_finger", r.free_finger)?;
    d.set_item("free_dofs", r.free_dofs.clone())?;
    d.set_item("qdot_des", PyArray1::from_slice(py, &r.qdot_des))?;
    d.set_item("torque", PyArray1::from_slice(py, &r.torque))?;
    d.set_item("quality_rate", r.quality_rate)?;
    d.set_item("tangency_relaxed", r.tangency_relaxed)?;
    let fingers = PyList::empty(py);
    for fr in &r.fingers {
        let e = PyDict::new(py);
        e.set_item("name", &fr.name)?;
        e.set_item("in_contact", fr.in_contact)?;
        e.set_item("manipulability", fr.manipulability)?;
        e.set_item("remaining_quality", fr.remaining_quality)?;
        e.set_item("remaining_force_closure", fr.remaining_force_closure)?;
        fingers.append(e)?;
    }
    d.set_item("fingers", fingers)?;
    Ok(d)
}

/// The closed-loop lift-and-rotate task of thesis 9.4 on the four-finger cylinder, the same as
/// `dexplan manip gait run --scenario rotate-cylinder`: `gaits` switches the finger-gait stage,
/// `target` is the rotation to reach (deg), `rate` the rotation rate (rad/s), `seed` the seed
/// of the tactile noise. Returns a dict of numpy time series sampled every 20 ms (`time`,
/// `rotation` and `reference_rotation` (rad), `position_error` (m), `orientation_error` (rad),
/// `quality` (NaN without gaits), `free_finger` (-1 = none), `fingers_in_contact`) and the
/// summary (`max_rotation`, `reached_target`, `grasp_lost`, `stall_time`, `stall_rotation`,
/// `max_position_error`, `max_orientation_error`, `gaits_started`, `unsafe_releases`).
#[pyfunction]
#[pyo3(signature = (scenario="rotate-cylinder", gaits=true, target=360.0, rate=0.2, seed=0))]
pub(crate) fn gait_run<'py>(
    py: Python<'py>,
    scenario: &str,
    gaits: bool,
    target: f64,
    rate: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    use dexplan_manip::gaits::{RotateSettings, run_rotate};
    if scenario != "rotate-cylinder" {
        return Err(invalid(format!("scenario '{scenario}': expected rotate-cylinder")));
    }
    if !(target.is_finite() && target > 0.0 && target <= 3600.0) {
        return Err(invalid(format!("target {target}: must be in (0, 3600] deg")));
    }
    if !(rate.is_finite() && rate > 0.0 && rate <= 5.0) {
        return Err(invalid(format!("rate {rate}: must be in (0, 5] rad/s")));
    }
    let settings = RotateSettings { gaits, target: target.to_radians(), rate, seed, ..Default::default() };
    let r = guard(|| py.detach(|| run_rotate(&settings)).map_err(|e| invalid(e.to_string())))?;
    let d = PyDict::new(py);
    d.set_item("time", PyArray1::from_slice(py, &r.time))?;
    d.set_item("rotation", PyArray1::from_slice(py, &r.rotation))?;
    d.set_item("reference_rotation", PyArray1::from_slice(py, &r.reference_rotation))?;
    d.set_item("position_error", PyArray1::from_slice(py, &r.position_error))?;
    d.set_item("orientation_error", PyArray1::from_slice(py, &r.orientation_error))?;
    d.set_item("quality", PyArray1::from_slice(py, &r.quality))?;
    d.set_item("free_finger", PyArray1::from_slice(py, &r.free_finger))?;
    let nc: Vec<u64> = r.fingers_in_contact.iter().map(|&n| n as u64).collect();
    d.set_item("fingers_in_contact", PyArray1::from_slice(py, &nc))?;
    d.set_item("max_rotation", r.max_rotation)?;
    d.set_item("reached_target", r.reached_target)?;
    d.set_item("grasp_lost", r.grasp_lost)?;
    d.set_item("stall_time", r.stall_time)?;
    d.set_item("stall_rotation", r.stall_rotation)?;
    d.set_item("max_position_error", r.max_position_error)?;
    d.set_item("max_orientation_error", r.max_orientation_error)?;
    d.set_item("gaits_started", r.gaits_started)?;
    d.set_item("unsafe_releases", r.unsafe_releases)?;
    d.set_item("gaits", r.gaits)?;
    Ok(d)
}
