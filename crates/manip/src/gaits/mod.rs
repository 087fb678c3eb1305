//! Finger gaits (thesis ch. 9): the dual-stage framework of Fig. 9.1, whose planner parts are
//!
//! - [`quality`]: grasp quality `Q = w1 Q_o + w2 Q_h` (9.1), its rate coefficient (9.4) and
//!   the free-finger selection with the force-closure guard;
//! - [`velocity`]: the velocity-level LP (9.5-9.6) and the velocity-force controller (9.7);
//! - [`planner`]: the gait stage of one tick on a hand model (trigger, selection, LP, torques);
//! - [`report`]: one step as a serialisable report (CLI and Python);
//! - [`jump`]: short-range jump control around sharp edges (9.9);
//! - [`lp`]: the small dense two-phase bounded simplex that solves both LPs.

pub mod jump;
pub mod lp;
pub mod planner;
pub mod quality;
pub mod report;
pub mod rotate;
pub mod velocity;

pub use jump::{JumpController, JumpSettings, JumpStep, jump_triggered};
pub use lp::{DenseLp, LpOutcome, LpStatus};
pub use planner::{GaitPlanner, GaitSettings, GaitTick, TipContact, fingertip_points};
pub use quality::{
    FingerState, Quality, QualitySettings, grasp_quality, object_quality_gradient, select_free_finger,
};
pub use report::{FingerReport, GaitStepReport, gait_step};
pub use rotate::{GaitRunResult, RotateSettings, run_rotate};
pub use velocity::{
    PlannerInput, PlannerSettings, PlannerStep, VelocityForceGains, VelocityPlanner, joint_limit_weight,
    velocity_force_torque,
};
