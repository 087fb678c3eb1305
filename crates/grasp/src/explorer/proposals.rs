//! Region proposals of the explorer (thesis ch. 3) and their features.
//!
//! The thesis's R-CNN slides anchor windows over the depth image. Here the windows are 3-D:
//! the object cloud is binned into cubes of [`ExplorerSettings::region_size`] jaw openings,
//! and every cube holding at least [`ExplorerSettings::min_points`] points proposes the
//! centroid of its points. Cubes follow the visible surface (no empty windows over the bin
//! floor), cost one pass over the cloud (k-means with as many centres costs a hundred), and
//! a centroid is a mean of cloud points, so a proposal never lies outside the cloud's
//! bounds. The proposals are handed to ISF's [`Planner`] as the arms of Alg. 3
//! ([`Planner::with_centres`]), so each gets ISF's antipodal start axes.

use std::collections::BTreeMap;

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use super::ExplorerSettings;
use super::features::{RegionContext, feature_count, region_features};
use crate::Planner;
use crate::error::{GraspError, Result};
use crate::isf::{IsfHand, IsfSettings, IsfWorkspace};

/// A planner over the proposals, and the features of each (row-major, one row per centre).
#[derive(Debug)]
pub struct Proposals {
    /// ISF's planner with one arm per proposal.
    pub planner: Planner,
    /// `centres x features` values.
    pub features: Vec<f64>,
    /// Values per row.
    pub cols: usize,
}

/// Centroids of the points in each occupied cube of side `edge` holding at least
/// `min_points` points, in cube order (deterministic).
pub fn region_centres(cloud: &PointCloud, edge: f64, min_points: usize) -> Vec<Point3<f64>> {
    let mut cells: BTreeMap<[i64; 3], (Vector3<f64>, usize)> = BTreeMap::new();
    for p in cloud.points() {
        let key = [(p.x / edge).floor() as i64, (p.y / edge).floor() as i64, (p.z / edge).floor() as i64];
        let e = cells.entry(key).or_insert((Vector3::zeros(), 0));
        e.0 += p.coords;
        e.1 += 1;
    }
    cells
        .values()
        .filter(|(_, n)| *n >= min_points.max(1))
        .map(|(s, n)| Point3::from(s / *n as f64))
        .collect()
}

/// The hand's jaw widths at its DOF limits, narrow first.
fn jaw_widths(hand: &HandModel, isf: &IsfSettings) -> Result<[f64; 2]> {
    let h = IsfHand::new(hand, isf)?;
    let mut ws = IsfWorkspace::new(&h);
    let [lo, hi] = h.q_range();
    let (a, b) = (h.width(lo, &mut ws)?, h.width(hi, &mut ws)?);
    Ok([a.min(b), a.max(b)])
}

/// Proposes regions on `object` (with the collision-only `scene`) and computes their
/// features, in parallel over regions (same values at any thread count).
pub fn propose(
    hand: &HandModel,
    object: &PointCloud,
    scene: Option<&PointCloud>,
    isf: &IsfSettings,
    settings: &ExplorerSettings,
) -> Result<Proposals> {
    settings.validate()?;
    let widths = jaw_widths(hand, isf)?;
    let mut centres = region_centres(object, settings.region_size * widths[1], settings.min_points);
    if centres.is_empty() {
        // A sparse cloud: one region over everything rather than none.
        centres = region_centres(object, f64::INFINITY, 1);
    }
    if centres.is_empty() {
        return Err(GraspError::invalid("explorer: the object cloud is empty"));
    }
    let planner = Planner::with_centres(hand, object, scene, centres, isf)?;
    let lowest = |c: &PointCloud| c.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let floor = lowest(object).min(scene.map_or(f64::INFINITY, lowest));
    let ctx = RegionContext { widths, cells: settings.cells, floor };
    let cols = feature_count(settings.cells);
    let rows: Vec<Vec<f64>> = planner
        .centres()
        .par_iter()
        .zip(planner.pregrasps().par_iter())
        .map(|(c, axes)| {
            let widths: Vec<f64> = axes.iter().map(|p| p.width).collect();
            let mut row = Vec::with_capacity(cols);
            region_features(planner.object_tree(), planner.scene_tree(), c, &widths, &ctx, &mut row);
            row
        })
        .collect();
    Ok(Proposals { planner, features: rows.concat(), cols })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_centres_are_cube_centroids_with_enough_points() {
        let pts = vec![
            Point3::new(0.01, 0.01, 0.01),
            Point3::new(0.02, 0.02, 0.02),
            Point3::new(0.05, 0.01, 0.01),
            Point3::new(-0.01, 0.01, 0.01),
            Point3::new(-0.02, 0.01, 0.01),
        ];
        let cloud = PointCloud::new(pts).unwrap();
        let c = region_centres(&cloud, 0.03, 2);
        // Cube x in [-0.03, 0) and cube x in [0, 0.03) have two points each; x = 0.05 has one.
        assert_eq!(c.len(), 2);
        assert!((c[0] - Point3::new(-0.015, 0.01, 0.01)).norm() < 1e-12);
        assert!((c[1] - Point3::new(0.015, 0.015, 0.015)).norm() < 1e-12);
        assert_eq!(region_centres(&cloud, 0.03, 1).len(), 3);
        assert_eq!(region_centres(&cloud, f64::INFINITY, 1).len(), 1);
    }
}
