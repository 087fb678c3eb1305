//! Integration tests of dexplan-manip: one test binary (one link).

mod gaits;
mod lti;
mod planar;
