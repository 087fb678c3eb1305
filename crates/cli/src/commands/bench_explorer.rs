//! `dexplan bench explorer`: the heavy-clutter comparison of thesis ch. 3 (baseline ISF
//! 17.23 s to a first grasp; the learned explorer seven grasps in 1.52 s) on held-out bin
//! scenes ([`crate::commands::explorer`]: 8-12 procedural objects, seeds never used in
//! training). Per scene and method, on one thread by default: the wall time from the
//! cloud to the first valid (collision-free, every finger touching) grasp, counting the
//! planner's set-up (k-d trees, k-means, antipodal axes and, for the explorer, region
//! features and scoring), and the valid grasps found within the time budget. Methods:
//! `isf` (Alg. 3 as `dexplan plan` runs it, K = 6), `isf-regions` (guided sampling
//! over the explorer's region proposals without its scores: what the scores add) and `explorer`. A method that
//! finds nothing in its samples counts its whole run as the time to a first grasp (a lower
//! bound, marked `>`). Nothing is lift-tested.

use std::time::Instant;

use clap::Args;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::explorer::ExplorerScene;
use dexplan_grasp::explorer::proposals::propose;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::{Grasp, Planner};
use serde_json::{Value, json};

use crate::commands::explorer::{bin_clutters, load_model, scene_objects};
use crate::failure::input_error;
use crate::output::print_json;
use crate::progress::Progress;

/// Schema tag of `dexplan bench explorer --json`.
pub(crate) const EXPLORER_SCHEMA: &str = "dexplan.bench.explorer/1";

/// `dexplan bench explorer` options.
#[derive(Debug, Args)]
pub(crate) struct ExplorerBenchArgs {
    /// Explorer model (`dexplan explorer train`).
    #[arg(long, default_value = "assets/explorer/parallel-curved.json")]
    model: std::path::PathBuf,
    /// Held-out scenes (seeds S..S+N-1).
    #[arg(long, default_value_t = 20)]
    scenes: usize,
    /// First held-out scene seed S (must not overlap the model's training seeds).
    #[arg(long, default_value_t = 1_000_000)]
    seed: u64,
    /// ISF samples per scene and method.
    #[arg(long, default_value_t = 1000)]
    samples: usize,
    /// Time budget for counting grasps (s).
    #[arg(long, default_value_t = 0.2)]
    budget: f64,
    /// Worker threads of each plan (the timing protocol: 1). Grasps do not depend on it.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Print machine-readable results (`dexplan.bench.explorer/1`) instead of the table.
    #[arg(long)]
    json: bool,
}

/// One method's run on one scene.
struct Run {
    /// Seconds to the first valid grasp (None: none found).
    first: Option<f64>,
    /// Samples up to and including the first valid one.
    first_sample: Option<usize>,
    /// Valid grasps kept within the budget.
    in_budget: usize,
    /// Valid grasps of the whole run.
    valid: usize,
    /// Wall time of the whole run (s).
    total: f64,
    /// Explorer only: fell back to unbiased guided sampling.
    fallback: bool,
}

impl Run {
    fn first_or_total(&self) -> f64 {
        self.first.unwrap_or(self.total)
    }

    fn json(&self) -> Value {
        json!({
            "first_valid_seconds": self.first,
            "first_valid_sample": self.first_sample,
            "valid_in_budget": self.in_budget,
            "valid": self.valid,
            "total_seconds": self.total,
            "fallback": self.fallback,
        })
    }
}

