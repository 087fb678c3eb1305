//! `dexplan manip run`: the ch. 7 architecture (MIC, the DOB baseline or the ch. 8 robust
//! controller + the contact-force QP) on the planar two-finger scenario, once or over a mass
//! sweep; error profiles as PNG in the style of thesis Figs. 8.6/8.9.

use std::path::PathBuf;

use clap::Args;
use dexplan_manip::mic::{ControllerSettings, HighLevel};
use dexplan_manip::run::{RunResult, RunSettings, SWEEP_SYNTAX, Sweep, run_planar, run_sweep};
use serde_json::json;

use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};

/// `dexplan manip run` arguments.
#[derive(Debug, Args)]
pub(crate) struct RunArgs {
    /// Scenario: `planar` (two-finger 4-DOF hand, 0.5 kg box, thesis 7.3) or `cylinder`
    /// (four-finger 12-DOF hand, 0.535 kg cylinder, thesis 8.5; controller `mic`).
    #[arg(long, default_value = "planar")]
    pub(super) scenario: String,
    /// High-level controller: `mic` (modified impedance control), `dob` (disturbance observer)
    /// or `rmc` (robust manipulation controller, ch. 8).
    #[arg(long, default_value = "mic")]
    pub(super) controller: String,
    /// Weights of the RMC design: `planar` (this project's) or `table-8.1` (the thesis').
    #[arg(long, default_value = "planar")]
    pub(super) rmc_preset: String,
    /// Relative error of the true object mass against the controller's belief (0.2 = 20% heavier).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub(super) mass_error: f64,
    /// Sweep the mass error: `mass=FROM:TO:COUNT`, e.g. `mass=-0.4:0.5:10`.
    #[arg(long)]
    pub(super) sweep: Option<String>,
    /// Simulated time per run (s; default 6 planar, 5 cylinder).
    #[arg(long)]
    pub(super) horizon: Option<f64>,
    /// Write the time series (or the sweep) as JSON.
    #[arg(long, value_name = "JSON")]
    pub(super) out: Option<PathBuf>,
    /// Record the run as MCAP (Foxglove schemas; not with --sweep).
    #[arg(long, value_name = "MCAP")]
    pub(super) mcap: Option<PathBuf>,
    /// Plot the pose error profiles (mm, deg) as PNG; a sweep plots the mean over its runs.
    #[arg(long, value_name = "PNG")]
    pub(super) plot: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub(super) force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub(super) json: bool,
}

/// `--horizon` or `default`, in (0, 600] s.
pub(super) fn checked_horizon(h: Option<f64>, default: f64) -> anyhow::Result<f64> {
    let h = h.unwrap_or(default);
    if !(h.is_finite() && h > 0.0 && h <= 600.0) {
        return Err(input_error(format!("--horizon {h}: must be in (0, 600] s")));
    }
    Ok(h)
}

pub(super) fn fmt_s(t: Option<f64>) -> String {
    t.map_or_else(|| "not settled".into(), |v| format!("{v:.3} s"))
}

