//! The visual outputs of `dexplan plan`: `--render` (a PNG grid, one panel per
//! top grasp: the posed hand surface over the object cloud, contact points,
//! approach arrow) and `--mcap` (a Foxglove log of the ISF iterations of the
//! top samples, thesis ch. 2 Alg. 2 / Fig. 2.5: per iteration the palm frame,
//! the posed hand surface, the fitted contact-surface points and the fitting
//! error).
//!
//! Each planned grasp records its sample index; [`trace_top_samples`] replays
//! those samples with `Planner::trace_sample` and accepts a trace only if it
//! ends at the planned configuration bit for bit. When that check fails the
//! log holds the final grasps only and says so.

use std::path::Path;

use anyhow::Context;
use dexplan_geometry::PointCloud;
use dexplan_geometry::render::{DEFAULT_DIRECTION, RgbImage, Scene, View};
use dexplan_geometry::robot::{
    HandConfig, HandModel, HandSurface, PosedSurface, SampleCount, SurfaceOptions,
};
use dexplan_grasp::isf::{IsfTrace, IsfWorkspace};
use dexplan_grasp::{Grasp, Planner};
use dexplan_sim::record::{Arrow, FrameTransform, LogLevel, McapRecorder, Rgba, SceneEntity, Sphere, Text};
use nalgebra::Point3;

use crate::failure::input_error;
use crate::progress::Progress;

/// Panel side in pixels.
const PANEL: u32 = 480;
/// Columns of the render grid.
const COLUMNS: usize = 2;
/// Hand surface points drawn per grasp panel.
const RENDER_HAND_POINTS: usize = 4000;
/// Hand surface points logged per ISF iteration (keeps the log small).
const LOG_HAND_POINTS: usize = 600;
/// How far beyond the object's bounding sphere the framed part of the hand reaches (m).
const FRAME_MARGIN: f64 = 0.03;
/// Seconds between logged ISF iterations.
const STEP_SECONDS: f64 = 0.1;

const OBJECT_RGB: [u8; 3] = [70, 130, 200];
const SCENE_RGB: [u8; 3] = [175, 175, 175];
const HAND_RGB: [u8; 3] = [240, 150, 40];
const CONTACT_RGB: [u8; 3] = [210, 20, 20];
const ARROW_RGB: [u8; 3] = [20, 20, 20];

/// The hand surface sampled for display, with reusable posing buffers.
struct PosedHand<'h> {
    hand: &'h HandModel,
    surface: HandSurface,
    posed: PosedSurface,
}

impl<'h> PosedHand<'h> {
    fn new(hand: &'h HandModel, points: usize) -> anyhow::Result<Self> {
        let options = SurfaceOptions { count: SampleCount::Total(points), ..Default::default() };
        let surface = HandSurface::sample(hand, &options).context("sampling the hand surface")?;
        let posed = surface.posed_buffers(hand);
        Ok(Self { hand, surface, posed })
    }

    fn pose(&mut self, config: &HandConfig) -> anyhow::Result<&[Point3<f64>]> {
        self.surface.transform_into(self.hand, config, &mut self.posed).context("posing the hand surface")?;
        Ok(&self.posed.points)
    }

    /// Approach arrow: 4 cm along the approach axis, ending at `tip`.
    fn approach(&self, config: &HandConfig, tip: Point3<f64>) -> (Point3<f64>, Point3<f64>) {
        let dir = config.palm.rotation * self.hand.approach_axis().into_inner();
        (tip - 0.04 * dir, tip)
    }
}

fn contact_points(g: &Grasp) -> Vec<Point3<f64>> {
    g.contacts.iter().flat_map(|c| c.points.iter().map(|p| Point3::new(p[0], p[1], p[2]))).collect()
}

fn centroid(points: &[Point3<f64>]) -> Option<Point3<f64>> {
    (!points.is_empty()).then(|| {
        Point3::from(
            points.iter().fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64,
        )
    })
}

/// Writes the PNG grid of the `grasps` (best first) to `out`.
pub(crate) fn render(
    out: &Path,
    hand: &HandModel,
    cloud: &PointCloud,
    scene: Option<&PointCloud>,
    grasps: &[&Grasp],
) -> anyhow::Result<()> {
    let mut posed = PosedHand::new(hand, RENDER_HAND_POINTS)?;
    let centre = centroid(cloud.points()).unwrap_or_else(Point3::origin);
    let reach = cloud.points().iter().map(|p| (p - centre).norm()).fold(0.0, f64::max) + FRAME_MARGIN;
    let mut panels = Vec::with_capacity(grasps.len());
    for g in grasps {
        let hand_points = posed.pose(&g.config)?.to_vec();
        let contacts = contact_points(g);
        let tip = centroid(&contacts).unwrap_or(Point3::from(g.config.palm.translation.vector));
        let (tail, tip) = posed.approach(&g.config, tip);
        // Frame the object and the part of the hand near it (the fingers); the
        // rest of the hand and the scene (e.g. a table) may extend beyond.
        let near = hand_points.iter().filter(|p| (*p - centre).norm() < reach);
        let framed: Vec<Point3<f64>> = cloud.points().iter().chain(near).copied().collect();
        let view = View::framing(&framed, PANEL, PANEL, &DEFAULT_DIRECTION)?;
        let mut s = Scene::new();
        if let Some(sc) = scene {
            s = s.with_cloud(sc, SCENE_RGB, 1.5);
        }
        s = s
            .with_cloud(cloud, OBJECT_RGB, 2.0)
            .with_points(&hand_points, HAND_RGB, 1.5)
            .with_points_on_top(&contacts, CONTACT_RGB, 2.5)
            .with_arrow(tail, tip, ARROW_RGB, 2.0);
        panels.push(s.render(&view)?);
    }
    let grid = RgbImage::grid(&panels, COLUMNS, 4, [255, 255, 255])?;
    grid.write_png(out).map_err(|e| input_error(e.to_string()))
}

