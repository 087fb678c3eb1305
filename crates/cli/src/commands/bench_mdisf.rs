//! `dexplan bench mdisf`: the Table 6.1 protocol of thesis ch. 6 (Sec. 6.4): MDISF with guided
//! sampling (`K = 6` k-means centres, 10 samples per object, seed 1, one thread by default) for the
//! BarrettHand BH8-282 on the first 10 procedural benchmark objects at their real size (the set of
//! `bench precision`), each resting on the ground (z = its lowest point), sampled area-uniformly to
//! 2000 points with normals; power and precision mode (Fig. 6.9). Per object and mode:
//! collision-free / total (no object point deeper than the tolerance inside a link box, nothing
//! below the ground), valid (collision-free with every finger touching), force closure and `Q_gsp`
//! (6.13) of the collision-free grasps (soft-finger contact extraction), planning time per collision-free
//! grasp and ranking time. `--plot` writes the Fig. 6.7 error profile (mean fitting distance and
//! collision cost per MDISF iteration, averaged over all samples).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::mdisf::{GraspMode, MdisfPlanner, MdisfSettings, RankSettings, rank};
use dexplan_grasp::precision::Ground;
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::{Value, json};

use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};

/// Schema tag of `dexplan bench mdisf --json`.
pub(crate) const MDISF_SCHEMA: &str = "dexplan.bench.mdisf/1";

/// Points sampled on every object.
const OBJECT_POINTS: usize = 2000;
/// Objects of the Table 6.1 protocol.
const OBJECTS: usize = 10;

/// `dexplan bench mdisf` options.
#[derive(Debug, Args)]
pub(crate) struct MdisfBenchArgs {
    /// Print machine-readable results (`dexplan.bench.mdisf/1`) instead of the table.
    #[arg(long)]
    json: bool,
    /// Samples per object (Table 6.1: 10).
    #[arg(long, default_value_t = 10)]
    samples: usize,
    /// Random seed (planner and object sampling).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (Table 6.1's timing protocol: 1). Results do not depend on it.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Hand (built-in name or URDF path).
    #[arg(long, default_value = "barrett-bh8-282")]
    hand: String,
    /// Only these objects (comma-separated names of `dexplan object list`'s benchmark set).
    #[arg(long, value_delimiter = ',')]
    objects: Vec<String>,
    /// Only this mode (default: both, power first).
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Write the Fig. 6.7 error profile (power mode) to this PNG.
    #[arg(long, value_name = "PNG")]
    plot: Option<PathBuf>,
    /// Overwrite --plot if it exists.
    #[arg(long)]
    force: bool,
}

/// `--mode` of `plan` and `bench mdisf`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum ModeArg {
    /// Power grasps (Fig. 6.4a).
    Power,
    /// Precision grasps (Fig. 6.4b).
    Precision,
}

impl From<ModeArg> for GraspMode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Power => GraspMode::Power,
            ModeArg::Precision => GraspMode::Precision,
        }
    }
}

fn mode_name(m: GraspMode) -> &'static str {
    match m {
        GraspMode::Power => "power",
        GraspMode::Precision => "precision",
    }
}

