//! Running a controller on a scenario: the loop (controller + environment + recorder),
//! the 5% settling time of the thesis, and parameter sweeps.
//!
//! [`run_planar`] builds the [`PlanarScenario`] with the true object mass
//! `nominal * (1 + mass_error)` and drives it with a [`PlanarController`] that believes the
//! nominal mass, one tick per control period, until the horizon or a lost grasp (the box
//! more than 30 mm from both start and goal). [`settling_time`]: per axis, the last time the
//! error leaves the band of 5% of that axis' step; the run's settling time is the largest.

use std::path::Path;

use dexplan_sim::scenarios::{PlanarReadings, PlanarScenario, planar_pose};
use serde::{Deserialize, Serialize};

use crate::error::{ManipError, Result};
use crate::mic::{ControllerSettings, HighLevel, PlanarController};
use crate::rmc::RobustController;

/// Settings of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// The scenario (its `mass` is replaced by `nominal_mass * (1 + mass_error)`).
    pub scenario: PlanarScenario,
    /// The controller (its `nominal_mass` is the belief).
    pub controller: ControllerSettings,
    /// Relative error of the true mass against the belief (0.2 = 20% heavier).
    pub mass_error: f64,
    /// Settling band, relative to each axis' step (thesis: 0.05).
    pub settling_band: f64,
    /// A synthesised robust controller for RMC (`None`: synthesised from the preset per run).
    pub robust: Option<RobustController>,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            scenario: PlanarScenario::default(),
            controller: ControllerSettings::default(),
            mass_error: 0.0,
            settling_band: 0.05,
            robust: None,
        }
    }
}

/// Time series and summary of one run (`"schema": "dexplan.manip_run/1"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Schema tag.
    pub schema: String,
    /// `"mic"`, `"dob"` or `"rmc"`.
    pub controller: String,
    /// True object mass (kg).
    pub mass: f64,
    /// Mass the controller believed (kg).
    pub nominal_mass: f64,
    /// Start and goal `(x, z, theta)`.
    pub start: [f64; 3],
    /// Goal pose.
    pub goal: [f64; 3],
    /// Tick times (s).
    pub time: Vec<f64>,
    /// Object pose `(x, z, theta)` at every tick.
    pub pose: Vec<[f64; 3]>,
    /// Object force command `F` at every tick.
    pub force: Vec<[f64; 3]>,
    /// Optimised contact forces `(f_t, f_n)` per contact at every tick.
    pub contact_forces: Vec<Vec<f64>>,
    /// Measured normal force per fingertip at every tick (N).
    pub measured_normal: Vec<Vec<f64>>,
    /// Joint torques at every tick (N m).
    pub torque: Vec<Vec<f64>>,
    /// Settling time per axis (s; `None` = not settled).
    pub settling_axes: [Option<f64>; 3],
    /// Settling time of the run (largest over the axes with a step).
    pub settling_time: Option<f64>,
    /// Final pose error `(x, z, theta)`.
    pub final_error: [f64; 3],
    /// Whether the box left the hand.
    pub grasp_lost: bool,
    /// Ticks whose QP did not solve (previous forces kept).
    pub qp_failures: usize,
}

