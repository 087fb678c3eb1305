//! `dexplan register`: point-to-plane ICP of one cloud onto another (thesis eqs. 2.3-2.5).

use std::path::PathBuf;

use clap::Args;
use dexplan_geometry::process::{NormalOrientation, estimate_normals};
use dexplan_grasp::isf::{RegisterSettings, register};

use super::common::{InputCloud, OutputFile, median};
use crate::failure::input_error;

/// Align a source cloud to a target cloud by point-to-plane ICP.
#[derive(Debug, Args)]
pub(crate) struct RegisterArgs {
    /// Cloud to move.
    #[arg(long)]
    source: PathBuf,
    /// Fixed cloud (normals estimated when missing).
    #[arg(long)]
    target: PathBuf,
    /// Correspondences farther apart are outliers (m).
    #[arg(long, default_value_t = 0.05)]
    max_distance: f64,
    /// Maximum iterations.
    #[arg(long, default_value_t = 100)]
    iterations: usize,
    /// Stop when an iteration moves the source by less than this (RMS, m); 0 runs all iterations.
    #[arg(long, default_value_t = 1e-7)]
    tolerance: f64,
    /// Run the registration this many times and report the median time (for
    /// benchmarks: the first run also pays for starting the thread pool and
    /// touching fresh memory; the result is the same every time).
    #[arg(long, default_value_t = 1)]
    repeat: usize,
    /// Print the result as JSON (schema dexplan.registration/1) instead of text.
    #[arg(long)]
    json: bool,
    /// Write the aligned source cloud here.
    #[arg(long, short = 'o')]
    out: Option<PathBuf>,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    force: bool,
}

pub(crate) fn run(a: RegisterArgs) -> anyhow::Result<()> {
    // Start rayon's workers while the clouds load: spawning them inside the
    // first registration took 2-3 ms of a 12 ms 10,000-point ICP.
    rayon::spawn(|| {});
    let out = a.out.as_ref().map(|p| OutputFile { out: p.clone(), force: a.force });
    if let Some(o) = &out {
        o.check(&[&a.source, &a.target])?;
    }
    let source = InputCloud { path: a.source.clone(), format: None }.load()?;
    let mut target = InputCloud { path: a.target.clone(), format: None }.load()?;
    if !target.has_normals() {
        eprintln!("note: target {} has no normals; estimating them (k = 15)", a.target.display());
        target = estimate_normals(&target, 15, NormalOrientation::Outward)
            .map_err(|e| input_error(format!("{}: estimating normals failed: {e}", a.target.display())))?;
    }
    if !(a.tolerance.is_finite() && a.tolerance >= 0.0) || a.iterations == 0 || a.repeat == 0 {
        return Err(input_error("--tolerance must be finite and >= 0, --iterations and --repeat at least 1"));
    }
    let settings = RegisterSettings {
        max_distance: a.max_distance,
        max_iterations: a.iterations,
        tolerance: a.tolerance,
    };
    let mut times = Vec::with_capacity(a.repeat);
    let mut reg = None;
    for _ in 0..a.repeat {
        let started = std::time::Instant::now();
        let run = register(&source, &target, &settings).map_err(|e| {
            if e.is_input_error() {
                input_error(format!("{} -> {}: {e}", a.source.display(), a.target.display()))
            } else {
                anyhow::Error::from(e)
            }
        })?;
        times.push(started.elapsed().as_secs_f64());
        reg = Some(run);
    }
    let reg = reg.expect("at least one run");
    let first_seconds = times[0];
    let seconds = median(&times).expect("at least one run");
    if a.json {
        let t = reg.transform.translation.vector;
        let q = reg.transform.rotation;
        let m = reg.transform.to_homogeneous();
        let rows: Vec<Vec<f64>> = (0..4).map(|i| (0..4).map(|j| m[(i, j)]).collect()).collect();
        crate::output::print_json(&serde_json::json!({
            "schema": "dexplan.registration/1",
            "source": a.source.display().to_string(),
            "target": a.target.display().to_string(),
            "source_points": source.len(),
            "target_points": target.len(),
            "rmse": reg.rmse,
            "pairs": reg.pairs,
            "iterations": reg.iterations,
            "converged": reg.converged,
            "repeats": a.repeat,
            "seconds": seconds,
            "seconds_per_iteration": seconds / reg.iterations.max(1) as f64,
            "first_run_seconds": first_seconds,
            "translation": [t.x, t.y, t.z],
            "quaternion": [q.i, q.j, q.k, q.w],
            "matrix": rows,
        }))?;
    } else {
        print_text(&reg, seconds, a.repeat);
    }
    if let Some(o) = &out {
        let aligned = source.transformed(&reg.transform);
        o.write_cloud_by_extension(&aligned, &[&a.source, &a.target])?;
        eprintln!("wrote {}", o.out.display());
    }
    Ok(())
}

fn print_text(reg: &dexplan_grasp::isf::Registration, seconds: f64, repeats: usize) {
    let t = reg.transform.translation.vector;
    let r = reg.transform.rotation.scaled_axis();
    println!("rmse:        {:.6} m", reg.rmse);
    println!(
        "iterations:  {} ({})",
        reg.iterations,
        if reg.converged { "converged" } else { "not converged" }
    );
    println!("pairs:       {}", reg.pairs);
    println!("translation: [{:.6}, {:.6}, {:.6}] m", t.x, t.y, t.z);
    println!("rotation:    [{:.6}, {:.6}, {:.6}] (axis-angle, rad)", r.x, r.y, r.z);
    println!(
        "time:        {:.2} ms ({:.3} ms per iteration){}",
        seconds * 1e3,
        seconds * 1e3 / reg.iterations.max(1) as f64,
        if repeats > 1 { format!(", median of {repeats} runs") } else { String::new() }
    );
}
