//! dexplan-assembly: learned industrial assembly.
//!
//! Status: skeleton. Nothing is implemented in this crate yet. Planned (see
//! `docs/architecture.md`): DDPG and TD3 baselines, trajectory optimisation and guided-DDPG
//! for peg-in-hole insertion (thesis ch. 10).
