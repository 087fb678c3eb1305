//! `dexplan bench env`: throughput of the insertion environment (issue 20
//! target: at least 5,000 env steps per second on one core). One env step is
//! one 5 ms control period: the arm's velocity IK and 5 rapier steps of 1 ms
//! with the peg in contact with the socket part of the time. Two action
//! streams per variant: the scripted servo (centres, then inserts: contact
//! heavy) and uniform random actions; episode resets are included.

use std::time::Instant;

use clap::Args;
use dexplan_sim::env::Env;
use dexplan_sim::scenarios::insertion::{InsertionObservation, InsertionScenario, scripted_servo};
use rand::{RngExt, SeedableRng};
use serde_json::json;

use crate::failure::input_error;
use crate::output::print_json;

/// Issue 20 target (env steps per second, one core).
const TARGET_STEPS_PER_SECOND: f64 = 5000.0;

/// `dexplan bench env` options.
#[derive(Debug, Args)]
pub(crate) struct EnvBenchArgs {
    /// Env steps per action stream and variant.
    #[arg(long, default_value_t = 50_000)]
    steps: usize,
    /// Task variants (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "nominal,clearance-0,cylinder")]
    variants: Vec<String>,
    /// Print JSON (schema dexplan.bench.env/1).
    #[arg(long)]
    json: bool,
}

struct Stream {
    steps_per_second: f64,
    episodes: usize,
    insertions: usize,
}

fn run_stream(
    scenario: &InsertionScenario,
    steps: usize,
    mut policy: impl FnMut(&InsertionObservation) -> [f64; 3],
) -> anyhow::Result<Stream> {
    let mut env = scenario.build()?;
    let start = Instant::now();
    let mut o = env.reset(0)?;
    let (mut episodes, mut insertions) = (0, 0);
    for _ in 0..steps {
        let s = env.step(&policy(&o))?;
        o = s.observation;
        if s.done {
            insertions += usize::from(o.inserted);
            episodes += 1;
            o = env.reset(episodes as u64)?;
        }
    }
    let steps_per_second = steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
    Ok(Stream { steps_per_second, episodes, insertions })
}

/// Runs `dexplan bench env`.
pub(crate) fn run_env(a: EnvBenchArgs) -> anyhow::Result<()> {
    if a.steps == 0 {
        return Err(input_error("--steps must be at least 1"));
    }
    let mut rows = Vec::new();
    for v in &a.variants {
        let scenario = InsertionScenario::default()
            .with_variant(v)
            .map_err(|e| input_error(format!("--variants {v}: {e}")))?;
        let servo = run_stream(&scenario, a.steps, scripted_servo)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let random = run_stream(&scenario, a.steps, |_| [0; 3].map(|_: u8| rng.random_range(-1.0..1.0)))?;
        rows.push((v.clone(), servo, random));
    }
    // The target is the lego-2x2 task's (nominal); other variants are reported alongside.
    let min = rows
        .iter()
        .filter(|(v, _, _)| v == "nominal")
        .flat_map(|(_, s, r)| [s.steps_per_second, r.steps_per_second])
        .fold(f64::INFINITY, f64::min);
    if a.json {
        let variants: Vec<_> = rows
            .iter()
            .map(|(v, s, r)| {
                json!({"variant": v,
                    "servo": {"steps_per_second": s.steps_per_second, "episodes": s.episodes, "insertions": s.insertions},
                    "random": {"steps_per_second": r.steps_per_second, "episodes": r.episodes}})
            })
            .collect();
        print_json(&json!({
            "schema": "dexplan.bench.env/1",
            "task": "lego-2x2",
            "steps_per_stream": a.steps,
            "control_period_s": InsertionScenario::default().control_period,
            "target_steps_per_second": TARGET_STEPS_PER_SECOND,
            "nominal_min_steps_per_second": if min.is_finite() { json!(min) } else { json!(null) },
            "variants": variants,
        }))?;
    } else {
        println!(
            "lego-2x2 env, {} steps per stream, one thread (target >= {TARGET_STEPS_PER_SECOND:.0} steps/s)",
            a.steps
        );
        println!(
            "{:<16} {:>14} {:>20} {:>14}",
            "variant", "servo steps/s", "servo insertions", "random steps/s"
        );
        for (v, s, r) in &rows {
            println!(
                "{:<16} {:>14.0} {:>13}/{:<6} {:>14.0}",
                v, s.steps_per_second, s.insertions, s.episodes, r.steps_per_second
            );
        }
        if min.is_finite() {
            let verdict =
                if min >= TARGET_STEPS_PER_SECOND { "meets the target" } else { "BELOW the target" };
            println!("lego-2x2 (nominal), slower stream: {min:.0} steps/s ({verdict})");
        }
    }
    Ok(())
}
