//! A small software renderer for people to look at grasps: point clouds as
//! z-buffered, shaded discs, overlaid coloured point sets (hand surface
//! points, contact points) and 3-D segments/arrows (approach directions),
//! seen through a pinhole [`View`] that is given or framed automatically on
//! the scene, tiled into grids of panels and written as PNG.
//!
//! It serves the "PNG render of the best grasps on the cloud" output of the
//! ISF planner (thesis ch. 2, Figs. 2.6-2.8 show grasps this way) and reuses
//! the camera module's intrinsics, `look_at` and PNG writer.
//!
//! ```
//! use dexplan_geometry::render::{RgbImage, Scene};
//! use nalgebra::Point3;
//! let scene = Scene::new()
//!     .with_points(&[Point3::origin(), Point3::new(0.1, 0.0, 0.0)], [200, 0, 0], 2.0)
//!     .with_arrow(Point3::new(0.0, 0.0, 0.1), Point3::origin(), [0, 0, 0], 1.0);
//! let a = scene.render_framed(80, 60, None).unwrap();
//! let grid = RgbImage::grid(&[a.clone(), a], 2, 2, [255; 3]).unwrap();
//! assert_eq!((grid.width(), grid.height()), (162, 60));
//! assert!(grid.distinct_colors() > 2);
//! ```

mod image;
mod scene;
mod view;

pub use image::RgbImage;
pub use scene::{PointLayer, Scene, Segment, Shading};
pub use view::{AUTO_HFOV, DEFAULT_DIRECTION, View};
