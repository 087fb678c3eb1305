//! `dexplan manip gait run`: the closed-loop lift-and-rotate task of thesis 9.4 on the
//! four-finger cylinder (`rotate-cylinder`), with the finger-gait stage or without it
//! (`--no-gaits`); error and quality profiles as PNG.

use std::path::PathBuf;

use clap::Args;
use dexplan_manip::gaits::{GaitRunResult, RotateSettings, run_rotate};
use serde_json::json;

use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};

/// `dexplan manip gait run` arguments.
#[derive(Debug, Args)]
pub(crate) struct GaitRunArgs {
    /// Scenario: `rotate-cylinder` (lift 11 mm, rotate about z at 0.2 rad/s, thesis 9.4).
    #[arg(long, default_value = "rotate-cylinder")]
    scenario: String,
    /// Run without the finger-gait stage (every finger stays on the manipulation controller).
    #[arg(long)]
    no_gaits: bool,
    /// Target rotation (deg).
    #[arg(long, default_value_t = 360.0)]
    target: f64,
    /// Rotation rate about z (rad/s).
    #[arg(long, default_value_t = 0.2)]
    rate: f64,
    /// Seed of the tactile noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write the time series as JSON (schema dexplan.gait_run/1).
    #[arg(long, value_name = "JSON")]
    out: Option<PathBuf>,
    /// Plot rotation, errors and quality against time as PNG.
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Record the run as MCAP (not yet for this scenario).
    #[arg(long, value_name = "MCAP")]
    mcap: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

fn deg(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |r| format!("{:.1} deg", r.to_degrees()))
}

pub(crate) fn run(a: GaitRunArgs) -> anyhow::Result<()> {
    match a.scenario.as_str() {
        "rotate-cylinder" => {}
        "rotate-ellipsoid" | "flip-box" => {
            return Err(input_error(format!(
                "--scenario {}: not yet (accepted: rotate-cylinder)",
                a.scenario
            )));
        }
        other => {
            return Err(input_error(format!(
                "--scenario '{other}': unknown scenario (accepted: rotate-cylinder)"
            )));
        }
    }
    if a.mcap.is_some() {
        return Err(input_error("--mcap on rotate-cylinder: not yet"));
    }
    if !(a.target.is_finite() && a.target > 0.0 && a.target <= 3600.0) {
        return Err(input_error(format!("--target {}: must be in (0, 3600] deg", a.target)));
    }
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= 5.0) {
        return Err(input_error(format!("--rate {}: must be in (0, 5] rad/s", a.rate)));
    }
    if let Some(p) = &a.plot
        && p.extension().and_then(|e| e.to_str()).is_none_or(|e| !e.eq_ignore_ascii_case("png"))
    {
        return Err(input_error(format!("--plot {}: the plot is a PNG file (*.png)", p.display())));
    }
    for p in a.out.iter().chain(a.plot.iter()) {
        check_writable(p, a.force, &[])?;
    }
    let settings = RotateSettings {
        gaits: !a.no_gaits,
        target: a.target.to_radians(),
        rate: a.rate,
        seed: a.seed,
        ..Default::default()
    };
    let res = run_rotate(&settings).map_err(|e| match e {
        dexplan_manip::ManipError::Invalid(m) => input_error(m),
        other => anyhow::anyhow!(other),
    })?;
    if let Some(p) = &a.plot {
        plot(p, &res)?;
    }
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string(&res)?)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    }
    let summary = json!({
        "scenario": res.scenario,
        "gaits": res.gaits,
        "max_rotation_deg": res.max_rotation.to_degrees(),
        "reached_target": res.reached_target,
        "grasp_lost": res.grasp_lost,
        "stall_time": res.stall_time,
        "stall_rotation_deg": res.stall_rotation.map(f64::to_degrees),
        "max_position_error": res.max_position_error,
        "max_orientation_error": res.max_orientation_error,
        "gaits_started": res.gaits_started,
        "unsafe_releases": res.unsafe_releases,
    });
    if a.json {
        return print_json(&summary);
    }
    println!(
        "{} {}: rotation {:.1} deg of {:.1} ({}){}",
        res.scenario,
        if res.gaits { "with gaits" } else { "without gaits" },
        res.max_rotation.to_degrees(),
        a.target,
        if res.reached_target { "target reached" } else { "target not reached" },
        if res.grasp_lost { "; the object was lost" } else { "" }
    );
    println!(
        "tracking stalled at {} (t = {}); max errors after the lift: {:.2} mm, {:.4} rad; {} gaits, {} unsafe releases",
        deg(res.stall_rotation),
        res.stall_time.map_or_else(|| "-".into(), |t| format!("{t:.2} s")),
        res.max_position_error * 1e3,
        res.max_orientation_error,
        res.gaits_started,
        res.unsafe_releases
    );
    Ok(())
}

fn plot(path: &std::path::Path, r: &GaitRunResult) -> anyhow::Result<()> {
    let pts = |v: &[f64], scale: f64| -> Vec<(f64, f64)> {
        r.time.iter().zip(v).filter(|(_, y)| y.is_finite()).map(|(&t, &y)| (t, y * scale)).collect()
    };
    let rot = pts(&r.rotation, 180.0 / std::f64::consts::PI / 10.0);
    let reference = pts(&r.reference_rotation, 180.0 / std::f64::consts::PI / 10.0);
    let pe = pts(&r.position_error, 1e3);
    let oe = pts(&r.orientation_error, 180.0 / std::f64::consts::PI);
    let free: Vec<f64> = r.free_finger.iter().map(|&f| f as f64 + 1.0).collect();
    let ff = pts(&free, 1.0);
    let series = [
        Series { label: "rotation (10 deg)", points: &rot },
        Series { label: "reference (10 deg)", points: &reference },
        Series { label: "position error (mm)", points: &pe },
        Series { label: "orientation error (deg)", points: &oe },
        Series { label: "free finger (0 = none)", points: &ff },
    ];
    let title = format!("{} {}", r.scenario, if r.gaits { "with gaits" } else { "without gaits" });
    let spec = PlotSpec { title: &title, x_label: "time (s)", y_label: "value", log_y: false };
    line_plot_png(path, &spec, &series)
}
