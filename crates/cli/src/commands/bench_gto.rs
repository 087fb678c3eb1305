//! `dexplan bench gto`: the Table 6.1 protocol of thesis ch. 6 (Sec. 6.4) for grasp trajectory
//! optimisation. The 12 procedural benchmark objects (`dexplan object list`) at real size rest
//! on the ground (z = their lowest point), sampled area-uniformly to 2000 points with normals.
//! Grasps: PPO-JPO precision grasps of the BarrettHand BH8-282 (ch. 5; the thesis used MDISF),
//! 10 samples per object, seed 1; the top 5 collision-free ones (or all when fewer, as the
//! thesis) get a GTO trajectory with the thesis defaults, one thread by default.
//!
//! Reported per object: collision-free grasps / samples, collision-free trajectories / grasps,
//! the same for naive finger closing along the same palm path (the start of GTO), GTO steps and
//! time per trajectory (pre-grasp, path, every step and check). A trajectory is collision-free
//! when no waypoint before the grasp has an object point deeper than 1 mm inside a link box or a
//! hand point below the ground. Thesis: 3.3 of 4.0 grasps per object, 0.61 s per trajectory.

use std::time::Instant;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::gto::{GtoSettings, Trajectory, TrajectoryOptimizer};
use dexplan_grasp::precision::{Ground, PrecisionPlanner, PrecisionSettings};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::{Value, json};

use crate::failure::input_error;
use crate::output::print_json;

/// Schema tag of `dexplan bench gto --json`.
pub(crate) const GTO_SCHEMA: &str = "dexplan.bench.gto/1";

/// Points sampled on every object.
const OBJECT_POINTS: usize = 2000;

/// `dexplan bench gto` options.
#[derive(Debug, Args)]
pub(crate) struct GtoBenchArgs {
    /// Print machine-readable results (`dexplan.bench.gto/1`) instead of the table.
    #[arg(long)]
    json: bool,
    /// Grasp samples per object (Table 6.1: 10).
    #[arg(long, default_value_t = 10)]
    samples: usize,
    /// Trajectories per object: the top N collision-free grasps (Table 6.1: 5).
    #[arg(long, default_value_t = 5)]
    top: usize,
    /// Random seed (planner and object sampling).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (timing protocol: 1). Results do not depend on it.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Hand (built-in name or URDF path).
    #[arg(long, default_value = "barrett-bh8-282")]
    hand: String,
    /// Only these objects (comma-separated names of `dexplan object list`'s benchmark set).
    #[arg(long, value_delimiter = ',')]
    objects: Vec<String>,
}

