//! Finger splitting (thesis ch. 4, Fan 2019): from a parallel grasp `{c_1, c_2, v_ap}` to a
//! precision grasp of a multi-fingered hand by the iterative CPO-PPO of Alg. 6.
//!
//! The problem (4.1) maximises `Q(c, q) = w1 Q_o(c) + w2 Q_h(q)` (4.2) over contacts on the
//! object, joints within their limits and the palm pose. [`map`] turns the parallel grasp into
//! a start (Alg. 6 line 2); [`cpo`] moves the contacts with the palm fixed (Alg. 4, (4.3)-(4.4));
//! [`ppo`] moves the object relative to the palm with the contacts fixed (Alg. 5, (4.6)-(4.10));
//! [`iterate`] alternates them (Alg. 6); [`supervoxel`] is the collision detection; [`planner`]
//! prepares a hand and an object and returns [`crate::Grasp`]s with the Fig. 4.9 metrics.
//!
//! Departures from the thesis (each documented where it lives): the sign of `w2`
//! ([`SplitSettings::w2`]); the `gamma` and collision tests bounded by the start when the start is
//! already worse ([`context::Context::misaligned`], [`context::Context::collides`]); the fingertip
//! point is the pad point closest to the surface ([`fingers`]); a final seating step
//! ([`iterate`]); point contacts and the object centre as reference of `G` in PPO ([`ppo`]).
//!
//! ```
//! use dexplan_grasp::splitting::SplitSettings;
//! let s = SplitSettings::default();
//! assert_eq!((s.t_s, s.max_inner, s.gamma, s.m, s.sigma_cpo, s.sigma_ppo), (0.05, 50, 0.6, 2, 0.15, 0.5));
//! ```

pub mod context;
pub mod cpo;
pub mod fingers;
pub mod iterate;
pub mod map;
pub mod objective;
pub mod planner;
pub mod ppo;
pub mod settings;
pub mod supervoxel;

pub use map::ParallelGrasp;
pub use planner::{SplitMetrics, SplitOutcome, Splitter, parallel_from_grasp};
pub use settings::SplitSettings;
