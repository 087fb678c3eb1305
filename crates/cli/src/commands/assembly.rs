//! `dexplan assembly`: learned peg-in-hole insertion (thesis ch. 10).
//!
//! `train` runs DDPG, TD3 or guided-DDPG (`dexplan-assembly`) on a task of
//! `dexplan_sim::scenarios::insertion` and writes the actor as a
//! `dexplan.assembly-policy/1` file, optionally with a learning-curve PNG;
//! `eval` runs a policy deterministically on the task or one of its variants
//! (hole offset, 4x2 brick, incomplete hole, cylinder, tighter clearances).

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use dexplan_assembly::{
    AgentSettings, Algo, AssemblyError, Budget, Checkpoint, EvalReport, GuidedSettings, LegoTask, Policy,
    TrainSettings, evaluate, train, train_guided,
};
use dexplan_sim::scenarios::insertion::{INSERTION_VARIANTS, InsertionScenario};
use serde_json::json;

use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};
use crate::progress::Progress;

/// `dexplan assembly ...`.
#[derive(Debug, Args)]
pub(crate) struct AssemblyArgs {
    #[command(subcommand)]
    command: AssemblyCommand,
}

#[derive(Debug, Subcommand)]
enum AssemblyCommand {
    /// Train an insertion policy (DDPG, TD3 or guided-DDPG) and write it as a dexplan.assembly-policy/1 file.
    Train(TrainArgs),
    /// Evaluate a policy file on its task or a variant: success rate and mean return.
    Eval(EvalArgs),
}

#[derive(Debug, Args)]
struct TaskArgs {
    /// Arm: built-in name (ur5) or a URDF path.
    #[arg(long, default_value = "ur5")]
    arm: String,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Args)]
struct TrainArgs {
    /// Task: lego-2x2 (ujoint is not implemented yet).
    #[arg(long, default_value = "lego-2x2")]
    task: String,
    /// Learner: ddpg, td3 or guided-ddpg (thesis Alg. 10).
    #[arg(long, default_value = "td3")]
    algo: String,
    /// Random seed (networks, exploration, episode starts).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Training episodes (rollouts; guided-ddpg counts its semi-supervisor's rollouts too).
    #[arg(long, default_value_t = 300)]
    episodes: usize,
    /// guided-ddpg: c of the supervision weight w_to = c / (c + N_roll) (thesis Fig. 10.6).
    #[arg(long, default_value_t = GuidedSettings::default().decay)]
    decay: f64,
    /// guided-ddpg: write the full learner state to this file after every epoch.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// guided-ddpg: continue a stopped run from its checkpoint file (same task, seed and settings).
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Stop once this many consecutive episodes succeed (0: run every episode).
    #[arg(long, default_value_t = 20)]
    stop_after: usize,
    /// Output policy file.
    #[arg(long)]
    out: PathBuf,
    /// Also write the learning curve (return and success per rollout) as PNG.
    #[arg(long)]
    curve: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    common: TaskArgs,
}

#[derive(Debug, Args)]
struct EvalArgs {
    /// Policy file written by `dexplan assembly train`.
    #[arg(long)]
    policy: PathBuf,
    /// Require the policy to be trained on this task (default: the policy's own task).
    #[arg(long)]
    task: Option<String>,
    /// Task variants to evaluate on (comma-separated; default nominal).
    #[arg(long, value_delimiter = ',', default_value = "nominal")]
    variant: Vec<String>,
    /// Episodes per variant.
    #[arg(long, default_value_t = 20)]
    episodes: usize,
    /// Seed of the first episode start (then seed + 1, ...).
    #[arg(long, default_value_t = 1000)]
    seed: u64,
    #[command(flatten)]
    common: TaskArgs,
}

/// Runs `dexplan assembly`.
pub(crate) fn run(a: AssemblyArgs) -> anyhow::Result<()> {
    match a.command {
        AssemblyCommand::Train(t) => run_train(t),
        AssemblyCommand::Eval(e) => run_eval(e),
    }
}

