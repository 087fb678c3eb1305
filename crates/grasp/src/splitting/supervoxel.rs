//! Collision detection of finger splitting (thesis ch. 4, "Collision Detection"): the object as
//! supervoxels (centroids of a voxel clustering, ref. [72]; here the voxel-grid means of
//! [`dexplan_geometry::process::voxel_downsample`]) tested for inclusion in the link boxes.
//!
//! The voxel edge is derived from the hand: a fraction of the thinnest finger-link box, so a
//! surface passing through a link leaves a centroid inside it. Fingertips touch the object, so a
//! centroid counts only when it lies deeper than a tolerance inside a box.

use dexplan_geometry::PointCloud;
use dexplan_geometry::process::voxel_downsample;
use dexplan_geometry::robot::HandConfig;
use nalgebra::{Isometry3, Point3};

use crate::error::{GraspError, Result};
use crate::splitting::SplitSettings;
use crate::splitting::fingers::SplitHand;

/// The supervoxel centroids of an object and the depth that counts as collision.
#[derive(Debug, Clone)]
pub struct Supervoxels {
    centroids: Vec<Point3<f64>>,
    voxel: f64,
    depth: f64,
}

impl Supervoxels {
    /// Clusters `object` with the voxel edge derived from `hand`.
    pub fn new(hand: &SplitHand, object: &PointCloud, s: &SplitSettings) -> Result<Self> {
        let h = hand.hand();
        let thinnest = hand
            .points()
            .surface()
            .boxes()
            .iter()
            .filter(|b| h.finger_of_link(b.link).is_some())
            .map(|b| 2.0 * b.in_link.half_extents.min())
            .filter(|t| *t > 0.0)
            .fold(f64::INFINITY, f64::min);
        if !thinnest.is_finite() {
            return Err(GraspError::invalid(format!(
                "hand '{}': no finger link has a collision box",
                h.name()
            )));
        }
        let voxel = s.voxel_fraction * thinnest;
        let centroids = voxel_downsample(object, voxel)?.points().to_vec();
        Ok(Self { centroids, voxel, depth: s.depth_fraction * voxel })
    }

    /// The centroids.
    pub fn centroids(&self) -> &[Point3<f64>] {
        &self.centroids
    }

    /// The voxel edge (m).
    pub fn voxel(&self) -> f64 {
        self.voxel
    }

    /// Depth (m) beyond which a centroid inside a box collides.
    pub fn tolerance(&self) -> f64 {
        self.depth
    }

    /// The deepest centroid inside any link box of the hand at `config` (0 when none), with
    /// `link_poses` the poses of `config`.
    pub fn depth(&self, hand: &SplitHand, link_poses: &[Isometry3<f64>]) -> f64 {
        let mut worst: f64 = 0.0;
        for lb in hand.points().surface().boxes() {
            let b = lb.in_link.transformed(&link_poses[lb.link]);
            let r2 = b.half_extents.norm_squared();
            let c = b.center();
            for p in &self.centroids {
                if (p - c).norm_squared() <= r2 {
                    worst = worst.max(-b.signed_distance(p));
                }
            }
        }
        worst
    }

    /// Whether `depth` (from [`Self::depth`]) is a collision.
    pub fn collides(&self, depth: f64) -> bool {
        depth > self.depth
    }

    /// [`Self::depth`] for a configuration.
    pub fn depth_of(
        &self,
        hand: &SplitHand,
        config: &HandConfig,
        poses: &mut [Isometry3<f64>],
    ) -> Result<f64> {
        hand.hand().link_poses(config, poses)?;
        Ok(self.depth(hand, poses))
    }
}
