//! dexplan-assembly: learned industrial assembly (thesis ch. 10).
//!
//! - [`agent`]: DDPG (eqs. 10.2-10.5) and TD3 actor-critic learners on `dexplan-nn`.
//! - [`replay`]: the replay buffer (Alg. 10's R2).
//! - [`task`]: the learner-facing task interface, the Lego insertion task over
//!   `dexplan_sim::scenarios::insertion`, and a 1-D point mass for tests.
//! - [`train`](mod@train): training and evaluation loops, learning curves.
//! - [`policy`]: policy files (`dexplan.assembly-policy/1`).
//! - [`trajopt`]: the deterministic iLQG step, checked against the Riccati recursion.
//! - [`dynamics`]: time-varying linear-Gaussian dynamics fitted from rollouts with a prior.
//! - [`controller`]: linear-Gaussian controllers, the linearised actor, the cost expansion.
//! - [`guided`]: guided-DDPG (Alg. 10), its supervision buffer R1 and checkpoints.
//! - [`supervisor`]: the semi-supervisor, LQG under a KL trust region with the eta dual and
//!   the adaptive epsilon (10.11-10.12).
//!
//! ```
//! use dexplan_assembly::{Algo, AgentSettings, PointMass, TrainSettings, train};
//! let mut task = PointMass::default();
//! let mut settings = TrainSettings::new(AgentSettings::new(Algo::Ddpg));
//! settings.episodes = 2;
//! settings.warmup_steps = 50;
//! let (_, report) = train(&mut task, &settings, 1, |_, _| {}).unwrap();
//! assert_eq!(report.episodes.len(), 2);
//! assert_eq!(report.env_steps, 100);
//! ```
#![warn(missing_docs)]

pub mod agent;
pub mod controller;
pub mod dynamics;
mod error;
pub mod guided;
pub mod policy;
pub mod replay;
mod state;
pub mod supervisor;
pub mod task;
pub mod train;
pub mod trajopt;

pub use agent::{Agent, AgentSettings, AgentState, Algo, SupervisionBatch, actor_network};
pub use error::{AssemblyError, Result};
pub use guided::{Budget, CHECKPOINT_SCHEMA, Checkpoint, GuidedSettings, train_guided};
pub use policy::{POLICY_SCHEMA, Policy};
pub use replay::{Batch, ReplayBuffer, SupervisionBuffer};
pub use task::{LegoTask, Outcome, PointMass, Task};
pub use train::{EpisodeStat, EvalReport, TrainReport, TrainSettings, evaluate, train};