pub(crate) fn run_gto(a: GtoBenchArgs) -> anyhow::Result<()> {
    if a.samples == 0 || a.threads == 0 || a.top == 0 {
        return Err(input_error("--samples, --top and --threads must be at least 1"));
    }
    let hand = HandModel::load(&a.hand).map_err(|e| input_error(format!("--hand {}: {e}", a.hand)))?;
    let planning = PrecisionSettings { samples: a.samples, seed: a.seed, ..Default::default() };
    let settings = GtoSettings::default();
    let mut objects = benchmark_objects();
    if !a.objects.is_empty() {
        if let Some(bad) = a.objects.iter().find(|n| !objects.iter().any(|(m, _)| m == *n)) {
            let names: Vec<&str> = objects.iter().map(|(n, _)| n.as_str()).collect();
            return Err(input_error(format!("unknown object {bad:?}; known: {}", names.join(", "))));
        }
        objects.retain(|(n, _)| a.objects.contains(n));
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let ground = Ground { point: Point3::origin(), normal: Vector3::z_axis() };
    let mut rows = Vec::new();
    let mut all: Vec<Trajectory> = Vec::new();
    for (name, spec) in &objects {
        let mesh = spec.mesh()?;
        let cloud = mesh.sample_surface(OBJECT_POINTS, a.seed)?;
        let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let cloud = cloud.transformed(&Isometry3::translation(0.0, 0.0, -lowest));
        let planned = pool.install(|| {
            PrecisionPlanner::new(&hand, &cloud, None, Some(ground), &planning).and_then(|p| p.plan())
        })?;
        let free: Vec<_> = planned.grasps.iter().filter(|g| !g.collision).collect();
        let configs: Vec<_> = free.iter().take(a.top).map(|g| g.config.clone()).collect();
        let t0 = Instant::now();
        let opt = TrajectoryOptimizer::new(&hand, &cloud, None, Some(ground), &settings)?;
        let prepare = t0.elapsed().as_secs_f64();
        let ts: Vec<Trajectory> =
            pool.install(|| opt.plan_all(&configs)).into_iter().collect::<Result<_, _>>()?;
        let n = ts.len().max(1) as f64;
        let mean = |f: &dyn Fn(&Trajectory) -> f64| ts.iter().map(f).sum::<f64>() / n;
        rows.push(json!({
            "object": name,
            "points": cloud.len(),
            "samples": a.samples,
            "collision_free_grasps": free.len(),
            "grasps": ts.len(),
            "collision_free_trajectories": ts.iter().filter(|t| t.collision_free).count(),
            "naive_collision_free": ts.iter().filter(|t| t.naive_collision_free).count(),
            "gto_steps": mean(&|t| t.iterations as f64),
            "ms_per_trajectory": mean(&|t| t.seconds * 1e3),
            "prepare_ms": prepare * 1e3,
            "max_penetration_mm": ts.iter().map(|t| t.max_penetration() * 1e3).fold(0.0, f64::max),
        }));
        all.extend(ts);
    }
    let objs = rows.len().max(1) as f64;
    let total = |k: &str| rows.iter().map(|r| r[k].as_f64().unwrap_or(0.0)).sum::<f64>();
    let n = all.len().max(1) as f64;
    let mean = |f: &dyn Fn(&Trajectory) -> f64| all.iter().map(f).sum::<f64>() / n;
    let mut ms: Vec<f64> = all.iter().map(|t| t.seconds * 1e3).collect();
    ms.sort_by(f64::total_cmp);
    let median = ms.get(ms.len() / 2).copied();
    let summary = json!({
        "collision_free_trajectories_per_object": total("collision_free_trajectories") / objs,
        "grasps_per_object": total("grasps") / objs,
        "naive_collision_free_per_object": total("naive_collision_free") / objs,
        "collision_free_grasps_per_object": total("collision_free_grasps") / objs,
        "trajectories": all.len(),
        "ms_per_trajectory": mean(&|t| t.seconds * 1e3),
        "median_ms_per_trajectory": median,
        "time_breakdown_ms": {
            "distances": mean(&|t| t.times.distances * 1e3),
            "qp": mean(&|t| t.times.qp * 1e3),
            "checks": mean(&|t| t.times.checks * 1e3),
        },
        "gto_steps": mean(&|t| t.iterations as f64),
        "lift_m": mean(&|t| t.lift),
        "thesis": {"collision_free_trajectories_per_object": 3.3, "grasps_per_object": 4.0, "ms_per_trajectory": 610.0},
    });
    let protocol = format!(
        "Table 6.1 protocol (GTO, {}; {} objects resting on the ground, {} points each; grasps: PPO-JPO, {} samples, \
         seed {}, top {} collision-free; S = {}, d_check = {} m, d_safe = {} m, {} steps at most, c0 = {}, mu = {}; \
         {} thread(s)); a trajectory is collision-free when no waypoint before the grasp penetrates by more than \
         {:.0} mm",
        hand.name(),
        rows.len(),
        OBJECT_POINTS,
        a.samples,
        a.seed,
        a.top,
        settings.samples,
        settings.d_check,
        settings.d_safe,
        settings.max_iterations,
        settings.c0,
        settings.mu,
        a.threads,
        settings.collision_tolerance * 1e3,
    );
    if a.json {
        let doc: Value = json!({
            "schema": GTO_SCHEMA,
            "protocol": protocol,
            "hand": hand.name(),
            "seed": a.seed,
            "threads": a.threads,
            "settings": serde_json::to_value(settings)?,
            "objects": rows,
            "summary": summary,
        });
        return print_json(&doc);
    }
    println!("{protocol}");
    println!(
        "{:<14} {:>10} {:>10} {:>10} {:>7} {:>8} {:>9}",
        "object", "grasps", "GTO free", "naive free", "steps", "ms/traj", "max pen mm"
    );
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    for r in &rows {
        println!(
            "{:<14} {:>7}/{:<2} {:>7}/{:<2} {:>7}/{:<2} {:>7.1} {:>8.2} {:>9.2}",
            r["object"].as_str().unwrap_or(""),
            r["collision_free_grasps"].as_u64().unwrap_or(0),
            r["samples"].as_u64().unwrap_or(0),
            r["collision_free_trajectories"].as_u64().unwrap_or(0),
            r["grasps"].as_u64().unwrap_or(0),
            r["naive_collision_free"].as_u64().unwrap_or(0),
            r["grasps"].as_u64().unwrap_or(0),
            f(&r["gto_steps"]),
            f(&r["ms_per_trajectory"]),
            f(&r["max_penetration_mm"]),
        );
    }
    let b = &summary["time_breakdown_ms"];
    println!(
        "average: {:.2}/{:.2} collision-free trajectories per object (thesis 3.3/4.0; naive closing {:.2}), \
         {:.2} ms per trajectory (median {:.2}; distances {:.2}, QP {:.2}, checks {:.2}; thesis 610 ms), {:.2} steps",
        f(&summary["collision_free_trajectories_per_object"]),
        f(&summary["grasps_per_object"]),
        f(&summary["naive_collision_free_per_object"]),
        f(&summary["ms_per_trajectory"]),
        median.unwrap_or(f64::NAN),
        f(&b["distances"]),
        f(&b["qp"]),
        f(&b["checks"]),
        f(&summary["gto_steps"]),
    );
    Ok(())
}
