//! `dexplan bench split`: the Table 4.1 / 4.2 protocol of thesis ch. 4 (Sec. 4.4). Ten procedural
//! benchmark objects (`dexplan object list`) at real size, each sampled area-uniformly (with
//! normals) to the vertex count of the thesis object in its row of Table 4.1 (100 to 148,616;
//! the 185,511-vertex mug capped at 150,000). Parallel grasps come from ISF with the virtual
//! parallel gripper (`parallel-jaw` by default; 20 samples on a 4000-point copy of the object,
//! seed 1); up to `--grasps` valid ones per object are split for the hand (uncoupled 8-DOF
//! BarrettHand by default, as in the thesis) on the full cloud, one thread by default.
//!
//! Reported per object (Table 4.1): outer iterations, accepted CPO / PPO iterations, time per
//! grasp (the whole split: `Map`, Alg. 6 and the grasp evaluation), and how many split grasps are
//! valid (collision-free against the full cloud, every fingertip touching); overall (Table 4.2)
//! the time per grasp in tangent search, projection and tests, and collision detection for CPO and
//! PPO; and (Fig. 4.9) the mean isotropy, `Q_vol` and Ferrari-Canny epsilon of the parallel grasp,
//! of the mapped start and after splitting, and the optimised quality `Q` before and after.
//! With `--lift`, the Fig. 4.10 comparison in the simulator ([`lift`]).

use std::time::Instant;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::splitting::{SplitOutcome, SplitSettings, Splitter, parallel_from_grasp};
use serde_json::{Value, json};

use crate::failure::input_error;
use crate::output::print_json;

#[path = "bench_split_lift.rs"]
mod lift;

/// Schema tag of `dexplan bench split --json`.
pub(crate) const SPLIT_SCHEMA: &str = "dexplan.bench.split/1";

/// The objects and their point counts (Table 4.1's vertex counts, largest capped at 150,000).
const OBJECTS: [(&str, usize); 10] = [
    ("mug", 150_000),
    ("bottle", 148_616),
    ("screwdriver", 46_721),
    ("tennis_ball", 43_318),
    ("rounded_block", 43_318),
    ("soup_can", 42_551),
    ("cracker_box", 29_659),
    ("dumbbell", 29_659),
    ("donut", 22_487),
    ("l_bracket", 100),
];

/// Points of the copy ISF plans the parallel grasps on.
const ISF_POINTS: usize = 4000;

/// `dexplan bench split` options.
#[derive(Debug, Args)]
pub(crate) struct SplitBenchArgs {
    /// Print machine-readable results (`dexplan.bench.split/1`) instead of the tables.
    #[arg(long)]
    json: bool,
    /// Valid parallel grasps split per object (the thesis splits one).
    #[arg(long, default_value_t = 10)]
    grasps: usize,
    /// Random seed (object sampling and ISF).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (timing protocol: 1). Results do not depend on it.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Hand to split for (built-in name or URDF path).
    #[arg(long, default_value = "barrett-8dof")]
    hand: String,
    /// The virtual parallel gripper of the ISF grasps.
    #[arg(long, default_value = "parallel-jaw")]
    gripper: String,
    /// Only these objects (comma-separated).
    #[arg(long, value_delimiter = ',')]
    objects: Vec<String>,
    /// Cap every object's point count (for quick runs; the protocol uses none).
    #[arg(long, value_name = "N")]
    max_points: Option<usize>,
    /// Also lift-test every parallel grasp with the gripper and its split grasp with the hand in the
    /// simulator, and list the Fig. 4.10 pairs (the parallel grasp drops, the split one holds).
    #[arg(long)]
    lift: bool,
}

