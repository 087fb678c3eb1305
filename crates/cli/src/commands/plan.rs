//! `dexplan plan`: grasp planning on a point cloud (thesis ch. 2: ISF with guided sampling).

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use dexplan_geometry::PointCloud;
use dexplan_geometry::process::{NormalOrientation, RansacSettings, estimate_normals, segment_plane};
use dexplan_geometry::robot::HandModel;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::quality::{EvaluatorSettings, GraspEvaluator};
use dexplan_grasp::ranking::{RankingSettings, rank_grasps};
use dexplan_grasp::{GraspError, GraspFile, Planner};

use super::common::InputCloud;

#[path = "plan_mdisf.rs"]
mod mdisf;
use crate::failure::{NothingValid, input_error};
use crate::output::check_writable;

/// Planning methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Method {
    /// Iterative surface fitting with guided sampling (thesis ch. 2; 1-DOF grippers).
    Isf,
    /// Iterative PPO-JPO precision grasps with guided sampling (thesis ch. 5; hands with 3 or more
    /// fingers). The object rests on the ground at the cloud's lowest z unless --no-ground.
    Precision,
    /// ISF with the parallel gripper --split-gripper, then finger splitting of its valid grasps into
    /// grasps of --hand (iterative CPO-PPO, thesis ch. 4; hands with 3 or more fingers).
    Split,
    /// Multi-dimensional iterative surface fitting with guided sampling (thesis ch. 6; hands with 3
    /// or more fingers), power or precision grasps (--mode); each valid grasp carries its force
    /// closure and Q_gsp. The object rests on the ground at the cloud's lowest z unless --no-ground.
    Mdisf,
}

/// How `dexplan plan` orders the valid grasps of its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum Order {
    /// By whether they hold: the weight balanced per unit grip force with torques about the
    /// centre of mass estimated from the cloud, plus Ferrari-Canny epsilon about it
    /// (`dexplan_grasp::ranking`; each grasp records its `ranking` score).
    Physical,
    /// By ISF's fitting error (how well the pads match the surface; thesis ch. 2).
    Fit,
}

/// Parses `x,y,z` (three finite numbers).
fn parse_vec3(text: &str) -> Result<[f64; 3], String> {
    let parts: Vec<Result<f64, _>> = text.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match parts.as_slice() {
        [Ok(x), Ok(y), Ok(z)] if [x, y, z].iter().all(|v| v.is_finite()) => Ok([*x, *y, *z]),
        _ => Err(format!("expected three finite numbers x,y,z, got {text:?}")),
    }
}

