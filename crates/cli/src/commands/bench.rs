//! `dexplan bench`: reproductions of the thesis tables.
//!
//! `dexplan bench isf` runs the Table 2.1 protocol of thesis ch. 2 (Sec. 2.4):
//! for each object, Alg. 3 (one sample per regret round, speculated in
//! parallel with `--threads` > 1 and the same result; see `--batch-size`) with `K = 6` k-means centres and `K_s` samples of
//! the parallel-curved gripper (width 1-3 cm, `d0 = 2 cm`); a sample counts
//! when the fitted gripper is collision-free and touches the object with every
//! finger. Reported per object: collision-free / total samples, total time
//! (hand surface, k-d tree, k-means and Alg. 3, like the thesis' `t_total`),
//! time per collision-free grasp, the mean point-to-surface distance before
//! and after ISF (Fig. 2.5a: 10 mm -> 1 mm) and the IPFO iterations per call
//! (Fig. 2.5b: within 7). Objects are scaled, as in the thesis, so that a
//! part fits the gripper; procedural objects are sampled to 700-4000 points,
//! and scanned partial clouds come from the simulated depth camera (one view,
//! 35 degrees above the object, depth noise 0.5 mm + 1e-3 z^2).
//!
//! | object | scale | graspable part (width range 1-3 cm) |
//! |---|---|---|
//! | soup_can | 0.3 | body, 2.0 cm diameter |
//! | tennis_ball | 0.3 | 2.0 cm diameter |
//! | screwdriver | 0.8 | handle 2.2 cm (shaft 0.5 cm too thin) |
//! | dumbbell | 0.55 | bar 1.1 cm, balls 2.75 cm |
//! | bottle | 0.4 | body 2.8 cm, neck 1.0 cm, cap 1.2 cm |
//! | star | 1.0 | plate thickness 2 cm |
//! | donut | 0.6 | tube 1.8 cm |

use std::time::Instant;

use clap::{Args, Subcommand};
use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at};
use dexplan_geometry::process::{NormalOrientation, estimate_normals, voxel_downsample};
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::benchmark_objects;
use dexplan_geometry::{Mesh, PointCloud};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use nalgebra::{Point3, Vector3};
use serde_json::{Value, json};

use crate::failure::input_error;
use crate::output::print_json;

#[path = "bench_env.rs"]
mod env;
#[path = "bench_explorer.rs"]
mod explorer;
#[path = "bench_grasp.rs"]
mod grasp;
#[path = "bench_gto.rs"]
mod gto;
#[path = "bench_lift.rs"]
mod lift;
#[path = "bench_mdisf.rs"]
pub(crate) mod mdisf;
#[path = "bench_precision.rs"]
mod precision;
#[path = "bench_split.rs"]
mod split;

/// Schema tag of `dexplan bench isf --json`.
pub(crate) const ISF_SCHEMA: &str = "dexplan.bench.isf/1";

/// Benchmark suites.
#[derive(Debug, Args)]
pub(crate) struct BenchArgs {
    #[command(subcommand)]
    suite: Suite,
}

#[derive(Debug, Subcommand)]
enum Suite {
    /// Table 2.1 of thesis ch. 2: ISF grasp planning on 10 objects (7 sampled, 3 scanned).
    Isf(IsfBenchArgs),
    /// Issue 6: lift-test the valid ISF grasps of every object; held fraction.
    Lift(lift::LiftBenchArgs),
    /// Issue 25: plan and lift-test every gripper of the zoo on seeded irregular objects.
    Grasp(grasp::GraspBenchArgs),
    /// Table 5.1 of thesis ch. 5: PPO-JPO precision grasps of the BarrettHand on 12 objects.
    Precision(precision::PrecisionBenchArgs),
    /// Table 6.1 of thesis ch. 6: MDISF power and precision grasps of the BarrettHand on 10 objects.
    Mdisf(mdisf::MdisfBenchArgs),
    /// Tables 4.1/4.2 and Fig. 4.9 of thesis ch. 4: finger splitting of ISF parallel grasps.
    Split(split::SplitBenchArgs),
    /// Table 6.1 of thesis ch. 6: grasp trajectory optimisation (GTO) to the top precision grasps.
    Gto(gto::GtoBenchArgs),
    /// Thesis ch. 3: baseline ISF vs the learned explorer on held-out heavy-clutter bin scenes.
    Explorer(explorer::ExplorerBenchArgs),
    /// Issue 20: steps per second of the lego-2x2 insertion environment (target >= 5,000).
    Env(env::EnvBenchArgs),
}

