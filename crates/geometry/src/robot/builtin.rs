//! Built-in hands: URDF + sidecar written by this project (see
//! `assets/hands/`), embedded into the crate.
//!
//! | name | DOFs (joints) | thesis | notes |
//! |---|---|---|---|
//! | `parallel-curved` | 1 (2) | ch. 2 | parallel jaws, curved (cylindrical) fingertip pads, width 1-3 cm, d0 = 2 cm |
//! | `parallel-jaw` | 1 (2) | ch. 2-3 | flat two-finger gripper, 0-8.5 cm |
//! | `barrett-bh8-282` | 4 (8) | ch. 4-6 | BarrettHand with its mimic couplings |
//! | `barrett-8dof` | 8 (8) | ch. 4 | the same without couplings |
//! | `three-finger-9dof` | 9 (9) | ch. 7, 9 | joints in [-90, 90] deg |
//! | `four-finger-12dof` | 12 (12) | ch. 7-9 | J1 [-10, 135], J2 [-45, 45], J3 [-10, 170] deg |
//! | `planar-two-finger` | 4 (4) | ch. 7-8 | planar fingers |
//! | `ur5` | 6 (6) | ch. 10 | UR5 arm from its DH parameters |
//!
//! Joint values of the parallel grippers are half the jaw width.
//!
//! **The gripper zoo** (`assets/hands/zoo/`): URDFs written in the styles
//! vendors ship them, loaded *without* a sidecar (except `zoo/independent-jaws`,
//! whose sidecar couples its jaws), their meshes embedded under
//! `package://zoo/meshes/...`. Dimensions from the vendors' data sheets (cited
//! in each URDF):
//!
//! | name | DOFs (joints) | opening | style |
//! |---|---|---|---|
//! | `zoo/thesis-curved` | 1 (2) | 1-3 cm | thesis ch. 2 gripper: prismatic carriages, curved OBJ fingertips |
//! | `zoo/flat-2f85` | 1 (6) | 0-8.5 cm | Robotiq 2F-85 class: four-bar linkages as mimic joints, q = 0 open, `drake:`/`gazebo`/`transmission`, COLLADA visual |
//! | `zoo/franka-hand` | 1 (2) | 0-8 cm | Franka Hand class: flange + hand at -45 deg, 5.35 cm prismatic fingers, q = 0 closed |
//! | `zoo/independent-jaws` | 1 (2) | 0-6 cm | two actuated jaws coupled by the sidecar's `[[coupling]]` |

use std::path::Path;

use super::geometry::MeshSource;
use super::sidecar::Sidecar;
use super::{HandModel, LoadOptions, RobotModel};
use crate::error::{GeometryError, Result};

/// (name, URDF, sidecar TOML).
const HANDS: &[(&str, &str, Option<&str>)] = &[
    (
        "parallel-curved",
        include_str!("../../../../assets/hands/parallel-curved.urdf"),
        Some(include_str!("../../../../assets/hands/parallel-curved.toml")),
    ),
    (
        "parallel-jaw",
        include_str!("../../../../assets/hands/parallel-jaw.urdf"),
        Some(include_str!("../../../../assets/hands/parallel-jaw.toml")),
    ),
    (
        "barrett-bh8-282",
        include_str!("../../../../assets/hands/barrett-bh8-282.urdf"),
        Some(include_str!("../../../../assets/hands/barrett-bh8-282.toml")),
    ),
    (
        "barrett-8dof",
        include_str!("../../../../assets/hands/barrett-8dof.urdf"),
        Some(include_str!("../../../../assets/hands/barrett-8dof.toml")),
    ),
    (
        "three-finger-9dof",
        include_str!("../../../../assets/hands/three-finger-9dof.urdf"),
        Some(include_str!("../../../../assets/hands/three-finger-9dof.toml")),
    ),
    (
        "four-finger-12dof",
        include_str!("../../../../assets/hands/four-finger-12dof.urdf"),
        Some(include_str!("../../../../assets/hands/four-finger-12dof.toml")),
    ),
    (
        "planar-two-finger",
        include_str!("../../../../assets/hands/planar-two-finger.urdf"),
        Some(include_str!("../../../../assets/hands/planar-two-finger.toml")),
    ),
    (
        "ur5",
        include_str!("../../../../assets/hands/ur5.urdf"),
        Some(include_str!("../../../../assets/hands/ur5.toml")),
    ),
    ("zoo/thesis-curved", include_str!("../../../../assets/hands/zoo/thesis-curved.urdf"), None),
    ("zoo/flat-2f85", include_str!("../../../../assets/hands/zoo/flat-2f85.urdf"), None),
    ("zoo/franka-hand", include_str!("../../../../assets/hands/zoo/franka-hand.urdf"), None),
    (
        "zoo/independent-jaws",
        include_str!("../../../../assets/hands/zoo/independent-jaws.urdf"),
        Some(include_str!("../../../../assets/hands/zoo/independent-jaws.toml")),
    ),
];

