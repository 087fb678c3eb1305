//! The subcommands of `dexplan`, one module each.

mod assembly;
mod bench;
mod cloud;
mod common;
mod demo;
mod explorer;
mod hand;
mod hand_args;
mod hand_check;
mod manip;
mod nn;
mod object;
mod plan;
mod plan_batch;
mod plan_output;
mod quality;
mod register;
mod scan;
mod sim;
mod split;
mod trajectory;
mod verify;
mod view;

use clap::Subcommand;

/// Top-level commands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Run the whole pipeline on an embedded default object and hand (no arguments needed).
    Demo(demo::DemoArgs),
    /// Inspect, convert and process point clouds.
    Cloud(cloud::CloudArgs),
    /// Generate procedural objects as meshes.
    Object(object::ObjectArgs),
    /// Simulate a depth camera looking at a mesh.
    Scan(scan::ScanArgs),
    /// Inspect hands and grippers (built-in or URDF), sample their surfaces, run forward kinematics.
    Hand(hand::HandArgs),
    /// Grasp-quality metrics for each grasp of a grasps file.
    Quality(quality::QualityArgs),
    /// Plan grasps on a point cloud (ISF, thesis ch. 2) and write them as JSON.
    #[command(after_help = plan::EXIT_CODES)]
    Plan(plan::PlanArgs),
    /// Align two clouds by point-to-plane ICP.
    Register(register::RegisterArgs),
    /// Reproduce the thesis tables (e.g. `bench isf`: Table 2.1).
    Bench(bench::BenchArgs),
    /// Simulated scenes: `sim bin` drops objects into a bin and takes a depth-camera cloud of the clutter.
    Sim(sim::SimArgs),
    /// In-hand manipulation: `manip run` drives a controller on a simulated scenario (thesis ch. 7),
    /// `manip synth` designs the robust controller (ch. 8).
    #[command(subcommand_required = true)]
    Manip(manip::ManipArgs),
    /// Lift-test planned grasps in the physics simulator and report the success rate.
    Verify(verify::VerifyArgs),
    /// Write an interactive 3-D page (one self-contained HTML file) of planned grasps.
    View(view::ViewArgs),
    /// Train a small dense network on a CSV table, and predict with it.
    Nn(nn::NnArgs),
    /// Split parallel grasps into precision grasps of a multi-fingered hand (CPO-PPO, thesis ch. 4).
    #[command(after_help = plan::EXIT_CODES)]
    Split(split::SplitArgs),
    /// Plan collision-free finger trajectories to planned grasps (GTO, thesis ch. 6).
    #[command(after_help = plan::EXIT_CODES)]
    Trajectory(trajectory::TrajectoryArgs),
    /// The learned grasp explorer for heavy clutter (thesis ch. 3): `explorer train` trains the
    /// region scorer on simulated bin scenes.
    Explorer(explorer::ExplorerArgs),
    /// Learned assembly (thesis ch. 10): `assembly train` a DDPG/TD3 insertion policy, `assembly eval` it.
    #[command(subcommand_required = true)]
    Assembly(assembly::AssemblyArgs),
}

/// Runs a parsed command.
pub(crate) fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Demo(a) => demo::run(a),
        Command::Cloud(a) => cloud::run(a),
        Command::Object(a) => object::run(a),
        Command::Scan(a) => scan::run(a),
        Command::Hand(a) => hand::run(a),
        Command::Quality(a) => quality::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Register(a) => register::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Sim(a) => sim::run(a),
        Command::Manip(a) => manip::run(a),
        Command::Verify(a) => verify::run(a),
        Command::View(a) => view::run(a),
        Command::Nn(a) => nn::run(a),
        Command::Split(a) => split::run(a),
        Command::Trajectory(a) => trajectory::run(a),
        Command::Explorer(a) => explorer::run(a),
        Command::Assembly(a) => assembly::run(a),
    }
}