/// Plan grasps for a hand on an object cloud and write them as JSON (`dexplan.grasps/1`).
#[derive(Debug, Args)]
pub(crate) struct PlanArgs {
    #[command(flatten)]
    pub(crate) hand: super::hand_args::HandArg,
    /// Object cloud (normals are estimated when missing), or a folder of clouds (PLY, PCD, XYZ,
    /// CSV, OBJ, STL): then every cloud is planned, in parallel over objects, and --out is a
    /// folder receiving one `<stem>.json` per cloud.
    #[arg(long = "cloud")]
    pub(crate) cloud: PathBuf,
    /// Optional scene cloud (e.g. the table) checked for collisions only.
    #[arg(long)]
    pub(crate) scene: Option<PathBuf>,
    /// Before planning, move up to N dominant planes (a table, a bin's floor and walls) out of
    /// the cloud into the collision-only scene: RANSAC, 5 mm threshold, each plane holding at
    /// least 2% of the points. For unsegmented clutter clouds (thesis Fig. 2.8); 0 plans on the
    /// cloud as given. Large flat object faces can count as planes too: use the smallest N that
    /// removes the support (1 for a table top).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub(crate) support_planes: usize,
    /// Planning method.
    #[arg(long, value_enum, default_value = "isf")]
    pub(crate) method: Method,
    /// ISF settings file (TOML): any of the `IsfSettings` fields, e.g. `alpha = 0.02`,
    /// `levels = 3`, `gamma = 0.3`, `batch_size = 2`, `q_range = [0.006, 0.014]`; the flags below
    /// override it. Unset fields keep the defaults (`--thesis-exact` lists the departures).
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
    pub(crate) threads: Option<usize>,
    /// ISF and Alg. 3 exactly as the thesis prints them: uniformly random start orientations,
    /// no repair, the printed regret update (applied after --config).
    #[arg(long)]
    thesis_exact: bool,
    /// Output grasp file (JSON); a folder (created if missing) when --cloud is a folder.
    #[arg(long, short = 'o')]
    pub(crate) out: PathBuf,
    /// Also render the best grasps (hand surface over the cloud, one panel each) to this PNG.
    #[arg(long, value_name = "PNG")]
    render: Option<PathBuf>,
    /// Also log the ISF iterations of the best samples to this MCAP file (Foxglove schemas).
    #[arg(long, value_name = "MCAP")]
    mcap: Option<PathBuf>,
    /// Evaluate every valid grasp's ch. 6 quality on the object cloud (soft-finger contacts,
    /// as `dexplan quality` by default: epsilon, wrench-space volume, force closure, Q_vol,
    /// isotropy, Q_gsp) and store it in the grasp file (it does not change the order).
    #[arg(long)]
    pub(crate) quality: bool,
    /// `--method isf`: order of the valid grasps in the file (invalid samples follow them).
    #[arg(long, value_enum, default_value = "physical")]
    pub(crate) order: Order,
    /// Gravity in the cloud's frame (m/s^2) for `--order physical`, as x,y,z; a cloud in a
    /// camera frame needs the camera's down direction here.
    #[arg(long, value_name = "X,Y,Z", default_value = "0,0,-9.81", value_parser = parse_vec3, allow_hyphen_values = true)]
    pub(crate) gravity: [f64; 3],
    /// How many of the best grasps --render and --mcap show.
    #[arg(long, default_value_t = 4)]
    top: usize,
    /// Overwrite the output files if they exist.
    #[arg(long)]
    pub(crate) force: bool,
    /// `--method isf`: start ISF where this learned explorer model (`dexplan explorer train`,
    /// thesis ch. 3) expects grasps: its region proposals replace the k-means centres (and
    /// --clusters) and its scores become their initial regrets.
    #[arg(long, value_name = "MODEL")]
    pub(crate) explorer: Option<PathBuf>,
    /// `--method precision`: no ground plane (by default the object rests on the plane z = its lowest point).
    #[arg(long)]
    no_ground: bool,
    /// `--method mdisf`: power or precision grasps (the fitting weights of thesis Fig. 6.4).
    #[arg(long, value_enum, default_value = "power")]
    pub(crate) mode: super::bench::mdisf::ModeArg,
    /// `--method split`: the virtual parallel gripper planned by ISF before splitting.
    #[arg(long, default_value = "parallel-jaw", value_name = "NAME|URDF")]
    pub(crate) split_gripper: String,
}

pub(crate) fn grasp_error(e: GraspError) -> anyhow::Error {
    if e.is_input_error() { input_error(e.to_string()) } else { e.into() }
}

/// Loads a cloud, estimating normals when it has none (the note says so).
pub(crate) fn load(path: &std::path::Path, what: &str) -> anyhow::Result<(PointCloud, Vec<String>)> {
    let input = InputCloud { path: path.to_path_buf(), format: None };
    let cloud = input.load()?;
    if cloud.has_normals() {
        return Ok((cloud, Vec::new()));
    }
    let note =
        format!("note: {what} {} has no normals; estimating them (k = 15, oriented outward)", path.display());
    let cloud = estimate_normals(&cloud, 15, NormalOrientation::Outward)
        .map_err(|e| input_error(format!("{}: estimating normals failed: {e}", path.display())))?;
    Ok((cloud, vec![note]))
}