fn task_for(task: &str, variant: &str, arm: &str) -> anyhow::Result<LegoTask> {
    let scenario = InsertionScenario::task(task)
        .and_then(|s| s.with_variant(variant))
        .map_err(|e| input_error(format!("--task {task} --variant {variant}: {e}")))?;
    let scenario = InsertionScenario { arm: arm.to_string(), ..scenario };
    LegoTask::new(scenario).map_err(|e| input_error(format!("--arm {arm}: {e}")))
}

fn policy_error(e: AssemblyError) -> anyhow::Error {
    match e {
        AssemblyError::Policy { .. } | AssemblyError::Invalid(_) => input_error(e.to_string()),
        other => other.into(),
    }
}

fn run_train(a: TrainArgs) -> anyhow::Result<()> {
    let algo = Algo::from_name(&a.algo).map_err(|e| input_error(format!("--algo: {e}")))?;
    if a.episodes == 0 {
        return Err(input_error("--episodes must be at least 1"));
    }
    if algo != Algo::GuidedDdpg && (a.checkpoint.is_some() || a.resume.is_some()) {
        return Err(input_error("--checkpoint and --resume are for --algo guided-ddpg"));
    }
    check_writable(&a.out, a.force, &[])?;
    if let Some(c) = &a.curve {
        check_writable(c, a.force, &[])?;
    }
    if let Some(c) = &a.checkpoint {
        check_writable(c, a.force || a.resume.as_ref() == Some(c), &[])?;
    }
    let resume = a.resume.as_deref().map(Checkpoint::load).transpose().map_err(policy_error)?;
    let mut task = task_for(&a.task, "nominal", &a.common.arm)?;
    let progress = Progress::new(a.episodes as u64, "rollouts");
    let (mut successes, mut supervised) = (0usize, 0usize);
    let on_episode = |i: usize, stat: &dexplan_assembly::EpisodeStat| {
        if stat.supervised {
            supervised += 1;
        } else {
            successes += usize::from(stat.success);
        }
        progress.set_label(&format!(
            "rollout {} ({supervised} supervisor) | actor successes {successes} | return {:.1}",
            i + 1,
            stat.ret
        ));
        progress.inc(1);
    };
    let (agent, report) = if algo == Algo::GuidedDdpg {
        let budget = Budget { max_rollouts: a.episodes, stop_after_successes: a.stop_after };
        if !(a.decay.is_finite() && a.decay > 0.0) {
            return Err(input_error(format!("--decay must be positive, got {}", a.decay)));
        }
        let settings = GuidedSettings { decay: a.decay, ..GuidedSettings::default() };
        train_guided(&mut task, &settings, a.seed, budget, resume, a.checkpoint.as_deref(), on_episode)
            .map_err(policy_error)?
    } else {
        let mut settings = TrainSettings::new(AgentSettings::new(algo));
        settings.episodes = a.episodes;
        settings.stop_after_successes = a.stop_after;
        train(&mut task, &settings, a.seed, on_episode)?
    };
    progress.finish();
    let policy = Policy { task: a.task.clone(), algo, seed: a.seed, actor: agent.actor().clone() };
    policy.save(&a.out, Some(&report)).map_err(policy_error)?;
    if let Some(c) = &a.curve {
        write_curve(c, &report, &format!("{} {} seed {}", a.task, algo.name(), a.seed))?;
    }
    let first = report.rollouts_to_success_rate(10, 0.5);
    let consistent = report.rollouts_to_success_rate(20, 1.0);
    let summary = json!({
        "schema": "dexplan.assembly.train/1",
        "task": a.task,
        "algo": algo.name(),
        "seed": a.seed,
        "rollouts": report.episodes.len(),
        "env_steps": report.env_steps,
        "updates": report.updates,
        "seconds": report.seconds,
        "env_steps_per_second": report.env_steps as f64 / report.seconds.max(1e-9),
        "successes": report.episodes.iter().filter(|e| e.success && !e.supervised).count(),
        "supervisor_rollouts": report.episodes.iter().filter(|e| e.supervised).count(),
        "rollouts_to_half_success_over_10": first,
        "rollouts_to_20_consecutive_successes": consistent,
        "policy": a.out.display().to_string(),
    });
    if a.common.json {
        print_json(&summary)?;
    } else {
        println!(
            "{} {} seed {}: {} rollouts, {} env steps in {:.1} s ({:.0} steps/s incl. learning), {} successes; \
             50% success over 10 rollouts after {}, 20 in a row after {}; policy -> {}",
            a.task,
            algo.name(),
            a.seed,
            report.episodes.len(),
            report.env_steps,
            report.seconds,
            summary["env_steps_per_second"].as_f64().unwrap_or(0.0),
            summary["successes"],
            first.map_or("-".into(), |v| v.to_string()),
            consistent.map_or("-".into(), |v| v.to_string()),
            a.out.display()
        );
    }
    Ok(())
}

