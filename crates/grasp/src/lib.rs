//! dexplan-grasp: grasp quality metrics and grasp planners.
//!
//! Status: skeleton. Nothing is implemented in this crate yet. Planned modules
//! (see `DESIGN.md`): `quality` (contact models, wrench spaces, Ferrari-Canny
//! epsilon, Q_gsp; thesis ch. 4, 6), `isf` and `sampling` (ch. 2), `explorer`
//! (ch. 3), `splitting` (ch. 4), `precision` (ch. 5), `mdisf`, `gto` and
//! `pipeline` (ch. 6).
