//! Recording simulator runs: [`RunRecording`] collects the [`SimSnapshot`]s an observer receives (e.g.
//! from [`lift_test`](crate::lift_test)), and [`write_run`] turns one run into Foxglove messages:
//!
//! * `/tf`: `world -> <link>` for every hand link and `world -> <object>` for every free object, per frame;
//! * `/hand`: one frame-locked entity per link with its URDF collision geometry (boxes and spheres as such,
//!   cylinders and capsules as their bounding boxes, meshes as triangle lists), written once;
//! * `/contacts`: the tactile contact forces of each frame as arrows (1 mm per 0.05 N, tail at the contact);
//! * `/log`: one line naming the run.
//!
//! Collecting owned frames first lets runs execute in parallel and be written in order afterwards.

use std::io::{Seek, Write};

use dexplan_geometry::robot::{RobotModel, Shape};
use nalgebra::{Isometry3, Point3, Vector3};

use super::message::{Arrow, Cube, FrameTransform, LogLevel, Rgba, SceneEntity, Sphere, Triangles};
use super::{McapRecorder, Result};
use crate::snapshot::SimSnapshot;

/// Arrow length per newton of contact force (m/N).
const ARROW_M_PER_N: f64 = 0.02;
/// Topic of the hand geometry.
pub const HAND_TOPIC: &str = "/hand";
/// Topic of the contact-force arrows.
pub const CONTACTS_TOPIC: &str = "/contacts";

/// One observed instant of a run, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedFrame {
    /// Simulated time (s).
    pub time: f64,
    /// `world_from_link` of every hand link.
    pub link_poses: Vec<Isometry3<f64>>,
    /// `world_from_object` of every free object.
    pub object_poses: Vec<Isometry3<f64>>,
    /// Contact point and total force on the hand link (world frame, N) of every tactile contact.
    pub contacts: Vec<(Point3<f64>, Vector3<f64>)>,
}

/// The frames of one run, as an observer collects them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunRecording {
    /// Hand link names (frame ids), from the first snapshot.
    pub link_names: Vec<String>,
    /// Free object names (frame ids), from the first snapshot.
    pub object_names: Vec<String>,
    /// The observed frames in time order.
    pub frames: Vec<RecordedFrame>,
}

impl RunRecording {
    /// An empty recording.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stores a snapshot; pass `&mut |s| recording.observe(s)` as the scenario's observer.
    pub fn observe(&mut self, s: &SimSnapshot<'_>) {
        if self.frames.is_empty() {
            self.link_names = s.link_names.to_vec();
            self.object_names = s.object_names.to_vec();
        }
        self.frames.push(RecordedFrame {
            time: s.time,
            link_poses: s.link_poses.to_vec(),
            object_poses: s.object_poses.to_vec(),
            contacts: s.contacts.iter().map(|c| (c.point, c.force())).collect(),
        });
    }

    /// Simulated time of the last frame (0 when empty).
    pub fn duration(&self) -> f64 {
        self.frames.last().map_or(0.0, |f| f.time)
    }
}

/// Writes `run` of a hand `robot` starting at recording time `t0` (s), labelled `label` on `/log`.
/// Returns the recording time just after the run, where the next run can start.
pub fn write_run<W: Write + Seek>(
    rec: &mut McapRecorder<W>,
    t0: f64,
    label: &str,
    robot: &RobotModel,
    run: &RunRecording,
) -> Result<f64> {
    rec.log(t0, LogLevel::Info, "sim", label)?;
    let hand: Vec<SceneEntity> = robot
        .links()
        .iter()
        .filter(|l| !l.collisions.is_empty() || !l.visuals.is_empty())
        .map(link_entity)
        .collect();
    rec.scene_update(t0, HAND_TOPIC, &hand)?;
    let frame_names: Vec<&String> = run.link_names.iter().chain(&run.object_names).collect();
    let mut transforms = Vec::with_capacity(frame_names.len());
    let mut previous = 0.0;
    for frame in &run.frames {
        let t = t0 + frame.time;
        transforms.clear();
        let poses = frame.link_poses.iter().chain(&frame.object_poses);
        transforms.extend(
            frame_names.iter().zip(poses).map(|(name, pose)| FrameTransform::new("world", *name, *pose)),
        );
        rec.frame_transforms(t, &transforms)?;
        let mut arrows =
            SceneEntity::new("contacts", "world").with_lifetime((frame.time - previous).max(1e-3));
        for (point, force) in &frame.contacts {
            arrows =
                arrows.with_arrow(Arrow::between(*point, point + force * ARROW_M_PER_N, 0.001, Rgba::RED));
        }
        rec.scene_update(t, CONTACTS_TOPIC, &[arrows])?;
        previous = frame.time;
    }
    Ok(t0 + run.duration() + 0.5)
}

