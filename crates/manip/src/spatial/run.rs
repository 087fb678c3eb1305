//! Running the spatial controller on the cylinder scenario (thesis 8.5, "Robustness to
//! Uncertainties": displacement (4, 4, 11) mm and (0, 0, 0.5) rad): the loop, the 5% settling
//! time per axis and mass sweeps.
//!
//! [`run_cylinder`] builds the [`CylinderScenario`] with the true mass
//! `nominal * (1 + mass_error)`, steps the reference to the goal at t = 0 (as the planar task)
//! and ticks a [`SpatialController`] every control period until the horizon or a lost grasp
//! (the object more than 20 mm from both start and goal, or fewer than three fingers touching
//! it for 0.2 s).

use dexplan_sim::scenarios::{CylinderReadings, CylinderScenario};
use nalgebra::{Isometry3, Vector6};
use serde::{Deserialize, Serialize};

use super::controller::{SpatialController, SpatialSettings};
use super::grasp::rotation_error;
use crate::error::{ManipError, Result};

/// Settings of one cylinder run.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderRunSettings {
    /// The scenario (its `mass` is replaced by `nominal_mass * (1 + mass_error)`).
    pub scenario: CylinderScenario,
    /// The controller (its `nominal_mass` is the belief).
    pub controller: SpatialSettings,
    /// Relative error of the true mass against the belief.
    pub mass_error: f64,
    /// Settling band relative to each axis' step (thesis 0.05).
    pub settling_band: f64,
    /// Seed of the scenario's tactile noise.
    pub seed: u64,
}

impl Default for CylinderRunSettings {
    fn default() -> Self {
        Self {
            scenario: CylinderScenario::default(),
            controller: SpatialSettings::default(),
            mass_error: 0.0,
            settling_band: 0.05,
            seed: 0,
        }
    }
}

/// Time series and summary of one spatial run (`"schema": "dexplan.manip_run_spatial/1"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpatialRunResult {
    /// Schema tag.
    pub schema: String,
    /// Scenario name (`cylinder`).
    pub scenario: String,
    /// `"mic"`.
    pub controller: String,
    /// True object mass (kg).
    pub mass: f64,
    /// Mass the controller believed (kg).
    pub nominal_mass: f64,
    /// Goal minus start: `(dx, dy, dz, rx, ry, rz)`.
    pub step: [f64; 6],
    /// Tick times (s).
    pub time: Vec<f64>,
    /// Object position (m) at every tick.
    pub position: Vec<[f64; 3]>,
    /// Pose error `(p_goal - p, log(R_goal R^T))` at every tick.
    pub error: Vec<[f64; 6]>,
    /// Object wrench command at every tick.
    pub force: Vec<[f64; 6]>,
    /// Measured normal force per fingertip at every tick (N).
    pub measured_normal: Vec<Vec<f64>>,
    /// Settling time per axis (s; `None` = not settled).
    pub settling_axes: [Option<f64>; 6],
    /// Settling time of the run (largest over the axes).
    pub settling_time: Option<f64>,
    /// Final pose error.
    pub final_error: [f64; 6],
    /// Whether the object left the hand.
    pub grasp_lost: bool,
    /// Ticks whose QP did not solve.
    pub qp_failures: usize,
}

/// Per axis, the first time after which `|e| <= band |step|` holds to the end (`None` when the
/// last sample is outside the band; `Some(0)` for axes without a step).
pub fn settling_time_axes<const N: usize>(
    time: &[f64],
    error: &[[f64; N]],
    step: &[f64; N],
    band: f64,
) -> [Option<f64>; N] {
    let mut out = [Some(0.0); N];
    for (k, o) in out.iter_mut().enumerate() {
        if step[k] == 0.0 {
            continue;
        }
        let tol = band * step[k].abs();
        match error.iter().rposition(|e| e[k].abs() > tol) {
            None => *o = time.first().copied(),
            Some(i) if i + 1 < time.len() => *o = Some(time[i + 1]),
            Some(_) => *o = None,
        }
    }
    out
}

/// `(p_ref - p, log(R_ref R^T))`.
pub fn pose_error(reference: &Isometry3<f64>, pose: &Isometry3<f64>) -> Vector6<f64> {
    let ep = reference.translation.vector - pose.translation.vector;
    let er = rotation_error(&reference.rotation, &pose.rotation);
    Vector6::new(ep.x, ep.y, ep.z, er.x, er.y, er.z)
}

