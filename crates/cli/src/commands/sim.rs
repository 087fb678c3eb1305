//! `dexplan sim bin`: drop objects into a bin, let them settle in the physics
//! simulator and take an unsegmented depth-camera cloud of the clutter
//! (thesis ch. 2, Fig. 2.8), with optional per-point labels, final poses and
//! an MCAP log of the settling run.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Subcommand};
use dexplan_geometry::camera::{DepthNoise, Intrinsics};
use dexplan_geometry::io;
use dexplan_sim::bin_scene::{BinObject, bin_object_from_mesh, bin_scene_observed, default_object_specs};
use dexplan_sim::record::{Cube, FrameTransform, LogLevel, McapRecorder, Rgba, SceneEntity, Triangles};
use dexplan_sim::{BinScene, BinSceneSettings, Decomposition, DropMode, SceneLabel};
use nalgebra::{Isometry3, Vector3};
use serde_json::{Value, json};

use super::common::{OutputFile, parse_point3};
use super::verify::{load_object, sim_error};
use crate::failure::input_error;
use crate::output::{check_writable, print_json};
use crate::progress::Progress;

/// Simulated scenes.
#[derive(Debug, Args)]
pub(crate) struct SimArgs {
    #[command(subcommand)]
    command: SimCommand,
}

#[derive(Debug, Subcommand)]
enum SimCommand {
    /// Drop objects into a bin, simulate until they rest, and write the depth-camera cloud of the clutter.
    Bin(BinArgs),
}

/// `dexplan sim bin` arguments.
#[derive(Debug, Args)]
pub(crate) struct BinArgs {
    /// Object meshes (OBJ, STL, PLY) or clouds, comma-separated, used in turn; default: a procedural
    /// set of nine 3-12 cm objects (box, cylinder, mug, sphere, L-bracket, ellipsoid, U-block, capsule, cross).
    #[arg(long, value_delimiter = ',')]
    objects: Vec<PathBuf>,
    /// Number of objects to drop.
    #[arg(long, default_value_t = 8)]
    n: usize,
    /// Random seed (spawn poses and depth noise).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    out: OutputFile,
    /// Also write per-point labels (0 ground, 1 bin, 2 + i object i) as JSON.
    #[arg(long, value_name = "JSON")]
    labels: Option<PathBuf>,
    /// Also write the final object poses, the bin and the camera as JSON.
    #[arg(long, value_name = "JSON")]
    poses: Option<PathBuf>,
    /// Also record the settling run (objects, bin, final cloud) as MCAP (Foxglove schemas).
    #[arg(long, value_name = "MCAP")]
    mcap: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Inner bin size length,width,wall-height (m).
    #[arg(long, default_value = "0.36,0.28,0.12", value_name = "L,W,H")]
    bin: String,
    /// Seconds between drops (0 = all objects at once, at non-overlapping poses).
    #[arg(long, default_value_t = 0.0)]
    drop_interval: f64,
    /// Simulated-time cap for settling (s).
    #[arg(long, default_value_t = 10.0)]
    max_time: f64,
    /// Object density (kg/m^3).
    #[arg(long, default_value_t = 500.0)]
    density: f64,
    /// Camera position x,y,z (m); default: 0.5 m from the target, 60 degrees up, on the bin's -x side.
    #[arg(long)]
    eye: Option<String>,
    /// Point looked at x,y,z (m); default: the bin centre, a quarter of the wall height up.
    #[arg(long)]
    target: Option<String>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 640)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 480)]
    height: u32,
    /// Horizontal field of view in degrees.
    #[arg(long, default_value_t = 58.0)]
    hfov: f64,
    /// Depth noise sigma = A + B z^2 (m), given as A,B; 0,0 for none.
    #[arg(long, default_value = "0.0005,0.001", value_name = "A,B")]
    noise: String,
}

/// A recorded instant of the settling run: time and the poses of the objects spawned so far.
type Frame = (f64, Vec<Isometry3<f64>>);

/// Steps between recorded frames of the settling run (10 ms at 1 ms steps).
const RECORD_EVERY: u64 = 10;

pub(crate) fn run(a: SimArgs) -> anyhow::Result<()> {
    match a.command {
        SimCommand::Bin(b) => run_bin(b),
    }
}

