//! `dexplan trajectory`: grasp trajectory optimisation (GTO, thesis ch. 6, eq. 6.14-6.17) from a
//! pre-grasp to each grasp of a grasps file, against the object cloud and the ground.

use std::path::{Path, PathBuf};

use clap::Args;
use dexplan_geometry::robot::{HandConfig, HandModel};
use dexplan_grasp::GraspFile;
use dexplan_grasp::gto::{GtoSettings, Trajectory, TrajectoryFile, TrajectoryOptimizer};
use dexplan_grasp::precision::Ground;
use dexplan_sim::record::{McapRecorder, RecordedFrame, RunRecording, write_run};
use nalgebra::{Isometry3, Point3, Vector3};

use super::plan::{grasp_error, load};
use crate::failure::{NothingValid, input_error};
use crate::output::check_writable;

/// Plan collision-free finger trajectories from a pre-grasp to each grasp of a grasps file
/// (grasp trajectory optimisation, thesis ch. 6): the palm follows an interpolated path, the
/// fingers are optimised against the point cloud and the ground.
#[derive(Debug, Args)]
pub(crate) struct TrajectoryArgs {
    #[command(flatten)]
    pub(crate) hand: super::hand_args::HandArg,
    /// Object cloud (normals are estimated when missing).
    #[arg(long)]
    pub(crate) cloud: PathBuf,
    /// Grasps file (`dexplan.grasps/1`) of the same hand, e.g. from `dexplan plan` or `dexplan split`.
    #[arg(long, value_name = "JSON")]
    pub(crate) grasps: PathBuf,
    /// GTO settings (TOML): any `GtoSettings` field, e.g. `samples = 40`, `lift = 0.3`.
    #[arg(long, value_name = "TOML")]
    pub(crate) config: Option<PathBuf>,
    /// Only the first N grasps of the file.
    #[arg(long, value_name = "N")]
    pub(crate) top: Option<usize>,
    /// Also plan to grasps the file marks as rejected (colliding or not touching).
    #[arg(long)]
    pub(crate) all: bool,
    /// No ground plane (by default the object rests on the plane z = its lowest point).
    #[arg(long)]
    pub(crate) no_ground: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Output trajectory file (JSON, `dexplan.trajectory/1`).
    #[arg(long, short = 'o')]
    pub(crate) out: PathBuf,
    /// Also write the trajectories as an MCAP log (Foxglove shows the hand moving).
    #[arg(long, value_name = "MCAP")]
    pub(crate) mcap: Option<PathBuf>,
    /// Overwrite the output files if they exist.
    #[arg(long)]
    pub(crate) force: bool,
}

/// Reads `--config` (or the defaults).
pub(crate) fn read_settings(config: Option<&Path>) -> anyhow::Result<GtoSettings> {
    super::common::read_toml_settings(config, GtoSettings::validate)
}

/// Reads a grasps file for `hand`: `(index, config)` of the valid grasps (all with `all`), the
/// first `top`. Errors name the file and the grasp.
pub(crate) fn read_grasps(
    path: &Path,
    hand: &HandModel,
    all: bool,
    top: Option<usize>,
) -> anyhow::Result<Vec<(usize, HandConfig)>> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| input_error(format!("{name}: cannot read: {e}")))?;
    super::split::check_fields(&text, &name)?;
    let file = GraspFile::from_json(&text, &name).map_err(grasp_error)?;
    if file.hand != hand.name() {
        return Err(input_error(format!(
            "{name}: its grasps are for hand '{}', not '{}'; pass --hand {}",
            file.hand,
            hand.name(),
            file.hand
        )));
    }
    let n = hand.num_dofs();
    let mut out = Vec::new();
    for (i, g) in file.grasps.iter().enumerate().take(top.unwrap_or(usize::MAX)) {
        if g.config.q.len() != n {
            return Err(input_error(format!(
                "{name}: grasp {i}: {} joint values, but hand '{}' has {n} DOFs",
                g.config.q.len(),
                hand.name()
            )));
        }
        if all || g.is_valid() {
            out.push((i, g.config.clone()));
        }
    }
    if out.is_empty() {
        return Err(input_error(format!(
            "{name}: no {}grasp to plan a trajectory to",
            if all { "" } else { "valid (collision-free, every finger touching) " }
        )));
    }
    Ok(out)
}

/// The ground under a cloud (the plane z = its lowest point), unless `no_ground`.
pub(crate) fn ground_under(cloud: &dexplan_geometry::PointCloud, no_ground: bool) -> Option<Ground> {
    let lowest = cloud.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    (!no_ground && lowest.is_finite())
        .then(|| Ground { point: Point3::new(0.0, 0.0, lowest), normal: Vector3::z_axis() })
}

