//! Python binding of the manipulation runs (`dexplan.manip.run`, thesis 7.3 / 8.5): the planar
//! two-finger scenario and the four-finger cylinder.

use dexplan_manip::mic::{ControllerSettings, HighLevel};
use dexplan_manip::run::{RunSettings, run_planar};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{guard, invalid};

fn rows<'py>(py: Python<'py>, v: &[Vec<f64>], width: usize) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> =
        v.iter().flat_map(|r| (0..width).map(|k| r.get(k).copied().unwrap_or(f64::NAN))).collect();
    let array =
        numpy::ndarray::Array2::from_shape_vec((v.len(), width), flat).expect("width entries per row");
    PyArray2::from_owned_array(py, array)
}

/// Runs a controller on the planar two-finger scenario, the same as `dexplan manip run
/// --scenario planar`: `controller` is `mic`, `dob` or `rmc`, `mass_error` the relative error
/// of the true object mass against the controller's belief, `horizon` the simulated time (s),
/// `rmc_preset` the weights of the RMC design (`planar` or `table-8.1`). Returns a dict of
/// numpy time series (`time` (T,), `pose` / `error` / `force` (T, 3) in (x, z, theta),
/// `contact_forces` (T, 4), `measured_normal` (T, 2), `torque` (T, 4)) and the summary
/// (`settling_time` (s or None), `settling_axes`, `final_error`, `grasp_lost`,
/// `qp_failures`, `mass`, `nominal_mass`, `start`, `goal`, `controller`).
///
/// `scenario="cylinder"` (controller `mic`) runs the four-finger cylinder task of thesis 8.5
/// (`dexplan manip run --scenario cylinder`) with `seed` driving the tactile noise and returns
/// `time` (T,), `position` (T, 3), `error` / `force` (T, 6) in (x, y, z, rx, ry, rz),
/// `measured_normal` (T, 4), `step` (6) and the same summary keys (axes of six).
#[pyfunction]
#[pyo3(signature = (controller="mic", mass_error=0.0, horizon=6.0, rmc_preset="planar", scenario="planar", seed=0))]
pub(crate) fn manip_run<'py>(
    py: Python<'py>,
    controller: &str,
    mass_error: f64,
    horizon: f64,
    rmc_preset: &str,
    scenario: &str,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    match scenario {
        "planar" => {}
        "cylinder" => return cylinder(py, controller, mass_error, horizon, seed),
        other => return Err(invalid(format!("scenario '{other}': expected planar or cylinder"))),
    }
    let high_level = match controller {
        "mic" => HighLevel::Mic,
        "dob" => HighLevel::Dob,
        "rmc" => HighLevel::Rmc,
        other => return Err(invalid(format!("controller '{other}': expected mic, dob or rmc"))),
    };
    if !(horizon.is_finite() && horizon > 0.0 && horizon <= 600.0) {
        return Err(invalid(format!("horizon {horizon}: must be in (0, 600] s")));
    }
    if !mass_error.is_finite() {
        return Err(invalid(format!("mass_error {mass_error} must be finite")));
    }
    let mut settings = RunSettings {
        controller: ControllerSettings { high_level, rmc_preset: rmc_preset.into(), ..Default::default() },
        mass_error,
        ..Default::default()
    };
    settings.scenario.horizon = horizon;
    let r = guard(|| py.detach(|| run_planar(&settings, None)).map_err(|e| invalid(e.to_string())))?;
    let d = PyDict::new(py);
    let to_rows = |v: &[[f64; 3]]| v.iter().map(|p| p.to_vec()).collect::<Vec<_>>();
    let error: Vec<Vec<f64>> = r.pose.iter().map(|p| (0..3).map(|k| p[k] - r.goal[k]).collect()).collect();
    d.set_item("time", PyArray1::from_slice(py, &r.time))?;
    d.set_item("pose", rows(py, &to_rows(&r.pose), 3))?;
    d.set_item("error", rows(py, &error, 3))?;
    d.set_item("force", rows(py, &to_rows(&r.force), 3))?;
    let nf = r.contact_forces.first().map_or(0, Vec::len);
    d.set_item("contact_forces", rows(py, &r.contact_forces, nf))?;
    let nm = r.measured_normal.first().map_or(0, Vec::len);
    d.set_item("measured_normal", rows(py, &r.measured_normal, nm))?;
    let nt = r.torque.first().map_or(0, Vec::len);
    d.set_item("torque", rows(py, &r.torque, nt))?;
    d.set_item("settling_time", r.settling_time)?;
    d.set_item("settling_axes", r.settling_axes.to_vec())?;
    d.set_item("final_error", r.final_error.to_vec())?;
    d.set_item("grasp_lost", r.grasp_lost)?;
    d.set_item("qp_failures", r.qp_failures)?;
    d.set_item("mass", r.mass)?;
    d.set_item("nominal_mass", r.nominal_mass)?;
    d.set_item("start", r.start.to_vec())?;
    d.set_item("goal", r.goal.to_vec())?;
    d.set_item("controller", &r.controller)?;
    Ok(d)
}

fn cylinder<'py>(
    py: Python<'py>,
    controller: &str,
    mass_error: f64,
    horizon: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    use dexplan_manip::spatial::{CylinderRunSettings, run_cylinder};
    if controller != "mic" {
        return Err(invalid(format!("controller '{controller}' on the cylinder: not yet (expected mic)")));
    }
    if !(horizon.is_finite() && horizon > 0.0 && horizon <= 600.0) {
        return Err(invalid(format!("horizon {horizon}: must be in (0, 600] s")));
    }
    if !mass_error.is_finite() {
        return Err(invalid(format!("mass_error {mass_error} must be finite")));
    }
    let mut settings = CylinderRunSettings { mass_error, seed, ..Default::default() };
    settings.scenario.horizon = horizon;
    let r = guard(|| py.detach(|| run_cylinder(&settings)).map_err(|e| invalid(e.to_string())))?;
    let d = PyDict::new(py);
    d.set_item("time", PyArray1::from_slice(py, &r.time))?;
    let pos: Vec<Vec<f64>> = r.position.iter().map(|p| p.to_vec()).collect();
    d.set_item("position", rows(py, &pos, 3))?;
    let err: Vec<Vec<f64>> = r.error.iter().map(|p| p.to_vec()).collect();
    d.set_item("error", rows(py, &err, 6))?;
    let force: Vec<Vec<f64>> = r.force.iter().map(|p| p.to_vec()).collect();
    d.set_item("force", rows(py, &force, 6))?;
    let nm = r.measured_normal.first().map_or(0, Vec::len);
    d.set_item("measured_normal", rows(py, &r.measured_normal, nm))?;
    d.set_item("step", r.step.to_vec())?;
    d.set_item("settling_time", r.settling_time)?;
    d.set_item("settling_axes", r.settling_axes.to_vec())?;
    d.set_item("final_error", r.final_error.to_vec())?;
    d.set_item("grasp_lost", r.grasp_lost)?;
    d.set_item("qp_failures", r.qp_failures)?;
    d.set_item("mass", r.mass)?;
    d.set_item("nominal_mass", r.nominal_mass)?;
    d.set_item("controller", &r.controller)?;
    d.set_item("scenario", &r.scenario)?;
    Ok(d)
}
