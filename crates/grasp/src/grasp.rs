//! The planned-grasp result type and its JSON file format `dexplan.grasps/1`:
//!
//! ```json
//! {"schema": "dexplan.grasps/1", "hand": "parallel-curved", "object": "obj.ply",
//!  "settings": {...IsfSettings...},
//!  "grasps": [{"palm": {"translation": [x, y, z], "quaternion": [x, y, z, w]},
//!              "q": [..], "width": m, "fitting_error": m, "collision": false,
//!              "width_feasible": true, "iterations": n,
//!              "contacts": [{"finger": 0, "points": [[x,y,z],..], "normals": [[x,y,z],..]}],
//!              "quality": {"contacts": 4, "epsilon": e, "volume": v, "force_closure": true,
//!                          "force_closure_exact": true, "q_vol": q, "isotropy": i, "q_gsp": g},
//!              "ranking": {"gravity": t, "epsilon": e, "com_offset": m, "score": s}}]}
//! ```
//!
//! Units are metres; `palm` is `world_from_palm`, `q` the actuated DOFs.
//! `quality` (thesis ch. 6, [`QualitySummary`]) is optional: present when the
//! planner was asked to evaluate the grasp (`dexplan plan --quality`).
//! `ranking` ([`PhysicalQuality`]) is optional: present when the grasps were
//! ordered by [`crate::ranking::rank_grasps`] (`dexplan plan`'s default order).

use dexplan_geometry::robot::HandConfig;
use nalgebra::{DVector, Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::{GraspError, Result};
use crate::isf::IsfSettings;
use crate::quality::GraspMetrics;
use crate::ranking::PhysicalQuality;

/// Schema tag of grasp files.
pub const GRASPS_SCHEMA: &str = "dexplan.grasps/1";

/// The object-side contact patch of one finger.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactPatch {
    /// Finger index (hand finger order).
    pub finger: usize,
    /// Object points in contact (m, world frame).
    pub points: Vec<[f64; 3]>,
    /// Their outward unit normals.
    pub normals: Vec<[f64; 3]>,
}

/// One planned grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct Grasp {
    /// Palm pose and DOFs.
    pub config: HandConfig,
    /// Jaw width at the final DOF (m).
    pub width: f64,
    /// Mean point-to-plane distance of the final correspondences (m).
    pub fitting_error: f64,
    /// Whether the gripper penetrates the object or scene (`f_col`).
    pub collision: bool,
    /// Whether the DOF ended strictly inside its range (not pinned at a jaw limit).
    pub width_feasible: bool,
    /// Whether a gripper's DOF ended at its *closing* limit: the jaws closed as far as they go and
    /// cannot squeeze (the object is thinner than the closed jaws). Such a grasp is not valid.
    pub closed_at_limit: bool,
    /// Per-finger contact patches on the object.
    pub contacts: Vec<ContactPatch>,
    /// ISF iterations (all levels).
    pub iterations: usize,
    /// Index of the planner sample that produced the grasp (for `Planner::trace_sample`); `None` for
    /// grasps evaluated without sampling or read from files that do not record it.
    pub sample: Option<usize>,
    /// Its ch. 6 quality on the object cloud, when it was evaluated.
    pub quality: Option<QualitySummary>,
    /// Its physical ranking score ([`crate::ranking`]), when the grasps were ranked by it.
    pub ranking: Option<PhysicalQuality>,
}

/// The headline ch. 6 metrics of a planned grasp (from [`GraspMetrics`],
/// the contacts extracted by [`crate::quality::GraspEvaluator`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct QualitySummary {
    /// Number of extracted contacts.
    pub contacts: usize,
    /// Ferrari-Canny epsilon of the L1 wrench space (0 without force closure).
    pub epsilon: f64,
    /// 6-D volume of the L1 wrench space.
    pub volume: f64,
    /// Force closure by the linearised cones' hull.
    pub force_closure: bool,
    /// Force closure with the exact cones; `None` when the solver gave no verdict.
    pub force_closure_exact: Option<bool>,
    /// `Q_vol = sqrt(det G G^T)`.
    pub q_vol: f64,
    /// Isotropy `sigma_min(G) / sigma_max(G)`.
    pub isotropy: f64,
    /// `Q_gsp` of eq. 6.13.
    pub q_gsp: f64,
}

