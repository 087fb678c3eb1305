//! The sidecar `<hand>.toml`: grasp semantics a URDF cannot express.
//!
//! [`super::HandModel::from_urdf_file`] looks for `<stem>.toml` next to
//! `<stem>.urdf`. Every key is optional; anything not given is inferred from
//! the kinematic tree (root = palm, leaves with geometry = fingertips,
//! approach = palm +z). Unknown keys, and link or joint names the URDF does
//! not define, are errors naming the sidecar file and the element.
//!
//! ```toml
//! palm = "palm_link"            # palm link (default: the root link)
//! approach = [0.0, 0.0, 1.0]    # approach axis in the palm frame (default +z)
//! opening = [0.0, 1.0, 0.0]     # opening direction of a parallel gripper, palm frame
//!
//! [[finger]]                    # if any finger is listed, the list replaces inference
//! name = "left"
//! tip = "left_pad"              # fingertip link; the finger is the chain palm -> tip
//!
//! [[contact_surface]]           # if any is listed, replaces the default (whole fingertip links)
//! link = "left_pad"
//! geometry = 1                  # optional: index of the <collision> element of that link
//! normal = [0.0, -1.0, 0.0]     # optional: outward normal direction, link frame
//! max_angle_deg = 60.0          # half-angle of the normal cone (default 60)
//!
//! [regions]                     # link -> palm | proximal | distal | fingertip | other
//! left_base = "proximal"
//!
//! [initial]                     # actuated joint -> initial value (rad or m), e.g. d0
//! left_jaw = 0.01
//!
//! [[coupling]]                  # drive independently actuated joints as one DOF
//! joints = ["left_jaw", "right_jaw"]  # the first leads; the others follow it
//! multipliers = [1.0]           # per following joint (default 1.0)
//! offsets = [0.0]               # per following joint (default 0.0), rad or m
//! ```
//!
//! A `[[coupling]]` entry makes every following joint `f` obey
//! `q_f = multiplier * q_leader + offset`, exactly as a URDF
//! `<mimic joint="leader" multiplier=".." offset=".."/>` on `f` would: the
//! coupling is applied to the [`super::RobotModel`] itself
//! ([`super::RobotModel::couple`]), so forward kinematics, hand surfaces,
//! planners and the simulator all see one DOF fewer per follower. Followers
//! must be actuated joints (not already mimic-driven); joints already mimicking
//! a follower move with the new leader. `[initial]` and everything else then
//! name the leader.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::error::{GeometryError, Origin, Result};

/// One `[[finger]]` entry.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FingerSpec {
    /// Finger name (default: the tip link's name).
    pub name: Option<String>,
    /// Fingertip link.
    pub tip: String,
}

/// One `[[contact_surface]]` entry.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSurfaceSpec {
    /// Link carrying the surface.
    pub link: String,
    /// Index of the `<collision>` element (default: all of the link's).
    pub geometry: Option<usize>,
    /// Outward normal direction of the surface in the link frame (default: any).
    pub normal: Option<[f64; 3]>,
    /// Half-angle of the accepted normal cone in degrees (default 60).
    pub max_angle_deg: Option<f64>,
}

/// One `[[coupling]]` entry: `joints[0]` leads, `joints[k]` follows with
/// `q = multipliers[k-1] * q_leader + offsets[k-1]`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    /// Leader first, then the followers (at least two joints).
    pub joints: Vec<String>,
    /// One multiplier per follower (default: all 1).
    pub multipliers: Option<Vec<f64>>,
    /// One offset per follower (default: all 0).
    pub offsets: Option<Vec<f64>>,
}

impl CouplingSpec {
    /// `(leader, follower, multiplier, offset)` for every follower.
    pub fn relations(&self) -> impl Iterator<Item = (&str, &str, f64, f64)> + '_ {
        self.joints.iter().skip(1).enumerate().map(move |(k, f)| {
            let m = self.multipliers.as_ref().and_then(|v| v.get(k).copied()).unwrap_or(1.0);
            let o = self.offsets.as_ref().and_then(|v| v.get(k).copied()).unwrap_or(0.0);
            (self.joints[0].as_str(), f.as_str(), m, o)
        })
    }
}

