//! `dexplan plan`: grasp planning on a point cloud (thesis ch. 2: ISF with guided sampling).

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{NormalOrientation, RansacSettings, estimate_normals, segment_plane};
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};
use dexplan_grasp::{GraspError, GraspFile, Planner};

use super::common::InputCloud;
use crate::failure::input_error;
use crate::output::check_writable;

/// Planning methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Method {
    /// Iterative surface fitting with guided sampling (thesis ch. 2; 1-DOF grippers).
    Isf,
}

/// Plan grasps for a hand on an object cloud and write them as JSON (`dexplan.grasps/1`).
#[derive(Debug, Args)]
pub(crate) struct PlanArgs {
    /// Hand: a built-in name (e.g. parallel-curved) or a URDF path.
    #[arg(long)]
    hand: String,
    /// Object cloud (normals are estimated when missing).
    #[arg(long = "cloud")]
    cloud: PathBuf,
    /// Optional scene cloud (e.g. the table) checked for collisions only.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Before planning, move up to N dominant planes (a table, a bin's floor and walls) out of
    /// the cloud into the collision-only scene: RANSAC, 5 mm threshold, each plane holding at
    /// least 2% of the points. For unsegmented clutter clouds (thesis Fig. 2.8); 0 plans on the
    /// cloud as given. Large flat object faces can count as planes too: use the smallest N that
    /// removes the support (1 for a table top).
    #[arg(long, default_value_t = 0, value_name = "N")]
    support_planes: usize,
    /// Planning method.
    #[arg(long, value_enum, default_value = "isf")]
    method: Method,
    /// ISF settings file (TOML): any of the `IsfSettings` fields, e.g. `alpha = 0.02`,
    /// `levels = 3`, `gamma = 0.3`, `batch_size = 2`, `q_range = [0.006, 0.014]`; the flags below
    /// override it. Unset fields keep the thesis defaults.
    #[arg(long, value_name = "TOML")]
    config: Option<PathBuf>,
    /// Number of samples K_s [default: 60].
    #[arg(long)]
    samples: Option<usize>,
    /// k-means centres K [default: 6].
    #[arg(long)]
    clusters: Option<usize>,
    /// Random seed [default: 1].
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Output grasp file (JSON).
    #[arg(long, short = 'o')]
    out: PathBuf,
    /// Also render the best grasps (hand surface over the cloud, one panel each) to this PNG.
    #[arg(long, value_name = "PNG")]
    render: Option<PathBuf>,
    /// Also log the ISF iterations of the best samples to this MCAP file (Foxglove schemas).
    #[arg(long, value_name = "MCAP")]
    mcap: Option<PathBuf>,
    /// Evaluate every valid grasp's ch. 6 quality on the object cloud (soft-finger contacts,
    /// as `dexplan quality` by default: epsilon, wrench-space volume, force closure, Q_vol,
    /// isotropy, Q_gsp) and store it in the grasp file. The ranking stays by fitting error.
    #[arg(long)]
    quality: bool,
    /// How many of the best grasps --render and --mcap show.
    #[arg(long, default_value_t = 4)]
    top: usize,
    /// Overwrite the output files if they exist.
    #[arg(long)]
    force: bool,
}

fn grasp_error(e: GraspError) -> anyhow::Error {
    if e.is_input_error() { input_error(e.to_string()) } else { e.into() }
}

fn load(path: &std::path::Path, what: &str) -> anyhow::Result<PointCloud> {
    let input = InputCloud { path: path.to_path_buf(), format: None };
    let cloud = input.load()?;
    if cloud.has_normals() {
        return Ok(cloud);
    }
    eprintln!("note: {what} {} has no normals; estimating them (k = 15, oriented outward)", path.display());
    estimate_normals(&cloud, 15, NormalOrientation::Outward)
        .map_err(|e| input_error(format!("{}: estimating normals failed: {e}", path.display())))
}

/// A plane must hold this fraction of the cloud to count as support (`--support-planes`).
const MIN_SUPPORT_FRACTION: f64 = 0.02;

