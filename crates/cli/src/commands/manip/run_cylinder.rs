//! `dexplan manip run --scenario cylinder`: the spatial MIC architecture on the four-finger
//! cylinder task of thesis 8.5 (displacement (4, 4, 11) mm, (0, 0, 0.5) rad), once or over a
//! mass sweep; error profiles (mm, deg) as PNG.

use dexplan_manip::run::{SWEEP_SYNTAX, Sweep};
use dexplan_manip::spatial::{CylinderRunSettings, SpatialRunResult, run_cylinder, run_cylinder_sweep};
use serde_json::json;

use super::run::{RunArgs, checked_horizon, fmt_s};
use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};

const AXES: [&str; 6] = ["x", "y", "z", "rx", "ry", "rz"];

pub(super) fn run(a: RunArgs) -> anyhow::Result<()> {
    if a.controller != "mic" {
        return Err(input_error(format!(
            "--controller '{}' on --scenario cylinder: not yet (accepted: mic; dob and rmc run on planar)",
            a.controller
        )));
    }
    if a.mcap.is_some() {
        return Err(input_error("--mcap on --scenario cylinder: not yet (MCAP logs are written for planar)"));
    }
    let horizon = checked_horizon(a.horizon, 5.0)?;
    let sweep = match &a.sweep {
        Some(s) => Some(s.parse::<Sweep>().map_err(|e| input_error(format!("--sweep: {e}")))?),
        None => None,
    };
    if let Some(p) = &a.plot
        && p.extension().and_then(|e| e.to_str()).is_none_or(|e| !e.eq_ignore_ascii_case("png"))
    {
        return Err(input_error(format!("--plot {}: the plot is a PNG file (*.png)", p.display())));
    }
    for p in a.out.iter().chain(a.plot.iter()) {
        check_writable(p, a.force, &[])?;
    }
    let mut settings = CylinderRunSettings { mass_error: a.mass_error, ..Default::default() };
    settings.scenario.horizon = horizon;
    let bad = |e: dexplan_manip::ManipError| match e {
        dexplan_manip::ManipError::Invalid(m) => input_error(m),
        other => anyhow::anyhow!(other),
    };
    if let Some(sweep) = sweep {
        let (points, runs) = run_cylinder_sweep(&settings, &sweep).map_err(bad)?;
        let settled: Vec<f64> = points.iter().filter_map(|p| p.settling_time).collect();
        let mean = (!settled.is_empty() && settled.len() == points.len())
            .then(|| settled.iter().sum::<f64>() / settled.len() as f64);
        let summary = json!({
            "schema": "dexplan.manip_sweep/1",
            "scenario": "cylinder",
            "controller": "mic",
            "parameter": sweep.parameter,
            "points": points,
            "mean_settling_time": mean,
            "grasps_lost": points.iter().filter(|p| p.grasp_lost).count(),
        });
        if let Some(p) = &a.plot {
            plot_errors(p, &format!("mic, cylinder, mean over {} runs", runs.len()), &runs)?;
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
        println!("mic on cylinder: mass sweep of {} points ({SWEEP_SYNTAX})", points.len());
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
    let res = run_cylinder(&settings).map_err(bad)?;
    if let Some(p) = &a.plot {
        plot_errors(p, "mic, cylinder", std::slice::from_ref(&res))?;
    }
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string(&res)?)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    }
    let summary = json!({
        "scenario": "cylinder",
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
    let axes: Vec<String> =
        AXES.iter().zip(&res.settling_axes).map(|(n, t)| format!("{n} {}", fmt_s(*t))).collect();
    println!(
        "mic on cylinder (mass {:.3} kg, belief {:.3} kg): settling time (5%) {} [{}]",
        res.mass,
        res.nominal_mass,
        fmt_s(res.settling_time),
        axes.join(", ")
    );
    let e = res.final_error;
    println!(
        "final error: ({:.3}, {:.3}, {:.3}) mm, ({:.3}, {:.3}, {:.3}) deg{}",
        e[0] * 1e3,
        e[1] * 1e3,
        e[2] * 1e3,
        e[3].to_degrees(),
        e[4].to_degrees(),
        e[5].to_degrees(),
        if res.grasp_lost { "; the grasp was lost" } else { "" }
    );
    Ok(())
}

/// Pose error profiles (mm, deg) against time, averaged over `runs`.
fn plot_errors(path: &std::path::Path, title: &str, runs: &[SpatialRunResult]) -> anyhow::Result<()> {
    let longest = runs.iter().max_by_key(|r| r.time.len()).map(|r| r.time.clone()).unwrap_or_default();
    let axes: Vec<Vec<(f64, f64)>> = (0..6)
        .map(|k| {
            let scale = if k < 3 { 1e3 } else { 180.0 / std::f64::consts::PI };
            longest
                .iter()
                .enumerate()
                .map(|(i, &t)| {
                    let vals: Vec<f64> =
                        runs.iter().filter_map(|r| r.error.get(i).map(|e| e[k] * scale)).collect();
                    (t, vals.iter().sum::<f64>() / vals.len().max(1) as f64)
                })
                .collect()
        })
        .collect();
    let labels = ["x (mm)", "y (mm)", "z (mm)", "rx (deg)", "ry (deg)", "rz (deg)"];
    let series: Vec<Series> = labels.iter().zip(&axes).map(|(l, p)| Series { label: l, points: p }).collect();
    let spec = PlotSpec {
        title: &format!("pose error, {title}"),
        x_label: "time (s)",
        y_label: "error (mm, deg)",
        log_y: false,
    };
    line_plot_png(path, &spec, &series)
}
