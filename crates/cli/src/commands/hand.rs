//! `dexplan hand ...`: inspect hands (built-in or URDF), sample their surfaces, run forward kinematics.

use clap::{Args, Subcommand};
use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{
    HandConfig, HandModel, HandSurface, JointKind, SampleCount, SurfaceOptions, builtin_hands,
};
use nalgebra::{DVector, Isometry3, UnitQuaternion};
use serde_json::{Value, json};

use super::common::OutputFile;
use super::hand_args::{HandFiles, load_hand};
use crate::failure::input_error;
use crate::output::print_json;

/// Inspect hands and grippers: built-in ones or any URDF (+ optional sidecar <name>.toml).
#[derive(Debug, Args)]
pub(crate) struct HandArgs {
    #[command(subcommand)]
    command: HandCommand,
}

#[derive(Debug, Subcommand)]
enum HandCommand {
    /// List the built-in hands (the gripper zoo's names start with `zoo/`).
    List,
    /// Show what dexplan guesses about a hand (fingers, pads, opening range, approach, DOFs and
    /// couplings); `--write-sidecar` saves it as an editable sidecar.
    Check(super::hand_check::CheckArgs),
    /// Print a hand's links, joints, actuated DOFs, fingers and grasp semantics.
    Info(InfoArgs),
    /// Sample the hand's surface (points with outward normals) at a configuration.
    Sample(SampleArgs),
    /// Forward kinematics: every link's pose at a configuration.
    Fk(FkArgs),
}

/// A hand given by built-in name or URDF path (positional), with the shared file options.
#[derive(Debug, Args)]
pub(crate) struct HandSpec {
    /// Built-in hand name (see `dexplan hand list`) or path to a URDF file.
    pub(crate) hand: String,
    #[command(flatten)]
    pub(crate) files: HandFiles,
}

impl HandSpec {
    /// Loads the hand (warnings on stderr).
    pub(crate) fn load(&self) -> anyhow::Result<HandModel> {
        load_hand(&self.hand, &self.files)
    }
}

/// Actuated joint values, `--q a,b,c` (defaults to the hand's initial configuration).
#[derive(Debug, Args)]
struct JointArgs {
    /// Actuated DOF values, comma-separated (rad or m), in the order of `dexplan hand info`.
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
}

impl JointArgs {
    fn config(&self, hand: &HandModel) -> anyhow::Result<HandConfig> {
        let mut config = hand.initial_config(Isometry3::identity());
        if let Some(text) = &self.q {
            let values: Vec<f64> =
                text.split(',').map(|t| t.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| {
                    input_error(format!("--q: expected comma-separated numbers, got {text:?}"))
                })?;
            if values.len() != hand.num_dofs() || values.iter().any(|v| !v.is_finite()) {
                return Err(input_error(format!(
                    "--q: hand {} has {} actuated DOFs, got {} values",
                    hand.name(),
                    hand.num_dofs(),
                    values.len()
                )));
            }
            config.q = DVector::from_vec(values);
        }
        Ok(config)
    }
}

#[derive(Debug, Args)]
struct InfoArgs {
    #[command(flatten)]
    hand: HandSpec,
    /// Print machine-readable JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct SampleArgs {
    #[command(flatten)]
    hand: HandSpec,
    #[command(flatten)]
    joints: JointArgs,
    #[command(flatten)]
    out: OutputFile,
    /// Number of points in total (thesis ch. 6: N_p = 450).
    #[arg(long, default_value_t = 450)]
    points: usize,
    /// Exactly this many points on every fingertip (thesis ch. 5: 216).
    #[arg(long)]
    per_fingertip: Option<usize>,
    /// Keep only the desired contact surfaces.
    #[arg(long)]
    contact_only: bool,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Debug, Args)]
struct FkArgs {
    #[command(flatten)]
    hand: HandSpec,
    #[command(flatten)]
    joints: JointArgs,
    /// Print machine-readable JSON.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: HandArgs) -> anyhow::Result<()> {
    match args.command {
        HandCommand::List => {
            for name in builtin_hands() {
                let hand = HandModel::builtin(name)?;
                let opening = hand
                    .guesses()
                    .opening_range
                    .map(|[a, b]| format!(", opening {:.1}-{:.1} cm", 100.0 * a.min(b), 100.0 * a.max(b)))
                    .unwrap_or_default();
                println!(
                    "{name:<22} {:>2} DOFs, {:>2} joints, {} fingers{opening}",
                    hand.num_dofs(),
                    hand.robot().movable_joints().len(),
                    hand.fingers().len()
                );
            }
            Ok(())
        }
        HandCommand::Check(a) => super::hand_check::run(a),
        HandCommand::Info(a) => info(a),
        HandCommand::Sample(a) => sample(a),
        HandCommand::Fk(a) => fk(a),
    }
}

fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Fixed => "fixed",
        JointKind::Revolute => "revolute",
        JointKind::Continuous => "continuous",
        JointKind::Prismatic => "prismatic",
    }
}