/// The settling time of `error` (one series per axis) against each axis' `step`:
/// the first time after which `|e| <= band |step|` holds to the end; `None` when the last
/// sample is outside the band. Axes with a zero step are skipped (`Some(0)`).
pub fn settling_time(time: &[f64], error: &[[f64; 3]], step: &[f64; 3], band: f64) -> [Option<f64>; 3] {
    let mut out = [Some(0.0); 3];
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

fn overall(axes: &[Option<f64>; 3]) -> Option<f64> {
    axes.iter().try_fold(0.0f64, |m, a| a.map(|v| m.max(v)))
}

/// Runs the planar scenario (see the module docs); `mcap` writes a Foxglove log.
pub fn run_planar(settings: &RunSettings, mcap: Option<&Path>) -> Result<RunResult> {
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
    let mut controller = settings.controller.clone();
    if controller.nominal_inertia.is_none() {
        let h = &scenario.half_extents;
        controller.nominal_inertia = Some(nominal * (h.x * h.x + h.z * h.z) / 3.0);
    }
    let mut ctl = PlanarController::with_robust(
        env.hand(),
        env.fingertips(),
        nalgebra::Isometry3::identity(),
        scenario.goal,
        scenario.control_period,
        controller,
        settings.robust.clone(),
    )?;
    let mut recorder = match mcap {
        Some(p) => Some(crate::record::RunRecorder::create(p, &env)?),
        None => None,
    };
    let start = scenario.start.to_array();
    let goal = scenario.goal.to_array();
    let steps = (scenario.horizon / scenario.control_period).round() as usize;
    let mut r = PlanarReadings::new(env.initial_q().len());
    let mut res = RunResult {
        schema: "dexplan.manip_run/1".into(),
        controller: settings.controller.high_level.name().into(),
        mass,
        nominal_mass: nominal,
        start,
        goal,
        time: Vec::with_capacity(steps + 1),
        pose: Vec::with_capacity(steps + 1),
        force: Vec::with_capacity(steps + 1),
        contact_forces: Vec::with_capacity(steps + 1),
        measured_normal: Vec::with_capacity(steps + 1),
        torque: Vec::with_capacity(steps + 1),
        settling_axes: [None; 3],
        settling_time: None,
        final_error: [0.0; 3],
        grasp_lost: false,
        qp_failures: 0,
    };
    let tips: Vec<usize> = env.fingertips().iter().map(|t| t.link).collect();
    let mut tau = vec![0.0; r.q.len()];
    for k in 0..=steps {
        env.read(&mut r)?;
        tau.copy_from_slice(ctl.tick(&r)?);
        let pose = planar_pose(&r.object_pose).to_array();
        res.time.push(r.time);
        res.pose.push(pose);
        let info = *ctl.last();
        res.force.push([info.force.x, info.force.y, info.force.z]);
        res.contact_forces.push(ctl.contact_forces().iter().copied().collect());
        res.measured_normal.push(
            tips.iter()
                .map(|&l| r.contacts.iter().filter(|c| c.link == l).map(|c| c.normal_force).sum())
                .collect(),
        );
        res.torque.push(tau.clone());
        if !info.qp.solved {
            res.qp_failures += 1;
        }
        if let Some(rec) = recorder.as_mut()
            && k % 10 == 0
        {
            rec.record(&env, &ctl, &r)?;
        }
        let far = |p: &[f64; 3]| ((pose[0] - p[0]).powi(2) + (pose[1] - p[1]).powi(2)).sqrt() > 0.03;
        if far(&start) && far(&goal) {
            res.grasp_lost = true;
            break;
        }
        if k < steps {
            env.apply_torques(&tau)?;
            env.advance()?;
        }
    }
    if let Some(rec) = recorder {
        rec.finish()?;
    }
    let errors: Vec<[f64; 3]> =
        res.pose.iter().map(|p| [p[0] - goal[0], p[1] - goal[1], p[2] - goal[2]]).collect();
    let step = [goal[0] - start[0], goal[1] - start[1], goal[2] - start[2]];
    res.final_error = errors.last().copied().unwrap_or([0.0; 3]);
    if !res.grasp_lost {
        res.settling_axes = settling_time(&res.time, &errors, &step, settings.settling_band);
        res.settling_time = overall(&res.settling_axes);
    }
    Ok(res)
}

/// A parameter sweep `name=from:to:count` (count >= 1 values, evenly spaced, ends included).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// Parameter name (`mass`: relative error of the true mass against the belief).
    pub parameter: String,
    /// The values.
    pub values: Vec<f64>,
}

/// Accepted sweep syntax, for error messages.
pub const SWEEP_SYNTAX: &str = "mass=FROM:TO:COUNT (relative mass error, e.g. mass=-0.4:0.5:10)";

impl std::str::FromStr for Sweep {
    type Err = ManipError;

