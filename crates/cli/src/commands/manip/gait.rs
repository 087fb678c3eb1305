//! `dexplan manip gait`: one step of the ch. 9 finger-gait planner on a hand state: the
//! quality analysis (9.1) per finger, the free finger (force-closure guarded) and its LP (9.6)
//! velocity and velocity-force (9.7) torques. `dexplan manip gait run` runs the closed-loop
//! lift-and-rotate scenario ([`super::gait_run`]).

use std::path::PathBuf;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use dexplan_manip::gaits::{GaitSettings, TipContact, gait_step};
use nalgebra::{Point3, Vector3};
use serde::Deserialize;

use crate::failure::input_error;
use crate::output::{check_writable, print_json};

/// `dexplan manip gait` arguments.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct GaitArgs {
    #[command(subcommand)]
    command: Option<GaitCommand>,
    /// Hand name (e.g. `four-finger-12dof`) or URDF path.
    #[arg(long, default_value = "four-finger-12dof")]
    hand: String,
    /// Hand state JSON: `{"q": [...], "contacts": [{"point": [x,y,z], "normal": [x,y,z],
    /// "force": N} or null, one per finger]}`, palm frame, normals into the object.
    #[arg(long, value_name = "JSON")]
    state: Option<PathBuf>,
    /// Friction coefficient of the force-closure check (default: the thesis planner value 0.5236).
    #[arg(long)]
    mu: Option<f64>,
    /// Write the report (schema dexplan.gait_step/1) as JSON.
    #[arg(long, value_name = "JSON")]
    out: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    force: bool,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StateFile {
    q: Vec<f64>,
    contacts: Vec<Option<ContactEntry>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactEntry {
    point: [f64; 3],
    normal: [f64; 3],
    #[serde(default)]
    force: f64,
}

#[derive(Debug, clap::Subcommand)]
enum GaitCommand {
    /// Run a closed-loop finger-gait scenario in the simulator (thesis 9.4): `rotate-cylinder`
    /// lifts the cylinder 11 mm and rotates it about z at 0.2 rad/s, with or without gaits.
    Run(super::gait_run::GaitRunArgs),
}

pub(crate) fn run(a: GaitArgs) -> anyhow::Result<()> {
    if let Some(GaitCommand::Run(r)) = a.command {
        return super::gait_run::run(r);
    }
    let state_path = a.state.clone().ok_or_else(|| {
        input_error(
            "--state JSON is required for one planner step (or run a scenario: dexplan manip gait run)",
        )
    })?;
    if let Some(out) = &a.out {
        check_writable(out, a.force, &[&state_path])?;
    }
    let mut settings = GaitSettings::default();
    let mu = a.mu.unwrap_or(settings.quality.mu);
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(input_error(format!("--mu {mu}: must be finite and >= 0")));
    }
    settings.quality.mu = mu;
    let model = HandModel::load(&a.hand).map_err(|e| input_error(format!("--hand {}: {e}", a.hand)))?;
    let text = std::fs::read_to_string(&state_path)
        .map_err(|e| input_error(format!("{}: cannot read: {e}", state_path.display())))?;
    let state: StateFile = serde_json::from_str(&text)
        .map_err(|e| input_error(format!("{}: not a gait state: {e}", state_path.display())))?;
    let contacts: Vec<Option<TipContact>> = state
        .contacts
        .iter()
        .map(|c| {
            c.as_ref().map(|c| TipContact {
                point: Point3::from(c.point),
                normal: Vector3::from(c.normal),
                normal_force: c.force,
            })
        })
        .collect();
    let report = gait_step(&model, &state.q, &contacts, &settings)
        .map_err(|e| input_error(format!("{}: {e}", state_path.display())))?;
    if let Some(out) = &a.out {
        std::fs::write(out, serde_json::to_string_pretty(&report)?)
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", out.display()))?;
    }
    if a.json {
        return print_json(&serde_json::to_value(&report)?);
    }
    let q = &report.quality;
    println!("hand {}: Q = {:.6} (Q_o {:.6} m^2, Q_h {:.4})", report.hand, q.total, q.object, q.hand);
    println!("finger  contact  m_k       Q_o(rest)  closure(rest)");
    for f in &report.fingers {
        println!(
            "{:<7} {:<8} {:<9.4} {:<10.6} {}",
            f.name,
            if f.in_contact { "yes" } else { "no" },
            f.manipulability,
            f.remaining_quality,
            if f.remaining_force_closure { "yes" } else { "no" }
        );
    }
    match report.free_finger {
        Some(k) => {
            println!(
                "free finger {} (DOFs {:?}): qdot_des {:?} rad/s, Qdot {:.3e}{}",
                report.fingers[k].name,
                report.free_dofs,
                report.qdot_des,
                report.quality_rate,
                if report.tangency_relaxed { " (tangency relaxed)" } else { "" }
            );
        }
        None => println!("no finger can be released without losing force closure"),
    }
    Ok(())
}
