//! `dexplan bench grasp`: do planned grasps hold on objects nobody tuned for?
//! (issue 25).
//!
//! Every gripper of the zoo (the built-in `parallel-curved` and
//! `parallel-jaw`, and every URDF in `assets/hands/zoo/`) plans on every
//! seeded irregular object ([`dexplan_geometry::shapes::irregular`]) that
//! fits its opening, and every valid grasp is lift-tested as `dexplan bench
//! lift` does it (`dexplan_sim::lift_test`, floating object, pre-grasp,
//! approach, close, lift 10 cm, hold 2 s). The grasps are ordered by the
//! physical ranking ([`dexplan_grasp::ranking`]); the fitting-error order of
//! the planner is reported next to it. Per gripper: objects that fit, objects
//! with at least one valid grasp, top-1 and top-5 lift success, held fraction
//! of all valid grasps, time per plan (ISF and the ranking, as `dexplan plan`).
//!
//! An object fits a gripper when its thinnest side (principal axes of the
//! mesh) is within the gripper's opening range with 2 mm to spare at the
//! top. Object `k` of set `--seed S` is `dexplan object gen random --param
//! seed=<10000 S + k>` at its drawn size (2-15 cm), sampled to `--points`
//! points with the same seed; its mass is 500 kg/m^3 (wood) times its
//! volume, within 5-500 g.

use std::time::Instant;

use clap::Args;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_geometry::shapes::{RandomParams, random_family, random_object, random_set};
use dexplan_geometry::{Mesh, PointCloud};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::{IsfHand, IsfSettings, IsfWorkspace};
use dexplan_grasp::ranking::{RankingSettings, rank_grasps};
use dexplan_sim::{LiftObject, LiftOutcome, LiftSettings};
use nalgebra::{Isometry3, Matrix3, Vector3};
use serde_json::{Value, json};

use super::lift::{lift_protocol, lift_settings, mesh_shape};
use crate::commands::common::median;
use crate::commands::verify::verify_all;
use crate::failure::input_error;
use crate::output::print_json;

/// Schema tag of `dexplan bench grasp --json`.
pub(crate) const GRASP_SCHEMA: &str = "dexplan.bench.grasp/1";
/// Issue 25 targets.
const TARGET_VALID: f64 = 0.95;
const TARGET_TOP1: f64 = 0.90;
const TARGET_TOP5: f64 = 0.85;
/// Density of the simulated objects (kg/m^3) and their mass range (kg).
const DENSITY: f64 = 500.0;
const MASS_RANGE: [f64; 2] = [0.005, 0.5];

/// The simulated mass of a mesh object (kg): [`DENSITY`] times its volume, within [`MASS_RANGE`].
pub(super) fn density_mass(mesh: &dexplan_geometry::Mesh) -> f64 {
    (DENSITY * mesh.signed_volume()).clamp(MASS_RANGE[0], MASS_RANGE[1])
}

/// [`density_mass`] as the lift protocol records it.
pub(super) fn density_mass_protocol() -> String {
    format!("{DENSITY} kg/m^3 x volume, {}-{} kg", MASS_RANGE[0], MASS_RANGE[1])
}
/// Spare opening an object must leave (m).
const SPARE: f64 = 0.002;
/// Built-in grippers of the zoo.
const BUILTIN_ZOO: [&str; 2] = ["parallel-curved", "parallel-jaw"];

/// Options of `dexplan bench grasp`.
#[derive(Debug, Args)]
pub(crate) struct GraspBenchArgs {
    /// Print machine-readable results (`dexplan.bench.grasp/1`) instead of the table.
    #[arg(long)]
    json: bool,
    /// Also write the JSON results to this file (overwritten).
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Number of generated objects (the set's first N).
    #[arg(long, default_value_t = 40)]
    objects: usize,
    /// Object set and planner seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Points sampled on every object.
    #[arg(long, default_value_t = 2500)]
    points: usize,
    /// Samples K_s per plan.
    #[arg(long, default_value_t = 60)]
    samples: usize,
    /// Grippers (built-in names or URDF paths, comma-separated; default: the zoo).
    #[arg(long, value_delimiter = ',')]
    hands: Vec<String>,
    /// Planner settings (an `IsfSettings` TOML file, as `dexplan plan --config`); `--samples` and
    /// `--seed` override its values.
    #[arg(long)]
    config: Option<std::path::PathBuf>,
    /// Worker threads for planning and lift tests (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

/// One generated object.
struct Object {
    seed: usize,
    mesh: Mesh,
    cloud: PointCloud,
    /// Thinnest side along the mesh's principal axes (m).
    thinnest: f64,
    size: f64,
    mass: f64,
}

/// The zoo: the built-in grippers and the URDFs of `assets/hands/zoo/`, by name.
fn zoo() -> Vec<String> {
    let mut hands: Vec<String> = BUILTIN_ZOO.iter().map(|s| s.to_string()).collect();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hands/zoo");
    if let Ok(entries) = std::fs::read_dir(&dir) {
        let mut files: Vec<String> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
            .map(|p| p.display().to_string())
            .collect();
        files.sort();
        hands.extend(files);
    }
    hands
}

/// Side lengths of `mesh` along its principal axes (vertex covariance), smallest first.
fn principal_sides(mesh: &Mesh) -> [f64; 3] {
    let v = mesh.vertices();
    let n = v.len().max(1) as f64;
    let mean = v.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cov = v.iter().fold(Matrix3::zeros(), |a, p| {
        let d = p.coords - mean;
        a + d * d.transpose()
    }) / n;
    let eig = cov.symmetric_eigen();
    let mut sides = [0.0; 3];
    for (k, side) in sides.iter_mut().enumerate() {
        let axis = eig.eigenvectors.column(k).into_owned();
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let t = p.coords.dot(&axis);
            (lo.min(t), hi.max(t))
        });
        *side = hi - lo;
    }
    sides.sort_by(f64::total_cmp);
    sides
}

