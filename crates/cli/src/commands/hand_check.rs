//! `dexplan hand check`: what dexplan guessed about a hand (fingers, knuckles
//! set aside, pads, approach, opening range, DOFs and couplings), and an
//! editable sidecar with those guesses (`--write-sidecar`).

use std::path::PathBuf;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use serde_json::{Value, json};

use super::hand_args::{HandFiles, load_hand};
use crate::failure::input_error;
use crate::output::{check_writable, print_json};

/// Show what dexplan infers about a hand without a sidecar, optionally writing it as one.
#[derive(Debug, Args)]
pub(crate) struct CheckArgs {
    /// Built-in hand name (see `dexplan hand list`) or path to a URDF file.
    hand: String,
    #[command(flatten)]
    files: HandFiles,
    /// Print machine-readable JSON (`dexplan.hand-check/1`).
    #[arg(long)]
    json: bool,
    /// Write the semantics as an editable sidecar TOML (load it with --sidecar, or save it as
    /// `<stem>.toml` next to the URDF).
    #[arg(long, value_name = "TOML")]
    write_sidecar: Option<PathBuf>,
    /// Overwrite the --write-sidecar file if it exists.
    #[arg(long)]
    force: bool,
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn check_json(hand: &HandModel) -> Value {
    let robot = hand.robot();
    let links = robot.links();
    let g = hand.guesses();
    let fingers: Vec<Value> = hand
        .fingers()
        .iter()
        .map(|f| {
            json!({"name": f.name, "tip": links[f.tip].name,
                   "links": f.links.iter().map(|&l| links[l].name.clone()).collect::<Vec<_>>(),
                   "dofs": f.dofs.iter().map(|&d| robot.dofs()[d].name.clone()).collect::<Vec<_>>()})
        })
        .collect();
    let excluded: Vec<Value> =
        g.excluded_tips.iter().map(|e| json!({"link": links[e.link].name, "reason": e.reason})).collect();
    let pads: Vec<Value> = hand
        .contact_surfaces()
        .iter()
        .map(|c| {
            json!({"link": links[c.link].name, "geometry": c.geometry,
                   "normal": c.normal.map(|n| v3(&n)), "max_angle_deg": c.max_angle.to_degrees()})
        })
        .collect();
    let dofs: Vec<Value> =
        robot.dofs().iter().map(|d| json!({"name": d.name, "lower": d.lower, "upper": d.upper})).collect();
    let couplings: Vec<Value> = robot
        .joints()
        .iter()
        .filter(|j| j.mimics.is_some())
        .filter_map(|j| {
            let c = j.coupling?;
            Some(json!({"joint": j.name, "dof": robot.dofs()[c.dof].name,
                        "multiplier": c.multiplier, "offset": c.offset}))
        })
        .collect();
    let opening = g.opening_range.map(|[lo, hi]| {
        json!({"at_lower": lo, "at_upper": hi, "min": lo.min(hi), "max": lo.max(hi),
               "open_at": if lo >= hi { "lower" } else { "upper" }})
    });
    json!({
        "schema": "dexplan.hand-check/1",
        "name": hand.name(),
        "source": robot.source(),
        "warnings": hand.warnings(),
        "palm": links[hand.palm_link()].name,
        "approach_axis": v3(&hand.approach_axis()),
        "opening_direction": hand.opening_direction().map(|o| v3(&o)),
        "opening_range_m": opening,
        "fingers": fingers,
        "not_fingers": excluded,
        "pads": pads,
        "dofs": dofs,
        "couplings": couplings,
        "initial_q": hand.initial_q().as_slice(),
        "guessed": {"fingers": g.fingers, "pads": g.pads, "approach": g.approach, "opening": g.opening},
    })
}

pub(crate) fn run(a: CheckArgs) -> anyhow::Result<()> {
    if let Some(out) = &a.write_sidecar {
        let hand_path = PathBuf::from(&a.hand);
        check_writable(out, a.force, &[hand_path.as_path()])?;
    }
    let hand = load_hand(&a.hand, &a.files)?;
    let value = check_json(&hand);
    if let Some(out) = &a.write_sidecar {
        std::fs::write(out, hand.sidecar_toml())
            .map_err(|e| input_error(format!("{}: cannot write the sidecar: {e}", out.display())))?;
        eprintln!("sidecar -> {}", out.display());
    }
    if a.json {
        return print_json(&value);
    }
    print_report(&hand, &value);
    Ok(())
}

fn print_report(hand: &HandModel, value: &Value) {
    let guessed = |key: &str| if value["guessed"][key].as_bool() == Some(true) { " (guessed)" } else { "" };
    let s = |v: &Value| v.as_str().unwrap_or("").to_string();
    println!("hand:      {} ({})", hand.name(), hand.robot().source());
    println!("palm:      {}", s(&value["palm"]));
    println!("approach:  {}{}", value["approach_axis"], guessed("approach"));
    match hand.opening_direction() {
        Some(_) => println!("opening:   {}{}", value["opening_direction"], guessed("opening")),
        None => println!("opening:   none (not a two-finger gripper)"),
    }
    if let Some([lo, hi]) = hand.guesses().opening_range {
        let (d, names) = (hand.robot().dofs(), |i: usize| hand.robot().dofs()[i].name.clone());
        let open = if lo >= hi { "lower" } else { "upper" };
        println!(
            "opening range: {:.2}-{:.2} cm (pad gap {:.2} cm at the lower limits, {:.2} cm at the upper; open at the {open} limit{})",
            100.0 * lo.min(hi),
            100.0 * lo.max(hi),
            100.0 * lo,
            100.0 * hi,
            if d.len() == 1 { format!(" of {}", names(0)) } else { "s".into() }
        );
    }
    println!("fingers ({}){}:", hand.fingers().len(), guessed("fingers"));
    for f in value["fingers"].as_array().into_iter().flatten() {
        let chain: Vec<String> = f["links"].as_array().into_iter().flatten().map(s).collect();
        println!("  {:<28} chain {}", s(&f["tip"]), chain.join(" > "));
    }
    for e in value["not_fingers"].as_array().into_iter().flatten() {
        println!("  not a finger: {}: {}", s(&e["link"]), s(&e["reason"]));
    }
    println!("pads{}:", guessed("pads"));
    for p in value["pads"].as_array().into_iter().flatten() {
        let geometry =
            p["geometry"].as_u64().map_or("all collisions".to_string(), |g| format!("collision {g}"));
        println!(
            "  {:<28} {geometry}, normal {} (link frame), cone {:.0} deg",
            s(&p["link"]),
            p["normal"],
            p["max_angle_deg"].as_f64().unwrap_or(0.0)
        );
    }
    println!("DOFs ({}):", hand.num_dofs());
    for (i, d) in hand.robot().dofs().iter().enumerate() {
        println!("  {i:>2} {:<28} [{:.4}, {:.4}]", d.name, d.lower, d.upper);
    }
    let couplings = value["couplings"].as_array().cloned().unwrap_or_default();
    if !couplings.is_empty() {
        println!("couplings (joint = multiplier * DOF + offset):");
        for c in &couplings {
            println!("  {:<28} = {} * {} + {}", s(&c["joint"]), c["multiplier"], s(&c["dof"]), c["offset"]);
        }
    }
}