fn hand_json(hand: &HandModel) -> Value {
    let robot = hand.robot();
    let links = robot.links();
    let joints: Vec<Value> = robot
        .joints()
        .iter()
        .map(|j| {
            json!({
                "name": j.name, "type": kind_name(j.kind),
                "parent": links[j.parent].name, "child": links[j.child].name,
                "lower": j.lower, "upper": j.upper, "mimics": j.mimics,
                "dof": j.coupling.map(|c| robot.dofs()[c.dof].name.clone()),
                "multiplier": j.coupling.map(|c| c.multiplier),
            })
        })
        .collect();
    let dofs: Vec<Value> =
        robot.dofs().iter().map(|d| json!({"name": d.name, "lower": d.lower, "upper": d.upper})).collect();
    let fingers: Vec<Value> = hand
        .fingers()
        .iter()
        .map(|f| json!({"name": f.name, "tip": links[f.tip].name, "links": f.links.iter().map(|&l| links[l].name.clone()).collect::<Vec<_>>()}))
        .collect();
    let contact: Vec<&str> = hand.contact_surfaces().iter().map(|c| links[c.link].name.as_str()).collect();
    let a = hand.approach_axis();
    json!({
        "schema": "dexplan.hand-info/1",
        "name": hand.name(),
        "source": robot.source(),
        "palm": links[hand.palm_link()].name,
        "approach_axis": [a.x, a.y, a.z],
        "opening_direction": hand.opening_direction().map(|o| vec![o.x, o.y, o.z]),
        "links": links.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
        "joints": joints,
        "dofs": dofs,
        "initial_q": hand.initial_q().as_slice(),
        "fingers": fingers,
        "contact_surface_links": contact,
    })
}

fn info(a: InfoArgs) -> anyhow::Result<()> {
    let hand = a.hand.load()?;
    let value = hand_json(&hand);
    if a.json {
        return print_json(&value);
    }
    println!("hand:      {} ({})", hand.name(), hand.robot().source());
    println!("palm:      {}", value["palm"].as_str().unwrap_or("?"));
    println!("approach:  {}", value["approach_axis"]);
    println!("links:     {}", hand.robot().num_links());
    println!("DOFs ({}):", hand.num_dofs());
    for (i, d) in hand.robot().dofs().iter().enumerate() {
        println!("  {i:>2} {:<24} [{:.4}, {:.4}]", d.name, d.lower, d.upper);
    }
    println!("joints:");
    for j in value["joints"].as_array().into_iter().flatten() {
        let mimic =
            j["mimics"].as_str().map(|m| format!(" mimics {m} x{}", j["multiplier"])).unwrap_or_default();
        println!(
            "  {:<24} {:<10} {} -> {}{mimic}",
            j["name"].as_str().unwrap_or(""),
            j["type"].as_str().unwrap_or(""),
            j["parent"].as_str().unwrap_or(""),
            j["child"].as_str().unwrap_or("")
        );
    }
    println!("fingers:");
    for f in value["fingers"].as_array().into_iter().flatten() {
        println!("  {:<12} tip {}", f["name"].as_str().unwrap_or(""), f["tip"].as_str().unwrap_or(""));
    }
    println!("contact surfaces on: {}", value["contact_surface_links"]);
    Ok(())
}

fn sample(a: SampleArgs) -> anyhow::Result<()> {
    let hand = a.hand.load()?;
    let config = a.joints.config(&hand)?;
    let options = SurfaceOptions {
        count: SampleCount::Total(a.points),
        seed: a.seed,
        contact_only: a.contact_only,
        per_fingertip: a.per_fingertip,
    };
    let surface = HandSurface::sample(&hand, &options)?;
    let mut posed = surface.posed_buffers(&hand);
    surface.transform_into(&hand, &config, &mut posed)?;
    let cloud = PointCloud::with_normals(posed.points.clone(), posed.normals.clone())?;
    a.out.write_cloud_by_extension(&cloud, &[])?;
    eprintln!(
        "{} surface points of {} ({} link boxes) -> {}",
        cloud.len(),
        hand.name(),
        posed.boxes.len(),
        a.out.out.display()
    );
    Ok(())
}

fn pose_json(pose: &Isometry3<f64>) -> Value {
    let t = pose.translation.vector;
    let q: &UnitQuaternion<f64> = &pose.rotation;
    json!({"xyz": [t.x, t.y, t.z], "quat_wxyz": [q.w, q.i, q.j, q.k]})
}

fn fk(a: FkArgs) -> anyhow::Result<()> {
    let hand = a.hand.load()?;
    let config = a.joints.config(&hand)?;
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    hand.link_poses(&config, &mut poses)?;
    let links = hand.robot().links();
    if a.json {
        let value: Vec<Value> =
            links.iter().zip(&poses).map(|(l, p)| json!({"link": l.name, "pose": pose_json(p)})).collect();
        return print_json(
            &json!({"schema": "dexplan.fk/1", "hand": hand.name(), "q": config.q.as_slice(), "links": value}),
        );
    }
    println!("{:<28} {:>10} {:>10} {:>10}   quaternion (w, x, y, z)", "link", "x", "y", "z");
    for (l, p) in links.iter().zip(&poses) {
        let t = p.translation.vector;
        let r = p.rotation;
        println!(
            "{:<28} {:>10.5} {:>10.5} {:>10.5}   ({:.4}, {:.4}, {:.4}, {:.4})",
            l.name, t.x, t.y, t.z, r.w, r.i, r.j, r.k
        );
    }
    Ok(())
}
