//! A self-contained interactive 3-D page of planned grasps (`dexplan view`):
//! one HTML file with the object cloud, every grasp's hand (the link
//! geometry posed at the grasp by forward kinematics, its desired contact
//! surfaces and the object-side contact points of thesis ch. 2 eq. 2.6) and
//! a list to step through the grasps with their metrics and lift outcomes.
//!
//! The page embeds its data (JSON) and a small WebGL renderer written for it
//! (`assets/viewer/`); it loads nothing from the network. To keep the file
//! small the cloud is thinned to at most [`ViewOptions::max_cloud_points`]
//! (every k-th point), the hand's meshes are stored once in link frames (each
//! grasp adds one pose per link) and URDF meshes beyond
//! [`ViewOptions::max_hand_triangles`] are simplified.

mod hand_mesh;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::{HandModel, HandSurface, SampleCount, SurfaceOptions};
use nalgebra::{Isometry3, Point3, Vector3};
use serde_json::{Value, json};

use crate::error::Result;
use crate::grasp::Grasp;

const TEMPLATE: &str = include_str!("../../assets/viewer/viewer.html");
const STYLE: &str = include_str!("../../assets/viewer/viewer.css");
const SCRIPT: &str = include_str!("../../assets/viewer/viewer.js");

/// Limits that keep the page small.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewOptions {
    /// Most object-cloud points drawn (every k-th point beyond it).
    pub max_cloud_points: usize,
    /// Most scene-cloud points drawn.
    pub max_scene_points: usize,
    /// Most hand triangles (URDF meshes beyond it are simplified by vertex clustering).
    pub max_hand_triangles: usize,
    /// Points sampled on the hand's desired contact surfaces (drawn on the posed hand).
    pub contact_surface_points: usize,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            max_cloud_points: 20_000,
            max_scene_points: 10_000,
            max_hand_triangles: 20_000,
            contact_surface_points: 400,
        }
    }
}

/// The outcome of one grasp's lift test, as `dexplan verify --json` reports it.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftSummary {
    /// `held`, `slipped` or `dropped`.
    pub outcome: String,
    /// How far the object slid in the hand during the hold (m).
    pub slip_distance: f64,
    /// How far the object rose with the hand (m).
    pub object_rise: f64,
    /// Largest contact force (N).
    pub peak_contact_force: f64,
}

/// What the page shows.
#[derive(Debug, Clone, Copy)]
pub struct ViewInput<'a> {
    /// Page title (e.g. the object's file name).
    pub title: &'a str,
    /// The hand the grasps were planned for.
    pub hand: &'a HandModel,
    /// The object cloud.
    pub cloud: &'a PointCloud,
    /// An optional collision-only scene (e.g. the table).
    pub scene: Option<&'a PointCloud>,
    /// The grasps, best first.
    pub grasps: &'a [Grasp],
    /// Lift outcomes by grasp index (shorter than `grasps` or `None` where untested).
    pub lifts: &'a [Option<LiftSummary>],
}

/// Rounds to `digits` decimals (keeps the page small; 1e-5 m is 10 µm).
fn round(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    let r = (x * s).round() / s;
    if r.is_finite() { r } else { 0.0 }
}

fn flat(points: impl Iterator<Item = Point3<f64>>, digits: i32) -> Vec<f64> {
    points.flat_map(|p| [p.x, p.y, p.z]).map(|v| round(v, digits)).collect()
}

/// Every k-th point so that at most `max` remain; also says how many of how many.
fn thin(points: &[Point3<f64>], max: usize) -> (Vec<f64>, Option<String>) {
    let step = points.len().div_ceil(max.max(1)).max(1);
    let kept = flat(points.iter().step_by(step).copied(), 5);
    let note =
        (step > 1).then(|| format!("{} of {} points shown (every {step}th)", kept.len() / 3, points.len()));
    (kept, note)
}

