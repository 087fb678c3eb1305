//! dexplan-manip: in-hand manipulation controllers.
//!
//! Status: skeleton. Nothing is implemented in this crate yet. Planned (see
//! `docs/architecture.md`): modified impedance control and contact-force optimisation
//! (thesis ch. 7), robust manipulation control (ch. 8) and finger gaits (ch. 9).
