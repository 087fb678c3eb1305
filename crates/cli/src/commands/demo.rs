//! `dexplan demo`: the main job on an embedded default object, no arguments needed.
//!
//! It runs the pipeline of docs/architecture.md: a procedural cylinder on a table, a simulated
//! depth scan, table removal by RANSAC, object clustering by DBSCAN, normal
//! estimation, downsampling, the k-means sampling centres of thesis ch. 2
//! (Alg. 3), ISF grasp planning with the `parallel-curved` gripper (the table
//! counts for collisions), and the physical verification of the best grasps
//! by the lift test of `dexplan-sim` (the true cylinder on the table).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use dexplan_geometry::camera::{DepthCamera, DepthNoise, Intrinsics, look_at};
use dexplan_geometry::cluster::{KMeansSettings, dbscan, kmeans};
use dexplan_geometry::io;
use dexplan_geometry::process::{
    NormalOrientation, RansacSettings, estimate_normals, segment_plane, voxel_downsample,
};
use dexplan_geometry::robot::HandModel;
use dexplan_geometry::shapes::{BoxParams, ShapeSpec};
use dexplan_geometry::{Mesh, PointCloud};
use dexplan_grasp::Planner;
use dexplan_grasp::isf::IsfSettings;
use dexplan_grasp::ranking::{RankingSettings, rank_grasps};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::failure::input_error;

/// Run the pipeline on an embedded default scene: a cylinder on a table seen by a depth camera.
#[derive(Debug, Args)]
pub(crate) struct DemoArgs {
    /// Write the scene mesh, scanned cloud, segmented object and depth images into this folder
    /// (created if missing; existing files are not overwritten without --force).
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// Overwrite files in --out-dir.
    #[arg(long)]
    force: bool,
    /// Random seed (depth noise, RANSAC, k-means).
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// Voxel size of the object cloud (m).
const VOXEL: f64 = 0.003;
/// Number of k-means sampling centres (thesis ch. 2: K = 6).
const SAMPLING_CENTRES: usize = 6;
/// The embedded default object: a marker-sized cylinder, 2 cm across and 8 cm
/// tall, that the 1-3 cm gripper can hold.
fn demo_object() -> anyhow::Result<Mesh> {
    let params = [("radius".to_string(), 0.01), ("height".to_string(), 0.08)];
    Ok(ShapeSpec::from_name_and_params("cylinder", &params)?.mesh()?)
}
/// The gripper of the demo (thesis ch. 2: parallel jaws with curved fingertips, 1-3 cm).
const DEMO_HAND: &str = "parallel-curved";
/// How many of the best grasps are printed.
const BEST_SHOWN: usize = 5;

struct Stage {
    name: &'static str,
    millis: f64,
    detail: String,
}

pub(crate) fn run(a: DemoArgs) -> anyhow::Result<()> {
    let mut stages = Vec::new();
    let mut timed = |name: &'static str, start: Instant, detail: String| {
        stages.push(Stage { name, millis: start.elapsed().as_secs_f64() * 1e3, detail });
    };

    let t = Instant::now();
    let (object, scene) = default_scene()?;
    timed("scene", t, format!("cylinder ({} triangles) on a table", object.num_triangles()));

    let t = Instant::now();
    let eye = Point3::new(0.35, 0.0, 0.30);
    let camera = DepthCamera::new(
        Intrinsics::from_hfov(320, 240, 60f64.to_radians())?,
        look_at(eye, Point3::new(0.0, 0.0, 0.05), Vector3::z())?,
    )?;
    let noise = DepthNoise { sigma_base: 0.0005, sigma_quadratic: 0.001 };
    let image = camera.render_noisy(&scene, &noise, a.seed)?;
    let scan = image.to_cloud(camera.intrinsics(), camera.world_from_camera())?.without_normals();
    timed("depth scan", t, format!("{} points from a 320x240 camera", scan.len()));

    let t = Instant::now();
    let settings = RansacSettings { distance_threshold: 0.004, seed: a.seed, ..RansacSettings::default() };
    let seg = segment_plane(&scan, &settings)?;
    let n = seg.plane.normal;
    timed(
        "table removal",
        t,
        format!("plane normal ({:.3}, {:.3}, {:.3}), {} table points", n.x, n.y, n.z, seg.inliers.len()),
    );

    let t = Instant::now();
    let clusters = dbscan(&seg.rest, 0.01, 10)?;
    let largest = (0..clusters.num_clusters)
        .map(|c| clusters.members(c))
        .max_by_key(|m| m.len())
        .ok_or_else(|| input_error("demo: no object found above the table"))?;
    let object_cloud = seg.rest.select(&largest)?;
    timed(
        "object clustering",
        t,
        format!("{} clusters; object has {} points", clusters.num_clusters, largest.len()),
    );