impl From<&GraspMetrics> for QualitySummary {
    fn from(m: &GraspMetrics) -> Self {
        QualitySummary {
            contacts: m.contacts,
            epsilon: m.epsilon,
            volume: m.volume,
            force_closure: m.force_closure,
            force_closure_exact: m.force_closure_exact,
            q_vol: m.q_vol,
            isotropy: m.isotropy,
            q_gsp: m.gsp.q_gsp,
        }
    }
}

/// Fewest contact points on a finger for it to count as touching the object
/// (points within [`crate::isf::IsfSettings::contact_distance`] of the object's surface).
pub const MIN_FINGER_CONTACTS: usize = 3;

impl Grasp {
    /// Whether every finger has at least [`MIN_FINGER_CONTACTS`] contact points.
    /// A configuration where a finger touches nothing holds nothing, however
    /// small the fitting error of the other finger is.
    pub fn touches_every_finger(&self) -> bool {
        !self.contacts.is_empty() && self.contacts.iter().all(|c| c.points.len() >= MIN_FINGER_CONTACTS)
    }

    /// A usable grasp: collision-free, touching the object with every finger, and with room to
    /// squeeze (not [`Self::closed_at_limit`]).
    pub fn is_valid(&self) -> bool {
        !self.collision && !self.closed_at_limit && self.touches_every_finger()
    }

    /// The order of a plan's grasps: valid ones first, then collision-free ones, each by
    /// fitting error.
    pub fn plan_order(a: &Self, b: &Self) -> std::cmp::Ordering {
        (!a.is_valid(), a.collision)
            .cmp(&(!b.is_valid(), b.collision))
            .then(a.fitting_error.total_cmp(&b.fitting_error))
    }

    /// Why the grasp is not valid (`None` when it is): the collision, or the
    /// fingers with fewer than [`MIN_FINGER_CONTACTS`] contact points.
    pub fn rejection(&self) -> Option<String> {
        let mut reasons = Vec::new();
        if self.collision {
            reasons.push("penetrates the object or scene".to_string());
        }
        if self.closed_at_limit {
            reasons.push(
                "the jaws closed to their limit and cannot squeeze (object thinner than the closed jaws)"
                    .to_string(),
            );
        }
        if self.contacts.is_empty() {
            reasons.push("no finger touches the object".to_string());
        }
        for c in self.contacts.iter().filter(|c| c.points.len() < MIN_FINGER_CONTACTS) {
            reasons.push(format!(
                "finger {} has {} contact points (needs {MIN_FINGER_CONTACTS})",
                c.finger,
                c.points.len()
            ));
        }
        (!reasons.is_empty()).then(|| reasons.join("; "))
    }
}

#[derive(Serialize, Deserialize)]
struct Palm {
    translation: [f64; 3],
    quaternion: [f64; 4],
}

#[derive(Serialize, Deserialize)]
struct GraspRecord {
    palm: Palm,
    q: Vec<f64>,
    width: f64,
    fitting_error: f64,
    collision: bool,
    width_feasible: bool,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    closed_at_limit: bool,
    iterations: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sample: Option<usize>,
    contacts: Vec<ContactPatch>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    quality: Option<QualitySummary>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ranking: Option<PhysicalQuality>,
}