/// Checks every output (no overwrite without --force, not an input, no two outputs the same file).
fn check_outputs(a: &BinArgs) -> anyhow::Result<()> {
    let mut taken: Vec<&Path> = a.objects.iter().map(PathBuf::as_path).collect();
    let outputs = [
        ("--out", Some(&a.out.out)),
        ("--labels", a.labels.as_ref()),
        ("--poses", a.poses.as_ref()),
        ("--mcap", a.mcap.as_ref()),
    ];
    let given: Vec<(&str, &PathBuf)> = outputs.iter().filter_map(|(n, p)| p.map(|p| (*n, p))).collect();
    for (i, (name, out)) in given.iter().enumerate() {
        if let Some((other, _)) = given[..i].iter().find(|(_, p)| p == out) {
            return Err(input_error(format!("{}: {other} and {name} name the same file", out.display())));
        }
        check_writable(out, a.out.force, &taken)?;
        taken.push(out);
    }
    io::CloudFormat::from_path(&a.out.out)?;
    Ok(())
}

fn parse_pair(text: &str, what: &str) -> anyhow::Result<(f64, f64)> {
    let p = parse_point3(&format!("{text},0"), what)
        .map_err(|_| input_error(format!("{what}: expected A,B numbers, got {text:?}")))?;
    Ok((p.x, p.y))
}

/// The scene settings from the arguments (objects loaded, camera built).
fn settings(a: &BinArgs) -> anyhow::Result<(BinSceneSettings, Vec<Option<dexplan_geometry::Mesh>>)> {
    if a.n == 0 {
        return Err(input_error("--n must be at least 1"));
    }
    let mut s = BinSceneSettings { count: a.n, density: a.density, ..Default::default() };
    s.bin.inner = parse_point3(&a.bin, "--bin")?.coords;
    s.settle.max_time = a.max_time;
    s.drop = if a.drop_interval == 0.0 {
        DropMode::Together
    } else {
        DropMode::Sequential { interval: a.drop_interval }
    };
    s.camera.intrinsics = Intrinsics::from_hfov(a.width, a.height, a.hfov.to_radians())
        .map_err(|e| input_error(format!("--width/--height/--hfov: {e}")))?;
    s.camera.eye = a.eye.as_deref().map(|e| parse_point3(e, "--eye")).transpose()?;
    s.camera.target = a.target.as_deref().map(|t| parse_point3(t, "--target")).transpose()?;
    let (sigma_base, sigma_quadratic) = parse_pair(&a.noise, "--noise")?;
    s.camera.noise = DepthNoise { sigma_base, sigma_quadratic };
    let mut meshes = Vec::new();
    if a.objects.is_empty() {
        for (name, spec) in default_object_specs() {
            let mesh = spec.mesh()?;
            s.objects.push(bin_object_from_mesh(&name, &mesh).map_err(|e| sim_error(&name, e))?);
            meshes.push(Some(mesh));
        }
    } else {
        for path in &a.objects {
            let shape = load_object(path, Decomposition::Auto { resolution: 32 })?;
            let name = path.file_stem().map_or("object".into(), |n| n.to_string_lossy().into_owned());
            s.objects.push(BinObject { name, shape });
            meshes.push(io::read_mesh(path).ok().filter(|m| !m.is_empty()));
        }
    }
    Ok((s, meshes))
}

fn run_bin(a: BinArgs) -> anyhow::Result<()> {
    check_outputs(&a)?;
    let (settings, meshes) = settings(&a)?;
    let progress = Progress::spinner("settling");
    let start = Instant::now();
    let mut recording: Vec<Frame> = Vec::new();
    let every = if a.mcap.is_some() { RECORD_EVERY } else { 0 };
    let scene = bin_scene_observed(&settings, a.seed, every, &mut |s| {
        recording.push((s.time, s.object_poses.to_vec()));
    })
    .map_err(|e| sim_error("sim bin", e))?;
    let wall = start.elapsed().as_secs_f64();
    progress.finish();
    if scene.cloud.is_empty() {
        return Err(input_error("sim bin: the camera sees nothing; check --eye/--target"));
    }
    let inputs: Vec<&Path> = a.objects.iter().map(PathBuf::as_path).collect();
    a.out.write_cloud_by_extension(&scene.cloud, &inputs)?;
    if let Some(p) = &a.labels {
        write_json(p, &labels_json(&scene, &a.out.out))?;
    }
    if let Some(p) = &a.poses {
        write_json(p, &poses_json(&scene, &settings, a.seed))?;
    }
    if let Some(p) = &a.mcap {
        write_mcap(p, &scene, &settings, &meshes, &recording)?;
    }
    let summary = summary_json(&scene, wall, &a);
    if a.json {
        print_json(&summary)?;
    }
    eprintln!("{}", summary_text(&scene, wall, &a.out.out));
    Ok(())
}

