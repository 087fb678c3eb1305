//! dexplan-grasp: grasp quality metrics and grasp planners.
//!
//! Implemented: `isf` and `sampling` (thesis ch. 2: iterative surface fitting
//! for customised grippers with guided sampling) and the `grasp` result type.
//! Planned modules (see `DESIGN.md`): `quality` (ch. 4, 6), `explorer` (ch. 3),
//! `splitting` (ch. 4), `precision` (ch. 5), `mdisf`, `gto` and `pipeline` (ch. 6).

pub mod error;
pub mod grasp;
pub mod isf;
pub mod sampling;

pub use error::{GraspError, Result};
pub use grasp::{ContactPatch, Grasp, GraspFile};
pub use sampling::{PlanResult, PlanStats, Planner};
