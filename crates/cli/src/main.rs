//! `dexplan`: the command-line front end of the dexplan planner.
//!
//! Exit codes: 0 success, 2 bad input (a one-line message naming the file and
//! the problem), 1 internal error.

mod commands;
mod failure;
mod output;
mod progress;

use std::process::ExitCode;

use clap::Parser;

use commands::Command;

/// Grasp planning and dexterous manipulation on point clouds, for any gripper or hand described in URDF.
#[derive(Debug, Parser)]
#[command(name = "dexplan", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // clap prints help/version to stdout (exit 0) and usage errors to stderr (exit 2).
            let _ = err.print();
            return ExitCode::from(if err.use_stderr() { 2 } else { 0 });
        }
    };
    match commands::run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            let (code, message) = failure::describe(&err);
            eprintln!("error: {message}");
            ExitCode::from(code)
        }
    }
}