fn write_curve(path: &Path, report: &dexplan_assembly::TrainReport, title: &str) -> anyhow::Result<()> {
    // x: rollouts so far (the semi-supervisor's included); success % over the actor's last 10.
    let (mut actor, mut supervisor, mut rate) = (Vec::new(), Vec::new(), Vec::new());
    let mut last: std::collections::VecDeque<bool> = std::collections::VecDeque::new();
    for (i, e) in report.episodes.iter().enumerate() {
        let x = (i + 1) as f64;
        if e.supervised {
            supervisor.push((x, e.ret));
            continue;
        }
        actor.push((x, e.ret));
        last.push_back(e.success);
        if last.len() > 10 {
            last.pop_front();
        }
        rate.push((x, 100.0 * last.iter().filter(|s| **s).count() as f64 / last.len() as f64));
    }
    let spec = PlotSpec { title, x_label: "rollout", y_label: "return / success % (last 10)", log_y: false };
    let mut series = vec![Series { label: "actor return", points: &actor }];
    if !supervisor.is_empty() {
        series.push(Series { label: "semi-supervisor return", points: &supervisor });
    }
    series.push(Series { label: "actor success % (10)", points: &rate });
    line_plot_png(path, &spec, &series)
}

fn run_eval(a: EvalArgs) -> anyhow::Result<()> {
    let policy = match &a.task {
        Some(t) => Policy::load_for(&a.policy, t),
        None => Policy::load(&a.policy),
    }
    .map_err(policy_error)?;
    for v in &a.variant {
        if !INSERTION_VARIANTS.contains(&v.as_str()) {
            return Err(input_error(format!(
                "--variant {v}: unknown (known: {})",
                INSERTION_VARIANTS.join(", ")
            )));
        }
    }
    let mut rows = Vec::new();
    for v in &a.variant {
        let mut task = task_for(&policy.task, v, &a.common.arm).map_err(|e| {
            input_error(format!("{}: policy task '{}': {e}", a.policy.display(), policy.task))
        })?;
        let r: EvalReport = evaluate(&mut task, &policy.actor, a.episodes, a.seed).map_err(policy_error)?;
        rows.push((v.clone(), r));
    }
    if a.common.json {
        let variants: Vec<_> = rows
            .iter()
            .map(|(v, r)| {
                json!({"variant": v, "episodes": r.episodes, "successes": r.successes,
                       "success_rate": r.success_rate(), "mean_return": r.mean_return, "mean_steps": r.mean_steps})
            })
            .collect();
        print_json(&json!({
            "schema": "dexplan.assembly.eval/1",
            "policy": a.policy.display().to_string(),
            "task": policy.task,
            "algo": policy.algo.name(),
            "variants": variants,
        }))?;
    } else {
        println!(
            "{:<16} {:>9} {:>9} {:>12} {:>10}",
            "variant", "episodes", "success", "mean return", "mean steps"
        );
        for (v, r) in &rows {
            println!(
                "{:<16} {:>9} {:>8.0}% {:>12.2} {:>10.1}",
                v,
                r.episodes,
                100.0 * r.success_rate(),
                r.mean_return,
                r.mean_steps
            );
        }
    }
    Ok(())
}
