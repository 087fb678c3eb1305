//! `dexplan manip`: in-hand manipulation (thesis ch. 7-9): controllers run in the simulator and
//! the robust controller's synthesis.

mod gait;
mod gait_run;
mod run;
mod run_cylinder;
mod synth;

use clap::{Args, Subcommand};

/// In-hand manipulation.
#[derive(Debug, Args)]
pub(crate) struct ManipArgs {
    #[command(subcommand)]
    command: ManipCommand,
}

#[derive(Debug, Subcommand)]
enum ManipCommand {
    /// Run a controller on a manipulation scenario in the simulator; report the 5% settling time.
    Run(run::RunArgs),
    /// Design the robust manipulation controller (H-inf on the section 8.3 model with the
    /// weights of Table 8.1 or 8.2) and report gamma, controller order and robust margin.
    Synth(synth::SynthArgs),
    /// One finger-gait planner step (thesis ch. 9) on a hand state: quality analysis, the free
    /// finger (never one whose release loses force closure) and its LP velocity and torques;
    /// `gait run` runs the closed-loop lift-and-rotate scenario.
    Gait(gait::GaitArgs),
}

/// Runs `dexplan manip ...`.
pub(crate) fn run(args: ManipArgs) -> anyhow::Result<()> {
    match args.command {
        ManipCommand::Run(a) => run::run(a),
        ManipCommand::Synth(a) => synth::run(a),
        ManipCommand::Gait(a) => gait::run(a),
    }
}