/// The parsed sidecar, names still unresolved.
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sidecar {
    /// Palm link.
    pub palm: Option<String>,
    /// Approach axis, palm frame.
    pub approach: Option<[f64; 3]>,
    /// Opening direction, palm frame.
    pub opening: Option<[f64; 3]>,
    /// Fingers.
    #[serde(default)]
    pub finger: Vec<FingerSpec>,
    /// Desired contact surfaces.
    #[serde(default)]
    pub contact_surface: Vec<ContactSurfaceSpec>,
    /// Region overrides, link name -> region name.
    #[serde(default)]
    pub regions: BTreeMap<String, String>,
    /// Initial values of actuated DOFs, by driving joint name.
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    /// Joints driven together as one DOF.
    #[serde(default)]
    pub coupling: Vec<CouplingSpec>,
    /// The file it was read from (for error messages); not part of the schema.
    #[serde(skip)]
    pub file: String,
}

impl Sidecar {
    /// Parses sidecar text; `file` names it in errors.
    ///
    /// ```
    /// use dexplan_geometry::robot::sidecar::Sidecar;
    /// let s = Sidecar::parse("palm = 'base'\n[[finger]]\ntip = 'a'\n", "hand.toml").unwrap();
    /// assert_eq!(s.finger[0].tip, "a");
    /// let e = Sidecar::parse("plam = 'base'", "hand.toml").unwrap_err().to_string();
    /// assert!(e.contains("hand.toml") && e.contains("plam"));
    /// ```
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let origin = Origin::file(file);
        let mut s: Sidecar = toml::from_str(text).map_err(|e| {
            let line = e.span().map(|sp| text.bytes().take(sp.start).filter(|&b| b == b'\n').count() + 1);
            let origin = match line {
                Some(l) => origin.at_line(l),
                None => origin.clone(),
            };
            GeometryError::parse(&origin, format!("invalid hand sidecar: {}", e.message()))
        })?;
        s.file = file.to_string();
        let check = |v: &Option<[f64; 3]>, key: &str| -> Result<()> {
            if let Some(v) = v
                && !(v.iter().all(|x| x.is_finite()) && v.iter().map(|x| x * x).sum::<f64>() > 1e-24)
            {
                return Err(s.error(format!("{key}: must be a non-zero finite 3-vector, got {v:?}")));
            }
            Ok(())
        };
        check(&s.approach, "approach")?;
        check(&s.opening, "opening")?;
        for (i, c) in s.contact_surface.iter().enumerate() {
            check(&c.normal, &format!("contact_surface[{i}].normal"))?;
            if let Some(a) = c.max_angle_deg
                && !(a.is_finite() && (0.0..=180.0).contains(&a))
            {
                return Err(
                    s.error(format!("contact_surface[{i}].max_angle_deg: must be in [0, 180], got {a}"))
                );
            }
        }
        for (i, c) in s.coupling.iter().enumerate() {
            let followers = c.joints.len().saturating_sub(1);
            if followers == 0 {
                return Err(s.error(format!("coupling[{i}].joints: name a leader and at least one follower")));
            }
            for (key, v) in [("multipliers", &c.multipliers), ("offsets", &c.offsets)] {
                if let Some(v) = v {
                    if v.len() != followers {
                        return Err(s.error(format!(
                            "coupling[{i}].{key}: {} values for {followers} following joint(s)",
                            v.len()
                        )));
                    }
                    if v.iter().any(|x| !x.is_finite()) {
                        return Err(s.error(format!("coupling[{i}].{key}: values must be finite")));
                    }
                }
            }
            if c.multipliers.as_ref().is_some_and(|m| m.contains(&0.0)) {
                return Err(
                    s.error(format!("coupling[{i}].multipliers: a multiplier of 0 freezes the joint"))
                );
            }
        }
        Ok(s)
    }

    /// A model error located in this sidecar file.
    pub fn error(&self, message: String) -> GeometryError {
        GeometryError::Model { origin: Origin::file(self.file.clone()), message }
    }
}