pub(crate) fn run_mdisf(a: MdisfBenchArgs) -> anyhow::Result<()> {
    if a.samples == 0 || a.threads == 0 {
        return Err(input_error("--samples and --threads must be at least 1"));
    }
    if let Some(p) = &a.plot {
        check_writable(p, a.force, &[])?;
    }
    let hand = HandModel::load(&a.hand).map_err(|e| input_error(e.to_string()))?;
    let mut objects = benchmark_objects();
    if a.objects.is_empty() {
        objects.truncate(OBJECTS);
    } else {
        if let Some(bad) = a.objects.iter().find(|n| !objects.iter().any(|(m, _)| m == *n)) {
            let names: Vec<&str> = objects.iter().map(|(n, _)| n.as_str()).collect();
            return Err(input_error(format!("unknown object {bad:?}; known: {}", names.join(", "))));
        }
        objects.retain(|(n, _)| a.objects.contains(n));
    }
    let modes: Vec<GraspMode> = match a.mode {
        Some(m) => vec![m.into()],
        None => vec![GraspMode::Power, GraspMode::Precision],
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let mut clouds = Vec::new();
    for (name, spec) in &objects {
        let cloud = spec.mesh()?.sample_surface(OBJECT_POINTS, a.seed)?;
        let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        clouds.push((name.clone(), cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest))));
    }
    let ground = Ground { point: Point3::origin(), normal: Vector3::z_axis() };
    let mut summaries = Vec::new();
    let mut rows = Vec::new();
    let mut profiles: Vec<Vec<(f64, f64)>> = Vec::new();
    for &mode in &modes {
        let settings = MdisfSettings { mode, samples: a.samples, seed: a.seed, ..Default::default() };
        let mut mode_rows = Vec::new();
        for (name, cloud) in &clouds {
            let t0 = Instant::now();
            let (plan, planner_settings) = pool.install(|| -> anyhow::Result<_> {
                let planner = MdisfPlanner::new(&hand, cloud, None, Some(ground), &settings)?;
                Ok((planner.plan_with_runs()?, *planner.settings()))
            })?;
            let seconds = t0.elapsed().as_secs_f64();
            let mut grasps = plan.result.grasps;
            let t1 = Instant::now();
            let ranks = pool.install(|| -> anyhow::Result<_> {
                let normals = cloud.normals().unwrap_or_default();
                let ev = GraspEvaluator::new(&hand, cloud.points(), normals, &EvaluatorSettings::default())?;
                Ok(rank(&ev, &mut grasps, &RankSettings::default())?)
            })?;
            let rank_seconds = t1.elapsed().as_secs_f64();
            if mode == modes[0] {
                profiles.extend(plan.runs.iter().map(|r| {
                    std::iter::once(&r.before)
                        .chain(&r.profile)
                        .map(|p| (p.fitting, p.collision))
                        .collect::<Vec<_>>()
                }));
            }
            let free = grasps.iter().filter(|g| !g.collision).count();
            let valid = grasps.iter().filter(|g| g.is_valid()).count();
            let fc = ranks.iter().filter(|r| r.force_closure).count();
            let q_gsp = ranks.iter().map(|r| r.q_gsp).sum::<f64>() / ranks.len().max(1) as f64;
            let before: f64 =
                plan.runs.iter().map(|r| r.before.fitting).sum::<f64>() / plan.runs.len().max(1) as f64;
            let col_before: f64 =
                plan.runs.iter().map(|r| r.before.collision).sum::<f64>() / plan.runs.len().max(1) as f64;
            let last = |f: fn(&dexplan_grasp::mdisf::ProfilePoint) -> f64| {
                plan.runs.iter().filter_map(|r| r.profile.last().map(f)).sum::<f64>()
                    / plan.runs.len().max(1) as f64
            };
            mode_rows.push(json!({
                "object": name,
                "mode": mode_name(mode),
                "points": cloud.len(),
                "samples": plan.result.stats.samples,
                "collision_free": free,
                "valid": valid,
                "force_closure": fc,
                "mean_q_gsp": (!ranks.is_empty()).then_some(q_gsp),
                "best_robust_q_gsp": ranks.first().and_then(|r| r.robust_q_gsp),
                "seconds": seconds,
                "rank_seconds": rank_seconds,
                "seconds_per_collision_free": (free > 0).then(|| seconds / free as f64),
                "ipfo_calls": plan.result.stats.ipfo_calls,
                "pfo_iterations": plan.result.stats.ipfo_iterations,
                "fitting_before_m": before,
                "fitting_after_m": last(|p| p.fitting),
                "collision_before_m2": col_before,
                "collision_after_m2": last(|p| p.collision),
                "contact_distance_m": planner_settings.contact_distance,
            }));
        }
        let total = |k: &str| mode_rows.iter().map(|r| r[k].as_f64().unwrap_or(0.0)).sum::<f64>();
        let n = mode_rows.len().max(1) as f64;
        let (free, valid, fc, seconds, rank_s) = (
            total("collision_free"),
            total("valid"),
            total("force_closure"),
            total("seconds"),
            total("rank_seconds"),
        );
        let gsp: Vec<f64> = mode_rows.iter().filter_map(|r| r["mean_q_gsp"].as_f64()).collect();
        summaries.push(json!({
            "mode": mode_name(mode),
            "collision_free_per_object": free / n,
            "valid_per_object": valid / n,
            "force_closure_fraction": (free > 0.0).then(|| fc / free),
            "mean_q_gsp": (!gsp.is_empty()).then(|| gsp.iter().sum::<f64>() / gsp.len() as f64),
            "seconds": seconds,
            "rank_seconds": rank_s,
            "ms_per_collision_free": (free > 0.0).then(|| 1e3 * seconds / free),
            "ms_per_valid": (valid > 0.0).then(|| 1e3 * seconds / valid),
            "ipfo_calls_per_sample": total("ipfo_calls") / (n * a.samples as f64),
            "pfo_per_sample": total("pfo_iterations") / (n * a.samples as f64),
        }));
        rows.extend(mode_rows);
    }
    if let Some(path) = &a.plot {
        write_profile(path, &profiles)?;
    }
    let base = MdisfSettings::default();
    let protocol = format!(
        "Table 6.1 protocol (MDISF, {}, {} objects resting on the ground, {} points each, K = {}, {} samples, \
         alpha = {}, N_p = {}, L = {}, I_0 = {}, eps_0 = {}, T_max = {}, seed {}, {} thread(s)); collision-free: \
         no object point > {:.0} mm inside a link box and nothing below the ground; valid: collision-free with \
         every finger touching within the contact distance; force closure and Q_gsp of the collision-free grasps \
         (soft-finger contact extraction, mu 0.5)",
        hand.name(),
        clouds.len(),
        OBJECT_POINTS,
        base.clusters,
        a.samples,
        base.alpha,
        base.hand_points,
        base.levels,
        base.i0,
        base.eps0,
        base.t_max,
        a.seed,
        a.threads,
        base.collision_tolerance * 1e3,
    );
    let thesis = json!({"collision_free_per_object": 6.2, "force_closure": "6.1/6.2", "mean_q_gsp": 2.068,
        "ms_per_collision_free": 400.0, "precision_vs_power_bunny": "8/10 vs 5/10"});
    if a.json {
        let doc: Value = json!({
            "schema": MDISF_SCHEMA,
            "planner": "mdisf",
            "protocol": protocol,
            "hand": hand.name(),
            "seed": a.seed,
            "threads": a.threads,
            "objects": rows,
            "summary": summaries,
            "thesis": thesis,
        });
        return print_json(&doc);
    }
    println!("{protocol}");
    println!(
        "{:<14} {:>9} {:>14} {:>6} {:>5} {:>8} {:>9} {:>12} {:>8} {:>16}",
        "object",
        "mode",
        "collision-free",
        "valid",
        "FC",
        "Q_gsp",
        "time ms",
        "ms/col-free",
        "rank ms",
        "fit mm"
    );
    for r in &rows {
        println!(
            "{:<14} {:>9} {:>11}/{:<2} {:>6} {:>5} {:>8} {:>9.1} {:>12} {:>8.1} {:>6.2} -> {:<6.2}",
            r["object"].as_str().unwrap_or(""),
            r["mode"].as_str().unwrap_or(""),
            r["collision_free"].as_u64().unwrap_or(0),
            r["samples"].as_u64().unwrap_or(0),
            r["valid"].as_u64().unwrap_or(0),
            r["force_closure"].as_u64().unwrap_or(0),
            r["mean_q_gsp"].as_f64().map_or_else(|| "-".into(), |q| format!("{q:.2}")),
            r["seconds"].as_f64().unwrap_or(0.0) * 1e3,
            r["seconds_per_collision_free"]
                .as_f64()
                .map_or_else(|| "-".into(), |t| format!("{:.2}", t * 1e3)),
            r["rank_seconds"].as_f64().unwrap_or(0.0) * 1e3,
            r["fitting_before_m"].as_f64().unwrap_or(0.0) * 1e3,
            r["fitting_after_m"].as_f64().unwrap_or(0.0) * 1e3,
        );
    }
    for s in &summaries {
        println!(
            "{} mode: {:.2}/{} collision-free (thesis 6.2/10), {:.2}/{} valid, force closure {} of the \
             collision-free (thesis 6.1/6.2), mean Q_gsp {} (thesis 2.07); {} ms per collision-free grasp (thesis 400 ms), \
             ranking {:.0} ms in all",
            s["mode"].as_str().unwrap_or(""),
            s["collision_free_per_object"].as_f64().unwrap_or(0.0),
            a.samples,
            s["valid_per_object"].as_f64().unwrap_or(0.0),
            a.samples,
            s["force_closure_fraction"]
                .as_f64()
                .map_or_else(|| "-".into(), |f| format!("{:.1} %", 100.0 * f)),
            s["mean_q_gsp"].as_f64().map_or_else(|| "-".into(), |q| format!("{q:.2}")),
            s["ms_per_collision_free"].as_f64().map_or_else(|| "-".into(), |t| format!("{t:.2}")),
            s["rank_seconds"].as_f64().unwrap_or(0.0) * 1e3,
        );
    }
    if let Some(p) = &a.plot {
        println!("wrote the Fig. 6.7 error profile to {}", p.display());
    }
    Ok(())
}