/// The collision (else visual) geometry of a link as one frame-locked entity in the link's frame.
fn link_entity(link: &dexplan_geometry::robot::Link) -> SceneEntity {
    let color = Rgba::rgb(0.55, 0.6, 0.7);
    let geometries = if link.collisions.is_empty() { &link.visuals } else { &link.collisions };
    let mut entity = SceneEntity::new(link.name.clone(), link.name.clone());
    for g in geometries {
        let pose = g.link_from_geometry;
        entity = match &g.shape {
            Shape::Box { half_extents } => entity.with_cube(Cube { pose, size: half_extents * 2.0, color }),
            Shape::Sphere { radius } => {
                entity.with_sphere(Sphere::at(Point3::from(pose.translation.vector), 2.0 * radius, color))
            }
            Shape::Cylinder { radius, length } => entity.with_cube(Cube {
                pose,
                size: Vector3::new(2.0 * radius, 2.0 * radius, *length),
                color,
            }),
            Shape::Capsule { radius, length } => entity.with_cube(Cube {
                pose,
                size: Vector3::new(2.0 * radius, 2.0 * radius, length + 2.0 * radius),
                color,
            }),
            Shape::Mesh { mesh, .. } => {
                let vertices: Vec<Point3<f64>> = mesh.vertices().iter().map(|v| pose * v).collect();
                let triangles: Vec<[usize; 3]> =
                    mesh.triangles().iter().map(|t| t.map(|i| i as usize)).collect();
                entity.with_triangles(Triangles::from_mesh(&vertices, &triangles, color))
            }
        };
    }
    entity
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{Contactee, TactileContact};
    use dexplan_geometry::robot::HandModel;

    #[test]
    fn a_run_becomes_hand_geometry_frames_and_contact_arrows() {
        let hand = HandModel::builtin("parallel-jaw").unwrap();
        let names: Vec<String> = hand.robot().links().iter().map(|l| l.name.clone()).collect();
        let poses = vec![Isometry3::identity(); names.len()];
        let objects = vec!["box".to_string()];
        let contact = TactileContact {
            link: 1,
            other: Contactee::Static,
            point: Point3::new(0.0, 0.01, 0.0),
            normal: Vector3::y(),
            normal_force: 2.0,
            tangential_force: Vector3::zeros(),
        };
        let mut run = RunRecording::new();
        for step in 0..3u32 {
            let snapshot = SimSnapshot {
                time: 0.01 * f64::from(step),
                step: u64::from(step),
                link_names: &names,
                link_poses: &poses,
                object_names: &objects,
                object_poses: &[Isometry3::translation(0.0, 0.0, 0.001 * f64::from(step))],
                contacts: std::slice::from_ref(&contact),
            };
            run.observe(&snapshot);
        }
        assert_eq!(run.frames.len(), 3);
        assert_eq!(run.frames[2].contacts, vec![(contact.point, Vector3::new(0.0, 2.0, 0.0))]);
        let mut rec = McapRecorder::new(std::io::Cursor::new(Vec::new())).unwrap();
        let end = write_run(&mut rec, 1.0, "grasp 0", hand.robot(), &run).unwrap();
        assert!((end - (1.0 + 0.02 + 0.5)).abs() < 1e-12);
        // log + hand geometry + 3 x (tf + contacts)
        assert_eq!(rec.message_count(), 2 + 3 * 2);
    }
}