pub(crate) fn run(a: RunArgs) -> anyhow::Result<()> {
    match a.scenario.as_str() {
        "planar" => {}
        "cylinder" => return super::run_cylinder::run(a),
        other => {
            return Err(input_error(format!(
                "--scenario '{other}': unknown scenario (accepted: planar, cylinder)"
            )));
        }
    }
    let high_level = match a.controller.as_str() {
        "mic" => HighLevel::Mic,
        "dob" => HighLevel::Dob,
        "rmc" => HighLevel::Rmc,
        other => {
            return Err(input_error(format!(
                "--controller '{other}': unknown controller (accepted: mic, dob, rmc)"
            )));
        }
    };
    if !matches!(a.rmc_preset.as_str(), "planar" | "table-8.1") {
        return Err(input_error(format!(
            "--rmc-preset '{}': unknown preset (accepted: planar, table-8.1)",
            a.rmc_preset
        )));
    }
    let horizon = checked_horizon(a.horizon, 6.0)?;
    let sweep = match &a.sweep {
        Some(s) => Some(s.parse::<Sweep>().map_err(|e| input_error(format!("--sweep: {e}")))?),
        None => None,
    };
    if sweep.is_some() && a.mcap.is_some() {
        return Err(input_error(format!("--mcap records one run; drop it or --sweep ({SWEEP_SYNTAX})")));
    }
    if let Some(p) = &a.plot
        && p.extension().and_then(|e| e.to_str()).is_none_or(|e| !e.eq_ignore_ascii_case("png"))
    {
        return Err(input_error(format!("--plot {}: the plot is a PNG file (*.png)", p.display())));
    }
    for p in a.out.iter().chain(a.mcap.iter()).chain(a.plot.iter()) {
        check_writable(p, a.force, &[])?;
    }
    let mut settings = RunSettings {
        controller: ControllerSettings { high_level, rmc_preset: a.rmc_preset.clone(), ..Default::default() },
        mass_error: a.mass_error,
        ..Default::default()
    };
    settings.scenario.horizon = horizon;
    let bad = |e: dexplan_manip::ManipError| match e {
        dexplan_manip::ManipError::Invalid(m) => input_error(m),
        other => anyhow::anyhow!(other),
    };
    if let Some(sweep) = sweep {
        let (points, runs) = run_sweep(&settings, &sweep).map_err(bad)?;
        let settled: Vec<f64> = points.iter().filter_map(|p| p.settling_time).collect();
        let mean = (!settled.is_empty() && settled.len() == points.len())
            .then(|| settled.iter().sum::<f64>() / settled.len() as f64);
        let summary = json!({
            "schema": "dexplan.manip_sweep/1",
            "scenario": a.scenario,
            "controller": high_level.name(),
            "parameter": sweep.parameter,
            "points": points,
            "mean_settling_time": mean,
            "grasps_lost": points.iter().filter(|p| p.grasp_lost).count(),
        });
        if let Some(p) = &a.plot {
            plot_errors(p, &format!("{} mean over {} runs", high_level.name(), runs.len()), &runs)?;
        }
        if let Some(out) = &a.out {
            let mut full = summary.clone();
            full["runs"] = serde_json::to_value(&runs)?;
            std::fs::write(out, serde_json::to_string(&full)?)
                .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
        }
        if a.json {
            return print_json(&summary);
        }
        println!("{} on {}: mass sweep of {} points", high_level.name(), a.scenario, points.len());
        for p in &points {
            println!(
                "  mass error {:+.3}: settling {}{}",
                p.value,
                fmt_s(p.settling_time),
                if p.grasp_lost { " (grasp lost)" } else { "" }
            );
        }
        println!("mean settling time (5%): {}", fmt_s(mean));
        return Ok(());
    }
    let res = run_planar(&settings, a.mcap.as_deref()).map_err(bad)?;
    if let Some(p) = &a.plot {
        plot_errors(p, res.controller.as_str(), std::slice::from_ref(&res))?;
    }
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string(&res)?)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    }
    let summary = json!({
        "scenario": a.scenario,
        "controller": res.controller,
        "mass": res.mass,
        "nominal_mass": res.nominal_mass,
        "settling_time": res.settling_time,
        "settling_axes": res.settling_axes,
        "final_error": res.final_error,
        "grasp_lost": res.grasp_lost,
        "qp_failures": res.qp_failures,
        "ticks": res.time.len(),
    });
    if a.json {
        return print_json(&summary);
    }
    println!(
        "{} on {} (mass {:.3} kg, belief {:.3} kg): settling time (5%) {} [x {}, z {}, theta {}]",
        res.controller,
        a.scenario,
        res.mass,
        res.nominal_mass,
        fmt_s(res.settling_time),
        fmt_s(res.settling_axes[0]),
        fmt_s(res.settling_axes[1]),
        fmt_s(res.settling_axes[2])
    );
    println!(
        "final error: x {:.3} mm, z {:.3} mm, theta {:.3} deg{}",
        res.final_error[0] * 1e3,
        res.final_error[1] * 1e3,
        res.final_error[2].to_degrees(),
        if res.grasp_lost { "; the grasp was lost" } else { "" }
    );
    Ok(())
}

/// Pose error profiles (x, z in mm, theta in deg) against time, averaged over `runs` (the solid
/// lines of thesis Figs. 8.6/8.9); runs that ended early (lost grasp) count while they last.
fn plot_errors(path: &std::path::Path, title: &str, runs: &[RunResult]) -> anyhow::Result<()> {
    let longest = runs.iter().max_by_key(|r| r.time.len()).map(|r| r.time.clone()).unwrap_or_default();
    let scale = [1e3, 1e3, 180.0 / std::f64::consts::PI];
    let axes: Vec<Vec<(f64, f64)>> = (0..3)
        .map(|k| {
            longest
                .iter()
                .enumerate()
                .map(|(i, &t)| {
                    let vals: Vec<f64> = runs
                        .iter()
                        .filter_map(|r| r.pose.get(i).map(|p| (p[k] - r.goal[k]) * scale[k]))
                        .collect();
                    (t, vals.iter().sum::<f64>() / vals.len().max(1) as f64)
                })
                .collect()
        })
        .collect();
    let series = [
        Series { label: "x (mm)", points: &axes[0] },
        Series { label: "z (mm)", points: &axes[1] },
        Series { label: "theta (deg)", points: &axes[2] },
    ];
    let spec = PlotSpec {
        title: &format!("pose error, {title}"),
        x_label: "time (s)",
        y_label: "error (mm, deg)",
        log_y: false,
    };
    line_plot_png(path, &spec, &series)
}