pub(crate) fn run_split(a: SplitBenchArgs) -> anyhow::Result<()> {
    if a.grasps == 0 || a.threads == 0 || a.max_points == Some(0) {
        return Err(input_error("--grasps, --threads and --max-points must be at least 1"));
    }
    let hand = HandModel::load(&a.hand).map_err(|e| input_error(format!("--hand {}: {e}", a.hand)))?;
    let gripper =
        HandModel::load(&a.gripper).map_err(|e| input_error(format!("--gripper {}: {e}", a.gripper)))?;
    let mut list: Vec<(&str, usize)> = OBJECTS.to_vec();
    if !a.objects.is_empty() {
        if let Some(bad) = a.objects.iter().find(|n| !OBJECTS.iter().any(|(m, _)| m == n)) {
            let names: Vec<&str> = OBJECTS.iter().map(|(n, _)| *n).collect();
            return Err(input_error(format!("unknown object {bad:?}; known: {}", names.join(", "))));
        }
        list.retain(|(n, _)| a.objects.iter().any(|m| m == n));
    }
    let specs = benchmark_objects();
    let settings = SplitSettings::default();
    let isf = IsfSettings { samples: 20, seed: a.seed, ..IsfSettings::default() };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let mut rows = Vec::new();
    let mut lift_rows = Vec::new();
    let mut all: Vec<SplitOutcome> = Vec::new();
    for (name, count) in &list {
        let spec = &specs.iter().find(|(n, _)| n == name).expect("benchmark object").1;
        let mesh = spec.mesh()?;
        let points = a.max_points.map_or(*count, |m| (*count).min(m));
        let cloud = mesh.sample_surface(points, a.seed)?;
        let coarse = mesh.sample_surface(ISF_POINTS, a.seed)?;
        let planned = pool.install(|| Planner::new(&gripper, &coarse, None, &isf)?.plan())?;
        let chosen: Vec<_> =
            planned.grasps.iter().enumerate().filter(|(_, g)| g.is_valid()).take(a.grasps).collect();
        let parallel: Vec<_> = chosen
            .iter()
            .map(|(i, g)| parallel_from_grasp(g, &gripper, *i, name))
            .collect::<Result<_, _>>()?;
        let t0 = Instant::now();
        let splitter = pool.install(|| Splitter::new(&hand, &cloud, &settings))?;
        let prepare = t0.elapsed().as_secs_f64();
        let outcomes: Vec<SplitOutcome> =
            pool.install(|| splitter.split_all(&parallel)).into_iter().collect::<Result<_, _>>()?;
        let n = outcomes.len().max(1) as f64;
        let mean = |f: &dyn Fn(&SplitOutcome) -> f64| outcomes.iter().map(f).sum::<f64>() / n;
        rows.push(json!({
            "object": name,
            "points": cloud.len(),
            "supervoxels": splitter.supervoxels().centroids().len(),
            "parallel_grasps": parallel.len(),
            "valid": outcomes.iter().filter(|o| o.grasp.is_valid()).count(),
            "outer_iterations": mean(&|o| o.run.outer as f64),
            "cpo_iterations": mean(&|o| o.run.cpo_iterations as f64),
            "ppo_iterations": mean(&|o| o.run.ppo_iterations as f64),
            "ms_per_grasp": mean(&|o| o.total_seconds * 1e3),
            "prepare_ms": prepare * 1e3,
            "q_before": mean(&|o| o.before.q),
            "q_after": mean(&|o| o.after.q),
        }));
        if a.lift {
            let configs: Vec<_> = chosen.iter().map(|(_, g)| g.config.clone()).collect();
            lift_rows
                .push(pool.install(|| lift::lift_pairs(&gripper, &hand, &mesh, name, &configs, &outcomes))?);
        }
        all.extend(outcomes);
    }
    let lift_report = a.lift.then(
        || json!({"protocol": lift::protocol(), "objects": lift_rows, "summary": lift::summary(&lift_rows)}),
    );
    let n = all.len().max(1) as f64;
    let mean = |f: &dyn Fn(&SplitOutcome) -> f64| all.iter().map(f).sum::<f64>() / n;
    let ms = |f: &dyn Fn(&SplitOutcome) -> f64| mean(&|o| f(o) * 1e3);
    let breakdown = json!({
        "cpo": {"tangent": ms(&|o| o.run.cpo_times.tangent), "projection": ms(&|o| o.run.cpo_times.projection),
                "collision": ms(&|o| o.run.cpo_times.collision), "total": ms(&|o| o.run.cpo_times.total())},
        "ppo": {"tangent": ms(&|o| o.run.ppo_times.tangent), "projection": ms(&|o| o.run.ppo_times.projection),
                "collision": ms(&|o| o.run.ppo_times.collision), "total": ms(&|o| o.run.ppo_times.total())},
        "map": ms(&|o| o.map_seconds),
        "total": ms(&|o| o.total_seconds),
    });
    let fig = |f: &dyn Fn(&SplitOutcome) -> [f64; 3]| {
        let v = [0, 1, 2].map(|k| mean(&|o| f(o)[k]));
        json!({"parallel": v[0], "start": v[1], "split": v[2]})
    };
    let improved = |f: &dyn Fn(&SplitOutcome) -> (f64, f64)| {
        all.iter()
            .filter(|o| {
                let (a, b) = f(o);
                b >= a
            })
            .count()
    };
    let quality = json!({
        "isotropy": fig(&|o| [o.parallel.isotropy, o.before.isotropy, o.after.isotropy]),
        "q_vol": fig(&|o| [o.parallel.q_vol, o.before.q_vol, o.after.q_vol]),
        "epsilon": fig(&|o| [o.parallel.epsilon, o.before.epsilon, o.after.epsilon]),
        "q": {"start": mean(&|o| o.before.q), "split": mean(&|o| o.after.q)},
        "q_never_lower": improved(&|o| (o.before.q, o.after.q)),
        "first_stops_of_unmoved": unmoved_stops(&all),
        "profiles_monotone": all.iter().filter(|o| o.run.profile.windows(2).all(|w| w[1] > w[0])).count(),
        "grasps": all.len(),
    });
    let total_points: usize = rows.iter().map(|r| r["points"].as_u64().unwrap_or(0) as usize).sum();
    let protocol = format!(
        "Table 4.1/4.2 protocol (finger splitting, {} from ISF grasps of {}; {} objects, {} points on average, \
         up to {} valid parallel grasps each, seed {}, {} thread(s); thesis defaults T_s = {}, M = {}, gamma = {}, \
         m = {}, sigma_cpo = {}, sigma_ppo = {})",
        hand.name(),
        gripper.name(),
        rows.len(),
        total_points / rows.len().max(1),
        a.grasps,
        a.seed,
        a.threads,
        settings.t_s,
        settings.max_inner,
        settings.gamma,
        settings.m,
        settings.sigma_cpo,
        settings.sigma_ppo,
    );
    let summary = json!({
        "grasps": all.len(),
        "valid": all.iter().filter(|o| o.grasp.is_valid()).count(),
        "outer_iterations": mean(&|o| o.run.outer as f64),
        "cpo_iterations": mean(&|o| o.run.cpo_iterations as f64),
        "ppo_iterations": mean(&|o| o.run.ppo_iterations as f64),
        "ms_per_grasp": ms(&|o| o.total_seconds),
        "thesis": {"outer_iterations": 4.2, "cpo_iterations": 84.9, "ppo_iterations": 29.2, "ms_per_grasp": 582.1},
    });
    if a.json {
        let doc: Value = json!({
            "schema": SPLIT_SCHEMA,
            "protocol": protocol,
            "hand": hand.name(),
            "gripper": gripper.name(),
            "seed": a.seed,
            "threads": a.threads,
            "settings": serde_json::to_value(settings)?,
            "objects": rows,
            "time_breakdown_ms": breakdown,
            "quality": quality,
            "summary": summary,
        });
        let mut doc = doc;
        if let Some(l) = lift_report {
            doc["lift"] = l;
        }
        return print_json(&doc);
    }
    print_tables(&protocol, &rows, &breakdown, &quality, &summary);
    if let Some(l) = &lift_report {
        lift::print(l["objects"].as_array().map_or(&[][..], Vec::as_slice), &l["summary"]);
    }
    Ok(())
}

