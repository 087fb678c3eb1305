//! DBSCAN density-based clustering.
//!
//! A point is a *core* point when at least `min_points` points (itself
//! included) lie within distance `eps` (inclusive). Clusters are the connected
//! components of core points under the `eps` neighbourhood, plus the non-core
//! (*border*) points within `eps` of one of their core points; all other points
//! are noise. Points are scanned in index order and each new cluster is grown
//! breadth-first, so cluster ids follow the lowest-index core point and a
//! border point reachable from several clusters joins the first one to reach
//! it: the labelling is deterministic. Neighbourhoods come from a [`KdTree`].

use std::collections::VecDeque;

use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::kdtree::KdTree;

/// Result of [`dbscan`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dbscan {
    /// Cluster of each point, `None` for noise.
    pub labels: Vec<Option<usize>>,
    /// Number of clusters (labels are `0..num_clusters`).
    pub num_clusters: usize,
}

impl Dbscan {
    /// Indices of the points of cluster `c` (increasing).
    pub fn members(&self, c: usize) -> Vec<usize> {
        (0..self.labels.len()).filter(|&i| self.labels[i] == Some(c)).collect()
    }

    /// Number of noise points.
    pub fn noise_count(&self) -> usize {
        self.labels.iter().filter(|l| l.is_none()).count()
    }
}

/// Clusters `cloud` with radius `eps` (m) and density `min_points`; see the
/// module documentation. Fails on a non-positive or non-finite `eps` or
/// `min_points = 0`. An empty cloud has no clusters.
///
/// ```
/// use dexplan_geometry::PointCloud;
/// use dexplan_geometry::cluster::dbscan;
/// use nalgebra::Point3;
/// let pts = vec![
///     Point3::new(0.0, 0.0, 0.0), Point3::new(0.01, 0.0, 0.0), Point3::new(0.02, 0.0, 0.0),
///     Point3::new(1.0, 0.0, 0.0), Point3::new(1.01, 0.0, 0.0), Point3::new(1.02, 0.0, 0.0),
///     Point3::new(5.0, 5.0, 5.0),
/// ];
/// let db = dbscan(&PointCloud::new(pts).unwrap(), 0.015, 2).unwrap();
/// assert_eq!(db.num_clusters, 2);
/// assert_eq!(db.labels[4], Some(1));
/// assert_eq!(db.labels[6], None);
/// ```
pub fn dbscan(cloud: &PointCloud, eps: f64, min_points: usize) -> Result<Dbscan> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(GeometryError::invalid(format!("DBSCAN eps must be positive and finite, got {eps}")));
    }
    if min_points == 0 {
        return Err(GeometryError::invalid("DBSCAN min_points must be at least 1, got 0"));
    }
    let n = cloud.len();
    let mut labels: Vec<Option<usize>> = vec![None; n];
    if n == 0 {
        return Ok(Dbscan { labels, num_clusters: 0 });
    }
    let points = cloud.points();
    let tree = KdTree::new(points)?;
    // visited: the point's neighbourhood has been examined.
    let mut visited = vec![false; n];
    let mut neighbours = Vec::new();
    let mut queue = VecDeque::new();
    let mut num_clusters = 0;
    for start in 0..n {
        if visited[start] {
            continue;
        }
        visited[start] = true;
        tree.within_radius(&points[start], eps, &mut neighbours);
        if neighbours.len() < min_points {
            continue; // noise for now; may become a border point later
        }
        let cluster = num_clusters;
        num_clusters += 1;
        labels[start] = Some(cluster);
        queue.clear();
        queue.extend(neighbours.iter().copied());
        while let Some(j) = queue.pop_front() {
            if labels[j].is_none() {
                labels[j] = Some(cluster);
            }
            if visited[j] {
                continue;
            }
            visited[j] = true;
            tree.within_radius(&points[j], eps, &mut neighbours);
            if neighbours.len() >= min_points {
                queue.extend(neighbours.iter().copied().filter(|&m| labels[m].is_none() || !visited[m]));
            }
        }
    }
    Ok(Dbscan { labels, num_clusters })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn validation_and_edge_cases() {
        let c = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
        assert!(dbscan(&c, 0.0, 2).is_err());
        assert!(dbscan(&c, f64::NAN, 2).is_err());
        assert!(dbscan(&c, 0.5, 0).is_err());
        // min_points = 1: every point is its own core.
        let db = dbscan(&c, 0.5, 1).unwrap();
        assert_eq!(db.labels, vec![Some(0), Some(1)]);
        let db = dbscan(&c, 0.5, 2).unwrap();
        assert_eq!((db.num_clusters, db.noise_count()), (0, 2));
        assert_eq!(dbscan(&PointCloud::default(), 0.5, 2).unwrap().num_clusters, 0);
    }

    #[test]
    fn border_point_joins_first_cluster() {
        // Point 4 (x = 5) is a border point of both groups; it joins cluster 0, found first.
        let xs = [0.0, 1.0, 2.0, 3.0, 5.0, 7.0, 8.0, 9.0, 10.0];
        let c = PointCloud::new(xs.iter().map(|&x| Point3::new(x, 0.0, 0.0)).collect()).unwrap();
        let db = dbscan(&c, 2.0, 4).unwrap();
        assert_eq!(db.num_clusters, 2);
        let expect: Vec<_> = [0, 0, 0, 0, 0, 1, 1, 1, 1].into_iter().map(Some).collect();
        assert_eq!(db.labels, expect);
    }
}