    fn from_str(s: &str) -> Result<Self> {
        let bad = || ManipError::invalid(format!("bad sweep '{s}': expected {SWEEP_SYNTAX}"));
        let (name, range) = s.split_once('=').ok_or_else(bad)?;
        if name.trim() != "mass" {
            return Err(ManipError::invalid(format!(
                "bad sweep '{s}': unknown parameter '{}'; expected {SWEEP_SYNTAX}",
                name.trim()
            )));
        }
        let parts: Vec<&str> = range.split(':').collect();
        if parts.len() != 3 {
            return Err(bad());
        }
        let from: f64 = parts[0].trim().parse().map_err(|_| bad())?;
        let to: f64 = parts[1].trim().parse().map_err(|_| bad())?;
        let count: usize = parts[2].trim().parse().map_err(|_| bad())?;
        if count == 0 || count > 1000 || !from.is_finite() || !to.is_finite() || from <= -1.0 || to <= -1.0 {
            return Err(ManipError::invalid(format!(
                "bad sweep '{s}': need 1 <= COUNT <= 1000 and mass errors > -1; expected {SWEEP_SYNTAX}"
            )));
        }
        let values = if count == 1 {
            vec![from]
        } else {
            (0..count).map(|i| from + (to - from) * i as f64 / (count - 1) as f64).collect()
        };
        Ok(Sweep { parameter: "mass".into(), values })
    }
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// The swept value.
    pub value: f64,
    /// Settling time (s).
    pub settling_time: Option<f64>,
    /// Settling time per axis.
    pub settling_axes: [Option<f64>; 3],
    /// Final pose error.
    pub final_error: [f64; 3],
    /// Whether the grasp was lost.
    pub grasp_lost: bool,
}

/// Runs `base` once per sweep value; returns the points and the runs. RMC synthesises its
/// robust controller once for the whole sweep.
pub fn run_sweep(base: &RunSettings, sweep: &Sweep) -> Result<(Vec<SweepPoint>, Vec<RunResult>)> {
    let mut base = base.clone();
    if base.controller.high_level == HighLevel::Rmc && base.robust.is_none() {
        base.robust = Some(robust_for(&base)?);
    }
    let mut points = Vec::with_capacity(sweep.values.len());
    let mut runs = Vec::with_capacity(sweep.values.len());
    for &v in &sweep.values {
        let s = RunSettings { mass_error: v, ..base.clone() };
        let r = run_planar(&s, None)?;
        points.push(SweepPoint {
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

/// The robust controller of `settings.controller.rmc_preset` at the scenario's control period.
pub fn robust_for(settings: &RunSettings) -> Result<RobustController> {
    let name = &settings.controller.rmc_preset;
    let preset = crate::lti::RmcPreset::by_name(name).ok_or_else(|| {
        ManipError::invalid(format!("unknown RMC preset '{name}' (accepted: planar, table-8.1)"))
    })?;
    RobustController::from_preset(&preset, settings.scenario.control_period)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_time_is_the_last_exit_from_the_band() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let e = [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.01, 0.0, 0.0], [0.06, 0.0, 0.0], [0.02, 0.0, 0.0]];
        let s = settling_time(&t, &e, &[-1.0, 0.0, 0.0], 0.05);
        assert_eq!(s, [Some(4.0), Some(0.0), Some(0.0)]);
        let e2 = [[1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.01, 0.0, 0.0], [0.02, 0.0, 0.0], [0.06, 0.0, 0.0]];
        assert_eq!(settling_time(&t, &e2, &[1.0, 0.0, 0.0], 0.05)[0], None);
    }

    #[test]
    fn sweep_strings_parse_or_name_the_syntax() {
        let s: Sweep = "mass=-0.4:0.5:10".parse().unwrap();
        assert_eq!(s.values.len(), 10);
        assert!((s.values[0] + 0.4).abs() < 1e-15 && (s.values[9] - 0.5).abs() < 1e-15);
        for bad in ["mass", "inertia=0:1:3", "mass=0:1", "mass=a:1:3", "mass=0:1:0", "mass=-1.5:0:3"] {
            let e = bad.parse::<Sweep>().unwrap_err().to_string();
            assert!(e.contains("mass=FROM:TO:COUNT"), "{bad}: {e}");
        }
    }
}
