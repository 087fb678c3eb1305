//! `dexplan explorer`: train the learned grasp explorer for heavy clutter (thesis ch. 3) on
//! simulated bin scenes, and the scenes it is trained and benchmarked on.
//!
//! Scene `s` is `dexplan sim bin --n (8 + s mod 5) --seed s` (8-12 procedural objects in
//! the default bin, default camera): ISF plans on the camera points of the objects
//! (unsegmented clutter, voxel-downsampled to 2 mm) and checks collisions against those of
//! the bin and the ground (4 mm).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Subcommand, ValueEnum};
use dexplan_geometry::PointCloud;
use dexplan_geometry::process::voxel_downsample;
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::explorer::{
    ExplorerModel, ExplorerScene, ExplorerSettings, RegionLabel, TrainSettings, generate, train,
};
use dexplan_grasp::isf::IsfSettings;
use dexplan_sim::bin_scene::bin_scene;
use dexplan_sim::{BinSceneSettings, SceneLabel};
use rayon::prelude::*;
use serde_json::json;

use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::plot::{PlotSpec, Series, line_plot_png};
use crate::progress::Progress;

/// `dexplan explorer ...`.
#[derive(Debug, Args)]
pub(crate) struct ExplorerArgs {
    #[command(subcommand)]
    command: ExplorerCommand,
}

#[derive(Debug, Subcommand)]
enum ExplorerCommand {
    /// Generate seeded bin scenes, label their regions with baseline ISF and train the region
    /// scorer; writes a dexplan.explorer/1 model (use it with `dexplan plan --explorer`).
    Train(TrainArgs),
}

/// `--label` of `explorer train`.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum LabelArg {
    /// A valid grasp (collision-free, every finger touching).
    Valid,
    /// A valid grasp that the physical ranking says can hold its object (force closure about
    /// its estimated centre of mass). Closer to lift success in principle (valid grasps in bins are
    /// mostly edge pinches), but it measured no better on held-out bins.
    Holds,
}

#[derive(Debug, Args)]
struct TrainArgs {
    /// Number of training scenes (seeds S..S+N-1).
    #[arg(long, default_value_t = 100)]
    scenes: usize,
    /// First scene seed S; also the seed of the network's weights and shuffling.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Hand (built-in name or URDF path).
    #[arg(long, default_value = "parallel-curved")]
    hand: String,
    /// Side of the region-proposal cubes, in the hand's widest jaw openings.
    #[arg(long, default_value_t = ExplorerSettings::default().region_size)]
    region_size: f64,
    /// Below this best score the explorer falls back to plain guided sampling.
    #[arg(long, default_value_t = ExplorerSettings::default().confidence)]
    confidence: f64,
    /// ISF samples per region for the labels.
    #[arg(long, default_value_t = ExplorerSettings::default().samples_per_region)]
    samples_per_region: usize,
    /// Which samples count as successes in the labels.
    #[arg(long, value_enum, default_value_t = LabelArg::Valid)]
    label: LabelArg,
    /// Training epochs.
    #[arg(long, default_value_t = TrainSettings::default().epochs)]
    epochs: usize,
    /// Worker threads (default: all cores). The model does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output model file (JSON).
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// Also write the training loss per epoch as a PNG plot.
    #[arg(long, value_name = "PNG")]
    curve: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    force: bool,
}

/// Runs `dexplan explorer`.
pub(crate) fn run(args: ExplorerArgs) -> anyhow::Result<()> {
    match args.command {
        ExplorerCommand::Train(a) => run_train(a),
    }
}

/// Voxel size of the object points (m): a fifth of the smallest jaw opening of the thesis
/// gripper (1 cm), well below the camera's spacing at the far end of the bin.
const OBJECT_VOXEL: f64 = 0.002;
/// Voxel size of the collision-only bin and ground points (m).
const SCENE_VOXEL: f64 = 0.004;

/// The object count of scene `seed` (8-12).
pub(crate) fn scene_objects(seed: u64) -> usize {
    8 + (seed % 5) as usize
}

/// Builds scene `seed` (see the module docs) and splits its cloud into the object points and
/// the collision-only rest.
pub(crate) fn bin_clutter(seed: u64) -> anyhow::Result<ExplorerScene> {
    bin_clutter_scene(seed).map(|(s, _)| s)
}

/// [`bin_clutter`] and the settled bin scene it comes from (objects, poses, per-point labels).
pub(crate) fn bin_clutter_scene(seed: u64) -> anyhow::Result<(ExplorerScene, dexplan_sim::BinScene)> {
    let settings = BinSceneSettings { count: scene_objects(seed), ..Default::default() };
    let scene = bin_scene(&settings, seed)?;
    let objects: Vec<usize> =
        (0..scene.labels.len()).filter(|&i| matches!(scene.labels[i], SceneLabel::Object(_))).collect();
    let rest: Vec<usize> =
        (0..scene.labels.len()).filter(|&i| !matches!(scene.labels[i], SceneLabel::Object(_))).collect();
    let object = voxel_downsample(&scene.cloud.select(&objects)?, OBJECT_VOXEL)?;
    let support: PointCloud = voxel_downsample(&scene.cloud.select(&rest)?, SCENE_VOXEL)?;
    Ok((ExplorerScene { object, scene: Some(support), seed }, scene))
}

/// Scenes `seeds` built in parallel (in seed order, identical at any thread count).
pub(crate) fn bin_clutters(seeds: &[u64], progress: &Progress) -> anyhow::Result<Vec<ExplorerScene>> {
    seeds
        .par_iter()
        .map(|&s| {
            let out = bin_clutter(s);
            progress.inc(1);
            out
        })
        .collect()
}

