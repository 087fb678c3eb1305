//! Robot and hand models: URDF kinematics, point Jacobians, grasp semantics
//! and sampled hand surfaces.
//!
//! * [`RobotModel`] is a kinematic tree loaded from URDF (revolute,
//!   continuous, prismatic and fixed joints; `mimic` couplings; box,
//!   cylinder, sphere, capsule and STL/OBJ mesh geometry). Two coordinate
//!   sets are kept apart everywhere:
//!   - **joint coordinates** `q_joints`: one value per movable (non-fixed)
//!     joint, in [`RobotModel::movable_joints`] order;
//!   - **actuated DOFs** `q_act`: one value per independent motor, i.e. per
//!     movable joint that is not a mimic joint, in [`RobotModel::dofs`]
//!     order. A mimic joint follows `q_j = multiplier * q_src + offset`
//!     (chains of mimics are resolved to the driving DOF).
//!
//!   A BarrettHand BH8-282 has 8 movable joints and 4 actuated DOFs.
//!   Forward kinematics ([`RobotModel::link_poses`]) and the 6 x n_act point
//!   Jacobian ([`RobotModel::point_jacobian`]) take actuated DOFs and do not
//!   allocate.
//! * The joint-centre manipulability of thesis ch. 4 (Sec. 4.2) and ch. 9
//!   (eq. 9.1): `Q_h(q) = -0.5 * sum_j ((q_j - qbar_j) / (q_max,j - q_min,j))^2`
//!   over the movable joints with finite limits,
//!   [`RobotModel::joint_centre_manipulability`] and its gradient.
//! * [`HandModel`] adds grasp semantics (palm link, finger chains, fingertip
//!   links, the desired contact surfaces of thesis ch. 2, approach axis,
//!   opening direction), inferred from the tree and overridable by a sidecar
//!   `<hand>.toml` (schema in [`sidecar`]).
//! * [`HandSurface`] samples points with outward normals, region tags and
//!   weights on the link surfaces plus one oriented box per link (ch. 5-6:
//!   `N_p` points, `N_b` boxes) and poses them for a [`HandConfig`] without
//!   allocating.
//! * Built-in hands written by this project live in `assets/hands/` and are
//!   listed by [`builtin_hands`].

mod builtin;
mod coupling;
mod geometry;
mod hand;
mod infer;
mod jacobian;
mod kinematics;
pub mod sidecar;
mod sidecar_write;
mod surface;
mod urdf;
mod urdf_filter;

use nalgebra::{Isometry3, Point3, Unit, Vector3};

pub use builtin::{builtin_hand_sources, builtin_hands, zoo_hands};
pub use geometry::{LinkGeometry, Shape};
pub use hand::{ContactSurface, Finger, Guesses, HandConfig, HandModel, Region};
pub use infer::Excluded;
pub use surface::{HandSurface, LinkBox, PosedSurface, SampleCount, SurfaceOptions};

/// How a URDF's external files are found.
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    /// Directories searched for `package://<pkg>/...` references: each entry
    /// is either a directory that contains `<pkg>/` or the package directory
    /// itself (its last component equal to `<pkg>`). After these, the URDF's
    /// folder and its parent are tried.
    pub package_paths: Vec<std::path::PathBuf>,
    /// Skip `<visual>` geometry entirely (collision geometry is always
    /// loaded). Useful for vendor URDFs whose visual meshes use formats
    /// dexplan does not read (e.g. COLLADA).
    pub skip_visuals: bool,
}

/// The type of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rigid connection; no coordinate.
    Fixed,
    /// Rotation about the axis (rad), with limits.
    Revolute,
    /// Rotation about the axis (rad), without limits.
    Continuous,
    /// Translation along the axis (m), with limits.
    Prismatic,
}

/// How a movable joint's coordinate follows the actuated DOFs:
/// `q_joint = multiplier * q_act[dof] + offset`. Actuated joints have
/// multiplier 1 and offset 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Index of the driving actuated DOF.
    pub dof: usize,
    /// Multiplier of the (resolved) mimic relation.
    pub multiplier: f64,
    /// Offset of the (resolved) mimic relation (rad or m).
    pub offset: f64,
}

