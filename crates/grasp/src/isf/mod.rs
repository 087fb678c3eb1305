//! Grasp planning for customised 1-DOF grippers by iterative surface fitting
//! (thesis ch. 2, Fan 2019).
//!
//! * [`ipfo`]: iterative palm-finger optimisation (Alg. 1, eqs. 2.5-2.13);
//! * [`fit`]: ISF over a multi-resolution pyramid (Alg. 2);
//! * [`collision`]: the whole-gripper collision check `f_col` of Alg. 3;
//! * [`repair`]: correction of colliding results (an extension of Alg. 2/3);
//! * [`pregrasp`]: surface-guided initial orientations (antipodal axes) for Alg. 3;
//! * [`register`]: point-to-plane ICP (eqs. 2.3-2.5) with the same machinery;
//! * [`grid`]: exact voxel-grid nearest neighbours for large ICP clouds
//!   (correspondences and their filter: `correspond`);
//! * [`settings`]: the thesis parameters;
//! * [`trace`]: per-iteration traces (observers) for logging.
//!
//! The guided sampling of Alg. 3 is [`crate::sampling`].

pub mod collision;
mod correspond;
pub mod fit;
pub mod grid;
pub mod ipfo;
pub mod pregrasp;
pub mod register;
pub mod repair;
pub mod settings;
pub mod trace;

pub use collision::gripper_collision;
pub use fit::{ContactPair, IsfFit, IsfHand, IsfObject, IsfWorkspace, isf, isf_from, isf_observed};
pub use ipfo::{DEFAULT_DAMPING, FitPair, Ipfo, IpfoParams, IpfoResult};
pub use register::{PARALLEL_MIN_POINTS, RegisterSettings, Registration, register};
pub use repair::repair_collision;
pub use settings::{IsfSettings, RegretFeedback};
pub use trace::{IsfObserver, IsfStep, IsfTrace, NoTrace, StepFn};
