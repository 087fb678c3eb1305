//! dexplan-geometry: the geometric ground floor of dexplan.
//!
//! Point clouds and meshes with their file formats, KD-tree queries and the
//! filtered correspondences of surface fitting (thesis ch. 2), cloud
//! processing (normals, downsampling, outlier removal, RANSAC plane
//! segmentation, k-means++, DBSCAN), oriented boxes for collision penalties
//! (ch. 5-6), procedural objects at grasping scale, and a simulated depth
//! camera. All units are SI (metres); the world frame has z up.
#![warn(missing_docs)]

pub mod bounds;
pub mod camera;
pub mod cloud;
pub mod cluster;
pub mod error;
pub mod io;
pub mod kdtree;
pub mod mesh;
pub mod obb;
pub mod parallel;
pub mod process;
pub mod random;
pub mod render;
pub mod robot;
pub mod shapes;

pub use bounds::Aabb;
pub use cloud::PointCloud;
pub use error::{GeometryError, Origin, Result};
pub use kdtree::{Correspondence, CorrespondenceFilter, Correspondences, KdTree, NormalAgreement};
pub use mesh::Mesh;
pub use obb::OrientedBox;