/// Loads an explorer model; a bad file is an input error naming it (exit 2).
pub(crate) fn load_model(path: &Path) -> anyhow::Result<ExplorerModel> {
    ExplorerModel::load(path).map_err(|e| input_error(e.to_string()))
}

fn run_train(a: TrainArgs) -> anyhow::Result<()> {
    check_writable(&a.out, a.force, &[])?;
    if let Some(curve) = &a.curve {
        check_writable(curve, a.force, &[&a.out])?;
        if curve == &a.out {
            return Err(input_error(format!("{}: --out and --curve name the same file", curve.display())));
        }
    }
    if a.scenes == 0 || a.threads == Some(0) || a.epochs == 0 {
        return Err(input_error("--scenes, --threads and --epochs must be at least 1"));
    }
    let last =
        a.seed.checked_add(a.scenes as u64 - 1).ok_or_else(|| input_error("--seed + --scenes overflows"))?;
    let settings = ExplorerSettings {
        region_size: a.region_size,
        confidence: a.confidence,
        samples_per_region: a.samples_per_region,
        label: match a.label {
            LabelArg::Valid => RegionLabel::Valid,
            LabelArg::Holds => RegionLabel::Holds,
        },
        ..Default::default()
    };
    settings.validate().map_err(|e| input_error(e.to_string()))?;
    let hand = HandModel::load(&a.hand).map_err(|e| input_error(e.to_string()))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let t0 = Instant::now();
    let seeds: Vec<u64> = (a.seed..=last).collect();
    let bar = Progress::new(a.scenes as u64, "scenes");
    let scenes = pool.install(|| bin_clutters(&seeds, &bar))?;
    bar.finish();
    let scene_seconds = t0.elapsed().as_secs_f64();
    let bar = Progress::new(a.scenes as u64, "labelling");
    let isf = IsfSettings::default();
    let data = pool.install(|| generate(&hand, &scenes, &isf, &settings, &|| bar.inc(1)))?;
    bar.finish();
    let data_seconds = t0.elapsed().as_secs_f64() - scene_seconds;
    let train_settings = TrainSettings { epochs: a.epochs, seed: a.seed, ..Default::default() };
    let bar = Progress::new(a.epochs as u64, "training");
    let t1 = Instant::now();
    let (model, report) = train(
        &data,
        &settings,
        &train_settings,
        hand.name(),
        "dexplan explorer bin scenes: 8 + (seed mod 5) procedural objects, default bin and camera",
        Some([a.seed, last]),
        |_, _| bar.inc(1),
    )?;
    bar.finish();
    let fit_seconds = t1.elapsed().as_secs_f64();
    model.save(&a.out)?;
    if let Some(curve) = &a.curve {
        let points: Vec<(f64, f64)> =
            report.epoch_losses.iter().enumerate().map(|(i, &l)| ((i + 1) as f64, l)).collect();
        let spec = PlotSpec {
            title: "explorer scorer training loss",
            x_label: "epoch",
            y_label: "bce",
            log_y: true,
        };
        line_plot_png(curve, &spec, &[Series { label: "bce", points: &points }])?;
    }
    let positives = model.provenance.positive_rows;
    print_json(&json!({
        "schema": "dexplan.explorer-train/1",
        "model": a.out.display().to_string(),
        "hand": hand.name(),
        "scenes": a.scenes,
        "scene_seeds": [a.seed, last],
        "rows": data.rows(),
        "positive_rows": positives,
        "isf_samples": data.samples,
        "valid_fraction": data.targets.iter().sum::<f64>() / data.rows().max(1) as f64,
        "epochs": a.epochs,
        "first_epoch_loss": report.epoch_losses.first(),
        "final_loss": report.final_loss,
        "scene_seconds": scene_seconds,
        "label_seconds": data_seconds,
        "fit_seconds": fit_seconds,
        "total_seconds": t0.elapsed().as_secs_f64(),
    }))
}

/// The planner of `dexplan plan` (`--method isf`): ISF's, or primed by `--explorer` (its
/// region proposals as Alg. 3's arms and its scores as their initial regrets); returns the
/// settings it plans with (`clusters` = the number of proposals).
pub(crate) fn planner_for(
    a: &super::plan::PlanArgs,
    hand: &HandModel,
    cloud: &PointCloud,
    scene: Option<&PointCloud>,
    settings: IsfSettings,
) -> anyhow::Result<(dexplan_grasp::Planner, IsfSettings)> {
    let planning = |e: dexplan_grasp::GraspError| {
        let hint = if hand.fingers().len() >= 3 { " (multi-fingered hands: --method precision)" } else { "" };
        if e.is_input_error() { input_error(format!("{e}{hint}")) } else { anyhow::Error::from(e) }
    };
    let Some(path) = &a.explorer else {
        return Ok((dexplan_grasp::Planner::new(hand, cloud, scene, &settings).map_err(planning)?, settings));
    };
    let model = load_model(path)?;
    let e = model.explore(hand, cloud, scene, &settings).map_err(planning)?;
    let best = e.starts.first().map_or(0.0, |_| e.scores.iter().copied().fold(0.0, f64::max));
    eprintln!(
        "explorer {}: {} regions in {:.0} ms, best score {best:.3}{}",
        path.display(),
        e.scores.len(),
        e.seconds * 1e3,
        if e.fallback { " (below its confidence: plain guided sampling)" } else { "" }
    );
    let clusters = e.planner.centres().len();
    Ok((e.planner, IsfSettings { clusters, ..settings }))
}
