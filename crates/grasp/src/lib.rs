//! dexplan-grasp: grasp quality metrics and grasp planners.
//!
//! Implemented: [`quality`] (contact models, grasp map and hand Jacobian, 6-D
//! grasp wrench space, Ferrari-Canny epsilon, force closure by hull and LP,
//! `Q_vol`, isotropy, `Q_o`, `Q_h`, `Q_gsp` with contact extraction, robust
//! quality; thesis ch. 4, 6, 9), [`isf`] and [`sampling`] (ch. 2: iterative
//! surface fitting for customised grippers with guided sampling), [`precision`] (ch. 5:
//! PPO-JPO precision grasps for multi-fingered hands), [`splitting`] (ch. 4: finger splitting
//! by iterative CPO-PPO from a parallel grasp) and the
//! [`grasp`] result type, and [`view`] (the self-contained 3-D HTML page of
//! planned grasps), and [`explorer`] (ch. 3: the learned grasp explorer for heavy clutter,
//! starting ISF where a trained region scorer expects grasps), [`gto`] (ch. 6: grasp trajectory
//! optimisation from a pre-grasp to the grasp) and [`ranking`] (the physical order of planned
//! grasps), [`mdisf`] (ch. 6: multi-dimensional iterative surface fitting for multi-fingered
//! hands, power and precision modes, Q_gsp ranking). Planned (see `docs/architecture.md`): `pipeline` (ch. 6).
#![warn(missing_docs)]

pub mod error;
pub mod explorer;
pub mod grasp;
pub mod gto;
pub mod isf;
pub mod mdisf;
pub mod precision;
pub mod quality;
pub mod ranking;
pub mod sampling;
pub mod splitting;
pub mod view;

pub use error::{GraspError, Result};
pub use grasp::{ContactPatch, Grasp, GraspFile, QualitySummary};
pub use sampling::{ArmPrior, PlanResult, PlanStats, Planner};
