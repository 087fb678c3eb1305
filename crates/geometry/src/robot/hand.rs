//! `HandModel`: a robot plus grasp semantics, and `HandConfig`.
//!
//! Semantics are inferred from the kinematic tree (see [`super::infer`] for
//! the rules: fingertips, parallel-linkage knuckles, pads, approach axis,
//! opening direction and range) and overridden by a sidecar (see
//! [`super::sidecar`]), which may also couple actuated joints into one DOF:
//! * palm: the root link (the sidecar may name a link rigidly attached to the root);
//! * fingers: the chain palm -> tip of every inferred (or listed) fingertip;
//! * regions: links rigidly attached to the palm are `Palm`, tips
//!   `Fingertip`, the link before a tip `Distal` on fingers of three or more
//!   links, other finger links `Proximal`;
//! * desired contact surfaces (thesis ch. 2, "finger contact surfaces"):
//!   the inferred pads of the fingertips.

use std::path::Path;

use nalgebra::{DVector, Isometry3, Unit, Vector3};
use serde::{Deserialize, Serialize};

use super::infer::{self, Excluded};
use super::sidecar::{CouplingSpec, Sidecar};
use super::{JointKind, LoadOptions, RobotModel};
use crate::error::{GeometryError, Result};

/// A hand configuration: palm pose and actuated DOFs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandConfig {
    /// `world_from_palm`.
    pub palm: Isometry3<f64>,
    /// Actuated DOFs (`q_act`, [`RobotModel::dofs`] order).
    pub q: DVector<f64>,
}

/// Surface region of a link, used for weight shaping (thesis ch. 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Region {
    /// The palm and links rigidly attached to it.
    Palm,
    /// Proximal finger links.
    Proximal,
    /// Distal (intermediate) finger links.
    Distal,
    /// Fingertip links.
    Fingertip,
    /// Anything else (e.g. links above the palm).
    Other,
}

impl Region {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "palm" => Self::Palm,
            "proximal" => Self::Proximal,
            "distal" => Self::Distal,
            "fingertip" => Self::Fingertip,
            "other" => Self::Other,
            _ => return None,
        })
    }
}

/// A finger: the chain from the palm (exclusive) to its tip (inclusive).
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    /// Finger name.
    pub name: String,
    /// Fingertip link.
    pub tip: usize,
    /// Links from the palm's child to the tip.
    pub links: Vec<usize>,
    /// Movable joints on the chain (palm side first).
    pub joints: Vec<usize>,
    /// Actuated DOFs that move this finger (sorted, unique).
    pub dofs: Vec<usize>,
}

/// A desired contact surface: the part of a link's geometry meant to touch the object.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSurface {
    /// Link index.
    pub link: usize,
    /// Index of the collision element, or all of them.
    pub geometry: Option<usize>,
    /// Outward normal direction (link frame) of the surface, or any direction.
    pub normal: Option<Unit<Vector3<f64>>>,
    /// Half-angle of the normal cone (rad).
    pub max_angle: f64,
}

impl ContactSurface {
    /// Whether a surface point of `link`, element `geometry`, with link-frame
    /// normal `normal_in_link` belongs to this contact surface.
    pub fn contains(&self, link: usize, geometry: usize, normal_in_link: &Vector3<f64>) -> bool {
        link == self.link
            && self.geometry.is_none_or(|g| g == geometry)
            && self.normal.is_none_or(|n| n.dot(normal_in_link) >= self.max_angle.cos() - 1e-12)
    }
}

/// A hand: robot model plus grasp semantics.
#[derive(Debug, Clone)]
pub struct HandModel {
    pub(crate) robot: RobotModel,
    palm: usize,
    root_from_palm: Isometry3<f64>,
    fingers: Vec<Finger>,
    regions: Vec<Region>,
    contact_surfaces: Vec<ContactSurface>,
    approach: Unit<Vector3<f64>>,
    opening: Option<Unit<Vector3<f64>>>,
    initial_q: DVector<f64>,
    guesses: Guesses,
}

/// What [`HandModel`] inferred rather than read from a sidecar.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Guesses {
    /// Fingers were inferred (no `[[finger]]` in the sidecar).
    pub fingers: bool,
    /// Leaf links set aside as parallel-linkage knuckles.
    pub excluded_tips: Vec<Excluded>,
    /// Contact surfaces (pads) were inferred.
    pub pads: bool,
    /// The approach axis was inferred.
    pub approach: bool,
    /// The opening direction was inferred.
    pub opening: bool,
    /// Couplings applied from the sidecar.
    pub couplings: Vec<CouplingSpec>,
    /// Gap between the first two fingers' pads with every DOF at its lower
    /// and at its upper limit (m); `None` unless the hand has two fingers,
    /// an opening direction and finite limits.
    pub opening_range: Option<[f64; 2]>,
}

