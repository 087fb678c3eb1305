//! dexplan-sim: physics verification and manipulation environments on rapier.
//!
//! Status: skeleton. Nothing is implemented in this crate yet. Planned (see
//! `DESIGN.md`): rapier worlds built from `RobotModel`s and objects, sensors
//! (encoders, tactile, wrist force/torque), the grasp lift test, bin scenes and
//! MCAP recording with Foxglove schemas.

pub mod record;