/// A joint of the kinematic tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Joint name from the URDF.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// `parent_from_joint`: the joint `<origin>`; the child link frame equals
    /// the joint frame moved by the joint coordinate.
    pub parent_from_joint: Isometry3<f64>,
    /// Unit joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad or m; `-inf` for continuous joints).
    pub lower: f64,
    /// Upper limit (rad or m; `+inf` for continuous joints).
    pub upper: f64,
    /// Effort limit from the URDF (N or N m; 0 when not given).
    pub effort: f64,
    /// Velocity limit from the URDF (rad/s or m/s; 0 when not given).
    pub velocity: f64,
    /// Index into the joint-coordinate vector (`None` for fixed joints).
    pub coordinate: Option<usize>,
    /// Resolved coupling to the actuated DOFs (`None` for fixed joints).
    pub coupling: Option<Coupling>,
    /// Name of the joint this one mimics, as written in the URDF.
    pub mimics: Option<String>,
}

/// Mass properties of a link (from `<inertial>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub center_of_mass: Point3<f64>,
}

/// A link of the kinematic tree.
#[derive(Debug, Clone)]
pub struct Link {
    /// Link name from the URDF.
    pub name: String,
    /// The joint whose child this link is (`None` for the root).
    pub parent_joint: Option<usize>,
    /// Joints whose parent this link is.
    pub child_joints: Vec<usize>,
    /// Mass properties, when the URDF gives a positive mass.
    pub inertial: Option<Inertial>,
    /// Collision geometry in the link frame.
    pub collisions: Vec<LinkGeometry>,
    /// Visual geometry in the link frame (empty with [`LoadOptions::skip_visuals`]).
    pub visuals: Vec<LinkGeometry>,
}

/// An actuated degree of freedom (a motor).
#[derive(Debug, Clone)]
pub struct Dof {
    /// Name: that of the driving (non-mimic) joint.
    pub name: String,
    /// Index of the driving joint.
    pub joint: usize,
    /// Lower limit: the driving joint's, tightened by the limits its mimic
    /// joints imply when that leaves a non-empty range.
    pub lower: f64,
    /// Upper limit (see `lower`).
    pub upper: f64,
}

/// A kinematic tree loaded from URDF.
///
/// Links are stored in topological order (the root is link 0, every parent
/// before its children); joint `i` is the parent joint of link `i + 1`.
#[derive(Debug, Clone)]
pub struct RobotModel {
    pub(crate) name: String,
    pub(crate) source: String,
    pub(crate) links: Vec<Link>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) movable: Vec<usize>,
    pub(crate) dofs: Vec<Dof>,
    pub(crate) warnings: Vec<String>,
}

impl RobotModel {
    /// Robot name (the `<robot name>` attribute).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Where the model came from (file path, or the name given for a string).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// What the loader skipped or could not read without failing: ignored
    /// extension elements (`<gazebo>`, `<transmission>`, `drake:*`, ...) and
    /// unreadable visual meshes. Library code never prints them.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Links in topological order (root first).
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Joints; joint `i` is the parent joint of link `i + 1`.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Actuated DOFs, the order of every `q_act` vector.
    pub fn dofs(&self) -> &[Dof] {
        &self.dofs
    }

    /// Indices of the movable joints, the order of every `q_joints` vector.
    pub fn movable_joints(&self) -> &[usize] {
        &self.movable
    }

    /// Number of links.
    pub fn num_links(&self) -> usize {
        self.links.len()
    }

    /// Number of movable joints (length of `q_joints`).
    pub fn num_joint_coords(&self) -> usize {
        self.movable.len()
    }

    /// Number of actuated DOFs (length of `q_act`).
    pub fn num_dofs(&self) -> usize {
        self.dofs.len()
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Index of the actuated DOF driven by the joint called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }

    /// The parent link of `link` (`None` for the root or an index out of range).
    pub fn parent_link(&self, link: usize) -> Option<usize> {
        let j = self.links.get(link)?.parent_joint?;
        Some(self.joints[j].parent)
    }

    /// Whether `ancestor` is `link` or one of its ancestors.
    pub fn is_ancestor(&self, ancestor: usize, link: usize) -> bool {
        let mut cur = Some(link);
        while let Some(l) = cur {
            if l == ancestor {
                return true;
            }
            cur = self.parent_link(l);
        }
        false
    }

    /// Lower and upper limits of the actuated DOFs.
    pub fn dof_limits(&self) -> (Vec<f64>, Vec<f64>) {
        (self.dofs.iter().map(|d| d.lower).collect(), self.dofs.iter().map(|d| d.upper).collect())
    }
}