/// Fig. 6.7: mean fitting distance (mm) and collision cost (mm^2) per MDISF iteration (0: the
/// start) over the samples still iterating; `profiles` holds `(fitting, collision)` per iteration.
fn write_profile(path: &std::path::Path, profiles: &[Vec<(f64, f64)>]) -> anyhow::Result<()> {
    let len = profiles.iter().map(Vec::len).max().unwrap_or(0);
    let mut fit = Vec::with_capacity(len);
    let mut col = Vec::with_capacity(len);
    for k in 0..len {
        let vals: Vec<(f64, f64)> = profiles.iter().filter_map(|r| r.get(k).copied()).collect();
        let n = vals.len() as f64;
        fit.push((k as f64, 1e3 * vals.iter().map(|v| v.0).sum::<f64>() / n));
        col.push((k as f64, 1e6 * vals.iter().map(|v| v.1).sum::<f64>() / n));
    }
    let spec = PlotSpec {
        title: "MDISF error profile (Fig. 6.7)",
        x_label: "MDISF iteration",
        y_label: "fitting mm / collision mm^2 (log)",
        log_y: true,
    };
    line_plot_png(
        path,
        &spec,
        &[
            Series { label: "mean fitting distance E_fit/|I| (mm)", points: &fit },
            Series { label: "collision cost E_col (mm^2)", points: &col },
        ],
    )
}