/// Splits up to `n` dominant planes off `cloud` (largest first); returns the rest and the
/// planes' points (`None` when no plane qualified).
fn split_support_planes(
    cloud: PointCloud,
    n: usize,
    path: &std::path::Path,
) -> anyhow::Result<(PointCloud, Option<PointCloud>)> {
    let total = cloud.len() as f64;
    let (mut rest, mut support): (PointCloud, Option<PointCloud>) = (cloud, None);
    for i in 0..n {
        if rest.len() < 3 {
            break;
        }
        let settings = RansacSettings { seed: i as u64, ..Default::default() };
        let seg = segment_plane(&rest, &settings)
            .map_err(|e| input_error(format!("{}: support plane {}: {e}", path.display(), i + 1)))?;
        if (seg.inliers.len() as f64) < MIN_SUPPORT_FRACTION * total {
            break;
        }
        support = Some(match support {
            Some(s) => s.concat(&seg.plane_cloud),
            None => seg.plane_cloud,
        });
        rest = seg.rest;
    }
    if rest.is_empty() {
        return Err(input_error(format!("{}: every point lies on a support plane", path.display())));
    }
    Ok((rest, support))
}

/// Checks every output path like `--out` (no overwrite without `--force`, never
/// an input) and that no two outputs are the same file.
fn check_outputs(a: &PlanArgs) -> anyhow::Result<()> {
    let mut inputs: Vec<&std::path::Path> = vec![&a.cloud];
    if let Some(s) = &a.scene {
        inputs.push(s);
    }
    let outputs = [("--out", Some(&a.out)), ("--render", a.render.as_ref()), ("--mcap", a.mcap.as_ref())];
    let given: Vec<(&str, &PathBuf)> = outputs.iter().filter_map(|(n, p)| p.map(|p| (*n, p))).collect();
    for (i, (name, out)) in given.iter().enumerate() {
        if let Some((other, _)) = given[..i].iter().find(|(_, p)| p == out) {
            return Err(input_error(format!("{}: {other} and {name} name the same file", out.display())));
        }
        check_writable(out, a.force, &inputs)?;
        inputs.push(out);
    }
    if (a.render.is_some() || a.mcap.is_some()) && a.top == 0 {
        return Err(input_error("--top must be at least 1"));
    }
    Ok(())
}

/// The seed `dexplan plan` uses without `--seed` or a `seed` in `--config`.
const DEFAULT_SEED: u64 = 1;

/// The ISF settings: thesis defaults, then `--config`, then the flags.
fn settings(a: &PlanArgs) -> anyhow::Result<IsfSettings> {
    let mut s = match &a.config {
        Some(path) => read_settings(path)?,
        None => IsfSettings { seed: DEFAULT_SEED, ..Default::default() },
    };
    if let Some(n) = a.samples {
        s.samples = n;
    }
    if let Some(k) = a.clusters {
        s.clusters = k;
    }
    if let Some(seed) = a.seed {
        s.seed = seed;
    }
    if a.samples == Some(0) || a.clusters == Some(0) {
        return Err(input_error("--samples and --clusters must be at least 1"));
    }
    s.validate().map_err(|e| match &a.config {
        Some(path) => input_error(format!("{}: {e}", path.display())),
        None => input_error(e.to_string()),
    })?;
    Ok(s)
}

