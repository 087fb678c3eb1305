//! Integration tests of the simulator: one test binary (one link) for bin scenes, the
//! lift test and the moving palm frame.

mod bin_scene;
mod insertion;
mod lift;
mod palm_frame;
