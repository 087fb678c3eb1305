//! End-to-end tests of the `dexplan` binary: one test binary (one link) with a module per
//! command family. Each test runs the built binary in a temporary directory.

mod assembly;
mod bench;
mod bench_grasp;
mod bench_lift;
mod common;
mod explorer;
mod gait;
mod general;
mod hand_zoo;
mod manip_cylinder;
mod mdisf;
mod nn;
mod plan;
mod render;
mod sim;
mod sim_bin;
mod split;
mod trajectory;
mod view;