fn make_object(seed: usize, points: usize, cloud_seed: u64) -> anyhow::Result<Object> {
    let mesh = random_object(&RandomParams { seed, ..Default::default() })?;
    let cloud = mesh.sample_surface(points, cloud_seed)?;
    let sides = principal_sides(&mesh);
    let size = mesh.aabb().map_or(0.0, |b| b.extent().max());
    let mass = density_mass(&mesh);
    Ok(Object { seed, mesh, cloud, thinnest: sides[0], size, mass })
}

/// The jaw widths at the DOF limits.
fn opening_range(hand: &HandModel, settings: &IsfSettings) -> anyhow::Result<[f64; 2]> {
    let isf = IsfHand::new(hand, settings)?;
    let mut ws = IsfWorkspace::new(&isf);
    let [lo, hi] = isf.q_range();
    let (a, b) = (isf.width(lo, &mut ws)?, isf.width(hi, &mut ws)?);
    Ok([a.min(b), a.max(b)])
}

/// Runs the suite.
pub(crate) fn run_grasp(a: GraspBenchArgs) -> anyhow::Result<()> {
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    if a.objects == 0 || a.samples == 0 || a.points < 100 {
        return Err(input_error("--objects and --samples must be at least 1, --points at least 100"));
    }
    if let Some(out) = &a.out {
        crate::output::check_writable(out, true, &[])?;
    }
    // Explicit --hands must load; a zoo gripper this planner cannot take (not loadable, not
    // 1-DOF) is listed under "skipped" with the reason.
    let mut hands = Vec::new();
    let mut skipped = Vec::new();
    for n in if a.hands.is_empty() { zoo() } else { a.hands.clone() } {
        let loaded = HandModel::load(&n)
            .map_err(|e| e.to_string())
            .and_then(|h| IsfHand::new(&h, &IsfSettings::default()).map(|_| h).map_err(|e| e.to_string()));
        match loaded {
            Ok(h) => hands.push(h),
            Err(e) if a.hands.is_empty() => skipped.push(json!({ "hand": n, "reason": e })),
            Err(e) => return Err(input_error(format!("--hands: {n}: {e}"))),
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let progress = crate::progress::Progress::new((a.objects * hands.len()) as u64, "bench grasp");
    let start = Instant::now();
    let seeds = random_set(a.seed as usize, a.objects);
    let objects = pool.install(|| {
        use rayon::prelude::*;
        seeds.par_iter().map(|&s| make_object(s, a.points, a.seed)).collect::<anyhow::Result<Vec<_>>>()
    })?;
    let from_file = match &a.config {
        Some(path) => crate::commands::plan::read_settings(path)?,
        None => IsfSettings::default(),
    };
    let base = IsfSettings { samples: a.samples, seed: a.seed, ..from_file };
    let ranking = RankingSettings::default();
    let mut per_hand = Vec::new();
    for hand in &hands {
        let range = opening_range(hand, &base)?;
        let settings = base;
        let scaled = base.for_hand(IsfHand::new(hand, &base)?.flat_pads());
        let mut rows = Vec::new();
        for o in &objects {
            progress.set_label(&format!("{} {}", hand.name(), o.seed));
            if o.thinnest >= range[0] && o.thinnest <= range[1] - SPARE {
                rows.push(pool.install(|| bench_pair(hand, o, &settings, &ranking))?);
            }
            progress.inc(1);
        }
        per_hand.push(json!({
            "hand": hand.name(),
            "opening_m": range,
            "settings": {
                "max_correspondence_distance_m": scaled.max_correspondence_distance,
                "contact_distance_m": scaled.contact_distance,
                "object_opening": scaled.object_opening,
                "hand_scaling": scaled.hand_scaling,
                "repair_fingers": scaled.repair_fingers,
            },
            "summary": summary(&rows),
            "objects": rows,
        }));
    }
    progress.finish();
    let lift = lift_settings("position", "soft");
    let report = json!({
        "schema": GRASP_SCHEMA,
        "protocol": {
            "planner": "ISF Alg. 3 with this project's defaults (surface-guided orientations, box collision \
                        model, 10 mm palm repair, object-sized opening), flat pads: 5 mm correspondence distance and finger repair; grasps ordered \
                        by the physical ranking (gravity wrench and epsilon about the cloud's centre of mass)",
            "samples": a.samples,
            "object_set": a.seed,
            "object_seeds": format!("{}..{}", seeds.first().copied().unwrap_or(0), seeds.last().copied().unwrap_or(0)),
            "objects": a.objects,
            "object_sizes_m": [dexplan_geometry::shapes::irregular::MIN_SIZE, dexplan_geometry::shapes::irregular::MAX_SIZE],
            "points": a.points,
            "cloud_seed": a.seed,
            "planner_seed": a.seed,
            "fits": "thinnest principal side within the opening range, 2 mm to spare",
            "mass": density_mass_protocol(),
            "lift": lift_protocol(&lift, "position", "soft"),
        },
        "threads": pool.current_num_threads(),
        "hands": per_hand,
        "skipped_hands": skipped,
        "wall_seconds": start.elapsed().as_secs_f64(),
        "targets": { "valid_fraction": TARGET_VALID, "top1": TARGET_TOP1, "top5": TARGET_TOP5 },
    });
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string_pretty(&report)? + "\n")
            .map_err(|e| input_error(format!("{}: cannot write: {e}", out.display())))?;
    }
    if a.json {
        print_json(&report)
    } else {
        print_table(&report);
        Ok(())
    }
}

