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
//! bound, marked `>`). The best `--lift-top` valid grasps of `isf` and `explorer` (`dexplan
//! plan`'s physical ranking) are lift-tested on the object they grasp, alone at its settled pose ([`lift`]
//! gives the protocol and why not among its neighbours): grasps tested, held, held
//! fraction and the scenes whose first grasp held, per method.

use std::time::Instant;

#[path = "bench_explorer_lift.rs"]
mod lift;

use clap::Args;
use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::explorer::ExplorerScene;
use dexplan_grasp::explorer::proposals::propose;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::ranking::{RankingSettings, rank_grasps};
use dexplan_grasp::{Grasp, Planner};
use serde_json::{Value, json};

use crate::commands::explorer::{load_model, scene_objects};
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
    /// Lift-test the best N valid grasps (physical ranking, as `dexplan plan`) of `isf` and `explorer`
    /// per scene (0: none).
    #[arg(long, default_value_t = 5)]
    lift_top: usize,
    /// Worker threads of the lift tests, run after all timed plans (default: all cores). Results do
    /// not depend on it.
    #[arg(long)]
    lift_threads: Option<usize>,
    /// Print machine-readable results (`dexplan.bench.explorer/1`) instead of the table.
    #[arg(long)]
    json: bool,
}

/// The methods whose chosen grasps are lift-tested (`isf`, `explorer`).
const LIFTED: [usize; 2] = [0, 2];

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
    /// The best `--lift-top` valid grasps, physical ranking.
    chosen: Vec<Grasp>,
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

/// Plans with `planner` (built since `t0`), times every kept sample and keeps the `top` best valid
/// grasps in `dexplan plan`'s order (the physical ranking on `cloud`, each grasp about the object
/// it holds; not timed: both methods pay it alike).
fn timed(
    planner: &Planner,
    cloud: &PointCloud,
    t0: Instant,
    budget: f64,
    fallback: bool,
    top: usize,
) -> anyhow::Result<Run> {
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
        chosen: if top == 0 { Vec::new() } else { best_ranked(&result.grasps, cloud, top)? },
    })
}