/// Reads an `IsfSettings` TOML file; unknown keys are errors (a typo would otherwise be ignored).
pub(crate) fn read_settings(path: &std::path::Path) -> anyhow::Result<IsfSettings> {
    let named = |m: String| input_error(format!("{}: {m}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| named(format!("cannot read: {e}")))?;
    let line_of = |e: &toml::de::Error| {
        e.span().map_or(String::new(), |sp| {
            format!("line {}: ", text.bytes().take(sp.start).filter(|&b| b == b'\n').count() + 1)
        })
    };
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| named(format!("{}{}", line_of(&e), e.message())))?;
    let known = serde_json::to_value(IsfSettings::default())?;
    let known = known.as_object().context("settings serialize to an object")?;
    if let Some(key) = table.keys().find(|k| !known.contains_key(*k)) {
        let names: Vec<&str> = known.keys().map(String::as_str).collect();
        return Err(named(format!("unknown setting {key:?}; known: {}", names.join(", "))));
    }
    let mut settings: IsfSettings =
        toml::from_str(&text).map_err(|e| named(format!("{}{}", line_of(&e), e.message())))?;
    if !table.contains_key("seed") {
        settings.seed = DEFAULT_SEED;
    }
    Ok(settings)
}

pub(crate) fn run(a: PlanArgs) -> anyhow::Result<()> {
    check_outputs(&a)?;
    let settings = settings(&a)?;
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    let hand = HandModel::load(&a.hand).map_err(|e| input_error(format!("--hand {}: {e}", a.hand)))?;
    let cloud = load(&a.cloud, "cloud")?;
    let mut scene = a.scene.as_ref().map(|p| load(p, "scene")).transpose()?;
    let cloud = if a.support_planes > 0 {
        let given = cloud.len();
        let (rest, support) = split_support_planes(cloud, a.support_planes, &a.cloud)?;
        if let Some(support) = support {
            eprintln!(
                "moved {} of {given} points on support planes into the collision-only scene",
                support.len()
            );
            scene = Some(match scene {
                Some(s) => s.concat(&support),
                None => support,
            });
        }
        rest
    } else {
        cloud
    };
    let Method::Isf = a.method;
    let planner = Planner::new(&hand, &cloud, scene.as_ref(), &settings).map_err(grasp_error)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let result = pool.install(|| planner.plan()).map_err(grasp_error)?;
    let stats = &result.stats;
    if stats.collision_free == 0 {
        let [lo, hi] = planner.hand().q_range();
        let mut ws = dexplan_grasp::isf::IsfWorkspace::new(planner.hand());
        let (wmin, wmax) = (planner.hand().width(lo, &mut ws)?, planner.hand().width(hi, &mut ws)?);
        let smallest = cloud.aabb().map_or(0.0, |b| b.extent().min());
        let why = if smallest > wmax {
            format!(
                "the object's smallest extent is {:.1} cm but the gripper opens at most {:.1} cm",
                smallest * 100.0,
                wmax * 100.0
            )
        } else if result.grasps.iter().all(|g| g.contacts.iter().all(|c| c.points.is_empty())) {
            "no finger surface came within the correspondence distance of the object".to_string()
        } else {
            format!(
                "every fitted grasp penetrates the object or scene (width range {:.1}-{:.1} cm); \
                 try more --samples or another seed",
                wmin * 100.0,
                wmax * 100.0
            )
        };
        return Err(input_error(format!(
            "{}: all {} samples collide: {why}",
            a.cloud.display(),
            stats.samples
        )));
    }
    let mut grasps = result.grasps;
    if a.quality {
        pool.install(|| attach_quality(&hand, &cloud, &mut grasps))?;
    }
    let top: Vec<&dexplan_grasp::Grasp> = grasps.iter().filter(|g| g.is_valid()).take(a.top).collect();
    if let Some(png) = &a.render {
        pool.install(|| super::plan_output::render(png, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("rendered the best {} grasps to {}", top.len(), png.display());
    }
    if let Some(mcap) = &a.mcap {
        pool.install(|| super::plan_output::mcap(mcap, &planner, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("logged the ISF iterations of the best {} samples to {}", top.len(), mcap.display());
    }
    let file =
        GraspFile { hand: hand.name().to_string(), object: a.cloud.display().to_string(), settings, grasps };
    std::fs::write(&a.out, file.to_json() + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", a.out.display())))?;
    let best = &file.grasps[0];
    if let Some(q) = &best.quality {
        eprintln!(
            "best grasp quality: {} contacts, epsilon {:.3e}, force closure {}, Q_gsp {:.3}",
            q.contacts,
            q.epsilon,
            if q.force_closure { "yes" } else { "no" },
            q.q_gsp
        );
    }
    eprintln!(
        "{} of {} samples valid (collision-free, every finger touching) in {:.0} ms; best: width {:.2} cm, fitting error {:.2} mm; \
         mean error {:.2} -> {:.2} mm; wrote {}",
        stats.collision_free,
        stats.samples,
        stats.total_seconds * 1e3,
        best.width * 100.0,
        best.fitting_error * 1e3,
        stats.mean_error_before * 1e3,
        stats.mean_error_after * 1e3,
        a.out.display()
    );
    Ok(())
}

/// Evaluates the ch. 6 quality of every valid grasp (in parallel, same values at any thread count).
fn attach_quality(
    hand: &HandModel,
    cloud: &PointCloud,
    grasps: &mut [dexplan_grasp::Grasp],
) -> anyhow::Result<()> {
    let normals = cloud.normals().context("the planned cloud has normals")?;
    let evaluator = GraspEvaluator::new(hand, cloud.points(), normals, &EvaluatorSettings::default())
        .map_err(grasp_error)?;
    evaluator.attach_quality(grasps).map_err(grasp_error)
}