/// Options every suite shares.
#[derive(Debug, Args)]
pub(crate) struct SuiteArgs {
    /// Print machine-readable results (the suite's `dexplan.bench.*` schema) instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the JSON results to this file (overwritten).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Samples K_s per object.
    #[arg(long, default_value_t = 60)]
    samples: usize,
    /// Random seed (planner and scans).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only these objects (comma-separated names from the table).
    #[arg(long, value_delimiter = ',')]
    objects: Vec<String>,
    /// ISF and Alg. 3 exactly as the thesis prints them: uniformly random start
    /// orientations, no repair, no closing to contact, the printed regret update
    /// (overrides the variant flags below).
    #[arg(long)]
    thesis_exact: bool,
    /// Start every sample from a uniformly random orientation (as Alg. 3)
    /// instead of the surface-guided antipodal axes.
    #[arg(long)]
    uniform_orientation: bool,
    /// Check collisions of primitive hand elements by their exact shapes instead of
    /// their bounding boxes (more valid grasps, fewer of which hold in the simulator).
    #[arg(long)]
    exact_collision: bool,
    /// Largest correction of a colliding ISF result (mm; 0: no repair, as
    /// Alg. 3): the palm's retreat along the approach axis, and with
    /// `--repair-fingers` each finger's outward motion.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    repair_mm: f64,
    /// Also repair collisions of finger elements by moving the finger out
    /// (more valid grasps, far fewer of which hold in the simulator).
    #[arg(long)]
    repair_fingers: bool,
    /// Samples per regret round of Alg. 3 (1: the sequential algorithm,
    /// whose samples threads speculate with the same result; a round of b
    /// samples takes b distinct k-means centres before any feedback, so
    /// b >= 6 ignores the regrets).
    #[arg(long, default_value_t = 1)]
    batch_size: usize,
}

impl SuiteArgs {
    /// The planner settings of the suite (thesis defaults otherwise).
    fn isf_settings(&self) -> IsfSettings {
        let s = IsfSettings {
            samples: self.samples,
            seed: self.seed,
            surface_orientation: !self.uniform_orientation,
            exact_collision: self.exact_collision,
            repair_distance: self.repair_mm * 1e-3,
            repair_fingers: self.repair_fingers,
            batch_size: self.batch_size,
            ..Default::default()
        };
        if self.thesis_exact { s.without_departures() } else { s }
    }

    /// The planner variant, as recorded in the JSON reports (from the settings actually used).
    fn variant(&self) -> Value {
        let s = self.isf_settings();
        json!({
            "thesis_exact": s.is_thesis_exact(),
            "orientation": if s.surface_orientation { "surface" } else { "uniform" },
            "collision_model": if s.exact_collision { "exact" } else { "boxes" },
            "repair_mm": s.repair_distance * 1e3,
            "repair_fingers": s.repair_fingers,
            "close_to_contact": s.close_to_contact,
            "regret_feedback": s.regret_feedback,
            "batch_size": s.batch_size,
        })
    }