/// Plans, ranks and lift-tests one hand on one object.
fn bench_pair(
    hand: &HandModel,
    o: &Object,
    settings: &IsfSettings,
    ranking: &RankingSettings,
) -> anyhow::Result<Value> {
    let t = Instant::now();
    let result = Planner::new(hand, &o.cloud, None, settings)?.plan()?;
    let plan_seconds = t.elapsed().as_secs_f64();
    let by_fit: Vec<_> = result.grasps.iter().filter(|g| g.is_valid()).cloned().collect();
    let mut grasps = result.grasps;
    let t = Instant::now();
    let scores = rank_grasps(&mut grasps, &o.cloud, ranking)?;
    let rank_seconds = t.elapsed().as_secs_f64();
    let valid: Vec<_> = grasps.iter().filter(|g| g.is_valid()).collect();
    let shape = mesh_shape(&o.mesh, &format!("random-{}", o.seed))?;
    let object = LiftObject { name: format!("random-{}", o.seed), shape, pose: Isometry3::identity() };
    let lift = LiftSettings { object_mass: o.mass, ..lift_settings("position", "soft") };
    let configs: Vec<HandConfig> = valid.iter().map(|g| g.config.clone()).collect();
    let t = Instant::now();
    let reports = verify_all(hand, &configs, &object, &lift)?;
    let sim_seconds = t.elapsed().as_secs_f64();
    let held: Vec<bool> = reports.iter().map(|r| r.outcome == LiftOutcome::Held).collect();
    // The fitting-error order of the same grasps: where each landed in the ranked list.
    let held_by_fit: Vec<bool> = by_fit
        .iter()
        .map(|g| valid.iter().position(|v| v.sample == g.sample).is_some_and(|i| held[i]))
        .collect();
    Ok(json!({
        "seed": o.seed,
        "family": random_family(o.seed),
        "size_m": o.size,
        "thinnest_m": o.thinnest,
        "mass_kg": o.mass,
        "points": o.cloud.len(),
        "planned": grasps.len(),
        "valid": valid.len(),
        "held": held.iter().filter(|&&h| h).count(),
        "held_ranked": held,
        "held_by_fit": held_by_fit,
        "scores": scores.iter().flatten().map(|q| q.score).collect::<Vec<f64>>(),
        "gravity": scores.iter().flatten().map(|q| q.gravity).collect::<Vec<f64>>(),
        "epsilon": scores.iter().flatten().map(|q| q.epsilon).collect::<Vec<f64>>(),
        "fitting_errors_mm": valid.iter().map(|g| g.fitting_error * 1e3).collect::<Vec<f64>>(),
        "plan_seconds": plan_seconds,
        "rank_seconds": rank_seconds,
        "sim_seconds": sim_seconds,
    }))
}

