//! Scenario definitions as data + builders, shared by the controllers of
//! `dexplan-manip`, the learners, the CLI and Python (docs/architecture.md,
//! "Chapters 3-10"). A scenario is plain data ([`PlanarScenario`]); its
//! builder makes an [`crate::env::Env`] that takes joint torques and returns
//! sensor readings. The loops that drive an environment live in the
//! controller crates, never here.
//!
//! - [`planar`]: the planar two-finger 4-DOF hand holding a box (thesis
//!   ch. 7.3 and 8.5, Fig. 7.4(a) / 8.5(b)).
//! - [`cylinder`]: the four-finger 12-DOF hand holding a cylinder (thesis ch. 8.5 and 9.4).
//! - [`insertion`]: peg-in-hole with a UR5-class arm and a wrist F/T sensor
//!   (thesis ch. 10.4: Lego 2x2 brick and its variants).

pub mod cylinder;
mod fingertip_hand;
pub mod insertion;
pub mod planar;

pub use cylinder::{CylinderEnv, CylinderReadings, CylinderScenario};
pub use planar::{Fingertip, PlanarEnv, PlanarPose, PlanarReadings, PlanarScenario, planar_pose};