    let t = Instant::now();
    let with_normals = estimate_normals(&object_cloud, 15, NormalOrientation::TowardViewpoint(eye))?;
    let object_cloud = voxel_downsample(&with_normals, VOXEL)?;
    timed("normals + downsampling", t, format!("{} points at {} mm voxels", object_cloud.len(), VOXEL * 1e3));

    let t = Instant::now();
    let km = kmeans(&object_cloud, SAMPLING_CENTRES, &KMeansSettings { seed: a.seed, ..Default::default() })?;
    timed("sampling centres", t, format!("k-means K = {SAMPLING_CENTRES}, inertia {:.2e} m^2", km.inertia));

    let t = Instant::now();
    let hand = HandModel::builtin(DEMO_HAND)?;
    let settings = IsfSettings { seed: a.seed, ..IsfSettings::default() };
    let planner = Planner::new(&hand, &object_cloud, Some(&seg.plane_cloud), &settings)?;
    let mut plan = planner.plan()?;
    timed(
        "ISF grasp planning",
        t,
        format!(
            "{DEMO_HAND}: {} of {} samples valid (collision-free, both fingers touching)",
            plan.stats.collision_free, plan.stats.samples
        ),
    );
    let t = Instant::now();
    // As `dexplan plan` orders them: by whether they hold (world z is up in the scan).
    rank_grasps(&mut plan.grasps, &object_cloud, &RankingSettings::default())?;
    timed(
        "physical ranking",
        t,
        "weight carried per unit grip force about the centre of mass, + epsilon".into(),
    );

    println!("dexplan demo: a cylinder on a table, scanned, segmented and grasped (seed {})", a.seed);
    for s in &stages {
        println!("  {:<24} {:>8.2} ms  {}", s.name, s.millis, s.detail);
    }
    let total: f64 = stages.iter().map(|s| s.millis).sum();
    println!("  {:<24} {:>8.2} ms", "total", total);
    for (i, c) in km.centres.iter().enumerate() {
        println!("  centre {i}: ({:.4}, {:.4}, {:.4}) m", c.x, c.y, c.z);
    }
    println!("best grasps by the physical ranking (palm position, jaw width, fitting error, score):");
    for g in plan.grasps.iter().filter(|g| g.is_valid()).take(BEST_SHOWN) {
        let p = g.config.palm.translation.vector;
        println!(
            "  ({:.4}, {:.4}, {:.4}) m  width {:.1} mm  error {:.2} mm  score {:.2}",
            p.x,
            p.y,
            p.z,
            g.width * 1e3,
            g.fitting_error * 1e3,
            g.ranking.map_or(0.0, |r| r.score)
        );
    }
    if plan.stats.collision_free == 0 {
        println!("  none: no sample reached a collision-free grasp with both fingers on the object");
    }
    let t = Instant::now();
    let best_index: Vec<usize> =
        (0..plan.grasps.len()).filter(|&i| plan.grasps[i].is_valid()).take(BEST_SHOWN).collect();
    let best: Vec<_> = best_index.iter().map(|&i| plan.grasps[i].config.clone()).collect();
    let mut lifts = vec![None; plan.grasps.len()];
    if !best.is_empty() {
        let shape = dexplan_sim::ObjectShape::from_mesh(
            &object,
            dexplan_sim::Decomposition::ConvexHull,
            "demo cylinder",
        )
        .map_err(|e| super::verify::sim_error("demo object", e))?;
        let lift_object =
            dexplan_sim::LiftObject { name: "cylinder".into(), shape, pose: Isometry3::identity() };
        let lift = dexplan_sim::LiftSettings { support: dexplan_sim::Support::Table, ..Default::default() };
        let reports = super::verify::verify_all(&hand, &best, &lift_object, &lift)?;
        for (&i, r) in best_index.iter().zip(&reports) {
            lifts[i] = Some(lift_summary(r));
        }
        let held = reports.iter().filter(|r| r.outcome == dexplan_sim::LiftOutcome::Held).count();
        println!(
            "physical verification (lift 10 cm, hold 2 s): held {held}/{} ({:.0}%) in {:.2} s",
            reports.len(),
            100.0 * held as f64 / reports.len() as f64,
            t.elapsed().as_secs_f64()
        );
    }
    match &a.out_dir {
        Some(dir) => {
            let pictures = Pictures { planner: &planner, hand: &hand, object: &object_cloud, lifts: &lifts };
            std::fs::create_dir_all(dir)
                .with_context(|| format!("{}: cannot create folder", dir.display()))?;
            for f in PICTURES {
                crate::output::check_writable(&dir.join(f), a.force, &[])?;
            }
            write_outputs(dir, a.force, &scene, &scan, &object_cloud, &image)?;
            pictures.write(dir, &seg.plane_cloud, &plan.grasps)?;
            let grasps = dexplan_grasp::GraspFile {
                hand: DEMO_HAND.to_string(),
                object: "embedded cylinder scan".to_string(),
                settings,
                grasps: plan.grasps,
            };
            let path = dir.join("grasps.json");
            crate::output::check_writable(&path, a.force, &[])?;
            std::fs::write(&path, grasps.to_json()).with_context(|| path.display().to_string())?;
            println!(
                "  outputs written to {}: open {} in a browser (3-D view), best.png, isf.mcap in Foxglove",
                dir.display(),
                dir.join("view.html").display()
            );
        }
        None => println!(
            "to look at the result: dexplan demo --out-dir demo-out   (writes view.html, an interactive 3-D \
             page; best.png, the best grasps; isf.mcap, the ISF iterations for Foxglove; and the clouds)"
        ),
    }
    Ok(())
}

