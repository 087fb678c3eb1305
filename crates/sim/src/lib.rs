//! dexplan-sim: physics verification and manipulation environments on
//! rapier3d-f64 (the thesis used MuJoCo; see docs/architecture.md).
//!
//! * [`World`]: a deterministic fixed-step world (default 1 ms) with the
//!   contact settings measured for grasping, ground, tables, bins and free
//!   objects ([`ObjectShape`]: primitives, meshes via convex hull or VHACD,
//!   clouds via convex hulls).
//! * [`SimHand`]: any `HandModel` as a multibody on a translational arm (or
//!   on a fixed root, for the lift test's moving palm frame, [`palm_frame`]),
//!   with joint limits, mimic couplings and per-DOF position / velocity /
//!   torque control ([`JointCommand`]).
//! * [`sensors`]: joint encoders and efforts, tactile contacts per link,
//!   wrist force/torque, object pose, optional seeded noise.
//! * [`bin_scene()`]: cluttered bins settled by simulation and seen by a
//!   ray-cast depth camera ([`camera`]), with per-point labels.
//! * [`lift_test`]: the grasp verification of thesis ch. 2-6.
//! * [`record`]: MCAP logs with Foxglove's JSON schemas (frame transforms,
//!   scene entities, point clouds, text logs).
//! * [`env::Env`]: reset / step / observe / reward for scenario work,
//!   implemented by [`env::GraspEnv`].
#![warn(missing_docs)]

pub mod approach;
pub mod bin_scene;
pub mod camera;
pub mod control;
mod convert;
pub mod env;
pub mod error;
mod finger_force;
pub mod grip;
pub mod hand;
pub mod lift;
mod link_mesh;
pub mod object;
pub mod pad;
pub mod palm_frame;
pub mod record;
pub mod scenarios;
pub mod sensors;
pub mod snapshot;
pub mod solver_budget;
pub mod world;

pub use approach::Approach;
pub use bin_scene::{
    BinCamera, BinObject, BinScene, BinSceneSettings, BinSpec, DropMode, PlacedObject, SceneLabel,
    SettleCriteria, bin_scene,
};
pub use camera::{RayCloud, SurfaceId, ray_cast_cloud};
pub use control::{JointCommand, ServoGains};
pub use error::{Result, SimError};
pub use grip::GripReading;
pub use hand::{HandSimSettings, SimHand};
pub use lift::{
    CloseStrategy, LiftObject, LiftOutcome, LiftReport, LiftSettings, PalmMotion, Shake, Support, lift_test,
};
pub use object::{Decomposition, ObjectShape};
pub use pad::PadSettings;
pub use sensors::{Contactee, SensorNoise, TactileContact, Wrench};
pub use snapshot::SimSnapshot;
pub use world::{Material, ObjectId, World, WorldSettings};
