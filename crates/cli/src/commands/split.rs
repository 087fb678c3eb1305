//! `dexplan split`: finger splitting (thesis ch. 4) of parallel grasps into grasps of a
//! multi-fingered hand, and the shared code of `dexplan plan --method split`.

use std::path::{Path, PathBuf};

use clap::Args;
use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::splitting::{ParallelGrasp, SplitOutcome, SplitSettings, Splitter, parallel_from_grasp};
use dexplan_grasp::{Grasp, GraspFile};
use serde_json::json;

use super::hand_args::{HandFiles, load_hand};
use super::plan::{grasp_error, grasps_doc, load};
use crate::failure::{NothingValid, input_error};
use crate::output::check_writable;

/// Split the parallel grasps of a grasps file (e.g. from `dexplan plan --hand parallel-jaw`) into
/// precision grasps of a hand with three or more fingers (iterative CPO-PPO, thesis ch. 4).
#[derive(Debug, Args)]
pub(crate) struct SplitArgs {
    #[command(flatten)]
    pub(crate) hand: super::hand_args::HandArg,
    /// Object cloud (normals are estimated when missing).
    #[arg(long)]
    pub(crate) cloud: PathBuf,
    /// Grasps file (`dexplan.grasps/1`) of a two-finger gripper.
    #[arg(long = "from", value_name = "JSON")]
    pub(crate) from: PathBuf,
    /// The gripper of the parallel grasps (built-in name or URDF) [default: the file's `hand`].
    #[arg(long, value_name = "NAME|URDF")]
    pub(crate) gripper: Option<String>,
    /// Splitting settings (TOML): any `SplitSettings` field, e.g. `line_search = true`, `m = 3`.
    #[arg(long, value_name = "TOML")]
    pub(crate) config: Option<PathBuf>,
    /// Split only the first N grasps of the file.
    #[arg(long, value_name = "N")]
    pub(crate) top: Option<usize>,
    /// Also split grasps the file marks as rejected (colliding or not touching with both fingers).
    #[arg(long)]
    pub(crate) all: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Output grasps file (JSON).
    #[arg(long, short = 'o')]
    pub(crate) out: PathBuf,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    pub(crate) force: bool,
}

/// The split grasps of one run, with the index of the parallel grasp each came from.
pub(crate) struct SplitRun {
    /// `(source index, outcome)` in source order.
    pub(crate) outcomes: Vec<(usize, SplitOutcome)>,
    /// The settings used.
    pub(crate) settings: SplitSettings,
}

/// Reads `--config` (or the defaults).
pub(crate) fn read_settings(config: Option<&Path>) -> anyhow::Result<SplitSettings> {
    super::common::read_toml_settings(config, SplitSettings::validate)
}

