//! Region proposals of the explorer (thesis ch. 3) and their features.
//!
//! The thesis's R-CNN proposes image regions. Here the regions are the k-means centres of
//! the object cloud, computed by ISF's own [`Planner`] with `K` = [`ExplorerSettings::proposals`]:
//! the clusters follow the visible surface (no empty windows over the bin floor), every
//! proposal is directly an arm of Alg. 3's guided sampling with ISF's antipodal start axes,
//! and a centre is a mean of cloud points, so it never lies outside the cloud's bounds.

use dexplan_geometry::PointCloud;
use dexplan_geometry::robot::HandModel;
use rayon::prelude::*;

use super::ExplorerSettings;
use super::features::{RegionContext, feature_count, region_features};
use crate::Planner;
use crate::error::Result;
use crate::isf::{IsfSettings, IsfWorkspace};

/// A planner over the proposals, and the features of each (row-major, one row per centre).
pub struct Proposals {
    /// ISF's planner with one k-means centre per proposal.
    pub planner: Planner,
    /// `centres x features` values.
    pub features: Vec<f64>,
    /// Values per row.
    pub cols: usize,
}

/// The ISF settings of the explorer's planner: `base` with `K` = the proposal count.
pub fn proposal_settings(base: &IsfSettings, settings: &ExplorerSettings) -> IsfSettings {
    IsfSettings { clusters: settings.proposals, ..*base }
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
    let planner = Planner::new(hand, object, scene, &proposal_settings(isf, settings))?;
    let mut ws = IsfWorkspace::new(planner.hand());
    let [lo, hi] = planner.hand().q_range();
    let (a, b) = (planner.hand().width(lo, &mut ws)?, planner.hand().width(hi, &mut ws)?);
    let lowest = |c: &PointCloud| c.points().iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let floor = lowest(object).min(scene.map_or(f64::INFINITY, lowest));
    let ctx = RegionContext { widths: [a.min(b), a.max(b)], cells: settings.cells, floor };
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