/// Runs the cylinder set-point task (see the module docs).
pub fn run_cylinder(settings: &CylinderRunSettings) -> Result<SpatialRunResult> {
    let nominal = settings.controller.nominal_mass;
    let mass = nominal * (1.0 + settings.mass_error);
    if !(mass.is_finite() && mass > 0.0) {
        return Err(ManipError::invalid(format!(
            "mass error {} gives a non-positive mass",
            settings.mass_error
        )));
    }
    let mut scenario = settings.scenario.clone();
    scenario.mass = mass;
    let mut env = scenario.build()?;
    env.reset(settings.seed)?;
    let mut ctl = SpatialController::new(
        env.hand(),
        env.fingertips(),
        Isometry3::identity(),
        scenario.control_period,
        settings.controller,
    )?;
    let (start, goal) = (scenario.start, scenario.goal);
    let step: [f64; 6] = pose_error(&goal, &start).into();
    let steps = (scenario.horizon / scenario.control_period).round() as usize;
    let nt = env.fingertips().len();
    let tips: Vec<usize> = env.fingertips().iter().map(|t| t.link).collect();
    let mut r = CylinderReadings::new(env.initial_q().len());
    let mut res = SpatialRunResult {
        schema: "dexplan.manip_run_spatial/1".into(),
        scenario: "cylinder".into(),
        controller: "mic".into(),
        mass,
        nominal_mass: nominal,
        step,
        time: Vec::with_capacity(steps + 1),
        position: Vec::with_capacity(steps + 1),
        error: Vec::with_capacity(steps + 1),
        force: Vec::with_capacity(steps + 1),
        measured_normal: Vec::with_capacity(steps + 1),
        settling_axes: [None; 6],
        settling_time: None,
        final_error: [0.0; 6],
        grasp_lost: false,
        qp_failures: 0,
    };
    let zero = Vector6::zeros();
    let mut tau = vec![0.0; r.q.len()];
    let mut short = 0usize;
    let patience = (0.2 / scenario.control_period).ceil() as usize;
    for k in 0..=steps {
        env.read(&mut r)?;
        tau.copy_from_slice(ctl.tick(&r, &goal, &zero)?);
        let info = *ctl.last();
        let p = r.object_pose.translation.vector;
        res.time.push(r.time);
        res.position.push([p.x, p.y, p.z]);
        res.error.push(info.error.into());
        res.force.push(info.force.into());
        res.measured_normal.push(
            tips.iter()
                .map(|&l| r.contacts.iter().filter(|c| c.link == l).map(|c| c.normal_force).sum())
                .collect(),
        );
        if !info.qp.solved {
            res.qp_failures += 1;
        }
        short = if info.fingers_in_contact < 3.min(nt) { short + 1 } else { 0 };
        let far = |q: &Isometry3<f64>| (q.translation.vector - p).norm() > 0.02;
        if (far(&start) && far(&goal)) || short > patience {
            res.grasp_lost = true;
            break;
        }
        if k < steps {
            env.apply_torques(&tau)?;
            env.advance()?;
        }
    }
    res.final_error = res.error.last().copied().unwrap_or([0.0; 6]);
    if !res.grasp_lost {
        res.settling_axes = settling_time_axes(&res.time, &res.error, &step, settings.settling_band);
        res.settling_time = res.settling_axes.iter().try_fold(0.0f64, |m, a| a.map(|v| m.max(v)));
    }
    Ok(res)
}

/// One point of a cylinder mass sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpatialSweepPoint {
    /// The swept mass error.
    pub value: f64,
    /// Settling time (s).
    pub settling_time: Option<f64>,
    /// Settling time per axis.
    pub settling_axes: [Option<f64>; 6],
    /// Final pose error.
    pub final_error: [f64; 6],
    /// Whether the grasp was lost.
    pub grasp_lost: bool,
}

/// Runs `base` once per value of a mass sweep ([`crate::run::Sweep`]).
pub fn run_cylinder_sweep(
    base: &CylinderRunSettings,
    sweep: &crate::run::Sweep,
) -> Result<(Vec<SpatialSweepPoint>, Vec<SpatialRunResult>)> {
    let mut points = Vec::with_capacity(sweep.values.len());
    let mut runs = Vec::with_capacity(sweep.values.len());
    for &v in &sweep.values {
        let r = run_cylinder(&CylinderRunSettings { mass_error: v, ..base.clone() })?;
        points.push(SpatialSweepPoint {
            value: v,
            settling_time: r.settling_time,
            settling_axes: r.settling_axes,
            final_error: r.final_error,
            grasp_lost: r.grasp_lost,
        });
        runs.push(r);
    }
    Ok((points, runs))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_time_axes_matches_the_planar_definition() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let e = [[1.0, 0.0], [0.5, 0.0], [0.01, 0.0], [0.06, 0.0], [0.02, 0.0]];
        assert_eq!(settling_time_axes(&t, &e, &[-1.0, 0.0], 0.05), [Some(4.0), Some(0.0)]);
    }
}
