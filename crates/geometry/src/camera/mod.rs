//! A simulated depth camera: pinhole intrinsics, z-buffer rendering of
//! meshes, depth noise, back-projection to world-frame point clouds, and
//! 16-bit / jet-colormap PNG export.
//!
//! The thesis plans on point clouds captured by stereo and structured-light
//! cameras (Ensenso N35, Kinect; ch. 2, 5, 7) and feeds rendered depth images
//! in jet colormap to its learned explorer (ch. 3, Fig. 3.3). [`scan`] turns a
//! procedural object into the same kind of data: a single-view, partial,
//! noisy cloud with camera-facing normals.

mod image;
mod intrinsics;
mod render;

pub(crate) use image::write_png;
pub use image::{DepthImage, jet};
pub use intrinsics::{Intrinsics, MAX_IMAGE_SIDE, look_at};
pub use render::{DepthCamera, DepthNoise, scan};
