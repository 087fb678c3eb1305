//! The trajectory file, schema `dexplan.trajectory/1`: the trajectories of GTO to the grasps of
//! a grasps file, with the hand, object and settings that produced them.

use nalgebra::{DVector, Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::{GtoSettings, Trajectory};
use crate::error::{GraspError, Result};
use crate::precision::Ground;

/// Schema tag of trajectory files.
pub const TRAJECTORY_SCHEMA: &str = "dexplan.trajectory/1";

/// A trajectory file.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFile {
    /// Hand name.
    pub hand: String,
    /// Object (cloud file or label).
    pub object: String,
    /// The grasps file the trajectories lead to.
    pub grasps: String,
    /// Settings used.
    pub settings: GtoSettings,
    /// The ground, if the scene had one.
    pub ground: Option<Ground>,
    /// `(index of the grasp in the grasps file, trajectory)`, in file order.
    pub trajectories: Vec<(usize, Trajectory)>,
}

#[derive(Serialize, Deserialize)]
struct PalmRecord {
    translation: [f64; 3],
    quaternion: [f64; 4],
}

#[derive(Serialize, Deserialize)]
struct WaypointRecord {
    palm: PalmRecord,
    q: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct TrajectoryRecord {
    grasp: usize,
    collision_free: bool,
    naive_collision_free: bool,
    iterations: usize,
    lift: f64,
    #[serde(default)]
    rise: f64,
    max_penetration: f64,
    naive_max_penetration: f64,
    penetration: Vec<f64>,
    naive_penetration: Vec<f64>,
    waypoints: Vec<WaypointRecord>,
    naive_q: Vec<Vec<f64>>,
}

#[derive(Serialize, Deserialize)]
struct GroundRecord {
    point: [f64; 3],
    normal: [f64; 3],
}

#[derive(Serialize, Deserialize)]
struct FileRecord {
    schema: String,
    hand: String,
    object: String,
    grasps: String,
    settings: GtoSettings,
    ground: Option<GroundRecord>,
    trajectories: Vec<TrajectoryRecord>,
}

fn palm_record(p: &Isometry3<f64>) -> PalmRecord {
    let t = p.translation.vector;
    let r = p.rotation;
    PalmRecord { translation: [t.x, t.y, t.z], quaternion: [r.i, r.j, r.k, r.w] }
}

fn palm_from(r: &PalmRecord) -> Option<Isometry3<f64>> {
    let [x, y, z, w] = r.quaternion;
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    let finite = r.quaternion.iter().chain(&r.translation).all(|v| v.is_finite());
    if !(finite && norm > 0.5 && norm < 1.5) {
        return None;
    }
    let rotation = if (norm - 1.0).abs() < 1e-12 {
        UnitQuaternion::new_unchecked(q)
    } else {
        UnitQuaternion::from_quaternion(q)
    };
    let [tx, ty, tz] = r.translation;
    Some(Isometry3::from_parts(Translation3::new(tx, ty, tz), rotation))
}

impl TrajectoryFile {
    /// The JSON text (pretty-printed).
    pub fn to_json(&self) -> String {
        let trajectories = self
            .trajectories
            .iter()
            .map(|(grasp, t)| TrajectoryRecord {
                grasp: *grasp,
                collision_free: t.collision_free,
                naive_collision_free: t.naive_collision_free,
                iterations: t.iterations,
                lift: t.lift,
                rise: t.rise,
                max_penetration: t.max_penetration(),
                naive_max_penetration: t.naive_max_penetration(),
                penetration: t.penetration.clone(),
                naive_penetration: t.naive_penetration.clone(),
                waypoints: t
                    .palm
                    .iter()
                    .zip(&t.q)
                    .map(|(p, q)| WaypointRecord { palm: palm_record(p), q: q.iter().copied().collect() })
                    .collect(),
                naive_q: t.naive_q.iter().map(|q| q.iter().copied().collect()).collect(),
            })
            .collect();
        let rec = FileRecord {
            schema: TRAJECTORY_SCHEMA.to_string(),
            hand: self.hand.clone(),
            object: self.object.clone(),
            grasps: self.grasps.clone(),
            settings: self.settings,
            ground: self.ground.map(|g| GroundRecord {
                point: [g.point.x, g.point.y, g.point.z],
                normal: [g.normal.x, g.normal.y, g.normal.z],
            }),
            trajectories,
        };
        serde_json::to_string_pretty(&rec).unwrap_or_default() + "\n"
    }

    /// Parses a trajectory file; `file` names it in errors, which also name the trajectory.
    pub fn from_json(text: &str, file: &str) -> Result<Self> {
        let parse = |message: String| GraspError::Parse { file: file.to_string(), message };
        let rec: FileRecord = serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
        if rec.schema != TRAJECTORY_SCHEMA {
            return Err(parse(format!("schema is '{}', expected '{TRAJECTORY_SCHEMA}'", rec.schema)));
        }
        let ground = match rec.ground {
            None => None,
            Some(g) => {
                let normal = Unit::try_new(Vector3::from(g.normal), 1e-9)
                    .filter(|_| g.point.iter().chain(&g.normal).all(|v| v.is_finite()))
                    .ok_or_else(|| parse("ground: needs a finite point and a non-zero normal".into()))?;
                Some(Ground { point: Point3::from(g.point), normal })
            }
        };
        let mut trajectories = Vec::with_capacity(rec.trajectories.len());
        for (i, t) in rec.trajectories.into_iter().enumerate() {
            let bad = |m: &str| parse(format!("trajectory {i} (grasp {}): {m}", t.grasp));
            if t.waypoints.len() < 2 {
                return Err(bad("needs at least two waypoints"));
            }
            let n = t.waypoints[0].q.len();
            let mut palm = Vec::with_capacity(t.waypoints.len());
            let mut q = Vec::with_capacity(t.waypoints.len());
            for (k, w) in t.waypoints.iter().enumerate() {
                let p = palm_from(&w.palm).ok_or_else(|| {
                    bad(&format!("waypoint {k}: palm pose is not finite with a unit quaternion"))
                })?;
                if w.q.len() != n || !w.q.iter().all(|v| v.is_finite()) {
                    return Err(bad(&format!("waypoint {k}: \"q\" must be {n} finite numbers")));
                }
                palm.push(p);
                q.push(DVector::from_column_slice(&w.q));
            }
            let naive_q = t.naive_q.iter().map(|v| DVector::from_column_slice(v)).collect();
            trajectories.push((
                t.grasp,
                Trajectory {
                    palm,
                    q,
                    naive_q,
                    lift: t.lift,
                    rise: t.rise,
                    iterations: t.iterations,
                    penetration: t.penetration,
                    naive_penetration: t.naive_penetration,
                    collision_free: t.collision_free,
                    naive_collision_free: t.naive_collision_free,
                    seconds: 0.0,
                    times: Default::default(),
                },
            ));
        }
        Ok(Self {
            hand: rec.hand,
            object: rec.object,
            grasps: rec.grasps,
            settings: rec.settings,
            ground,
            trajectories,
        })
    }
}