fn write_json(path: &Path, value: &Value) -> anyhow::Result<()> {
    std::fs::write(path, serde_json::to_string(value)? + "\n")
        .map_err(|e| input_error(format!("{}: cannot write: {e}", path.display())))
}

/// Point counts by label: ground, bin, objects.
fn label_counts(scene: &BinScene) -> (usize, usize, usize) {
    let count = |f: fn(&SceneLabel) -> bool| scene.labels.iter().filter(|l| f(l)).count();
    (
        count(|l| *l == SceneLabel::Ground),
        count(|l| *l == SceneLabel::Bin),
        count(|l| matches!(l, SceneLabel::Object(_))),
    )
}

fn summary_json(scene: &BinScene, wall: f64, a: &BinArgs) -> Value {
    let (ground, bin, objects) = label_counts(scene);
    json!({
        "schema": "dexplan.sim-bin/1",
        "cloud": a.out.out.display().to_string(),
        "seed": a.seed,
        "objects": scene.objects.len(),
        "in_bin": scene.objects.len() - scene.escaped(),
        "escaped": scene.objects.iter().filter(|o| !o.in_bin).map(|o| o.name.clone()).collect::<Vec<_>>(),
        "settled": scene.settled,
        "simulated_s": scene.time,
        "wall_s": wall,
        "points": scene.cloud.len(),
        "points_by_label": {"ground": ground, "bin": bin, "objects": objects},
    })
}

fn summary_text(scene: &BinScene, wall: f64, out: &Path) -> String {
    let (ground, bin, objects) = label_counts(scene);
    let n = scene.objects.len();
    let state = if scene.settled {
        format!("settled after {:.2} s simulated", scene.time)
    } else {
        format!("NOT settled within the {:.2} s cap (objects still moving)", scene.time)
    };
    let mut text = format!(
        "{} of {n} objects in the bin, {} escaped; {state} ({wall:.2} s wall)\n\
         cloud: {} points (objects {objects}, bin {bin}, ground {ground}) -> {}",
        n - scene.escaped(),
        scene.escaped(),
        scene.cloud.len(),
        out.display()
    );
    if !scene.settled {
        for o in &scene.objects {
            text += &format!("\nmoving: {} at {:.4} m/s, {:.3} rad/s", o.name, o.speed.0, o.speed.1);
        }
    }
    for o in scene.objects.iter().filter(|o| !o.in_bin) {
        let t = o.pose.translation.vector;
        text += &format!("\nescaped: {} at ({:.3}, {:.3}, {:.3}) m", o.name, t.x, t.y, t.z);
    }
    text
}

fn labels_json(scene: &BinScene, cloud: &Path) -> Value {
    json!({
        "schema": "dexplan.bin-labels/1",
        "cloud": cloud.display().to_string(),
        "legend": {"0": "ground", "1": "bin", "2+i": "objects[i]"},
        "objects": scene.objects.iter().map(|o| o.name.clone()).collect::<Vec<_>>(),
        "labels": scene.labels.iter().map(|l| l.code()).collect::<Vec<_>>(),
    })
}

fn pose_json(pose: &Isometry3<f64>) -> Value {
    let t = pose.translation.vector;
    let q = pose.rotation.coords;
    json!({"position": [t.x, t.y, t.z], "quaternion_xyzw": [q.x, q.y, q.z, q.w]})
}