/// Why the grasps that never moved stopped: counts of the last CPO stop reason.
fn unmoved_stops(all: &[SplitOutcome]) -> Value {
    let mut counts = serde_json::Map::new();
    for o in all.iter().filter(|o| o.run.cpo_iterations + o.run.ppo_iterations == 0) {
        let key = format!("{:?}", o.run.last_stops[0]);
        let n = counts.get(&key).and_then(Value::as_u64).unwrap_or(0);
        counts.insert(key, (n + 1).into());
    }
    counts.into()
}

fn print_tables(protocol: &str, rows: &[Value], breakdown: &Value, quality: &Value, summary: &Value) {
    let f = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
    println!("{protocol}");
    println!(
        "{:<14} {:>8} {:>7} {:>6} {:>7} {:>12} {:>9}",
        "object", "points", "grasps", "valid", "#iters", "#CPO/PPO", "ms/grasp"
    );
    for r in rows {
        println!(
            "{:<14} {:>8} {:>7} {:>6} {:>7.2} {:>5.1}/{:<6.1} {:>9.2}",
            r["object"].as_str().unwrap_or(""),
            r["points"].as_u64().unwrap_or(0),
            r["parallel_grasps"].as_u64().unwrap_or(0),
            r["valid"].as_u64().unwrap_or(0),
            f(&r["outer_iterations"]),
            f(&r["cpo_iterations"]),
            f(&r["ppo_iterations"]),
            f(&r["ms_per_grasp"]),
        );
    }
    println!(
        "average: {:.2} outer, {:.1}/{:.1} CPO/PPO iterations, {:.2} ms per grasp, {}/{} valid \
         (thesis: 4.20, 84.9/29.2, 582.1 ms)",
        f(&summary["outer_iterations"]),
        f(&summary["cpo_iterations"]),
        f(&summary["ppo_iterations"]),
        f(&summary["ms_per_grasp"]),
        summary["valid"].as_u64().unwrap_or(0),
        summary["grasps"].as_u64().unwrap_or(0),
    );
    println!(
        "time per grasp (ms)  tangent  projection&test  collision  total   (Table 4.2; Map {:.2} ms)",
        f(&breakdown["map"])
    );
    for stage in ["cpo", "ppo"] {
        let b = &breakdown[stage];
        println!(
            "{:<20} {:>7.3} {:>15.3} {:>10.3} {:>6.3}",
            stage.to_uppercase(),
            f(&b["tangent"]),
            f(&b["projection"]),
            f(&b["collision"]),
            f(&b["total"]),
        );
    }
    println!("quality (Fig. 4.9; means)   parallel     start     split");
    for k in ["isotropy", "q_vol", "epsilon"] {
        let q = &quality[k];
        println!("{:<26} {:>9.4e} {:>9.4e} {:>9.4e}", k, f(&q["parallel"]), f(&q["start"]), f(&q["split"]));
    }
    println!("grasps that never moved, by why CPO stopped: {}", quality["first_stops_of_unmoved"]);
    println!(
        "optimised Q: {:.5} -> {:.5}; never lower in {}/{} grasps, profile monotone in {}/{}",
        f(&quality["q"]["start"]),
        f(&quality["q"]["split"]),
        quality["q_never_lower"].as_u64().unwrap_or(0),
        quality["grasps"].as_u64().unwrap_or(0),
        quality["profiles_monotone"].as_u64().unwrap_or(0),
        quality["grasps"].as_u64().unwrap_or(0),
    );
}