/// The `top` best valid grasps by the physical ranking.
fn best_ranked(grasps: &[Grasp], cloud: &PointCloud, top: usize) -> anyhow::Result<Vec<Grasp>> {
    let mut ranked: Vec<Grasp> = grasps.iter().filter(|g| g.is_valid()).cloned().collect();
    rank_grasps(&mut ranked, cloud, &RankingSettings::default())?;
    ranked.truncate(top);
    Ok(ranked)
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
    if a.scenes == 0 || a.samples == 0 || a.threads == 0 || a.lift_threads == Some(0) {
        return Err(input_error("--scenes, --samples, --threads and --lift-threads must be at least 1"));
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
    let scenes: Vec<(ExplorerScene, lift::LiftScene)> = lift::held_out_scenes(&seeds, &bar)?;
    bar.finish();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads).build()?;
    let isf = IsfSettings { samples: a.samples, ..Default::default() };
    let bar = Progress::new(a.scenes as u64, "planning");
    let mut rows = Vec::new();
    for (s, _) in &scenes {
        let settings = IsfSettings { seed: s.seed, ..isf };
        let runs = pool.install(|| -> anyhow::Result<[Run; 3]> {
            let t0 = Instant::now();
            let base = Planner::new(&hand, &s.object, s.scene.as_ref(), &settings)?;
            let base = timed(&base, &s.object, t0, a.budget, false, a.lift_top)?;
            let t0 = Instant::now();
            let p = propose(&hand, &s.object, s.scene.as_ref(), &settings, &model.settings)?;
            let k = timed(&p.planner, &s.object, t0, a.budget, false, 0)?;
            let t0 = Instant::now();
            let e = model.explore(&hand, &s.object, s.scene.as_ref(), &settings)?;
            let e = timed(&e.planner, &s.object, t0, a.budget, e.fallback, a.lift_top)?;
            Ok([base, k, e])
        })?;
        bar.inc(1);
        rows.push((s.seed, s.object.len(), runs));
    }
    bar.finish();
    // Lift tests of the chosen grasps of `isf` and `explorer`, after every timed plan.
    let jobs: Vec<lift::Job<'_>> = rows
        .iter()
        .enumerate()
        .flat_map(|(scene, r)| {
            LIFTED.iter().flat_map(move |&method| {
                r.2[method].chosen.iter().map(move |grasp| lift::Job { scene, method, grasp })
            })
        })
        .collect();
    let bar = Progress::new(jobs.len() as u64, "lift tests");
    let lift_pool = rayon::ThreadPoolBuilder::new().num_threads(a.lift_threads.unwrap_or(0)).build()?;
    let lifts = lift_pool.install(|| lift::lift_all(&hand, &scenes, &jobs, &bar))?;
    bar.finish();
    // lifted[m][scene]: method m's lifts on that scene, in chosen order.
    let lifted: Vec<Vec<Vec<&lift::GraspLift>>> = (0..3)
        .map(|m| {
            (0..rows.len())
                .map(|s| {
                    jobs.iter()
                        .zip(&lifts)
                        .filter(|(j, _)| j.scene == s && j.method == m)
                        .map(|(_, l)| l)
                        .collect()
                })
                .collect()
        })
        .collect();
    let lift_summary: Vec<lift::LiftSummary> = lifted.iter().map(|m| lift::LiftSummary::new(m)).collect();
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
        "lift_top": a.lift_top,
        "lift_protocol": lift::protocol(a.lift_top),
        "scenes": rows.iter().enumerate().map(|(i, (seed, points, runs))| json!({
            "seed": seed,
            "objects": scene_objects(*seed),
            "object_points": points,
            "methods": names.iter().zip(runs.iter()).enumerate().map(|(m, (n, r))| {
                let mut v = r.json();
                if LIFTED.contains(&m) {
                    v["lift"] = lift::scene_json(&lifted[m][i]);
                }
                (n.clone(), v)
            }).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "summary": names.iter().enumerate().map(|(m, n)| {
            let mut v = json!({
                "median_first_valid_seconds": med(m),
                "median_first_valid_sample": med_samples(m),
                "scenes_with_a_valid_grasp": found(m),
                "valid_in_budget": budget_sum(m),
                "valid": valid_sum(m),
                "first_valid_speedup_of_explorer": ratio(m),
            });
            if LIFTED.contains(&m) {
                v["lift"] = lift_summary[m].json();
            }
            (n.clone(), v)
        }).collect::<serde_json::Map<_, _>>(),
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
    println!(
        "lift: the best {} valid grasps (physical ranking) of isf and explorer per scene on the grasped object (camera labels; \
         fingers on two objects fail as 'split') alone at its settled pose: floating, 500 kg/m^3 x volume (5-500 g), \
         position closing, soft pads, lift 10 cm, hold 2 s",
        a.lift_top
    );
    println!(
        "per method: ms to the first valid grasp, valid grasps within the budget; lift: held/tested (first held: *)"
    );
    println!(
        "{:>8} {:>4} {:>7}  {:>13}  {:>13}  {:>13}  {:>8}  {:>8}",
        "seed", "objs", "points", names[0], names[1], names[2], "lift isf", "lift exp"
    );
    let lift_cell = |l: &[&lift::GraspLift]| {
        let held = l.iter().filter(|g| g.held()).count();
        let first = if l.first().is_some_and(|g| g.held()) { "*" } else { " " };
        format!("{held}/{}{first}", l.len())
    };
    for (i, (seed, points, runs)) in rows.iter().enumerate() {
        println!(
            "{seed:>8} {:>4} {points:>7}  {}  {}  {}  {:>8}  {:>8}{}",
            scene_objects(*seed),
            cell(&runs[0]),
            cell(&runs[1]),
            cell(&runs[2]),
            lift_cell(&lifted[0][i]),
            lift_cell(&lifted[2][i]),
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
    let pct = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{:.1}%", 100.0 * x));
    for &m in &LIFTED {
        let l = &lift_summary[m];
        println!(
            "{:>11}: lift {}/{} held ({}; {} split), first grasp held in {}/{} scenes with a grasp ({}), \
             a held grasp in {}/{} scenes",
            names[m],
            l.held,
            l.tested,
            pct(l.held_fraction()),
            l.split,
            l.top1,
            l.scenes,
            pct(l.top1_fraction()),
            l.any_held,
            l.all
        );
    }
    Ok(())
}