/// `[r00 r01 r02 t0 r10 ... t2]`: a pose as 12 numbers, row-major 3x4.
fn pose12(p: &Isometry3<f64>) -> Vec<f64> {
    let m = p.to_homogeneous();
    (0..3).flat_map(|r| (0..4).map(move |c| (r, c))).map(|(r, c)| round(m[(r, c)], 6)).collect()
}

fn centroid(points: &[Point3<f64>]) -> Option<Point3<f64>> {
    (!points.is_empty())
        .then(|| Point3::from(points.iter().map(|p| p.coords).sum::<Vector3<f64>>() / points.len() as f64))
}

/// The page's data (everything the script draws), as JSON.
pub fn view_data(input: &ViewInput<'_>, options: &ViewOptions) -> Result<Value> {
    let hand = input.hand;
    let mut notes = Vec::new();
    let (cloud, note) = thin(input.cloud.points(), options.max_cloud_points);
    notes.extend(note.map(|n| format!("object cloud: {n}")));
    let scene = match input.scene {
        Some(s) => {
            let (pts, note) = thin(s.points(), options.max_scene_points);
            notes.extend(note.map(|n| format!("scene cloud: {n}")));
            pts
        }
        None => Vec::new(),
    };
    let meshes = hand_mesh::link_meshes(hand, options.max_hand_triangles)?;
    let links: Vec<Value> = meshes
        .iter()
        .map(|m| {
            json!({
                "name": m.name,
                "region": m.region,
                "vertices": flat(m.mesh.vertices().iter().copied(), 6),
                "triangles": m.mesh.triangles().iter().flatten().collect::<Vec<_>>(),
            })
        })
        .collect();
    // Desired contact surfaces, grouped by the page's link index.
    let surface = HandSurface::sample(
        hand,
        &SurfaceOptions {
            count: SampleCount::Total(options.contact_surface_points),
            contact_only: true,
            ..Default::default()
        },
    )
    .ok();
    let mut contact_surface = vec![Vec::<f64>::new(); meshes.len()];
    if let Some(s) = &surface {
        for (l, p) in s.links().iter().zip(s.points_in_link()) {
            if let Some(k) = meshes.iter().position(|m| m.link == *l) {
                contact_surface[k].extend(flat(std::iter::once(*p), 6));
            }
        }
    }
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    let approach = hand.approach_axis().into_inner();
    let mut grasps = Vec::with_capacity(input.grasps.len());
    for (i, g) in input.grasps.iter().enumerate() {
        hand.link_poses(&g.config, &mut poses)?;
        let contacts: Vec<Point3<f64>> =
            g.contacts.iter().flat_map(|c| c.points.iter().map(|p| Point3::new(p[0], p[1], p[2]))).collect();
        let tip = centroid(&contacts).unwrap_or(Point3::from(g.config.palm.translation.vector));
        let tail = tip - 0.04 * (g.config.palm.rotation * approach);
        let lift = input.lifts.get(i).and_then(Option::as_ref).map(|l| {
            json!({
                "outcome": l.outcome, "slip_distance": l.slip_distance,
                "object_rise": l.object_rise, "peak_contact_force": l.peak_contact_force,
            })
        });
        grasps.push(json!({
            "index": i,
            "sample": g.sample,
            "valid": g.is_valid(),
            "rejected": g.rejection(),
            "width": g.width,
            "fitting_error": g.fitting_error,
            "q": g.config.q.iter().copied().collect::<Vec<_>>(),
            "iterations": g.iterations,
            "quality": g.quality,
            "lift": lift,
            "poses": meshes.iter().map(|m| pose12(&poses[m.link])).collect::<Vec<_>>(),
            "contacts": flat(contacts.into_iter(), 5),
            "approach": flat([tail, tip].into_iter(), 5),
        }));
    }
    Ok(json!({
        "schema": "dexplan.view/1",
        "title": input.title,
        "hand": hand.name(),
        "cloud": cloud,
        "cloud_points": input.cloud.len(),
        "scene": scene,
        "links": links,
        "contact_surface": contact_surface,
        "grasps": grasps,
        "notes": notes,
    }))
}

