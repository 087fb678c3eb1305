//! `dexplan verify`: physical verification of planned grasps by the lift
//! test of `dexplan-sim` (the thesis verified grasps in MuJoCo, ch. 2-6):
//! per grasp, pre-grasp, approach, close, lift 10 cm, hold 2 s; prints the
//! outcome of each grasp and the success rate (overall and over the
//! collision-free planned grasps).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use dexplan_geometry::io;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_sim::record::{McapRecorder, RunRecording, write_run};
use dexplan_sim::{
    CloseStrategy, Decomposition, LiftObject, LiftOutcome, LiftReport, LiftSettings, ObjectShape,
    PadSettings, Shake, SimError, Support, lift_test,
};
use nalgebra::Isometry3;
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::failure::input_error;
use crate::output::{check_writable, print_json};

/// Lift-test every grasp of a grasps file in the rapier simulator.
#[derive(Debug, Args)]
pub(crate) struct VerifyArgs {
    #[command(flatten)]
    hand: super::hand_args::HandArg,
    /// The object, in the frame the grasps were planned in: a mesh (OBJ, STL, PLY with faces;
    /// convex decomposition) or a cloud (PLY, PCD, XYZ, CSV; convex hull).
    #[arg(long)]
    object: PathBuf,
    /// Grasps file (`dexplan.grasps/1`, as written by `dexplan plan`).
    #[arg(long)]
    grasps: PathBuf,
    /// Object mass (kg).
    #[arg(long, default_value_t = 0.1)]
    mass: f64,
    /// Object friction coefficient (the hand's is 1.0; rapier averages them).
    #[arg(long, default_value_t = 0.8)]
    friction: f64,
    /// How the fingers close.
    #[arg(long, value_enum, default_value = "position")]
    strategy: StrategyArg,
    /// What holds the object before the fingers close.
    #[arg(long, value_enum, default_value = "floating")]
    support: SupportArg,
    /// How a mesh becomes convex colliders.
    #[arg(long, value_enum, default_value = "auto")]
    decomposition: DecompositionArg,
    /// Contact model of the hand's pads.
    #[arg(long, value_enum, default_value = "soft")]
    contacts: ContactsArg,
    /// Duration of the 10 cm lift (s).
    #[arg(long, default_value_t = 0.5)]
    lift_seconds: f64,
    /// Largest force (N) each fingertip is pushed with: a DOF's URDF effort is lowered to this
    /// force times its lever (vendor URDFs often carry placeholder efforts); 0 keeps the URDF's.
    #[arg(long, default_value_t = dexplan_sim::lift::MAX_FINGERTIP_FORCE, value_name = "N")]
    grip_force: f64,
    /// Write the object's convex colliders (the pieces the simulator uses) to this OBJ file, one
    /// `o piece_<k>` group per convex piece (e.g. to give another simulator the same geometry).
    #[arg(long, value_name = "FILE")]
    export_colliders: Option<PathBuf>,
    /// Shake the palm (5 mm, 3 Hz, 1 s) during the hold.
    #[arg(long)]
    shake: bool,
    /// Only test the first N grasps (the file lists the best first).
    #[arg(long)]
    max_grasps: Option<usize>,
    /// Only test collision-free grasps that touch the object with every finger.
    #[arg(long)]
    valid_only: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Print JSON (`dexplan.verify/1`) to stdout instead of a table.
    #[arg(long)]
    json: bool,
    /// Record every lift test, one after the other, to this MCAP file (Foxglove schemas: link and
    /// object frames on /tf, hand geometry on /hand, contact forces on /contacts).
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Overwrite the --mcap file if it exists.
    #[arg(long)]
    force: bool,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum StrategyArg {
    /// Position targets beyond the plan; the servos saturate at their effort limits.
    Position,
    /// 50% of each joint's effort limit as a constant torque.
    Torque,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SupportArg {
    /// Gravity off for the object until the fingers have closed (grasps from any side).
    Floating,
    /// A table plane under the object's lowest point.
    Table,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ContactsArg {
    /// Soft-finger pads: Hertz contact patches of the pad rubber resist twisting (dexplan-sim `pad`).
    Soft,
    /// Rigid point contacts (nothing resists twisting about a single contact normal).
    Point,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum DecompositionArg {
    /// The hull for convex meshes, VHACD (resolution 64) otherwise.
    Auto,
    /// One convex hull.
    Hull,
    /// VHACD convex decomposition (resolution 32).
    Vhacd,
}

/// Maps simulator errors to input errors (exit 2) where the input is at fault.
pub(crate) fn sim_error(context: &str, e: SimError) -> anyhow::Error {
    match e {
        SimError::Invalid(_) | SimError::Object { .. } | SimError::Robot { .. } => {
            input_error(format!("{context}: {e}"))
        }
        other => anyhow::Error::new(other).context(context.to_string()),
    }
}

/// Loads an object file as a collision shape: meshes by decomposition, clouds by convex hull.
pub(crate) fn load_object(path: &Path, decomposition: Decomposition) -> anyhow::Result<ObjectShape> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let name = path.display().to_string();
    let mesh = match ext.as_str() {
        "obj" | "stl" => Some(io::read_mesh(path)?),
        "ply" => io::read_mesh(path).ok().filter(|m| !m.is_empty()),
        _ => None,
    };
    let shape = match mesh {
        Some(m) => ObjectShape::from_mesh(&m, decomposition, &name),
        None => ObjectShape::from_cloud(&io::read_cloud(path)?, None, &name),
    };
    shape.map_err(|e| sim_error(&name, e))
}

/// Lift-tests every configuration, in parallel over grasps, results in input order.
pub(crate) fn verify_all(
    hand: &HandModel,
    configs: &[HandConfig],
    object: &LiftObject,
    settings: &LiftSettings,
) -> anyhow::Result<Vec<LiftReport>> {
    Ok(verify_recorded(hand, configs, object, settings, false)?.into_iter().map(|(r, _)| r).collect())
}

/// [`verify_all`], also collecting each run's snapshots when `record` is set (observing does not change
/// the physics, so the reports are the same).
fn verify_recorded(
    hand: &HandModel,
    configs: &[HandConfig],
    object: &LiftObject,
    settings: &LiftSettings,
    record: bool,
) -> anyhow::Result<Vec<(LiftReport, Option<RunRecording>)>> {
    configs
        .par_iter()
        .map(|c| {
            if !record {
                return lift_test(hand, c, object, settings, None).map(|r| (r, None));
            }
            let mut run = RunRecording::new();
            let report = lift_test(hand, c, object, settings, Some(&mut |s| run.observe(s)))?;
            Ok((report, Some(run)))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| sim_error("lift test", e))
}

/// Writes the recorded runs one after the other to an MCAP file.
fn write_recording(
    path: &Path,
    hand: &HandModel,
    chosen: &[(usize, &dexplan_grasp::Grasp)],
    results: &[(LiftReport, Option<RunRecording>)],
) -> anyhow::Result<()> {
    let named = |e: dexplan_sim::record::RecordError| input_error(format!("{}: {e}", path.display()));
    let mut rec = McapRecorder::create(path).map_err(named)?;
    let mut t = 0.0;
    for ((i, _), (report, run)) in chosen.iter().zip(results) {
        let Some(run) = run else { continue };
        let label = format!("grasp {i}: {}", outcome_name(report.outcome));
        t = write_run(&mut rec, t, &label, hand.robot(), run).map_err(named)?;
    }
    rec.finish().map_err(named)?;
    Ok(())
}

fn outcome_name(o: LiftOutcome) -> &'static str {
    match o {
        LiftOutcome::Held => "held",
        LiftOutcome::Slipped => "slipped",
        LiftOutcome::Dropped => "dropped",
    }
}

pub(crate) fn run(a: VerifyArgs) -> anyhow::Result<()> {
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    if !(a.mass.is_finite() && a.mass > 0.0) {
        return Err(input_error(format!("--mass must be positive, got {}", a.mass)));
    }
    if !(a.friction.is_finite() && a.friction >= 0.0) {
        return Err(input_error(format!("--friction must be >= 0, got {}", a.friction)));
    }
    if !(a.lift_seconds.is_finite() && a.lift_seconds > 0.0) {
        return Err(input_error(format!("--lift-seconds must be positive, got {}", a.lift_seconds)));
    }
    if !(a.grip_force.is_finite() && a.grip_force >= 0.0) {
        return Err(input_error(format!("--grip-force must be >= 0, got {}", a.grip_force)));
    }
    let hand = a.hand.load()?;
    let file = super::common::read_grasp_file_for(&a.grasps, &hand)?;
    for path in a.mcap.iter().chain(&a.export_colliders) {
        check_writable(path, a.force, &[&a.grasps, &a.object])?;
    }
    let decomposition = match a.decomposition {
        DecompositionArg::Auto => Decomposition::Auto { resolution: 64 },
        DecompositionArg::Hull => Decomposition::ConvexHull,
        DecompositionArg::Vhacd => Decomposition::Vhacd { resolution: 32 },
    };
    let shape = load_object(&a.object, decomposition)?;
    if let Some(path) = &a.export_colliders {
        write_colliders(path, &shape)?;
    }
    let object = LiftObject { name: a.object.display().to_string(), shape, pose: Isometry3::identity() };
    let mut settings = LiftSettings {
        object_mass: a.mass,
        strategy: match a.strategy {
            StrategyArg::Position => CloseStrategy::Position { squeeze: 0.3 },
            StrategyArg::Torque => CloseStrategy::Torque { fraction: 0.5 },
        },
        support: match a.support {
            SupportArg::Floating => Support::Floating,
            SupportArg::Table => Support::Table,
        },
        lift_time: a.lift_seconds,
        shake: a.shake.then_some(Shake { amplitude: 0.005, frequency: 3.0, duration: 1.0 }),
        ..LiftSettings::default()
    };
    settings.object_material.friction = a.friction;
    settings.hand.max_fingertip_force = (a.grip_force > 0.0).then_some(a.grip_force);
    if matches!(a.contacts, ContactsArg::Point) {
        settings.hand.pads = PadSettings { modulus: None };
    }
    let chosen: Vec<(usize, &dexplan_grasp::Grasp)> = file
        .grasps
        .iter()
        .enumerate()
        .filter(|(_, g)| !a.valid_only || g.is_valid())
        .take(a.max_grasps.unwrap_or(usize::MAX))
        .collect();
    if chosen.is_empty() {
        return Err(input_error(format!("{}: no grasp to verify", a.grasps.display())));
    }
    let configs: Vec<HandConfig> = chosen.iter().map(|(_, g)| g.config.clone()).collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let results = pool.install(|| verify_recorded(&hand, &configs, &object, &settings, a.mcap.is_some()))?;
    if let Some(path) = &a.mcap {
        write_recording(path, &hand, &chosen, &results)?;
    }
    let reports: Vec<LiftReport> = results.into_iter().map(|(r, _)| r).collect();
    let held = reports.iter().filter(|r| r.outcome == LiftOutcome::Held).count();
    let free: Vec<bool> = chosen.iter().map(|(_, g)| g.is_valid()).collect();
    let free_n = free.iter().filter(|v| **v).count();
    let free_held = reports.iter().zip(&free).filter(|(r, v)| **v && r.outcome == LiftOutcome::Held).count();
    let rate = |a: usize, b: usize| if b == 0 { None } else { Some(a as f64 / b as f64) };
    if a.json {
        let results: Vec<Value> = chosen
            .iter()
            .zip(&reports)
            .map(|((i, g), r)| {
                json!({
                    "index": i, "valid": g.is_valid(), "outcome": outcome_name(r.outcome),
                    "slip_distance": r.slip_distance, "object_rise": r.object_rise,
                    "peak_contact_force": r.peak_contact_force, "peak_total_force": r.peak_total_force,
                    "links_in_contact": r.links_in_contact, "steps": r.steps, "sim_time": r.sim_time,
                    "approach": r.approach, "grip": r.grip,
                    "pre_contact_motion": r.pre_contact_motion, "substeps": r.substeps,
                })
            })
            .collect();
        return print_json(&json!({
            "schema": "dexplan.verify/1", "hand": hand.name(), "object": a.object.display().to_string(),
            "grasps": a.grasps.display().to_string(), "tested": reports.len(), "held": held,
            "success_rate": rate(held, reports.len()), "valid": free_n, "valid_held": free_held,
            "valid_success_rate": rate(free_held, free_n), "results": results,
        }));
    }
    println!(
        "lift test of {} grasps: hand {}, object {} ({} convex pieces, {:.3} kg)",
        reports.len(),
        hand.name(),
        a.object.display(),
        object.shape.pieces(),
        a.mass
    );
    println!(
        "  {:>5}  {:<5}  {:<8}  {:>9}  {:>8}  {:>8}  {:>5}  {:>11}",
        "grasp", "valid", "outcome", "slip mm", "rise mm", "peak N", "links", "approach mm"
    );
    for ((i, g), r) in chosen.iter().zip(&reports) {
        println!(
            "  {:>5}  {:<5}  {:<8}  {:>9.2}  {:>8.1}  {:>8.1}  {:>5}  {:>11}",
            i,
            if g.is_valid() { "yes" } else { "no" },
            outcome_name(r.outcome),
            r.slip_distance * 1e3,
            r.object_rise * 1e3,
            r.peak_contact_force,
            r.links_in_contact,
            approach_cell(&r.approach)
        );
    }
    let pct = |v: Option<f64>| v.map_or("n/a".to_string(), |x| format!("{:.1}%", x * 100.0));
    println!("held {held}/{} ({})", reports.len(), pct(rate(held, reports.len())));
    println!("collision-free grasps held {free_held}/{free_n} ({})", pct(rate(free_held, free_n)));
    Ok(())
}

/// Writes the convex pieces of `shape` as one OBJ group each.
fn write_colliders(path: &Path, shape: &ObjectShape) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    let mut text = String::from("# dexplan verify --export-colliders: one group per convex piece (m)\n");
    let mut base = 1;
    for (k, (verts, tris)) in shape.convex_pieces().iter().enumerate() {
        let _ = writeln!(text, "o piece_{k}");
        for v in verts {
            let _ = writeln!(text, "v {} {} {}", v.x, v.y, v.z);
        }
        for t in tris {
            let _ = writeln!(
                text,
                "f {} {} {}",
                t[0] as usize + base,
                t[1] as usize + base,
                t[2] as usize + base
            );
        }
        base += verts.len();
    }
    std::fs::write(path, text).map_err(|e| input_error(format!("{}: {e}", path.display())))
}

/// The approach column: back-off in mm, `!` when no clear approach was found.
fn approach_cell(a: &dexplan_sim::Approach) -> String {
    format!("{:.0}{}", a.distance * 1e3, if a.clear { "" } else { "!" })
}