fn has_geometry(robot: &RobotModel, l: usize) -> bool {
    !robot.links[l].collisions.is_empty() || !robot.links[l].visuals.is_empty()
}

impl HandModel {
    /// Loads a URDF file and, if present, the sidecar `<stem>.toml` next to it.
    pub fn from_urdf_file(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Self> {
        Self::from_urdf_file_with_sidecar(path, None, options)
    }

    /// Loads a URDF file with the sidecar `sidecar` (`None`: `<stem>.toml`
    /// next to the URDF, if present).
    pub fn from_urdf_file_with_sidecar(
        path: impl AsRef<Path>,
        sidecar: Option<&Path>,
        options: &LoadOptions,
    ) -> Result<Self> {
        let path = path.as_ref();
        let robot = RobotModel::from_urdf_file(path, options)?;
        let side = match sidecar {
            Some(s) => Some(s.to_path_buf()),
            None => Some(path.with_extension("toml")).filter(|s| s.is_file()),
        };
        let sidecar = match side {
            Some(side) => {
                let text = std::fs::read_to_string(&side)
                    .map_err(|e| GeometryError::io(side.display().to_string(), &e))?;
                Some(Sidecar::parse(&text, &side.display().to_string())?)
            }
            None => None,
        };
        Self::new(robot, sidecar.as_ref())
    }

    /// A built-in hand by name (see [`super::builtin_hands`]) or a URDF path.
    pub fn load(name_or_path: &str) -> Result<Self> {
        if super::builtin_hands().contains(&name_or_path) {
            Self::builtin(name_or_path)
        } else if Path::new(name_or_path).is_file() {
            Self::from_urdf_file(name_or_path, &LoadOptions::default())
        } else {
            Err(GeometryError::invalid(format!(
                "'{name_or_path}' is neither a built-in hand ({}) nor an existing URDF file",
                super::builtin_hands().join(", ")
            )))
        }
    }

    /// A hand from a robot model and an optional sidecar.
    pub fn new(mut robot: RobotModel, sidecar: Option<&Sidecar>) -> Result<Self> {
        let empty = Sidecar { file: "<no sidecar>".into(), ..Sidecar::default() };
        let sc = sidecar.unwrap_or(&empty);
        for (i, c) in sc.coupling.iter().enumerate() {
            for (leader, follower, m, o) in c.relations() {
                robot.couple(leader, follower, m, o).map_err(|e| sc.error(format!("coupling[{i}]: {e}")))?;
            }
        }
        let mut guesses = Guesses { couplings: sc.coupling.clone(), ..Guesses::default() };
        let link = |name: &str, element: &str| {
            robot.link_index(name).ok_or_else(|| {
                sc.error(format!(
                    "{element}: unknown link '{name}' (robot '{}' from {})",
                    robot.name, robot.source
                ))
            })
        };
        let palm = match &sc.palm {
            Some(p) => link(p, "palm")?,
            None => 0,
        };
        let mut root_from_palm = Isometry3::identity();
        let mut cur = palm;
        while let Some(ji) = robot.links[cur].parent_joint {
            let j = &robot.joints[ji];
            if j.kind != JointKind::Fixed {
                return Err(sc.error(format!(
                    "palm: link '{}' is moved by joint '{}'; the palm must be rigidly attached to the root",
                    robot.links[palm].name, j.name
                )));
            }
            root_from_palm = j.parent_from_joint * root_from_palm;
            cur = j.parent;
        }
        let tips: Vec<(Option<String>, usize)> = if sc.finger.is_empty() {
            let (tips, excluded) = infer::infer_tips(&robot, palm);
            guesses.fingers = true;
            guesses.excluded_tips = excluded;
            tips.into_iter().map(|t| (None, t)).collect()
        } else {
            let mut v = Vec::new();
            for (i, f) in sc.finger.iter().enumerate() {
                let t = link(&f.tip, &format!("finger[{i}].tip"))?;
                if t == palm || !robot.is_ancestor(palm, t) {
                    return Err(sc.error(format!("finger[{i}].tip: link '{}' is not below the palm", f.tip)));
                }
                v.push((f.name.clone(), t));
            }
            v
        };
        let fingers: Vec<Finger> =
            tips.iter().map(|(n, t)| finger_chain(&robot, palm, *t, n.clone())).collect();
        let regions = infer_regions(&robot, palm, &fingers, sc, &link)?;
        let tip_links: Vec<usize> = fingers.iter().map(|f| f.tip).collect();
        let approach = match sc.approach.and_then(|a| Unit::try_new(Vector3::from(a), 1e-12)) {
            Some(a) => a,
            None => {
                guesses.approach = true;
                infer::infer_approach(&robot, palm, &tip_links)
            }
        };
        let contact_surfaces = if sc.contact_surface.is_empty() {
            guesses.pads = true;
            infer::infer_pads(&robot, palm, &tip_links, &approach)
        } else {
            let mut v = Vec::new();
            for (i, c) in sc.contact_surface.iter().enumerate() {
                let l = link(&c.link, &format!("contact_surface[{i}].link"))?;
                if let Some(g) = c.geometry
                    && g >= robot.links[l].collisions.len()
                {
                    return Err(sc.error(format!(
                        "contact_surface[{i}].geometry: link '{}' has {} <collision> elements, index {g} given",
                        c.link,
                        robot.links[l].collisions.len()
                    )));
                }
                let normal = c.normal.and_then(|n| Unit::try_new(Vector3::from(n), 1e-12));
                let max_angle = c.max_angle_deg.unwrap_or(60.0).to_radians();
                v.push(ContactSurface { link: l, geometry: c.geometry, normal, max_angle });
            }
            v
        };
        let opening = match sc.opening {
            Some(o) => Unit::try_new(Vector3::from(o), 1e-12),
            None => {
                guesses.opening = true;
                infer::infer_opening(&robot, palm, &tip_links, &contact_surfaces, &approach)
            }
        };
        if let Some(o) = &opening {
            let (lo, hi) = robot.dof_limits();
            if lo.iter().chain(&hi).all(|v| v.is_finite()) {
                let gap = |q: &[f64]| infer::pad_gap(&robot, palm, &tip_links, &contact_surfaces, o, q);
                if let (Some(a), Some(b)) = (gap(&lo), gap(&hi)) {
                    guesses.opening_range = Some([a, b]);
                }
            }
        }
        let mut initial_q = DVector::zeros(robot.num_dofs());
        robot.dof_centres(initial_q.as_mut_slice())?;
        for (name, &value) in &sc.initial {
            let element = format!("initial.{name}");
            let Some(d) = robot.dof_index(name) else {
                let msg = if robot.joint_index(name).is_some() {
                    format!("{element}: joint '{name}' is not actuated (fixed or mimic-driven)")
                } else {
                    format!(
                        "{element}: unknown joint '{name}' (robot '{}' from {})",
                        robot.name, robot.source
                    )
                };
                return Err(sc.error(msg));
            };
            let dof = &robot.dofs[d];
            if !(value.is_finite() && value >= dof.lower && value <= dof.upper) {
                return Err(sc.error(format!(
                    "{element}: value {value} is outside the limits [{}, {}]",
                    dof.lower, dof.upper
                )));
            }
            initial_q[d] = value;
        }
        Ok(Self {
            robot,
            palm,
            root_from_palm,
            fingers,
            regions,
            contact_surfaces,
            approach,
            opening,
            initial_q,
            guesses,
        })
    }

    /// What was inferred rather than read from the sidecar, and the opening range.
    pub fn guesses(&self) -> &Guesses {
        &self.guesses
    }

    /// Warnings of the URDF loader (see [`RobotModel::warnings`]).
    pub fn warnings(&self) -> &[String] {
        self.robot.warnings()
    }

    /// The kinematic model.
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// Hand name (the URDF robot name).
    pub fn name(&self) -> &str {
        self.robot.name()
    }

    /// Number of actuated DOFs (length of [`HandConfig::q`]).
    pub fn num_dofs(&self) -> usize {
        self.robot.num_dofs()
    }

    /// Palm link index.
    pub fn palm_link(&self) -> usize {
        self.palm
    }

    /// `root_from_palm` (constant: the palm is rigidly attached to the root).
    pub fn root_from_palm(&self) -> &Isometry3<f64> {
        &self.root_from_palm
    }

    /// Fingers.
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// Fingertip link of every finger.
    pub fn fingertip_links(&self) -> Vec<usize> {
        self.fingers.iter().map(|f| f.tip).collect()
    }

    /// Region of every link (indexed by link).
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// Desired contact surfaces.
    pub fn contact_surfaces(&self) -> &[ContactSurface] {
        &self.contact_surfaces
    }

    /// Approach axis (unit, palm frame).
    pub fn approach_axis(&self) -> Unit<Vector3<f64>> {
        self.approach
    }

    /// Opening direction of a parallel gripper (unit, palm frame), if any.
    pub fn opening_direction(&self) -> Option<Unit<Vector3<f64>>> {
        self.opening
    }

    /// Initial actuated DOFs: the sidecar's `[initial]` values, else the middle of each range.
    pub fn initial_q(&self) -> &DVector<f64> {
        &self.initial_q
    }

    /// A configuration with the palm at `world_from_palm` and the initial DOFs.
    pub fn initial_config(&self, world_from_palm: Isometry3<f64>) -> HandConfig {
        HandConfig { palm: world_from_palm, q: self.initial_q.clone() }
    }

    /// `world_from_root` for a configuration.
    pub fn world_from_root(&self, config: &HandConfig) -> Isometry3<f64> {
        config.palm * self.root_from_palm.inverse()
    }

    /// `world_from_link` of every link for a configuration; `out` has one slot
    /// per link. Does not allocate.
    pub fn link_poses(&self, config: &HandConfig, out: &mut [Isometry3<f64>]) -> Result<()> {
        self.robot.link_poses(&self.world_from_root(config), config.q.as_slice(), out)
    }

    /// Index of the finger whose chain contains `link` (the first one for shared links).
    pub fn finger_of_link(&self, link: usize) -> Option<usize> {
        self.fingers.iter().position(|f| f.links.contains(&link))
    }
}

fn finger_chain(robot: &RobotModel, palm: usize, tip: usize, name: Option<String>) -> Finger {
    let mut links = Vec::new();
    let mut cur = tip;
    while cur != palm {
        links.push(cur);
        cur = robot.parent_link(cur).expect("tips are below the palm");
    }
    links.reverse();
    let joints: Vec<usize> = links
        .iter()
        .filter_map(|&l| robot.links[l].parent_joint)
        .filter(|&j| robot.joints[j].kind != JointKind::Fixed)
        .collect();
    let mut dofs: Vec<usize> =
        joints.iter().filter_map(|&j| robot.joints[j].coupling.map(|c| c.dof)).collect();
    dofs.sort_unstable();
    dofs.dedup();
    Finger { name: name.unwrap_or_else(|| robot.links[tip].name.clone()), tip, links, joints, dofs }
}

fn infer_regions(
    robot: &RobotModel,
    palm: usize,
    fingers: &[Finger],
    sc: &Sidecar,
    link: &dyn Fn(&str, &str) -> Result<usize>,
) -> Result<Vec<Region>> {
    let n = robot.num_links();
    let mut regions = vec![Region::Other; n];
    for (l, r) in regions.iter_mut().enumerate() {
        // Rigidly attached to the palm (or above it), or the palm itself.
        let mut cur = l;
        let mut rigid = true;
        while cur != palm {
            match robot.links[cur].parent_joint {
                Some(ji) if robot.joints[ji].kind == JointKind::Fixed => cur = robot.joints[ji].parent,
                Some(_) => {
                    rigid = false;
                    break;
                }
                None => break,
            }
        }
        if rigid && (robot.is_ancestor(palm, l) || robot.is_ancestor(l, palm)) {
            *r = Region::Palm;
        }
    }
    for f in fingers {
        let with_geom: Vec<usize> = f.links.iter().copied().filter(|&l| has_geometry(robot, l)).collect();
        for (k, &l) in with_geom.iter().enumerate() {
            if regions[l] == Region::Palm {
                continue;
            }
            regions[l] = if l == f.tip {
                Region::Fingertip
            } else if with_geom.len() >= 3 && k + 2 == with_geom.len() {
                Region::Distal
            } else {
                Region::Proximal
            };
        }
        regions[f.tip] = Region::Fingertip;
    }
    for (name, value) in &sc.regions {
        let l = link(name, &format!("regions.{name}"))?;
        regions[l] = Region::parse(value).ok_or_else(|| {
            sc.error(format!(
                "regions.{name}: unknown region '{value}' (expected palm, proximal, distal, fingertip or other)"
            ))
        })?;
    }
    Ok(regions)
}