/// Splits `parallel` (`(source index, grasp)`) on `cloud`; errors name `object`.
pub(crate) fn split_grasps(
    hand: &HandModel,
    cloud: &PointCloud,
    object: &str,
    parallel: &[(usize, ParallelGrasp)],
    settings: &SplitSettings,
    threads: Option<usize>,
) -> anyhow::Result<SplitRun> {
    let splitter = Splitter::new(hand, cloud, settings).map_err(|e| input_error(format!("{object}: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let grasps: Vec<ParallelGrasp> = parallel.iter().map(|(_, g)| *g).collect();
    let results = pool.install(|| splitter.split_all(&grasps));
    let mut outcomes = Vec::with_capacity(results.len());
    for ((index, _), r) in parallel.iter().zip(results) {
        outcomes.push((*index, r.map_err(|e| grasp_error(e).context(format!("{object}: grasp {index}")))?));
    }
    Ok(SplitRun { outcomes, settings: *settings })
}

fn metrics_json(m: &dexplan_grasp::splitting::SplitMetrics) -> serde_json::Value {
    json!({"q": m.q, "isotropy": m.isotropy, "q_vol": m.q_vol, "epsilon": m.epsilon})
}

/// Writes the split grasps (valid first, then by `Q` after splitting) with their per-grasp
/// statistics under `"split"`; exits 3 when none is valid.
pub(crate) fn write_split(
    out: &Path,
    hand: &HandModel,
    object: &str,
    isf: &IsfSettings,
    run: SplitRun,
    source: &str,
) -> anyhow::Result<()> {
    let mut order: Vec<usize> = (0..run.outcomes.len()).collect();
    let key = |i: &usize| {
        let (_, o) = &run.outcomes[*i];
        (!o.grasp.is_valid(), -o.after.q)
    };
    order.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap_or(std::cmp::Ordering::Equal));
    let grasps: Vec<Grasp> = order.iter().map(|&i| run.outcomes[i].1.grasp.clone()).collect();
    let valid = grasps.iter().filter(|g| g.is_valid()).count();
    let diagnosis = (valid == 0).then(|| {
        let colliding = grasps.iter().filter(|g| g.collision).count();
        format!(
            "no valid split grasp among {}: {colliding} penetrate the object and the rest leave a fingertip \
             without contact",
            grasps.len()
        )
    });
    let stats: Vec<serde_json::Value> = order
        .iter()
        .map(|&i| {
            let (src, o) = &run.outcomes[i];
            json!({
                "source": src,
                "outer_iterations": o.run.outer,
                "cpo_iterations": o.run.cpo_iterations,
                "ppo_iterations": o.run.ppo_iterations,
                "last_stops": o.run.last_stops.map(|r| format!("{r:?}")),
                "milliseconds": o.total_seconds * 1e3,
                "parallel": metrics_json(&o.parallel),
                "before": metrics_json(&o.before),
                "after": metrics_json(&o.after),
                "profile": o.run.profile,
            })
        })
        .collect();
    let mut doc = grasps_doc(hand, object, isf, grasps, diagnosis.as_deref())?;
    if let Some(d) = doc.as_object_mut() {
        d.insert("method".into(), "split".into());
        d.insert("parallel_grasps".into(), source.into());
        d.insert("split_settings".into(), serde_json::to_value(run.settings)?);
        d.insert("split".into(), stats.into());
    }
    std::fs::write(out, serde_json::to_string_pretty(&doc)? + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", out.display())))?;
    let n = run.outcomes.len().max(1) as f64;
    let mean = |f: &dyn Fn(&SplitOutcome) -> f64| run.outcomes.iter().map(|(_, o)| f(o)).sum::<f64>() / n;
    let summary = format!(
        "{valid} of {} split grasps valid; mean {:.1} ms, {:.1} outer / {:.1} CPO / {:.1} PPO iterations; \
         Q {:.5} -> {:.5}, epsilon {:.4} (parallel) -> {:.4} -> {:.4}; wrote {}",
        run.outcomes.len(),
        mean(&|o| o.total_seconds * 1e3),
        mean(&|o| o.run.outer as f64),
        mean(&|o| o.run.cpo_iterations as f64),
        mean(&|o| o.run.ppo_iterations as f64),
        mean(&|o| o.before.q),
        mean(&|o| o.after.q),
        mean(&|o| o.parallel.epsilon),
        mean(&|o| o.before.epsilon),
        mean(&|o| o.after.epsilon),
        out.display()
    );
    if let Some(why) = diagnosis {
        return Err(anyhow::Error::new(NothingValid(format!(
            "{object}: {why}; wrote them to {}",
            out.display()
        ))));
    }
    eprintln!("{summary}");
    Ok(())
}

/// The parallel grasps of a grasps file: `(index, grasp)` of the valid ones (all with `all`),
/// the first `top`. Errors name the file and the grasp.
pub(crate) fn parallel_grasps(
    file: &GraspFile,
    gripper: &HandModel,
    path: &str,
    all: bool,
    top: Option<usize>,
) -> anyhow::Result<Vec<(usize, ParallelGrasp)>> {
    if gripper.fingers().len() != 2 {
        return Err(input_error(format!(
            "{path}: its grasps are for hand '{}' with {} fingers; splitting starts from two-finger grasps",
            gripper.name(),
            gripper.fingers().len()
        )));
    }
    let mut out = Vec::new();
    for (i, g) in file.grasps.iter().enumerate().take(top.unwrap_or(usize::MAX)) {
        if !all && !g.is_valid() {
            continue;
        }
        out.push((i, parallel_from_grasp(g, gripper, i, path).map_err(grasp_error)?));
    }
    if out.is_empty() {
        return Err(input_error(format!(
            "{path}: no {}grasp to split",
            if all { "" } else { "valid (collision-free, both fingers touching) " }
        )));
    }
    Ok(out)
}

/// Names the grasp and field of a malformed grasps file (serde would give only line and column).
pub(crate) fn check_fields(text: &str, path: &str) -> anyhow::Result<()> {
    let Ok(doc) = serde_json::from_str::<serde_json::Value>(text) else { return Ok(()) };
    let Some(list) = doc.get("grasps").and_then(|g| g.as_array()) else {
        return Err(input_error(format!("{path}: no \"grasps\" list")));
    };
    let numbers = |v: Option<&serde_json::Value>, n: usize| {
        v.and_then(|v| v.as_array())
            .is_some_and(|a| a.len() == n && a.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)))
    };
    for (i, g) in list.iter().enumerate() {
        for key in ["palm", "q", "contacts"] {
            if g.get(key).is_none() {
                return Err(input_error(format!("{path}: grasp {i}: missing field \"{key}\"")));
            }
        }
        let palm = &g["palm"];
        if !numbers(palm.get("translation"), 3) || !numbers(palm.get("quaternion"), 4) {
            return Err(input_error(format!(
                "{path}: grasp {i}: palm needs finite \"translation\" [x, y, z] and \"quaternion\" [x, y, z, w]"
            )));
        }
        let q = g["q"].as_array();
        if !q.is_some_and(|q| q.iter().all(|x| x.as_f64().is_some_and(f64::is_finite))) {
            return Err(input_error(format!("{path}: grasp {i}: \"q\" must be a list of finite numbers")));
        }
    }
    Ok(())
}

pub(crate) fn run(a: SplitArgs) -> anyhow::Result<()> {
    check_writable(&a.out, a.force, &[&a.cloud, &a.from])?;
    if a.threads == Some(0) || a.top == Some(0) {
        return Err(input_error("--threads and --top must be at least 1"));
    }
    let settings = read_settings(a.config.as_deref())?;
    let hand = a.hand.load()?;
    let path = a.from.display().to_string();
    let text =
        std::fs::read_to_string(&a.from).map_err(|e| input_error(format!("{path}: cannot read: {e}")))?;
    check_fields(&text, &path)?;
    let file = GraspFile::from_json(&text, &path).map_err(grasp_error)?;
    let gripper_name = a.gripper.clone().unwrap_or_else(|| file.hand.clone());
    let gripper = load_hand(&gripper_name, &HandFiles::default())
        .map_err(|e| input_error(format!("{path}: gripper '{gripper_name}': {e}")))?;
    let parallel = parallel_grasps(&file, &gripper, &path, a.all, a.top)?;
    let (cloud, notes) = load(&a.cloud, "cloud")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let object = a.cloud.display().to_string();
    let run = split_grasps(&hand, &cloud, &object, &parallel, &settings, a.threads)?;
    write_split(&a.out, &hand, &object, &file.settings, run, &path)
}

/// `dexplan plan --method split`: ISF with the parallel gripper `--split-gripper` on the cloud,
/// then splitting of its valid grasps (the scene is checked by ISF only).
pub(crate) fn run_plan(a: &super::plan::PlanArgs, isf: &IsfSettings) -> anyhow::Result<()> {
    if a.cloud.is_dir() {
        return Err(input_error(format!(
            "{}: --method split plans one cloud, not a folder",
            a.cloud.display()
        )));
    }
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    let settings = read_settings(None)?;
    let hand = a.hand.load()?;
    let gripper = load_hand(&a.split_gripper, &HandFiles::default())?;
    let (cloud, notes) = load(&a.cloud, "cloud")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let scene = super::plan::load_scene(a)?;
    let object = a.cloud.display().to_string();
    let planner = dexplan_grasp::Planner::new(&gripper, &cloud, scene.as_ref(), isf)
        .map_err(|e| input_error(format!("{object}: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let planned = pool.install(|| super::plan::plan_with(&planner, &gripper, &cloud, false, None))?;
    if let Some(why) = &planned.diagnosis {
        return Err(input_error(format!("{object}: no parallel grasp to split ({}): {why}", gripper.name())));
    }
    eprintln!("parallel grasps ({}): {}", gripper.name(), planned.summary());
    let file = GraspFile {
        hand: gripper.name().to_string(),
        object: object.clone(),
        settings: *isf,
        grasps: planned.grasps,
    };
    let label = format!("ISF with {}", gripper.name());
    let parallel = parallel_grasps(&file, &gripper, &label, false, None)?;
    let run = split_grasps(&hand, &cloud, &object, &parallel, &settings, a.threads)?;
    write_split(&a.out, &hand, &object, isf, run, &label)
}
