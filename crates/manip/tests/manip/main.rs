//! Integration tests of dexplan-manip: one test binary (one link).

mod cylinder;
mod gaits;
mod lti;
mod planar;
mod rotate;
