//! Integration tests of the grasp-quality metrics (thesis ch. 4, 6, 9) and the 6-D
//! wrench hull: one test binary (one link) for every quality module.

mod exact;
mod hull6;
mod metrics;
