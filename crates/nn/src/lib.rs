//! dexplan-nn: a small in-workspace multilayer perceptron.
//!
//! Status: skeleton. Nothing is implemented in this crate yet. Planned (see
//! `docs/architecture.md`): dense layers, activations, Adam and serde persistence, shared by
//! the learned grasp explorer (thesis ch. 3) and guided-DDPG (ch. 10).