    /// The chosen rows of [`ENTRIES`] (all when `--objects` is empty); checks
    /// `--samples` and the names.
    fn chosen(&self) -> anyhow::Result<Vec<&'static Entry>> {
        if self.samples == 0 {
            return Err(input_error("--samples must be at least 1"));
        }
        if self.batch_size == 0 {
            return Err(input_error("--batch-size must be at least 1"));
        }
        if !(self.repair_mm.is_finite() && self.repair_mm >= 0.0) {
            return Err(input_error("--repair-mm must be a finite number >= 0"));
        }
        if let Some(name) = self.objects.iter().find(|n| !ENTRIES.iter().any(|e| e.name == n.as_str())) {
            let names: Vec<&str> = ENTRIES.iter().map(|e| e.name).collect();
            return Err(input_error(format!(
                "--objects: unknown object '{name}' (one of {})",
                names.join(", ")
            )));
        }
        if let Some(out) = &self.out {
            crate::output::check_writable(out, true, &[])?;
        }
        Ok(ENTRIES
            .iter()
            .filter(|e| self.objects.is_empty() || self.objects.iter().any(|n| n == e.name))
            .collect())
    }

    /// Writes `report` to `--out` if given, then prints it as JSON or with `table`.
    fn emit(&self, report: &Value, table: fn(&Value)) -> anyhow::Result<()> {
        if let Some(out) = &self.out {
            std::fs::write(out, serde_json::to_string_pretty(report)? + "\n")
                .map_err(|e| input_error(format!("{}: cannot write: {e}", out.display())))?;
        }
        if self.json {
            print_json(report)
        } else {
            table(report);
            Ok(())
        }
    }
}