/// `--support-planes`: moves up to N planes of `cloud` into the collision-only scene.
pub(crate) fn move_support_planes(
    a: &PlanArgs,
    cloud: PointCloud,
    scene: Option<PointCloud>,
    path: &std::path::Path,
) -> anyhow::Result<(PointCloud, Option<PointCloud>, Vec<String>)> {
    if a.support_planes == 0 {
        return Ok((cloud, scene, Vec::new()));
    }
    let given = cloud.len();
    let (rest, support) = split_support_planes(cloud, a.support_planes, path)?;
    let Some(support) = support else { return Ok((rest, scene, Vec::new())) };
    let note =
        format!("moved {} of {given} points on support planes into the collision-only scene", support.len());
    let scene = Some(match scene {
        Some(s) => s.concat(&support),
        None => support,
    });
    Ok((rest, scene, vec![note]))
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

/// Checks the arguments of folder mode (`--cloud DIR --out DIR`).
fn check_folder_args(a: &PlanArgs) -> anyhow::Result<()> {
    if a.render.is_some() || a.mcap.is_some() {
        return Err(input_error(format!(
            "{}: --render and --mcap take one cloud, not a folder (render one object's grasps file with dexplan view)",
            a.cloud.display()
        )));
    }
    if a.out.exists() && !a.out.is_dir() {
        return Err(input_error(format!(
            "{}: --cloud is a folder, so --out must be a folder too, but this is a file",
            a.out.display()
        )));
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
    if a.thesis_exact {
        s = s.without_departures();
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

/// The exit codes of `dexplan plan` (its `--help` epilogue).
pub(crate) const EXIT_CODES: &str = "Exit codes: 0 valid grasps found; 3 planned, but no valid grasp \
(the grasps file is still written: every sample with its reason for rejection, and the diagnosis); \
2 bad input (a one-line message naming the file); 1 internal error. With a folder of clouds: 2 (or 1) \
when any object failed, else 3 when any object has no valid grasp, else 0.";

pub(crate) fn run(a: PlanArgs) -> anyhow::Result<()> {
    if let Some(model) = a.explorer.as_ref().filter(|_| a.method != Method::Isf) {
        return Err(input_error(format!("{}: --explorer works with --method isf", model.display())));
    }
    if a.method == Method::Precision {
        return run_precision(a);
    }
    if a.method == Method::Mdisf {
        return mdisf::run_mdisf(a);
    }
    if a.method == Method::Split {
        check_outputs(&a)?;
        let isf = settings(&a)?;
        return super::split::run_plan(&a, &isf);
    }
    if let Some(model) = a.explorer.as_ref().filter(|_| a.cloud.is_dir()) {
        return Err(input_error(format!("{}: --explorer plans one cloud, not a folder", model.display())));
    }
    if a.cloud.is_dir() {
        check_folder_args(&a)?;
    } else {
        check_outputs(&a)?;
    }
    let settings = settings(&a)?;
    if a.threads == Some(0) {
        return Err(input_error("--threads must be at least 1"));
    }
    let hand = a.hand.load()?;
    if a.cloud.is_dir() {
        return super::plan_batch::run(&a, &settings, &hand);
    }
    let (cloud, notes) = load(&a.cloud, "cloud")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let scene = load_scene(&a)?;
    let (cloud, scene, notes) = move_support_planes(&a, cloud, scene, &a.cloud)?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let (planner, settings) = super::explorer::planner_for(&a, &hand, &cloud, scene.as_ref(), settings)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let planned = pool.install(|| plan_with(&planner, &hand, &cloud, a.quality, ranking(&a).as_ref()))?;
    // The best valid grasps; without any, the best rejected samples (to see why).
    let valid = planned.diagnosis.is_none();
    let top: Vec<&dexplan_grasp::Grasp> =
        planned.grasps.iter().filter(|g| g.is_valid() || !valid).take(a.top).collect();
    let kind = if valid { "grasps" } else { "rejected samples" };
    if let Some(png) = &a.render {
        pool.install(|| super::plan_output::render(png, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("rendered the best {} {kind} to {}", top.len(), png.display());
    }
    if let Some(mcap) = &a.mcap {
        pool.install(|| super::plan_output::mcap(mcap, &planner, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("logged the ISF iterations of the best {} {kind} to {}", top.len(), mcap.display());
    }
    let object = a.cloud.display().to_string();
    write_grasps(&a.out, &hand, &object, &settings, planned.grasps.clone(), planned.diagnosis.as_deref())?;
    if let Some(why) = &planned.diagnosis {
        return Err(anyhow::Error::new(NothingValid(format!(
            "{object}: {why}; wrote every sample with its reason for rejection to {}",
            a.out.display()
        ))));
    }
    if let Some(q) = &planned.grasps[0].quality {
        eprintln!(
            "best grasp quality: {} contacts, epsilon {:.3e}, force closure {}, Q_gsp {:.3}",
            q.contacts,
            q.epsilon,
            if q.force_closure { "yes" } else { "no" },
            q.q_gsp
        );
    }
    eprintln!("{}; wrote {}", planned.summary(), a.out.display());
    Ok(())
}

/// The outcome of planning one cloud.
pub(crate) struct Planned {
    /// Ranked grasps (valid first), one per sample.
    pub(crate) grasps: Vec<dexplan_grasp::Grasp>,
    /// Planner statistics.
    pub(crate) stats: dexplan_grasp::PlanStats,
    /// Why no grasp is valid (`None` when some are).
    pub(crate) diagnosis: Option<String>,
    /// Time spent on the physical ranking (s; 0 in fitting-error order).
    pub(crate) rank_seconds: f64,
}

impl Planned {
    /// One line: valid count, time, best grasp, error profile.
    pub(crate) fn summary(&self) -> String {
        let s = &self.stats;
        let best = &self.grasps[0];
        let (ranked, score) = match best.ranking {
            Some(r) => {
                (format!(" + {:.0} ms ranking", self.rank_seconds * 1e3), format!("score {:.2}, ", r.score))
            }
            None => (String::new(), String::new()),
        };
        format!(
            "{} of {} samples valid (collision-free, every finger touching) in {:.0} ms{ranked}; best: {score}width {:.2} cm, \
             fitting error {:.2} mm; mean error {:.2} -> {:.2} mm",
            s.collision_free,
            s.samples,
            s.total_seconds * 1e3,
            best.width * 100.0,
            best.fitting_error * 1e3,
            s.mean_error_before * 1e3,
            s.mean_error_after * 1e3
        )
    }
}

/// The physical ranking `--order` asks for (`None`: keep the fitting-error order).
pub(crate) fn ranking(a: &PlanArgs) -> Option<RankingSettings> {
    (a.order == Order::Physical).then(|| RankingSettings { gravity: a.gravity, ..Default::default() })
}

/// Plans with `planner` (in the current rayon pool), orders the grasps by `ranking` when given,
/// attaches the quality when asked, and diagnoses a plan without valid grasps.
pub(crate) fn plan_with(
    planner: &Planner,
    hand: &HandModel,
    cloud: &PointCloud,
    quality: bool,
    ranking: Option<&RankingSettings>,
) -> anyhow::Result<Planned> {
    let result = planner.plan().map_err(grasp_error)?;
    let mut grasps = result.grasps;
    let t = std::time::Instant::now();
    if let Some(settings) = ranking {
        rank_grasps(&mut grasps, cloud, settings).map_err(grasp_error)?;
    }
    let rank_seconds = if ranking.is_some() { t.elapsed().as_secs_f64() } else { 0.0 };
    if quality {
        attach_quality(hand, cloud, &mut grasps)?;
    }
    let diagnosis =
        if result.stats.collision_free == 0 { Some(diagnose(planner, cloud, &grasps)?) } else { None };
    Ok(Planned { grasps, stats: result.stats, diagnosis, rank_seconds })
}

/// Why none of the `grasps` is valid, in one sentence.
fn diagnose(
    planner: &Planner,
    cloud: &PointCloud,
    grasps: &[dexplan_grasp::Grasp],
) -> anyhow::Result<String> {
    let [lo, hi] = planner.hand().q_range();
    let mut ws = dexplan_grasp::isf::IsfWorkspace::new(planner.hand());
    let (w_lo, w_hi) = (planner.hand().width(lo, &mut ws)?, planner.hand().width(hi, &mut ws)?);
    // q = 0 may be the open end (linkage grippers): order the widths, not the DOF limits.
    let (wmin, wmax) = (w_lo.min(w_hi), w_lo.max(w_hi));
    let smallest = cloud.aabb().map_or(0.0, |b| b.extent().min());
    let colliding = grasps.iter().filter(|g| g.collision).count();
    let closed = grasps.iter().filter(|g| !g.collision && g.closed_at_limit).count();
    let idle =
        grasps.iter().filter(|g| !g.collision && !g.closed_at_limit && !g.touches_every_finger()).count();
    let why = if smallest > wmax {
        format!(
            "the object's smallest extent is {:.1} cm but the gripper opens at most {:.1} cm",
            smallest * 100.0,
            wmax * 100.0
        )
    } else if grasps.iter().all(|g| g.contacts.iter().all(|c| c.points.is_empty())) {
        "no finger surface came within the correspondence distance of the object".to_string()
    } else if closed > 0 && closed + colliding == grasps.len() {
        format!(
            "{closed} grasps close the jaws to their limit ({:.1} cm) without squeezing: the parts they reach \
             are thinner than the closed jaws",
            wmin * 100.0
        )
    } else if colliding == grasps.len() {
        format!(
            "every fitted grasp penetrates the object or scene (width range {:.1}-{:.1} cm); \
             try more --samples or another seed",
            wmin * 100.0,
            wmax * 100.0
        )
    } else {
        format!(
            "{colliding} fitted grasps penetrate the object or scene, {idle} leave a finger without contact \
             and {closed} close the jaws to their limit; try more --samples or another seed"
        )
    };
    Ok(format!("no valid grasp among {} samples ({colliding} colliding): {why}", grasps.len()))
}

/// Writes a `dexplan.grasps/1` file; each invalid grasp also gets its `rejected` reason, and a
/// plan without valid grasps its `diagnosis` (readers of the schema ignore both).
pub(crate) fn write_grasps(
    path: &std::path::Path,
    hand: &HandModel,
    object: &str,
    settings: &IsfSettings,
    grasps: Vec<dexplan_grasp::Grasp>,
    diagnosis: Option<&str>,
) -> anyhow::Result<()> {
    let doc = grasps_doc(hand, object, settings, grasps, diagnosis)?;
    std::fs::write(path, serde_json::to_string_pretty(&doc)? + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", path.display())))
}

/// The JSON document of [`write_grasps`].
pub(crate) fn grasps_doc(
    hand: &HandModel,
    object: &str,
    settings: &IsfSettings,
    grasps: Vec<dexplan_grasp::Grasp>,
    diagnosis: Option<&str>,
) -> anyhow::Result<serde_json::Value> {
    let reasons: Vec<Option<String>> = grasps.iter().map(dexplan_grasp::Grasp::rejection).collect();
    let file =
        GraspFile { hand: hand.name().to_string(), object: object.to_string(), settings: *settings, grasps };
    let mut doc: serde_json::Value = serde_json::from_str(&file.to_json())?;
    if let Some(list) = doc["grasps"].as_array_mut() {
        for (g, why) in list.iter_mut().zip(reasons) {
            if let (Some(why), Some(g)) = (why, g.as_object_mut()) {
                g.insert("rejected".into(), why.into());
            }
        }
    }
    if let (Some(why), Some(d)) = (diagnosis, doc.as_object_mut()) {
        d.insert("diagnosis".into(), why.into());
    }
    Ok(doc)
}

/// `--method precision`: PPO-JPO (thesis ch. 5) on one cloud.
fn run_precision(a: PlanArgs) -> anyhow::Result<()> {
    use dexplan_grasp::precision::{PrecisionPlanner, PrecisionSettings};
    if a.cloud.is_dir() || a.mcap.is_some() || a.thesis_exact {
        return Err(input_error(format!(
            "{}: --method precision plans one cloud and takes neither a folder, --mcap nor --thesis-exact",
            a.cloud.display()
        )));
    }
    check_outputs(&a)?;
    if a.threads == Some(0) || a.samples == Some(0) || a.clusters == Some(0) {
        return Err(input_error("--threads, --samples and --clusters must be at least 1"));
    }
    let mut s = match &a.config {
        Some(path) => {
            let named = |m: String| input_error(format!("{}: {m}", path.display()));
            let text = std::fs::read_to_string(path).map_err(|e| named(format!("cannot read: {e}")))?;
            toml::from_str::<PrecisionSettings>(&text).map_err(|e| named(e.message().to_string()))?
        }
        None => PrecisionSettings { seed: DEFAULT_SEED, ..Default::default() },
    };
    s.samples = a.samples.unwrap_or(s.samples);
    s.clusters = a.clusters.unwrap_or(s.clusters);
    s.seed = a.seed.unwrap_or(s.seed);
    s.validate().map_err(grasp_error)?;
    let (hand, cloud, scene, ground) = multi_finger_inputs(&a)?;
    let planner = PrecisionPlanner::new(&hand, &cloud, scene.as_ref(), ground, &s)
        .map_err(|e| input_error(format!("{}: {e}", a.cloud.display())))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let result = pool.install(|| planner.plan()).map_err(grasp_error)?;
    let mut grasps = result.grasps;
    if a.quality {
        pool.install(|| attach_quality(&hand, &cloud, &mut grasps))?;
    }
    let valid = result.stats.collision_free;
    let free = grasps.iter().filter(|g| !g.collision).count();
    let diagnosis = (valid == 0).then(|| {
        let idle = grasps.iter().filter(|g| !g.collision && !g.touches_every_finger()).count();
        format!(
            "no valid grasp among {} samples: {} penetrate the object, scene or ground and {idle} leave a \
             fingertip without contact; try more --samples or another seed",
            grasps.len(),
            grasps.len() - free
        )
    });
    if let Some(png) = &a.render {
        let top: Vec<&dexplan_grasp::Grasp> =
            grasps.iter().filter(|g| g.is_valid() || valid == 0).take(a.top).collect();
        pool.install(|| super::plan_output::render(png, &hand, &cloud, scene.as_ref(), &top))?;
        eprintln!("rendered the best {} grasps to {}", top.len(), png.display());
    }
    let object = a.cloud.display().to_string();
    let isf = IsfSettings { seed: s.seed, samples: s.samples, clusters: s.clusters, ..Default::default() };
    let mut doc = grasps_doc(&hand, &object, &isf, grasps, diagnosis.as_deref())?;
    if let Some(d) = doc.as_object_mut() {
        d.insert("method".into(), "precision".into());
        d.insert("precision_settings".into(), serde_json::to_value(s)?);
    }
    std::fs::write(&a.out, serde_json::to_string_pretty(&doc)? + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", a.out.display())))?;
    if let Some(why) = diagnosis {
        return Err(anyhow::Error::new(NothingValid(format!(
            "{object}: {why}; wrote every sample with its reason for rejection to {}",
            a.out.display()
        ))));
    }
    eprintln!(
        "{valid} of {} samples valid (collision-free, every fingertip touching; {free} collision-free) in {:.0} ms; \
         mean fingertip distance {:.2} -> {:.2} mm; wrote {}",
        result.stats.samples,
        result.stats.total_seconds * 1e3,
        result.stats.mean_error_before * 1e3,
        result.stats.mean_error_after * 1e3,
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

/// The `--scene` cloud, if given (loader notes on stderr).
pub(crate) fn load_scene(a: &PlanArgs) -> anyhow::Result<Option<PointCloud>> {
    let Some(path) = &a.scene else { return Ok(None) };
    let (scene, notes) = load(path, "scene")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    Ok(Some(scene))
}

/// The inputs of the multi-fingered planners (precision, MDISF): the hand, the cloud with any
/// support planes moved into the collision-only scene, and the ground at the cloud's lowest
/// point unless `--no-ground`.
pub(super) fn multi_finger_inputs(
    a: &PlanArgs,
) -> anyhow::Result<(HandModel, PointCloud, Option<PointCloud>, Option<dexplan_grasp::precision::Ground>)> {
    let hand = a.hand.load()?;
    let (cloud, notes) = load(&a.cloud, "cloud")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let scene = load_scene(a)?;
    let (cloud, scene, notes) = move_support_planes(a, cloud, scene, &a.cloud)?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let ground = (!a.no_ground).then(|| dexplan_grasp::precision::Ground {
        point: nalgebra::Point3::new(0.0, 0.0, lowest),
        normal: nalgebra::Vector3::z_axis(),
    });
    Ok((hand, cloud, scene, ground))
}
