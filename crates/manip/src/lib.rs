//! dexplan-manip: in-hand manipulation controllers (thesis ch. 7-9).
//!
//! The ch. 7 architecture, planar case (the two-finger 4-DOF hand of Fig. 7.4(a)):
//!
//! - [`dynamics`]: grasp map, hand Jacobian, hand and composite inertia, gravity terms and the
//!   torque of an object force with a null-space internal force (eqs. 7.1-7.6);
//! - [`impedance`]: the modified impedance controller, MIC (eqs. 7.7-7.9, with the integral term);
//! - [`dob`]: the disturbance-observer baseline of section 7.3 (thesis ref. [58]);
//! - [`force_opt`]: the contact-force optimiser (eq. 7.10), a QP in clarabel with the linearised
//!   friction pyramid or the exact second-order cone;
//! - [`tracking`]: low-level force tracking and torque tracking (Fig. 7.3);
//! - [`rmc`]: the robust manipulation controller of ch. 8 (H-inf controller + feedback linearisation);
//! - [`mic`]: the controller tick (state estimate -> high level -> QP -> torques), allocation-free;
//! - [`run`]: the loop that drives a `dexplan_sim::scenarios` environment, settling times, sweeps
//!   and MCAP recording.
//!
//! The spatial case (the four-finger 12-DOF hand holding a cylinder, ch. 8.5): [`spatial`].
//!
//! The ch. 8 toolbox: [`lti`] (state space, interconnection and LFTs, c2d, Riccati, H-inf norm
//! and synthesis, weights, the mu upper bound, the RMC presets of Tables 8.1/8.2).
//!
//! The ch. 9 finger-gait planner: [`gaits`] (quality analysis, the velocity-level LP on a dense
//! simplex, velocity-force and jump control).
#![warn(missing_docs)]

pub mod dob;
pub mod dynamics;
pub mod error;
pub mod force_opt;
pub mod gaits;
pub mod impedance;
pub mod lti;
pub mod mic;
mod record;
pub mod rmc;
pub mod run;
pub mod spatial;
pub mod tracking;

pub use error::{ManipError, Result};