/// Options of `dexplan bench isf`.
#[derive(Debug, Args)]
struct IsfBenchArgs {
    #[command(flatten)]
    suite: SuiteArgs,
    /// Worker threads (the Table 2.1 timing is single-threaded).
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

/// How a benchmark cloud is made.
#[derive(Debug, Clone, Copy)]
enum Source {
    /// Uniform surface sample of the scaled mesh with this many points.
    Sampled(usize),
    /// One view of the simulated depth camera at this distance (m).
    Scan(f64),
}

/// One row of the suite: name, benchmark object, scale, source.
struct Entry {
    name: &'static str,
    object: &'static str,
    scale: f64,
    source: Source,
}

const ENTRIES: &[Entry] = &[
    Entry { name: "soup_can", object: "soup_can", scale: 0.3, source: Source::Sampled(2000) },
    Entry { name: "tennis_ball", object: "tennis_ball", scale: 0.3, source: Source::Sampled(800) },
    Entry { name: "screwdriver", object: "screwdriver", scale: 0.8, source: Source::Sampled(930) },
    Entry { name: "dumbbell", object: "dumbbell", scale: 0.55, source: Source::Sampled(2200) },
    Entry { name: "bottle", object: "bottle", scale: 0.4, source: Source::Sampled(1700) },
    Entry { name: "star", object: "star", scale: 1.0, source: Source::Sampled(2300) },
    Entry { name: "donut", object: "donut", scale: 0.6, source: Source::Sampled(3700) },
    Entry { name: "soup_can_scan", object: "soup_can", scale: 0.3, source: Source::Scan(0.35) },
    Entry { name: "bottle_scan", object: "bottle", scale: 0.4, source: Source::Scan(0.3) },
    Entry { name: "dumbbell_scan", object: "dumbbell", scale: 0.55, source: Source::Scan(0.3) },
];

/// Table 2.1 averages (thesis ch. 2).
const THESIS_FREE: f64 = 36.2;
const THESIS_SECONDS: f64 = 2.33;
const THESIS_PER_FREE: f64 = 0.0644;
const THESIS_POINTS: f64 = 2022.1;
/// Fig. 2.5: mean point-to-surface distance before / after ISF (m), IPFO iterations.
const THESIS_ERROR: [f64; 2] = [0.010, 0.001];
const THESIS_IPFO: usize = 7;
/// Issue targets: collision-free samples out of 60, seconds per collision-free grasp.
const TARGET_FREE: f64 = 36.0;
const TARGET_PER_FREE: f64 = 0.002;
/// Largest cloud of the protocol; larger scans are voxel-downsampled.
const MAX_POINTS: usize = 4000;

pub(crate) fn run(a: BenchArgs) -> anyhow::Result<()> {
    match a.suite {
        Suite::Isf(a) => run_isf(a),
        Suite::Lift(a) => lift::run_lift(a),
        Suite::Grasp(a) => grasp::run_grasp(a),
        Suite::Precision(a) => precision::run_precision(a),
        Suite::Mdisf(a) => mdisf::run_mdisf(a),
        Suite::Split(a) => split::run_split(a),
        Suite::Gto(a) => gto::run_gto(a),
        Suite::Explorer(a) => explorer::run_explorer(a),
        Suite::Env(a) => env::run_env(a),
    }
}

fn run_isf(a: IsfBenchArgs) -> anyhow::Result<()> {
    if a.threads == 0 {
        return Err(input_error("--threads must be at least 1"));
    }
    let chosen = a.suite.chosen()?;
    let hand = HandModel::builtin("parallel-curved")?;
    let settings = a.suite.isf_settings();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let mut rows = Vec::new();
    let progress = crate::progress::Progress::new(chosen.len() as u64, "bench isf");
    for e in chosen {
        progress.set_label(e.name);
        let cloud = make_cloud(e, a.suite.seed)?;
        rows.push(pool.install(|| bench_object(e, &cloud, &hand, &settings))?);
        progress.inc(1);
    }
    progress.finish();
    let report = json!({
        "schema": ISF_SCHEMA,
        "hand": hand.name(),
        "samples": a.suite.samples,
        "clusters": settings.clusters,
        "seed": a.suite.seed,
        "threads": a.threads,
        "planner": a.suite.variant(),
        "objects": rows,
        "summary": summary(&rows, a.suite.samples),
        "thesis": {
            "collision_free_mean": THESIS_FREE, "samples": 60, "total_seconds_mean": THESIS_SECONDS,
            "seconds_per_collision_free": THESIS_PER_FREE, "points_mean": THESIS_POINTS,
            "error_before_mm": THESIS_ERROR[0] * 1e3, "error_after_mm": THESIS_ERROR[1] * 1e3,
            "ipfo_max_iterations": THESIS_IPFO,
        },
        "targets": { "collision_free_mean_of_60": TARGET_FREE, "seconds_per_collision_free": TARGET_PER_FREE },
    });
    a.suite.emit(&report, print_table)
}

/// The scaled benchmark mesh of `e`.
fn scaled_mesh(e: &Entry) -> anyhow::Result<Mesh> {
    let spec = benchmark_objects()
        .into_iter()
        .find(|(n, _)| n == e.object)
        .ok_or_else(|| anyhow::anyhow!("benchmark object '{}' is missing", e.object))?
        .1;
    Ok(spec.mesh()?.scaled(Vector3::repeat(e.scale))?)
}

/// The benchmark cloud of `e` (with normals).
fn make_cloud(e: &Entry, seed: u64) -> anyhow::Result<PointCloud> {
    let mesh = scaled_mesh(e)?;
    match e.source {
        Source::Sampled(n) => Ok(mesh.sample_surface(n, seed)?),
        Source::Scan(distance) => {
            let bounds = mesh.aabb().ok_or_else(|| anyhow::anyhow!("{}: empty mesh", e.name))?;
            let target = bounds.center();
            let el = 35f64.to_radians();
            let eye: Point3<f64> = target + Vector3::new(el.cos(), 0.3, el.sin()).normalize() * distance;
            let camera = DepthCamera::new(
                Intrinsics::from_hfov(640, 480, 60f64.to_radians())?,
                look_at(eye, target, Vector3::z())?,
            )?;
            let noise = DepthNoise { sigma_base: 0.0005, sigma_quadratic: 0.001 };
            let image = camera.render_noisy(&mesh, &noise, seed)?;
            let mut cloud = image.to_cloud(camera.intrinsics(), camera.world_from_camera())?;
            let mut voxel = 0.001;
            while cloud.len() > MAX_POINTS {
                cloud = voxel_downsample(&cloud, voxel)?;
                voxel *= 1.25;
            }
            Ok(estimate_normals(&cloud, 15, NormalOrientation::TowardViewpoint(eye))?)
        }
    }
}

fn bench_object(
    e: &Entry,
    cloud: &PointCloud,
    hand: &HandModel,
    settings: &IsfSettings,
) -> anyhow::Result<Value> {
    let t = Instant::now();
    let planner = Planner::new(hand, cloud, None, settings)?;
    let result = planner.plan()?;
    let seconds = t.elapsed().as_secs_f64();
    let st = &result.stats;
    let valid: Vec<f64> = result.grasps.iter().filter(|g| g.is_valid()).map(|g| g.fitting_error).collect();
    let (source, scale) = match e.source {
        Source::Sampled(_) => ("sampled", e.scale),
        Source::Scan(_) => ("scan", e.scale),
    };
    Ok(json!({
        "name": e.name,
        "object": e.object,
        "source": source,
        "scale": scale,
        "points": cloud.len(),
        "samples": st.samples,
        "collision_free": st.collision_free,
        "colliding": result.grasps.iter().filter(|g| g.collision).count(),
        "not_touching": result.grasps.iter().filter(|g| !g.touches_every_finger()).count(),
        "total_seconds": seconds,
        "plan_seconds": st.total_seconds,
        "seconds_per_collision_free": (st.collision_free > 0).then(|| seconds / st.collision_free as f64),
        "error_before_mm": st.mean_error_before * 1e3,
        "error_after_mm": st.mean_error_after * 1e3,
        "error_after_valid_mm": mean(&valid).map(|v| v * 1e3),
        "isf_iterations_per_sample": st.ipfo_calls as f64 / st.samples.max(1) as f64,
        "level_iterations_per_sample": st.level_iterations.iter().map(|&n| n as f64 / st.samples.max(1) as f64).collect::<Vec<f64>>(),
        "ipfo_mean_iterations": st.ipfo_iterations as f64 / st.ipfo_calls.max(1) as f64,
        "ipfo_max_iterations": st.ipfo_max_iterations,
    }))
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn summary(rows: &[Value], samples: usize) -> Value {
    let col = |k: &str| rows.iter().filter_map(|r| r[k].as_f64()).collect::<Vec<f64>>();
    let free: f64 = col("collision_free").iter().sum();
    let seconds: f64 = col("total_seconds").iter().sum();
    let n = rows.len().max(1) as f64;
    let free_mean = free / n;
    json!({
        "objects": rows.len(),
        "collision_free_mean": free_mean,
        "collision_free_mean_of_60": free_mean * 60.0 / samples as f64,
        "total_seconds_mean": seconds / n,
        "seconds_per_collision_free": (free > 0.0).then(|| seconds / free),
        "points_mean": mean(&col("points")),
        "error_before_mm": mean(&col("error_before_mm")),
        "error_after_mm": mean(&col("error_after_mm")),
        "error_after_valid_mm": mean(&col("error_after_valid_mm")),
        "ipfo_mean_iterations": mean(&col("ipfo_mean_iterations")),
        "ipfo_max_iterations": col("ipfo_max_iterations").iter().copied().fold(0.0, f64::max),
    })
}

fn print_table(r: &Value) {
    let f = |v: &Value, scale: f64, digits: usize| {
        v.as_f64().map_or_else(|| "-".to_string(), |x| format!("{:.*}", digits, x * scale))
    };
    println!(
        "Table 2.1 protocol ({}, K = {}, K_s = {}, seed {}, {} thread(s))",
        r["hand"].as_str().unwrap_or(""),
        r["clusters"],
        r["samples"],
        r["seed"],
        r["threads"]
    );
    println!("planner: {}", describe_planner(&r["planner"]));
    println!(
        "objects: procedural meshes scaled so a part fits the 1-3 cm jaws, sampled uniformly \
         (points per object below) or scanned in one simulated depth view (35 deg elevation, \
         noise 0.5 mm + 1e-3 z^2, at most {MAX_POINTS} points); a sample counts when the fitted \
         gripper is collision-free and every finger touches; no lift test (see bench lift)"
    );
    println!(
        "{:<14} {:>7} {:>5} {:>6} {:>10} {:>9} {:>10} {:>15} {:>9}",
        "object",
        "source",
        "scale",
        "points",
        "free/total",
        "total ms",
        "ms / free",
        "error mm",
        "IPFO avg/max"
    );
    for o in r["objects"].as_array().into_iter().flatten() {
        println!(
            "{:<14} {:>7} {:>5} {:>6} {:>10} {:>9} {:>10} {:>15} {:>9}",
            o["name"].as_str().unwrap_or(""),
            o["source"].as_str().unwrap_or(""),
            f(&o["scale"], 1.0, 2),
            o["points"],
            format!("{}/{}", o["collision_free"], o["samples"]),
            f(&o["total_seconds"], 1e3, 1),
            f(&o["seconds_per_collision_free"], 1e3, 2),
            format!("{} -> {}", f(&o["error_before_mm"], 1.0, 2), f(&o["error_after_mm"], 1.0, 2)),
            format!("{}/{}", f(&o["ipfo_mean_iterations"], 1.0, 1), o["ipfo_max_iterations"]),
        );
    }
    let s = &r["summary"];
    let t = &r["thesis"];
    println!(
        "average        ours: {}/60 collision-free, {} ms total, {} ms per collision-free grasp, \
         error {} -> {} mm, IPFO max {} iterations, {} points",
        f(&s["collision_free_mean_of_60"], 1.0, 1),
        f(&s["total_seconds_mean"], 1e3, 1),
        f(&s["seconds_per_collision_free"], 1e3, 2),
        f(&s["error_before_mm"], 1.0, 2),
        f(&s["error_after_mm"], 1.0, 2),
        s["ipfo_max_iterations"],
        f(&s["points_mean"], 1.0, 0),
    );
    println!(
        "               thesis: {}/60, {} ms total, {} ms per collision-free grasp (Matlab), \
         error {} -> {} mm, IPFO within {} iterations, {} points",
        t["collision_free_mean"],
        f(&t["total_seconds_mean"], 1e3, 0),
        f(&t["seconds_per_collision_free"], 1e3, 1),
        t["error_before_mm"],
        t["error_after_mm"],
        t["ipfo_max_iterations"],
        t["points_mean"],
    );
}

/// One line saying which ISF variant a bench ran, from its `planner` JSON
/// ([`SuiteArgs::variant`]): thesis-exact Alg. 3, or ours with each departure named.
pub(crate) fn describe_planner(v: &Value) -> String {
    if v["thesis_exact"].as_bool() == Some(true) {
        return "ISF + Alg. 3 exactly as printed in the thesis (uniform random orientations, no repair, \
                printed regret update; jaws opened back to touching contact before f_col)"
            .to_string();
    }
    let mut departures = Vec::new();
    if v["orientation"].as_str() == Some("surface") {
        departures.push("surface-guided antipodal start orientations".to_string());
    }
    if let Some(mm) = v["repair_mm"].as_f64().filter(|&mm| mm > 0.0) {
        let what = if v["repair_fingers"].as_bool() == Some(true) { "palm and fingers" } else { "palm" };
        departures.push(format!("repair of colliding results up to {mm} mm ({what})"));
    }
    if v["close_to_contact"].as_bool() == Some(false) {
        departures.push("jaws not opened back to touching contact".to_string());
    }
    if v["regret_feedback"].as_str() == Some("valid") {
        departures.push("regret fed the outlier distance for samples that give no valid grasp".to_string());
    }
    if v["collision_model"].as_str() == Some("exact") {
        departures.push("exact primitive collision shapes".to_string());
    }
    if v["batch_size"].as_u64().is_some_and(|b| b > 1) {
        departures.push(format!("regret rounds of {} samples", v["batch_size"]));
    }
    if departures.is_empty() {
        "ISF + Alg. 3 (no departure from the thesis)".to_string()
    } else {
        format!("ISF + Alg. 3 with our departures: {} (--thesis-exact turns them off)", departures.join("; "))
    }
}