/// Fraction of the first `k` entries that are true (None when empty).
fn top_k(held: &[Value], k: usize) -> Option<f64> {
    let top: Vec<bool> = held.iter().take(k).filter_map(Value::as_bool).collect();
    (!top.is_empty()).then(|| top.iter().filter(|&&h| h).count() as f64 / top.len() as f64)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn summary(rows: &[Value]) -> Value {
    let fit = rows.len();
    let with_valid: Vec<&Value> = rows.iter().filter(|r| r["valid"].as_u64().unwrap_or(0) > 0).collect();
    let per = |key: &str, k: usize| -> Vec<f64> {
        with_valid.iter().filter_map(|r| top_k(r[key].as_array()?, k)).collect()
    };
    let valid: u64 = rows.iter().filter_map(|r| r["valid"].as_u64()).sum();
    let held: u64 = rows.iter().filter_map(|r| r["held"].as_u64()).sum();
    // Time per plan as `dexplan plan` spends it: ISF, then the physical ranking.
    let plans: Vec<f64> = rows
        .iter()
        .filter_map(|r| Some(r["plan_seconds"].as_f64()? + r["rank_seconds"].as_f64().unwrap_or(0.0)))
        .collect();
    let valid_fraction = (fit > 0).then(|| with_valid.len() as f64 / fit as f64);
    let (top1, top5) = (mean(&per("held_ranked", 1)), mean(&per("held_ranked", 5)));
    json!({
        "objects_fit": fit,
        "objects_with_valid": with_valid.len(),
        "valid_fraction": valid_fraction,
        "top1": top1,
        "top5": top5,
        "top1_by_fit": mean(&per("held_by_fit", 1)),
        "top5_by_fit": mean(&per("held_by_fit", 5)),
        "valid_grasps": valid,
        "held_grasps": held,
        "held_fraction": (valid > 0).then(|| held as f64 / valid as f64),
        "plan_seconds_median": median(&plans),
        "plan_seconds_mean": mean(&plans),
        "sim_seconds": rows.iter().filter_map(|r| r["sim_seconds"].as_f64()).sum::<f64>(),
        "meets_targets": valid_fraction.is_some_and(|v| v >= TARGET_VALID)
            && top1.is_some_and(|v| v >= TARGET_TOP1)
            && top5.is_some_and(|v| v >= TARGET_TOP5),
    })
}

fn print_table(r: &Value) {
    let pct = |v: &Value| v.as_f64().map_or_else(|| "-".to_string(), |x| format!("{:.1}%", x * 100.0));
    let ms = |v: &Value| v.as_f64().map_or_else(|| "-".to_string(), |x| format!("{:.1}", x * 1e3));
    let p = &r["protocol"];
    println!(
        "grasp benchmark: object set {} ({} objects, seeds {}, 2-15 cm, {} points), K_s = {}, planner seed {}, {} thread(s)",
        p["object_set"],
        p["objects"],
        p["object_seeds"].as_str().unwrap_or(""),
        p["points"],
        p["samples"],
        p["planner_seed"],
        r["threads"]
    );
    println!("planner: {}", p["planner"].as_str().unwrap_or(""));
    println!(
        "lift: floating object, {}, position closing, lift 10 cm, hold 2 s, friction {}; fits: {}",
        p["mass"].as_str().unwrap_or(""),
        p["lift"]["object_friction"],
        p["fits"].as_str().unwrap_or("")
    );
    println!(
        "{:<22} {:>5} {:>11} {:>7} {:>7} {:>13} {:>13} {:>9}",
        "gripper", "fit", "valid objs", "top-1", "top-5", "top-1/5 (fit)", "held/valid", "plan ms"
    );
    for h in r["hands"].as_array().into_iter().flatten() {
        let s = &h["summary"];
        let name = h["hand"].as_str().unwrap_or("");
        println!(
            "{:<22} {:>5} {:>11} {:>7} {:>7} {:>13} {:>13} {:>9}",
            name,
            s["objects_fit"],
            format!("{} ({})", s["objects_with_valid"], pct(&s["valid_fraction"])),
            pct(&s["top1"]),
            pct(&s["top5"]),
            format!("{}/{}", pct(&s["top1_by_fit"]), pct(&s["top5_by_fit"])),
            format!("{}/{} {}", s["held_grasps"], s["valid_grasps"], pct(&s["held_fraction"])),
            ms(&s["plan_seconds_median"]),
        );
    }
    for h in r["skipped_hands"].as_array().into_iter().flatten() {
        println!("skipped {}: {}", h["hand"].as_str().unwrap_or(""), h["reason"].as_str().unwrap_or(""));
    }
    println!(
        "targets: valid grasp on >= {} of fitting objects, top-1 >= {}, top-5 >= {}; {:.1} s wall",
        pct(&r["targets"]["valid_fraction"]),
        pct(&r["targets"]["top1"]),
        pct(&r["targets"]["top5"]),
        r["wall_seconds"].as_f64().unwrap_or(0.0)
    );
}