/// The self-contained HTML page (no network access at view time).
pub fn view_html(input: &ViewInput<'_>, options: &ViewOptions) -> Result<String> {
    let data = view_data(input, options)?;
    // `<` only occurs inside JSON strings, where `\u003c` means the same: the
    // data can never close its <script> element.
    let data = serde_json::to_string(&data).unwrap_or_default().replace('<', "\\u003c");
    Ok(TEMPLATE.replace("/*STYLE*/", STYLE).replace("/*SCRIPT*/", SCRIPT).replace("\"__DATA__\"", &data))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::ContactPatch;
    use dexplan_geometry::robot::HandConfig;
    use nalgebra::DVector;

    fn grasp(x: f64) -> Grasp {
        Grasp {
            config: HandConfig {
                palm: Isometry3::translation(x, 0.0, 0.0),
                q: DVector::from_vec(vec![0.01]),
            },
            width: 0.02,
            fitting_error: 1e-4,
            collision: false,
            width_feasible: true,
            closed_at_limit: false,
            contacts: vec![ContactPatch {
                finger: 0,
                points: vec![[x, 0.0, 0.1]],
                normals: vec![[0.0, 0.0, 1.0]],
            }],
            iterations: 4,
            sample: Some(0),
            quality: None,
            ranking: None,
        }
    }

    #[test]
    fn page_embeds_thinned_cloud_posed_links_and_lifts() {
        let hand = HandModel::builtin("parallel-curved").unwrap();
        let points: Vec<Point3<f64>> = (0..1000).map(|i| Point3::new(i as f64 * 1e-4, 0.0, 0.0)).collect();
        let cloud = PointCloud::new(points).unwrap();
        let grasps = [grasp(0.0), grasp(0.5)];
        let lift = LiftSummary {
            outcome: "held".into(),
            slip_distance: 0.0,
            object_rise: 0.1,
            peak_contact_force: 3.0,
        };
        let input = ViewInput {
            title: "a </script> title",
            hand: &hand,
            cloud: &cloud,
            scene: None,
            grasps: &grasps,
            lifts: &[None, Some(lift)],
        };
        let options = ViewOptions { max_cloud_points: 300, ..Default::default() };
        let data = view_data(&input, &options).unwrap();
        assert_eq!(data["cloud"].as_array().unwrap().len(), 3 * 250, "every 4th of 1000 points");
        assert!(data["notes"][0].as_str().unwrap().contains("250 of 1000"));
        let links = data["links"].as_array().unwrap();
        assert_eq!(links.len(), 3);
        let g = data["grasps"].as_array().unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g[0]["lift"], Value::Null);
        assert_eq!(g[1]["lift"]["outcome"], "held");
        // The palm link's pose of the second grasp is the palm pose (translation 0.5 along x).
        let palm = links.iter().position(|l| l["name"] == "palm").unwrap();
        assert_eq!(g[1]["poses"][palm].as_array().unwrap()[3], 0.5);
        // Contact-surface points exist only on the two fingers.
        let cs = data["contact_surface"].as_array().unwrap();
        assert!(cs[palm].as_array().unwrap().is_empty());
        assert_eq!(cs.iter().map(|c| c.as_array().unwrap().len() / 3).sum::<usize>(), 400);
        let html = view_html(&input, &options).unwrap();
        assert!(!html.contains("__DATA__") && !html.contains("/*SCRIPT*/"));
        assert_eq!(html.matches("</script>").count(), SCRIPT_ELEMENTS, "the title cannot close a script");
        assert!(
            !html.contains("http://") && !html.contains("https://"),
            "nothing is loaded from the network"
        );
    }

    /// `<script>` elements of the template (error capture, data, renderer).
    const SCRIPT_ELEMENTS: usize = 3;
}