/// Writes the trajectories as an MCAP log: the object cloud on `/cloud`, then one run per
/// trajectory (hand links on `/tf` and `/hand`, 0.1 s per waypoint), labelled on `/log`.
pub(crate) fn write_mcap(
    path: &Path,
    hand: &HandModel,
    cloud: &[Point3<f64>],
    trajectories: &[(usize, Trajectory)],
) -> anyhow::Result<()> {
    let named = |e: dexplan_sim::record::RecordError| input_error(format!("{}: {e}", path.display()));
    let mut rec = McapRecorder::create(path).map_err(named)?;
    let robot = hand.robot();
    let names: Vec<String> = robot.links().iter().map(|l| l.name.clone()).collect();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    let mut t0 = 0.0;
    for (index, t) in trajectories {
        rec.point_cloud(t0, "/cloud", "world", cloud, None).map_err(named)?;
        let mut run =
            RunRecording { link_names: names.clone(), object_names: Vec::new(), frames: Vec::new() };
        for (k, (palm, q)) in t.palm.iter().zip(&t.q).enumerate() {
            hand.link_poses(&HandConfig { palm: *palm, q: q.clone() }, &mut poses)?;
            run.frames.push(RecordedFrame {
                time: 0.1 * k as f64,
                link_poses: poses.clone(),
                object_poses: Vec::new(),
                contacts: Vec::new(),
            });
        }
        let label = format!(
            "grasp {index}: {} (naive closing {}), {} GTO steps",
            if t.collision_free { "collision-free" } else { "collides" },
            if t.naive_collision_free { "collision-free" } else { "collides" },
            t.iterations
        );
        t0 = write_run(&mut rec, t0, &label, robot, &run).map_err(named)?;
    }
    rec.finish().map_err(named)?;
    Ok(())
}

pub(crate) fn run(a: TrajectoryArgs) -> anyhow::Result<()> {
    let inputs: [&Path; 3] = [&a.cloud, &a.grasps, a.config.as_deref().unwrap_or(Path::new(""))];
    check_writable(&a.out, a.force, &inputs)?;
    if let Some(m) = &a.mcap {
        check_writable(m, a.force, &inputs)?;
    }
    if a.threads == Some(0) || a.top == Some(0) {
        return Err(input_error("--threads and --top must be at least 1"));
    }
    let settings = read_settings(a.config.as_deref())?;
    let hand = a.hand.load()?;
    let grasps = read_grasps(&a.grasps, &hand, a.all, a.top)?;
    let (cloud, notes) = load(&a.cloud, "cloud")?;
    notes.iter().for_each(|n| eprintln!("{n}"));
    let object = a.cloud.display().to_string();
    let ground = ground_under(&cloud, a.no_ground);
    let opt = TrajectoryOptimizer::new(&hand, &cloud, None, ground, &settings)
        .map_err(|e| input_error(format!("{object}: {e}")))?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let configs: Vec<HandConfig> = grasps.iter().map(|(_, c)| c.clone()).collect();
    let results = pool.install(|| opt.plan_all(&configs));
    let gname = a.grasps.display().to_string();
    let mut trajectories = Vec::with_capacity(results.len());
    for ((index, _), r) in grasps.iter().zip(results) {
        let t = r.map_err(|e| grasp_error(e).context(format!("{gname}: grasp {index}")))?;
        trajectories.push((*index, t));
    }
    let file = TrajectoryFile {
        hand: hand.name().to_string(),
        object: object.clone(),
        grasps: gname.clone(),
        settings,
        ground,
        trajectories,
    };
    std::fs::write(&a.out, file.to_json())
        .map_err(|e| input_error(format!("{}: cannot write: {e}", a.out.display())))?;
    if let Some(m) = &a.mcap {
        write_mcap(m, &hand, cloud.points(), &file.trajectories)?;
    }
    let ts = &file.trajectories;
    let n = ts.len().max(1) as f64;
    let free = ts.iter().filter(|(_, t)| t.collision_free).count();
    let naive = ts.iter().filter(|(_, t)| t.naive_collision_free).count();
    let ms = ts.iter().map(|(_, t)| t.seconds).sum::<f64>() * 1e3 / n;
    let iters = ts.iter().map(|(_, t)| t.iterations).sum::<usize>() as f64 / n;
    if free == 0 {
        return Err(anyhow::Error::new(NothingValid(format!(
            "{object}: no collision-free trajectory to the {} grasp(s) of {gname}; wrote them to {}",
            ts.len(),
            a.out.display()
        ))));
    }
    eprintln!(
        "{free} of {} trajectories collision-free (naive finger closing: {naive}); mean {ms:.1} ms, {iters:.1} GTO \
         steps; wrote {}",
        ts.len(),
        a.out.display()
    );
    Ok(())
}
