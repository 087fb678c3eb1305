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

use std::path::Path;

use super::sidecar::Sidecar;
use super::{HandModel, RobotModel};
use crate::error::{GeometryError, Result};

/// (name, URDF, sidecar TOML).
const HANDS: &[(&str, &str, &str)] = &[
    (
        "parallel-curved",
        include_str!("../../../../assets/hands/parallel-curved.urdf"),
        include_str!("../../../../assets/hands/parallel-curved.toml"),
    ),
    (
        "parallel-jaw",
        include_str!("../../../../assets/hands/parallel-jaw.urdf"),
        include_str!("../../../../assets/hands/parallel-jaw.toml"),
    ),
    (
        "barrett-bh8-282",
        include_str!("../../../../assets/hands/barrett-bh8-282.urdf"),
        include_str!("../../../../assets/hands/barrett-bh8-282.toml"),
    ),
    (
        "barrett-8dof",
        include_str!("../../../../assets/hands/barrett-8dof.urdf"),
        include_str!("../../../../assets/hands/barrett-8dof.toml"),
    ),
    (
        "three-finger-9dof",
        include_str!("../../../../assets/hands/three-finger-9dof.urdf"),
        include_str!("../../../../assets/hands/three-finger-9dof.toml"),
    ),
    (
        "four-finger-12dof",
        include_str!("../../../../assets/hands/four-finger-12dof.urdf"),
        include_str!("../../../../assets/hands/four-finger-12dof.toml"),
    ),
    (
        "planar-two-finger",
        include_str!("../../../../assets/hands/planar-two-finger.urdf"),
        include_str!("../../../../assets/hands/planar-two-finger.toml"),
    ),
    (
        "ur5",
        include_str!("../../../../assets/hands/ur5.urdf"),
        include_str!("../../../../assets/hands/ur5.toml"),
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
];

/// Names of the built-in hands.
///
/// ```
/// assert!(dexplan_geometry::robot::builtin_hands().contains(&"barrett-bh8-282"));
/// ```
pub fn builtin_hands() -> &'static [&'static str] {
    NAMES
}

/// The embedded URDF and sidecar text of a built-in hand.
pub fn builtin_hand_sources(name: &str) -> Option<(&'static str, &'static str)> {
    HANDS.iter().find(|(n, _, _)| *n == name).map(|(_, u, t)| (*u, *t))
}

fn unknown(name: &str) -> GeometryError {
    GeometryError::invalid(format!("unknown built-in hand '{name}' (known: {})", NAMES.join(", ")))
}

impl RobotModel {
    /// The kinematic model of a built-in hand (see [`builtin_hands`]).
    pub fn builtin(name: &str) -> Result<Self> {
        let (urdf, _) = builtin_hand_sources(name).ok_or_else(|| unknown(name))?;
        Self::from_urdf_str(urdf, None::<&Path>, &format!("<builtin>/{name}.urdf"))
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
        let (_, toml) = builtin_hand_sources(name).ok_or_else(|| unknown(name))?;
        let robot = RobotModel::builtin(name)?;
        let sidecar = Sidecar::parse(toml, &format!("<builtin>/{name}.toml"))?;
        Self::new(robot, Some(&sidecar))
    }
}