impl From<&Grasp> for GraspRecord {
    fn from(g: &Grasp) -> Self {
        let t = g.config.palm.translation.vector;
        let r = g.config.palm.rotation;
        Self {
            palm: Palm { translation: [t.x, t.y, t.z], quaternion: [r.i, r.j, r.k, r.w] },
            q: g.config.q.iter().copied().collect(),
            width: g.width,
            fitting_error: g.fitting_error,
            collision: g.collision,
            width_feasible: g.width_feasible,
            closed_at_limit: g.closed_at_limit,
            sample: g.sample,
            iterations: g.iterations,
            contacts: g.contacts.clone(),
            quality: g.quality,
            ranking: g.ranking,
        }
    }
}

impl GraspRecord {
    fn into_grasp(self, index: usize, file: &str) -> Result<Grasp> {
        let [x, y, z, w] = self.palm.quaternion;
        let qn = Quaternion::new(w, x, y, z);
        let norm = qn.norm();
        let all = [x, y, z, w].into_iter().chain(self.palm.translation).chain(self.q.iter().copied());
        if !(all.into_iter().all(f64::is_finite) && norm > 0.5 && norm < 1.5) {
            return Err(GraspError::Parse {
                file: file.to_string(),
                message: format!("grasp {index}: palm pose is not finite with a unit quaternion"),
            });
        }
        let [tx, ty, tz] = self.palm.translation;
        // Keep already-unit quaternions bit-exact (stable round trips).
        let rotation = if (norm - 1.0).abs() < 1e-12 {
            UnitQuaternion::new_unchecked(qn)
        } else {
            UnitQuaternion::from_quaternion(qn)
        };
        Ok(Grasp {
            config: HandConfig {
                palm: Isometry3::from_parts(Translation3::new(tx, ty, tz), rotation),
                q: DVector::from_vec(self.q),
            },
            width: self.width,
            fitting_error: self.fitting_error,
            collision: self.collision,
            width_feasible: self.width_feasible,
            closed_at_limit: self.closed_at_limit,
            contacts: self.contacts,
            iterations: self.iterations,
            sample: self.sample,
            quality: self.quality,
            ranking: self.ranking,
        })
    }
}

/// A grasp file: hand, object, settings and the ranked grasps.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspFile {
    /// Hand name.
    pub hand: String,
    /// Object (file name or label).
    pub object: String,
    /// Settings used.
    pub settings: IsfSettings,
    /// Grasps, best first.
    pub grasps: Vec<Grasp>,
}

#[derive(Serialize, Deserialize)]
struct FileRecord {
    schema: String,
    hand: String,
    object: String,
    settings: IsfSettings,
    grasps: Vec<GraspRecord>,
}

impl GraspFile {
    /// The JSON text (pretty-printed).
    pub fn to_json(&self) -> String {
        let rec = FileRecord {
            schema: GRASPS_SCHEMA.to_string(),
            hand: self.hand.clone(),
            object: self.object.clone(),
            settings: self.settings,
            grasps: self.grasps.iter().map(GraspRecord::from).collect(),
        };
        // Serialising plain structs of numbers and strings cannot fail, except
        // for non-finite floats, which serde_json writes as null.
        serde_json::to_string_pretty(&rec).unwrap_or_default()
    }