fn poses_json(scene: &BinScene, s: &BinSceneSettings, seed: u64) -> Value {
    let k = scene.camera.intrinsics();
    json!({
        "schema": "dexplan.bin-scene/1",
        "seed": seed,
        "settled": scene.settled,
        "simulated_s": scene.time,
        "bin": {"inner": [s.bin.inner.x, s.bin.inner.y, s.bin.inner.z], "wall": s.bin.wall, "floor_top_z": 0.0},
        "camera": {
            "world_from_camera": pose_json(scene.camera.world_from_camera()),
            "intrinsics": {"width": k.width, "height": k.height, "fx": k.fx, "fy": k.fy, "cx": k.cx, "cy": k.cy},
        },
        "kinds": scene.kinds,
        "objects": scene.objects.iter().map(|o| json!({
            "name": o.name,
            "kind": scene.kinds[o.kind],
            "world_from_object": pose_json(&o.pose),
            "in_bin": o.in_bin,
            "spawn_time_s": o.spawn_time,
        })).collect::<Vec<_>>(),
    })
}

/// The bin as five boxes (world frame), like `World::add_bin`.
fn bin_entity(s: &BinSceneSettings) -> SceneEntity {
    let (i, w) = (s.bin.inner, s.bin.wall);
    let color = Rgba::new(0.45, 0.5, 0.6, 0.6);
    let boxes = [
        (Vector3::new(0.0, 0.0, -w / 2.0), Vector3::new(i.x + 2.0 * w, i.y + 2.0 * w, w)),
        (Vector3::new((i.x + w) / 2.0, 0.0, i.z / 2.0), Vector3::new(w, i.y + 2.0 * w, i.z)),
        (Vector3::new(-(i.x + w) / 2.0, 0.0, i.z / 2.0), Vector3::new(w, i.y + 2.0 * w, i.z)),
        (Vector3::new(0.0, (i.y + w) / 2.0, i.z / 2.0), Vector3::new(i.x, w, i.z)),
        (Vector3::new(0.0, -(i.y + w) / 2.0, i.z / 2.0), Vector3::new(i.x, w, i.z)),
    ];
    boxes.iter().fold(SceneEntity::new("bin", "world"), |e, (c, size)| {
        e.with_cube(Cube { pose: Isometry3::translation(c.x, c.y, c.z), size: *size, color })
    })
}

/// `/tf` per recorded frame, `/scene` with the bin and each object (its mesh, or its bounding box), the
/// final cloud on `/cloud`.
fn write_mcap(
    path: &Path,
    scene: &BinScene,
    s: &BinSceneSettings,
    meshes: &[Option<dexplan_geometry::Mesh>],
    run: &[Frame],
) -> anyhow::Result<()> {
    let fail = |e: dexplan_sim::record::RecordError| input_error(format!("{}: {e}", path.display()));
    let mut rec = McapRecorder::create(path).map_err(fail)?;
    rec.log(0.0, LogLevel::Info, "sim", &format!("bin scene, {} objects", scene.objects.len()))
        .map_err(fail)?;
    let mut entities = vec![bin_entity(s)];
    for o in &scene.objects {
        let color = Rgba::rgb(0.9, 0.55, 0.2);
        let e = SceneEntity::new(o.name.clone(), o.name.clone());
        entities.push(match &meshes[o.kind] {
            Some(m) => {
                let tris: Vec<[usize; 3]> = m.triangles().iter().map(|t| t.map(|i| i as usize)).collect();
                e.with_triangles(Triangles::from_mesh(m.vertices(), &tris, color))
            }
            None => {
                let (lo, hi) = s.objects[o.kind].shape.local_bounds();
                let c = nalgebra::center(&lo, &hi);
                e.with_cube(Cube { pose: Isometry3::translation(c.x, c.y, c.z), size: hi - lo, color })
            }
        });
    }
    rec.scene_update(0.0, "/scene", &entities).map_err(fail)?;
    let mut transforms = Vec::new();
    for (time, poses) in run {
        // Objects spawned later get transforms once they exist (poses are in spawn order).
        transforms.clear();
        transforms
            .extend(scene.objects.iter().zip(poses).map(|(o, p)| FrameTransform::new("world", &o.name, *p)));
        if !transforms.is_empty() {
            rec.frame_transforms(*time, &transforms).map_err(fail)?;
        }
    }
    let final_poses: Vec<FrameTransform> =
        scene.objects.iter().map(|o| FrameTransform::new("world", &o.name, o.pose)).collect();
    rec.frame_transforms(scene.time, &final_poses).map_err(fail)?;
    rec.point_cloud(scene.time, "/cloud", "world", scene.cloud.points(), None).map_err(fail)?;
    rec.finish().map_err(fail)?;
    Ok(())
}