/// Plans with `planner` (built since `t0`) and times every kept sample.
fn timed(planner: &Planner, t0: Instant, budget: f64, fallback: bool) -> anyhow::Result<Run> {
    let mut kept = Vec::new();
    let result = planner.plan_with_progress(&mut |done, _| {
        while kept.len() < done {
            kept.push(t0.elapsed().as_secs_f64());
        }
    })?;
    let total = t0.elapsed().as_secs_f64();
    let at = |g: &Grasp| g.sample.and_then(|i| kept.get(i).copied()).unwrap_or(total);
    let valid: Vec<&Grasp> = result.grasps.iter().filter(|g| g.is_valid()).collect();
    let first_sample = valid.iter().filter_map(|g| g.sample).min();
    Ok(Run {
        first: first_sample.map(|i| kept.get(i).copied().unwrap_or(total)),
        first_sample: first_sample.map(|i| i + 1),
        in_budget: valid.iter().filter(|g| at(g) <= budget).count(),
        valid: valid.len(),
        total,
        fallback,
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

pub(crate) fn run_explorer(a: ExplorerBenchArgs) -> anyhow::Result<()> {
    if a.scenes == 0 || a.samples == 0 || a.threads == 0 {
        return Err(input_error("--scenes, --samples and --threads must be at least 1"));
    }
    if !(a.budget.is_finite() && a.budget > 0.0) {
        return Err(input_error(format!("--budget must be positive, got {}", a.budget)));
    }
    let model = load_model(&a.model)?;
    let last =
        a.seed.checked_add(a.scenes as u64 - 1).ok_or_else(|| input_error("--seed + --scenes overflows"))?;
    if let Some([lo, hi]) = model.provenance.scene_seeds
        && a.seed <= hi
        && lo <= last
    {
        return Err(input_error(format!(
            "{}: trained on scene seeds {lo}-{hi}, which overlap the held-out seeds {}-{last}; choose another --seed",
            a.model.display(),
            a.seed
        )));
    }
    let hand = HandModel::load(&model.provenance.hand)
        .map_err(|e| input_error(format!("{}: hand: {e}", a.model.display())))?;
    let seeds: Vec<u64> = (a.seed..=last).collect();
    let bar = Progress::new(a.scenes as u64, "scenes");
    let scenes: Vec<ExplorerScene> = bin_clutters(&seeds, &bar)?;
    bar.finish();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let isf = IsfSettings { samples: a.samples, ..Default::default() };
    let bar = Progress::new(a.scenes as u64, "planning");
    let mut rows = Vec::new();
    for s in &scenes {
        let settings = IsfSettings { seed: s.seed, ..isf };
        let runs = pool.install(|| -> anyhow::Result<[Run; 3]> {
            let t0 = Instant::now();
            let base = Planner::new(&hand, &s.object, s.scene.as_ref(), &settings)?;
            let base = timed(&base, t0, a.budget, false)?;
            let t0 = Instant::now();
            let p = propose(&hand, &s.object, s.scene.as_ref(), &settings, &model.settings)?;
            let k = timed(&p.planner, t0, a.budget, false)?;
            let t0 = Instant::now();
            let e = model.explore(&hand, &s.object, s.scene.as_ref(), &settings)?;
            let e = timed(&e.planner, t0, a.budget, e.fallback)?;
            Ok([base, k, e])
        })?;
        bar.inc(1);
        rows.push((s.seed, s.object.len(), runs));
    }
    bar.finish();
    let names = ["isf", "isf-regions", "explorer"].map(String::from);
    let med = |m: usize| median(rows.iter().map(|r| r.2[m].first_or_total()).collect());
    let found = |m: usize| rows.iter().filter(|r| r.2[m].first.is_some()).count();
    let budget_sum = |m: usize| rows.iter().map(|r| r.2[m].in_budget).sum::<usize>();
    let valid_sum = |m: usize| rows.iter().map(|r| r.2[m].valid).sum::<usize>();
    let ratio = |m: usize| med(m) / med(2);
    // Samples to the first valid grasp (samples + 1 when none): independent of the machine's load.
    let med_samples =
        |m: usize| median(rows.iter().map(|r| r.2[m].first_sample.unwrap_or(a.samples + 1) as f64).collect());
    let doc = json!({
        "schema": EXPLORER_SCHEMA,
        "model": a.model.display().to_string(),
        "hand": hand.name(),
        "scene_seeds": [a.seed, last],
        "samples": a.samples,
        "budget_seconds": a.budget,
        "threads": a.threads,
        "scenes": rows.iter().map(|(seed, points, runs)| json!({
            "seed": seed,
            "objects": scene_objects(*seed),
            "object_points": points,
            "methods": names.iter().zip(runs.iter()).map(|(n, r)| (n.clone(), r.json())).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "summary": names.iter().enumerate().map(|(m, n)| (n.clone(), json!({
            "median_first_valid_seconds": med(m),
            "median_first_valid_sample": med_samples(m),
            "scenes_with_a_valid_grasp": found(m),
            "valid_in_budget": budget_sum(m),
            "valid": valid_sum(m),
            "first_valid_speedup_of_explorer": ratio(m),
        }))).collect::<serde_json::Map<_, _>>(),
        "explorer_fallbacks": rows.iter().filter(|r| r.2[2].fallback).count(),
    });
    if a.json {
        return print_json(&doc);
    }
    let cell = |r: &Run| match r.first {
        Some(t) => format!("{:>8.1} {:>4}", t * 1e3, r.in_budget),
        None => format!(">{:>7.1} {:>4}", r.total * 1e3, r.in_budget),
    };
    println!(
        "bench explorer: {} held-out bin scenes (seeds {}-{last}), hand {}, {} samples, budget {:.0} ms, {} thread(s)",
        a.scenes,
        a.seed,
        hand.name(),
        a.samples,
        a.budget * 1e3,
        a.threads
    );
    println!("per method: ms to the first valid grasp, valid grasps within the budget");
    println!(
        "{:>8} {:>4} {:>7}  {:>13}  {:>13}  {:>13}",
        "seed", "objs", "points", names[0], names[1], names[2]
    );
    for (seed, points, runs) in &rows {
        println!(
            "{seed:>8} {:>4} {points:>7}  {}  {}  {}{}",
            scene_objects(*seed),
            cell(&runs[0]),
            cell(&runs[1]),
            cell(&runs[2]),
            if runs[2].fallback { "  (fallback)" } else { "" }
        );
    }
    for (m, n) in names.iter().enumerate() {
        println!(
            "{n:>11}: median first valid {:.1} ms (sample {}; {} of {} scenes found one), {} valid within budget, {} valid in all{}",
            med(m) * 1e3,
            med_samples(m),
            found(m),
            rows.len(),
            budget_sum(m),
            valid_sum(m),
            if m < 2 {
                format!("; explorer {:.1}x faster to the first grasp", ratio(m))
            } else {
                String::new()
            }
        );
    }
    Ok(())
}