/// The lift outcome as the 3-D page shows it.
fn lift_summary(r: &dexplan_sim::LiftReport) -> dexplan_grasp::view::LiftSummary {
    let outcome = match r.outcome {
        dexplan_sim::LiftOutcome::Held => "held",
        dexplan_sim::LiftOutcome::Slipped => "slipped",
        dexplan_sim::LiftOutcome::Dropped => "dropped",
    };
    dexplan_grasp::view::LiftSummary {
        outcome: outcome.to_string(),
        slip_distance: r.slip_distance,
        object_rise: r.object_rise,
        peak_contact_force: r.peak_contact_force,
    }
}

/// The picture files of `--out-dir`.
const PICTURES: [&str; 3] = ["view.html", "best.png", "isf.mcap"];

/// The pictures of `--out-dir`: the 3-D page, the PNG of the best grasps and the ISF log.
struct Pictures<'a> {
    planner: &'a Planner,
    hand: &'a HandModel,
    object: &'a PointCloud,
    lifts: &'a [Option<dexplan_grasp::view::LiftSummary>],
}

impl Pictures<'_> {
    /// Writes [`PICTURES`] into `dir` (checked by the caller).
    fn write(&self, dir: &Path, table: &PointCloud, grasps: &[dexplan_grasp::Grasp]) -> anyhow::Result<()> {
        let files = PICTURES.map(|f| dir.join(f));
        let input = dexplan_grasp::view::ViewInput {
            title: "dexplan demo: a cylinder on a table",
            hand: self.hand,
            cloud: self.object,
            scene: Some(table),
            grasps,
            lifts: self.lifts,
        };
        super::view::write_page(&files[0], &input, &Default::default())?;
        let top: Vec<&dexplan_grasp::Grasp> = grasps.iter().filter(|g| g.is_valid()).take(4).collect();
        if !top.is_empty() {
            super::plan_output::render(&files[1], self.hand, self.object, Some(table), &top)?;
            super::plan_output::mcap(&files[2], self.planner, self.hand, self.object, Some(table), &top)?;
        }
        Ok(())
    }
}

/// The default object (standing on z = 0, centred at the origin) and the
/// scene: that object on a 40 x 40 cm table whose top is at z = 0.
fn default_scene() -> anyhow::Result<(Mesh, Mesh)> {
    let object = demo_object()?;
    let b = object.aabb().context("default object has vertices")?;
    let c = b.center();
    let object = object.transformed(&Isometry3::translation(-c.x, -c.y, -b.min.z));
    let table = ShapeSpec::Box(BoxParams { x: 0.4, y: 0.4, z: 0.02 }).mesh()?;
    let tb = table.aabb().context("table has vertices")?;
    let table = table.transformed(&Isometry3::translation(0.0, 0.0, -tb.max.z));
    let scene = object.merged(&table)?;
    Ok((object, scene))
}

fn write_outputs(
    dir: &std::path::Path,
    force: bool,
    scene: &Mesh,
    scan: &PointCloud,
    object: &PointCloud,
    image: &dexplan_geometry::camera::DepthImage,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create folder", dir.display()))?;
    let files = ["scene.ply", "scan.ply", "object.ply", "depth.png", "depth-jet.png"].map(|f| dir.join(f));
    for f in &files {
        crate::output::check_writable(f, force, &[])?;
    }
    io::write_mesh(&files[0], scene)?;
    io::write_cloud(&files[1], scan)?;
    io::write_cloud(&files[2], object)?;
    image.write_png16(&files[3], 1000.0)?;
    image.write_png_jet(&files[4])?;
    Ok(())
}