    /// Parses a grasp file; `file` names it in errors.
    pub fn from_json(text: &str, file: &str) -> Result<Self> {
        let parse = |message: String| GraspError::Parse { file: file.to_string(), message };
        let rec: FileRecord = serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
        if rec.schema != GRASPS_SCHEMA {
            return Err(parse(format!("schema is '{}', expected '{GRASPS_SCHEMA}'", rec.schema)));
        }
        let grasps =
            rec.grasps.into_iter().enumerate().map(|(i, g)| g.into_grasp(i, file)).collect::<Result<_>>()?;
        Ok(Self { hand: rec.hand, object: rec.object, settings: rec.settings, grasps })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_round_trip_and_schema_check() {
        let g = Grasp {
            config: HandConfig {
                palm: Isometry3::new(
                    nalgebra::Vector3::new(0.1, 0.2, 0.3),
                    nalgebra::Vector3::new(0.1, -0.2, 0.3),
                ),
                q: DVector::from_vec(vec![0.0125]),
            },
            width: 0.025,
            fitting_error: 4e-4,
            collision: false,
            width_feasible: true,
            closed_at_limit: false,
            contacts: vec![ContactPatch {
                finger: 1,
                points: vec![[1.0, 2.0, 3.0]],
                normals: vec![[0.0, 0.0, 1.0]],
            }],
            iterations: 17,
            sample: Some(3),
            quality: Some(QualitySummary {
                contacts: 4,
                epsilon: 0.05,
                volume: 1e-3,
                force_closure: true,
                force_closure_exact: None,
                q_vol: 2.0,
                isotropy: 0.1,
                q_gsp: 11.0,
            }),
            ranking: Some(PhysicalQuality { gravity: 0.4, epsilon: 0.07, com_offset: 0.003, score: 0.47 }),
        };
        let f = GraspFile {
            hand: "parallel-curved".into(),
            object: "obj".into(),
            settings: IsfSettings::default(),
            grasps: vec![g],
        };
        let text = f.to_json();
        let back = GraspFile::from_json(&text, "x.json").unwrap();
        // Files written before grasps recorded their sample index still read (as `None`).
        let old = GraspFile::from_json(&text.replace("\"sample\": 3,", ""), "old.json").unwrap();
        assert!(text.contains("\"sample\": 3,"), "{text}");
        assert_eq!(old.grasps[0].sample, None);
        assert_eq!(back.grasps[0].config.q, f.grasps[0].config.q);
        assert!((back.grasps[0].config.palm.rotation.angle_to(&f.grasps[0].config.palm.rotation)) < 1e-12);
        assert_eq!(back.grasps[0].contacts, f.grasps[0].contacts);
        assert_eq!(back.grasps[0].quality, f.grasps[0].quality);
        assert_eq!(back.grasps[0].ranking, f.grasps[0].ranking);
        // Files without quality read as `None`, and `None` writes no key.
        let plain = GraspFile { grasps: vec![Grasp { quality: None, ..f.grasps[0].clone() }], ..f.clone() };
        let plain_text = plain.to_json();
        assert!(!plain_text.contains("quality") && text.contains("\"q_gsp\": 11.0"));
        assert_eq!(GraspFile::from_json(&plain_text, "p.json").unwrap().grasps[0].quality, None);
        assert_eq!(back.settings, f.settings);
        let again = back.to_json();
        assert_eq!(GraspFile::from_json(&again, "y.json").unwrap().to_json(), again);
        let bad = text.replace(GRASPS_SCHEMA, "dexplan.grasps/9");
        assert!(GraspFile::from_json(&bad, "x.json").unwrap_err().to_string().contains("schema"));
    }

    #[test]
    fn rejection_names_the_collision_and_the_idle_fingers() {
        let patch =
            |finger, n| ContactPatch { finger, points: vec![[0.0; 3]; n], normals: vec![[0.0; 3]; n] };
        let g = Grasp {
            config: HandConfig { palm: Isometry3::identity(), q: DVector::from_vec(vec![0.01]) },
            width: 0.02,
            fitting_error: 1e-4,
            collision: false,
            width_feasible: true,
            closed_at_limit: false,
            contacts: vec![patch(0, 5), patch(1, 5)],
            iterations: 3,
            sample: None,
            quality: None,
            ranking: None,
        };
        assert!(g.is_valid() && g.rejection().is_none());
        let idle = Grasp { contacts: vec![patch(0, 5), patch(1, 1)], collision: true, ..g.clone() };
        assert_eq!(
            idle.rejection().as_deref(),
            Some("penetrates the object or scene; finger 1 has 1 contact points (needs 3)")
        );
        assert_eq!(
            Grasp { contacts: vec![], ..g }.rejection().as_deref(),
            Some("no finger touches the object")
        );
    }
}
