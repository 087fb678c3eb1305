//! Statistical outlier removal.
//!
//! For every point the mean distance `d_i` to its `k` nearest neighbours (the
//! point itself excluded) is computed; with `mu` and `sigma` the mean and
//! standard deviation of all `d_i`, points with `d_i > mu + std_ratio * sigma`
//! are removed (the PCL / Open3D `StatisticalOutlierRemoval` rule). Isolated
//! sensor noise and mixed pixels at depth edges have large `d_i`.

use rayon::prelude::*;

use super::check_k;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::kdtree::KdTree;

/// The cloud without statistical outliers, and the kept indices (increasing).
///
/// `k` is capped at `len - 1`; a cloud of fewer than two points is returned
/// unchanged. Fails on `k = 0` or a non-finite `std_ratio`.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::process::statistical_outlier_removal;
/// use nalgebra::Point3;
/// let mut pts: Vec<_> = (0..50).map(|i| Point3::new(i as f64 * 0.01, 0.0, 0.0)).collect();
/// pts.push(Point3::new(0.25, 3.0, 0.0));
/// let (clean, kept) = statistical_outlier_removal(&PointCloud::new(pts).unwrap(), 4, 1.0).unwrap();
/// assert_eq!(clean.len(), 50);
/// assert!(!kept.contains(&50));
/// ```
pub fn statistical_outlier_removal(
    cloud: &PointCloud,
    k: usize,
    std_ratio: f64,
) -> Result<(PointCloud, Vec<usize>)> {
    check_k("outlier removal k", k)?;
    if !std_ratio.is_finite() {
        return Err(GeometryError::invalid(format!("outlier std_ratio must be finite, got {std_ratio}")));
    }
    let n = cloud.len();
    if n < 2 {
        return Ok((cloud.clone(), (0..n).collect()));
    }
    let tree = KdTree::new(cloud.points())?;
    let kk = k.min(n - 1);
    let points = cloud.points();
    let mut mean_dist = vec![0.0f64; n];
    mean_dist.par_iter_mut().enumerate().for_each_init(
        || Vec::with_capacity(kk + 1),
        |buf, (i, d)| {
            tree.k_nearest(&points[i], kk + 1, buf);
            // Drop the point itself (or, among duplicates, one zero-distance entry).
            let skip = buf.iter().position(|&(j, _)| j == i).unwrap_or(buf.len() - 1);
            let sum: f64 = buf.iter().enumerate().filter(|&(m, _)| m != skip).map(|(_, &(_, dj))| dj).sum();
            *d = sum / kk as f64;
        },
    );
    let mu = mean_dist.iter().sum::<f64>() / n as f64;
    let var = mean_dist.iter().map(|d| (d - mu) * (d - mu)).sum::<f64>() / n as f64;
    let threshold = mu + std_ratio * var.sqrt();
    let kept: Vec<usize> = (0..n).filter(|&i| mean_dist[i] <= threshold).collect();
    Ok((cloud.select(&kept)?, kept))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn validation_and_small_clouds() {
        let c = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
        assert!(statistical_outlier_removal(&c, 0, 1.0).is_err());
        assert!(statistical_outlier_removal(&c, 3, f64::NAN).is_err());
        let (same, kept) = statistical_outlier_removal(&c, 5, 1.0).unwrap();
        assert_eq!((same.len(), kept), (2, vec![0, 1]));
        let one = PointCloud::new(vec![Point3::origin()]).unwrap();
        assert_eq!(statistical_outlier_removal(&one, 5, 1.0).unwrap().1, vec![0]);
        // Identical points: zero spread, nothing removed.
        let dup = PointCloud::new(vec![Point3::origin(); 20]).unwrap();
        assert_eq!(statistical_outlier_removal(&dup, 5, 0.0).unwrap().0.len(), 20);
    }
}
