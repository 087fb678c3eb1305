//! `dexplan bench split --lift`: the Fig. 4.10 comparison of thesis ch. 4 in the simulator. Every
//! parallel grasp the bench splits is lift-tested with the parallel gripper, and its split grasp
//! (when valid) with the multi-fingered hand, under the `bench grasp` protocol (floating object of
//! 500 kg/m^3 x volume, pre-grasp, position closing, soft pads, lift 10 cm, hold 2 s). A "pair" is
//! a grasp that the parallel gripper drops and the split grasp holds: the thesis' Fig. 4.10 shows
//! one (a mug); the report lists every pair, and the reverse cases too.

use dexplan_geometry::Mesh;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_grasp::splitting::SplitOutcome;
use dexplan_sim::{LiftObject, LiftOutcome, LiftSettings};
use nalgebra::Isometry3;
use serde_json::{Value, json};

use super::super::grasp::{density_mass, density_mass_protocol};
use super::super::lift::{lift_protocol, lift_settings, mesh_shape};
use crate::commands::verify::verify_all;

/// The lift protocol of `--lift`, for a mesh object.
fn settings(mesh: &Mesh) -> LiftSettings {
    LiftSettings { object_mass: density_mass(mesh), ..lift_settings("position", "soft") }
}

/// The protocol as recorded in the JSON report.
pub(super) fn protocol() -> Value {
    let mut p = lift_protocol(&lift_settings("position", "soft"), "position", "soft");
    p["object_mass_kg"] = json!(density_mass_protocol());
    p["pair"] =
        json!("the parallel gripper's grasp is not held and its split grasp is valid and held (Fig. 4.10)");
    p
}

/// Lift-tests the parallel grasps `parallel` (of `gripper`) and their split grasps `outcomes`
/// (of `hand`, in the same order) on `mesh`; the per-object row of the report.
pub(super) fn lift_pairs(
    gripper: &HandModel,
    hand: &HandModel,
    mesh: &Mesh,
    name: &str,
    parallel: &[HandConfig],
    outcomes: &[SplitOutcome],
) -> anyhow::Result<Value> {
    let object =
        LiftObject { name: name.to_string(), shape: mesh_shape(mesh, name)?, pose: Isometry3::identity() };
    let lift = settings(mesh);
    let held = |r: &dexplan_sim::LiftReport| r.outcome == LiftOutcome::Held;
    let parallel_held: Vec<bool> = verify_all(gripper, parallel, &object, &lift)?.iter().map(held).collect();
    let valid: Vec<usize> = (0..outcomes.len()).filter(|&i| outcomes[i].grasp.is_valid()).collect();
    let configs: Vec<HandConfig> = valid.iter().map(|&i| outcomes[i].grasp.config.clone()).collect();
    let reports = verify_all(hand, &configs, &object, &lift)?;
    let mut split_held = vec![None; outcomes.len()];
    for (&i, r) in valid.iter().zip(&reports) {
        split_held[i] = Some(held(r));
    }
    let pairs: Vec<usize> =
        (0..outcomes.len()).filter(|&i| !parallel_held[i] && split_held[i] == Some(true)).collect();
    let reverse: Vec<usize> =
        (0..outcomes.len()).filter(|&i| parallel_held[i] && split_held[i] == Some(false)).collect();
    Ok(json!({
        "object": name,
        "mass_kg": lift.object_mass,
        "parallel_tested": parallel_held.len(),
        "parallel_held": parallel_held.iter().filter(|&&h| h).count(),
        "split_tested": valid.len(),
        "split_held": split_held.iter().filter(|h| **h == Some(true)).count(),
        "pairs": pairs,
        "reverse": reverse,
    }))
}

/// Totals over the per-object rows of [`lift_pairs`].
pub(super) fn summary(rows: &[Value]) -> Value {
    let sum = |k: &str| rows.iter().map(|r| r[k].as_u64().unwrap_or(0)).sum::<u64>();
    let count = |k: &str| rows.iter().map(|r| r[k].as_array().map_or(0, Vec::len) as u64).sum::<u64>();
    let frac = |a: u64, b: u64| if b == 0 { Value::Null } else { json!(a as f64 / b as f64) };
    json!({
        "parallel_tested": sum("parallel_tested"),
        "parallel_held": sum("parallel_held"),
        "parallel_held_fraction": frac(sum("parallel_held"), sum("parallel_tested")),
        "split_tested": sum("split_tested"),
        "split_held": sum("split_held"),
        "split_held_fraction": frac(sum("split_held"), sum("split_tested")),
        "pairs": count("pairs"),
        "reverse": count("reverse"),
    })
}

/// The lift table of the text report.
pub(super) fn print(rows: &[Value], summary: &Value) {
    println!(
        "lift test (bench grasp protocol): held / tested; pairs = parallel not held, split held (Fig. 4.10)"
    );
    println!("{:<14} {:>9} {:>9} {:>6} {:>8}", "object", "parallel", "split", "pairs", "reverse");
    let ratio = |r: &Value, h: &str, t: &str| {
        format!("{}/{}", r[h].as_u64().unwrap_or(0), r[t].as_u64().unwrap_or(0))
    };
    for r in rows {
        println!(
            "{:<14} {:>9} {:>9} {:>6} {:>8}",
            r["object"].as_str().unwrap_or(""),
            ratio(r, "parallel_held", "parallel_tested"),
            ratio(r, "split_held", "split_tested"),
            r["pairs"].as_array().map_or(0, Vec::len),
            r["reverse"].as_array().map_or(0, Vec::len),
        );
    }
    println!(
        "{:<14} {:>9} {:>9} {:>6} {:>8}",
        "total",
        ratio(summary, "parallel_held", "parallel_tested"),
        ratio(summary, "split_held", "split_tested"),
        summary["pairs"],
        summary["reverse"],
    );
}
