//! Grasp trajectory optimisation, GTO (thesis ch. 6, Sec. 6.3, eq. 6.14-6.17, Fig. 6.5): a
//! collision-free way for the fingers from a pre-grasp to a planned grasp, computed against the
//! point cloud (no object mesh).
//!
//! The palm follows a predefined path from the pre-grasp (lifted along the approach axis, turned
//! to the nearest canonical orientation, fingers half-closed; [`pregrasp`]) to the grasp; the
//! finger DOFs at `S` waypoints minimise the trajectory length (6.14a) subject to no collision
//! with the object and the ground (6.14b), step bounds (6.14c), joint limits (6.14d) and fixed
//! ends (6.14e). Collisions are penalised TrajOpt-style with a hinge on the signed distance and
//! the safety distance `d_safe` (6.15), linearised per waypoint from the cloud against inflated
//! link boxes ([`distance`], Fig. 6.5, (6.16)); each convexified step (6.17) is a QP in clarabel
//! ([`qp`]) with a trust region, and the penalty grows by `mu` ([`optimizer`]).
//!
//! Departures from the thesis (each documented where it lives): the lift is derived from the hand
//! and the object instead of a fixed 0.3 m, and the turn to the canonical orientation happens in
//! the first half of the palm path ([`pregrasp`]); the hinge is squared (as the thesis's (6.16))
//! and solved with one slack per row; `Delta_q` and `Delta_delta_q` of prismatic DOFs are the
//! angular values times the hand's finger length ([`GtoSettings`]).
//!
//! ```
//! use dexplan_grasp::gto::GtoSettings;
//! let s = GtoSettings::default();
//! assert_eq!((s.d_check, s.d_safe, s.samples, s.max_iterations, s.c0, s.mu), (0.03, 0.01, 30, 20, 1.0, 2.0));
//! ```

pub mod distance;
pub mod file;
pub mod optimizer;
pub mod pregrasp;
pub mod qp;
pub mod settings;

pub use file::{TRAJECTORY_SCHEMA, TrajectoryFile};
pub use optimizer::{GtoTimes, Trajectory, TrajectoryOptimizer};
pub use settings::GtoSettings;
