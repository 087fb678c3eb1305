//! Multi-dimensional iterative surface fitting (MDISF, thesis ch. 6, Fan 2019) for multi-fingered
//! hands on point clouds.
//!
//! Problem (6.1) with the surface-fitting quality (6.2) becomes, under the current
//! correspondences, the penalised least squares (6.6): `E_fit` (6.3), the point-to-plane distance
//! and normal alignment of the hand's front surface against its nearest object points, plus
//! `w^2 E_col` (6.5), object points inside the link boxes and hand points below the ground, with the
//! joints in their limits. IPFO (Alg. 8) solves it by alternating the palm least squares
//! (6.7)-(6.8) and the finger box-constrained least squares (6.9)-(6.10); MDISF (Alg. 9) re-matches
//! the correspondences over a coarse-to-fine pyramid. The fitting weights are shaped for power or
//! precision grasps (Fig. 6.4), and the palm-orientation (6.11) and grasp-volume (6.12) regulations
//! can be switched on (the clutter setting of Fig. 6.12). Found grasps are ranked by Q_gsp (6.13)
//! with its robust perturbation average ([`rank`]).
//!
//! * [`hand`]: front surface, weights (Fig. 6.4), pyramid sets, spread DOFs, reach;
//! * [`rows`]: the residuals and their palm and finger Jacobians;
//! * [`ipfo`]: Alg. 8 with the thesis step size of (6.10);
//! * [`fit`]: Alg. 9 from one start and its error profile (Fig. 6.7);
//! * [`close`]: closing the fingers onto the object after the fit (an extension);
//! * [`planner`]: guided sampling, collision check, finger contacts;
//! * [`rank`]: force closure, epsilon and Q_gsp of the found grasps, diagnosis of empty plans;
//! * [`settings`]: the thesis parameters.
//!
//! The point representation, collision pairs (Fig. 5.3/6.3) and the palm solver are those of the
//! ch. 5 planner ([`crate::precision`]); the k-means centres and the regret bandit those of ch. 2.
//!
//! ```
//! use dexplan_grasp::mdisf::MdisfSettings;
//! let s = MdisfSettings::default();
//! assert_eq!((s.alpha, s.hand_points, s.levels, s.i0, s.t_max), (0.03, 450, 4, 200, 20));
//! assert_eq!((s.eps0, s.delta), (0.02, 1e-5));
//! ```

pub mod close;
pub mod fit;
pub mod hand;
pub mod ipfo;
pub mod planner;
pub mod rank;
pub mod rows;
pub mod settings;

pub use fit::{MdisfRun, ProfilePoint};
pub use hand::MdisfHand;
pub use planner::{MdisfPlan, MdisfPlanner};
pub use rank::{GraspRank, RankSettings, diagnose, rank};
pub use settings::{GraspMode, MdisfSettings};