/// Mesh files of the zoo hands, by the `package://` reference their URDFs use.
const ZOO_MESHES: &[(&str, &[u8])] = &[
    (
        "package://zoo/meshes/flat-2f85-base.dae",
        include_bytes!("../../../../assets/hands/zoo/meshes/flat-2f85-base.dae"),
    ),
    (
        "package://zoo/meshes/flat-2f85-inner-finger.stl",
        include_bytes!("../../../../assets/hands/zoo/meshes/flat-2f85-inner-finger.stl"),
    ),
    (
        "package://zoo/meshes/thesis-curved-fingertip.obj",
        include_bytes!("../../../../assets/hands/zoo/meshes/thesis-curved-fingertip.obj"),
    ),
];

const NAMES: &[&str] = &[
    "parallel-curved",
    "parallel-jaw",
    "barrett-bh8-282",
    "barrett-8dof",
    "three-finger-9dof",
    "four-finger-12dof",
    "planar-two-finger",
    "ur5",
    "zoo/thesis-curved",
    "zoo/flat-2f85",
    "zoo/franka-hand",
    "zoo/independent-jaws",
];

/// Names of the built-in hands.
///
/// ```
/// assert!(dexplan_geometry::robot::builtin_hands().contains(&"barrett-bh8-282"));
/// ```
pub fn builtin_hands() -> &'static [&'static str] {
    NAMES
}

/// Names of the zoo hands (the built-in hands whose names start with `zoo/`).
///
/// ```
/// assert!(dexplan_geometry::robot::zoo_hands().contains(&"zoo/flat-2f85"));
/// ```
pub fn zoo_hands() -> Vec<&'static str> {
    NAMES.iter().copied().filter(|n| n.starts_with("zoo/")).collect()
}

/// The embedded URDF and sidecar text of a built-in hand (the sidecar is
/// empty for zoo hands that have none).
pub fn builtin_hand_sources(name: &str) -> Option<(&'static str, &'static str)> {
    HANDS.iter().find(|(n, _, _)| *n == name).map(|(_, u, t)| (*u, t.unwrap_or("")))
}

fn unknown(name: &str) -> GeometryError {
    GeometryError::invalid(format!("unknown built-in hand '{name}' (known: {})", NAMES.join(", ")))
}

impl RobotModel {
    /// The kinematic model of a built-in hand (see [`builtin_hands`]).
    pub fn builtin(name: &str) -> Result<Self> {
        let (urdf, _) = builtin_hand_sources(name).ok_or_else(|| unknown(name))?;
        let options = LoadOptions::default();
        let src = MeshSource { base: None::<&Path>, options: &options, embedded: ZOO_MESHES };
        Self::load_urdf(urdf, &format!("<builtin>/{name}.urdf"), src)
    }
}

impl HandModel {
    /// A built-in hand with its sidecar semantics (see [`builtin_hands`]).
    ///
    /// ```
    /// use dexplan_geometry::robot::HandModel;
    /// let hand = HandModel::builtin("parallel-curved").unwrap();
    /// assert_eq!(hand.num_dofs(), 1);
    /// assert_eq!(hand.initial_q()[0], 0.01); // d0 = 2 cm
    /// assert!(HandModel::builtin("no-such-hand").is_err());
    /// ```
    pub fn builtin(name: &str) -> Result<Self> {
        let toml = HANDS.iter().find(|(n, _, _)| *n == name).ok_or_else(|| unknown(name))?.2;
        let robot = RobotModel::builtin(name)?;
        let sidecar = toml.map(|t| Sidecar::parse(t, &format!("<builtin>/{name}.toml"))).transpose()?;
        Self::new(robot, sidecar.as_ref())
    }
}