/// The ISF traces of the `wanted` planned grasps (same order), replayed by
/// [`Planner::trace_sample`] from the sample index each grasp records, or
/// `None` if a grasp has no index or its replay does not reproduce it exactly.
fn trace_top_samples(planner: &Planner, wanted: &[&Grasp]) -> anyhow::Result<Option<Vec<IsfTrace>>> {
    let progress = Progress::new(wanted.len() as u64, "tracing ISF samples");
    let mut traces = Vec::with_capacity(wanted.len());
    for g in wanted {
        let Some(sample) = g.sample else { return Ok(None) };
        let trace = planner.trace_sample(sample)?;
        if trace.fit.as_ref().map(|f| &f.config) != Some(&g.config) {
            return Ok(None);
        }
        traces.push(trace);
        progress.inc(1);
    }
    progress.finish();
    Ok(Some(traces))
}

fn to_rgba(c: [u8; 3]) -> Rgba {
    Rgba::rgb(f64::from(c[0]) / 255.0, f64::from(c[1]) / 255.0, f64::from(c[2]) / 255.0)
}

/// Logs one hand state: palm frame, posed hand surface, fitted points, label.
#[allow(clippy::too_many_arguments)]
fn log_state(
    rec: &mut McapRecorder<std::io::BufWriter<std::fs::File>>,
    t: f64,
    posed: &mut PosedHand<'_>,
    config: &HandConfig,
    fitted: &[Point3<f64>],
    label: &str,
    contacts: &[Point3<f64>],
) -> anyhow::Result<()> {
    rec.frame_transforms(t, &[FrameTransform::new("world", "palm", config.palm)])?;
    let hand_points = posed.pose(config)?.to_vec();
    rec.point_cloud(t, "/hand_surface", "world", &hand_points, None)?;
    rec.point_cloud(t, "/fitted_surface", "world", fitted, None)?;
    let tip = centroid(fitted).unwrap_or(Point3::from(config.palm.translation.vector));
    let (tail, tip) = posed.approach(config, tip);
    let mut entity = SceneEntity::new("grasp", "world")
        .with_arrow(Arrow::between(tail, tip, 0.002, to_rgba(ARROW_RGB)))
        .with_text(Text { position: tail, font_size: 14.0, color: Rgba::WHITE, text: label.to_string() });
    for p in contacts {
        entity = entity.with_sphere(Sphere::at(*p, 0.002, to_rgba(CONTACT_RGB)));
    }
    rec.scene_update(t, "/grasp", &[entity])?;
    Ok(())
}

/// Writes the MCAP log of the ISF iterations of the `grasps` (best first) to `out`.
pub(crate) fn mcap(
    out: &Path,
    planner: &Planner,
    hand: &HandModel,
    cloud: &PointCloud,
    scene: Option<&PointCloud>,
    grasps: &[&Grasp],
) -> anyhow::Result<()> {
    let traces = trace_top_samples(planner, grasps)?;
    let mut rec = McapRecorder::create(out).map_err(|e| input_error(e.to_string()))?;
    let colors = vec![to_rgba(OBJECT_RGB); cloud.len()];
    rec.point_cloud(0.0, "/object", "world", cloud.points(), Some(&colors))?;
    if let Some(sc) = scene {
        rec.point_cloud(0.0, "/scene", "world", sc.points(), None)?;
    }
    let mut posed = PosedHand::new(hand, LOG_HAND_POINTS)?;
    let mut ws = IsfWorkspace::new(planner.hand());
    let mut t = 0.0;
    match &traces {
        Some(traces) => {
            for (rank, (trace, g)) in traces.iter().zip(grasps).enumerate() {
                let n = trace.steps.len();
                for k in 0..=n {
                    let fitted = trace.contact_points(planner.hand(), k, &mut ws)?.unwrap_or_default();
                    let (config, text) = match trace.steps.get(k) {
                        Some(s) => (
                            &s.config,
                            format!(
                                "grasp {} (sample {}): level {} iteration {}: error {:.3} mm, {} pairs, {} IPFO iterations",
                                rank + 1,
                                trace.sample,
                                s.level,
                                s.iteration,
                                s.error * 1e3,
                                s.pairs,
                                s.ipfo_iterations
                            ),
                        ),
                        None => (
                            &g.config,
                            format!(
                                "grasp {} (sample {}): final: error {:.3} mm, width {:.2} cm",
                                rank + 1,
                                trace.sample,
                                g.fitting_error * 1e3,
                                g.width * 100.0
                            ),
                        ),
                    };
                    let contacts = if k == n { contact_points(g) } else { Vec::new() };
                    log_state(&mut rec, t, &mut posed, config, &fitted, &text, &contacts)?;
                    rec.log(t, LogLevel::Info, "isf", &text)?;
                    t += STEP_SECONDS;
                }
            }
        }
        None => {
            eprintln!(
                "note: could not reproduce the ISF iterations of the best samples; {} holds the final grasps only",
                out.display()
            );
            for (rank, g) in grasps.iter().enumerate() {
                let text = format!("grasp {}: final: error {:.3} mm", rank + 1, g.fitting_error * 1e3);
                let mut fitted = Vec::new();
                planner.hand().contact_points_at(&g.config, &mut ws, &mut fitted)?;
                log_state(&mut rec, t, &mut posed, &g.config, &fitted, &text, &contact_points(g))?;
                rec.log(t, LogLevel::Info, "isf", &text)?;
                t += STEP_SECONDS;
            }
        }
    }
    rec.finish().map_err(|e| input_error(e.to_string()))?;
    Ok(())
}
