//! `KdTree`: exact nearest-neighbour, k-nearest and radius queries over a
//! fixed set of 3-D points, and the filtered correspondences of surface fitting.
//!
//! The tree is our own static k-d tree (submodule `tree`: median splits on the
//! widest axis, 32-point leaf buckets, implicit node layout, incremental cell
//! distances at inner nodes, each leaf's tight bounding box). It replaced a wrapper over kiddo's `ImmutableKdTree`: the same
//! exact answers, about 2x faster nearest queries and allocation-free k-NN.
//! Queries return point indices into the slice the tree was built from, and
//! plain (not squared) Euclidean distances.
//!
//! Surface fitting (thesis ch. 2, ISF, "correspondence matching") pairs each
//! point of the gripper surface with its nearest neighbour on the object and
//! then applies outlier and duplicate filtering; see
//! [`KdTree::correspondences`] and the [`correspondence`] submodule.
//!
//! Single queries do not allocate (k-NN and radius searches reuse the
//! caller's buffer).

pub mod correspondence;
mod tree;

use nalgebra::{Point3, Vector3};

use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};

pub use correspondence::{Correspondence, CorrespondenceFilter, Correspondences, NormalAgreement};

thread_local! {
    /// Per-thread candidate buffer of [`KdTree::k_nearest`] (squared distances, `u32` items), so the
    /// public API can keep its `(usize, f64)` buffer without allocating per query.
    static K_NEAREST_SCRATCH: std::cell::RefCell<Vec<(u32, f64)>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Largest accepted coordinate magnitude (m). Squared distances of larger
/// coordinates would overflow `f64`.
pub const MAX_COORDINATE: f64 = 1e150;

/// Exact k-d tree over 3-D points.
///
/// ```
/// use dexplan_geometry::KdTree;
/// use nalgebra::Point3;
/// let pts = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0), Point3::new(0.0, 2.0, 0.0)];
/// let tree = KdTree::new(&pts).unwrap();
/// let (i, d) = tree.nearest(&Point3::new(0.9, 0.1, 0.0));
/// assert_eq!(i, 1);
/// assert!((d - 0.02_f64.sqrt()).abs() < 1e-12);
/// ```
pub struct KdTree {
    tree: tree::Tree,
    points: Vec<Point3<f64>>,
    normals: Option<Vec<Vector3<f64>>>,
}

impl std::fmt::Debug for KdTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KdTree")
            .field("len", &self.points.len())
            .field("has_normals", &self.normals.is_some())
            .finish()
    }
}

impl KdTree {
    /// Builds a tree over `points`. Fails on an empty slice, a non-finite
    /// coordinate, a coordinate beyond [`MAX_COORDINATE`], or more than
    /// `u32::MAX` points.
    pub fn new(points: &[Point3<f64>]) -> Result<Self> {
        Self::build(points.to_vec(), None)
    }

    /// Builds a tree over a cloud's points, keeping its normals (if any) for
    /// the normal-angle filter of [`KdTree::correspondences_oriented`].
    pub fn from_cloud(cloud: &PointCloud) -> Result<Self> {
        Self::build(cloud.points().to_vec(), cloud.normals().map(<[_]>::to_vec))
    }

    fn build(points: Vec<Point3<f64>>, normals: Option<Vec<Vector3<f64>>>) -> Result<Self> {
        if points.is_empty() {
            return Err(GeometryError::invalid("cannot build a KD-tree over zero points"));
        }
        if points.len() > u32::MAX as usize {
            return Err(GeometryError::invalid(format!(
                "cannot build a KD-tree over {} points (at most {})",
                points.len(),
                u32::MAX
            )));
        }
        if let Some(i) = points.iter().position(|p| !p.coords.iter().all(|v| v.abs() <= MAX_COORDINATE)) {
            let p = points[i];
            return Err(GeometryError::invalid(format!(
                "KD-tree point {i} has a non-finite or too large coordinate ({}, {}, {}); \
                 coordinates must be finite and within +-{MAX_COORDINATE:e} m",
                p.x, p.y, p.z
            )));
        }
        let arrays: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = tree::Tree::new(&arrays);
        Ok(Self { tree, points, normals })
    }

    /// Number of points in the tree.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a tree has at least one point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points the tree was built from (index `i` is what queries return).
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// The target normals, when built from a cloud with normals.
    pub fn normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// Index of the nearest point and its distance (not squared). Ties go to
    /// whichever point the search meets first.
    #[inline]
    pub fn nearest(&self, query: &Point3<f64>) -> (usize, f64) {
        let (i, d2) = self.nearest_squared(query);
        (i, d2.sqrt())
    }

    /// Index of the nearest point and its squared distance.
    #[inline]
    pub fn nearest_squared(&self, query: &Point3<f64>) -> (usize, f64) {
        let q = [query.x, query.y, query.z];
        let (item, d2) = self.tree.nearest(&q);
        (item as usize, d2)
    }

    /// The `k` nearest points, sorted by increasing distance (ties by index),
    /// written into `out` (cleared first). Fewer than `k` when the tree is
    /// smaller; nothing for `k = 0`.
    ///
    /// ```
    /// use dexplan_geometry::KdTree;
    /// use nalgebra::Point3;
    /// let pts: Vec<_> = (0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
    /// let tree = KdTree::new(&pts).unwrap();
    /// let mut out = Vec::new();
    /// tree.k_nearest(&Point3::new(6.2, 0.0, 0.0), 3, &mut out);
    /// assert_eq!(out.iter().map(|x| x.0).collect::<Vec<_>>(), vec![6, 7, 5]);
    /// ```
    pub fn k_nearest(&self, query: &Point3<f64>, k: usize, out: &mut Vec<(usize, f64)>) {
        out.clear();
        let k = k.min(self.points.len());
        if k == 0 {
            return;
        }
        let q = [query.x, query.y, query.z];
        K_NEAREST_SCRATCH.with_borrow_mut(|found| {
            self.tree.k_nearest(&q, k, found);
            out.extend(found.iter().map(|&(i, d2)| (i as usize, d2.sqrt())));
        });
        // sqrt can merge distinct squared distances; keep (distance, index) order exact.
        out.sort_unstable_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    }

    /// Allocating variant of [`KdTree::k_nearest`].
    pub fn k_nearest_vec(&self, query: &Point3<f64>, k: usize) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity(k.min(self.points.len()));
        self.k_nearest(query, k, &mut out);
        out
    }

    /// Indices of all points within distance `radius` (inclusive) of `query`,
    /// in increasing index order, written into `out` (cleared first). A
    /// negative or NaN radius finds nothing.
    ///
    /// ```
    /// use dexplan_geometry::KdTree;
    /// use nalgebra::Point3;
    /// let pts: Vec<_> = (0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
    /// let tree = KdTree::new(&pts).unwrap();
    /// let mut out = Vec::new();
    /// tree.within_radius(&Point3::new(4.0, 0.0, 0.0), 1.0, &mut out);
    /// assert_eq!(out, vec![3, 4, 5]);
    /// ```
    pub fn within_radius(&self, query: &Point3<f64>, radius: f64, out: &mut Vec<usize>) {
        out.clear();
        self.for_each_within(query, radius, |i| out.push(i));
        out.sort_unstable();
    }

    /// Calls `visit(i)` for every point within distance `radius` (inclusive)
    /// of `query`, in the tree's order (unspecified, but fixed for a tree and
    /// query): [`KdTree::within_radius`] without the buffer and the sort, for
    /// counts, minima and maxima. A negative or NaN radius visits nothing.
    ///
    /// ```
    /// use dexplan_geometry::KdTree;
    /// use nalgebra::Point3;
    /// let pts: Vec<_> = (0..10).map(|i| Point3::new(i as f64, 0.0, 0.0)).collect();
    /// let tree = KdTree::new(&pts).unwrap();
    /// let mut n = 0;
    /// tree.for_each_within(&Point3::new(4.0, 0.0, 0.0), 1.0, |_| n += 1);
    /// assert_eq!(n, 3);
    /// ```
    pub fn for_each_within(&self, query: &Point3<f64>, radius: f64, mut visit: impl FnMut(usize)) {
        if radius.is_nan() || radius < 0.0 {
            return;
        }
        let q = [query.x, query.y, query.z];
        let r2 = radius * radius;
        self.tree.within(&q, r2, &mut |item| visit(item as usize));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::rng_from_seed;
    use rand::RngExt;

    fn random_points(n: usize, seed: u64) -> Vec<Point3<f64>> {
        let mut rng = rng_from_seed(seed);
        (0..n).map(|_| Point3::new(rng.random(), rng.random(), rng.random())).collect()
    }

    #[test]
    fn rejects_bad_input() {
        assert!(KdTree::new(&[]).is_err());
        let err = KdTree::new(&[Point3::origin(), Point3::new(f64::NAN, 0.0, 0.0)]).unwrap_err();
        assert!(err.to_string().contains("point 1"), "{err}");
        assert!(KdTree::new(&[Point3::new(f64::MAX, 0.0, 0.0)]).is_err());
    }

    #[test]
    fn many_identical_points() {
        let pts = vec![Point3::new(0.5, -0.25, 1.0); 10_000];
        let tree = KdTree::new(&pts).unwrap();
        assert_eq!(tree.len(), 10_000);
        let (i, d) = tree.nearest(&Point3::new(0.5, -0.25, 2.0));
        assert!(i < 10_000);
        assert!((d - 1.0).abs() < 1e-12);
        let knn = tree.k_nearest_vec(&Point3::origin(), 10);
        assert_eq!(knn.len(), 10);
        let mut near = Vec::new();
        tree.within_radius(&Point3::new(0.5, -0.25, 1.0), 1e-9, &mut near);
        assert_eq!(near.len(), 10_000);
        assert_eq!(near, (0..10_000).collect::<Vec<_>>());
    }

    #[test]
    fn single_point_and_small_k() {
        let tree = KdTree::new(&[Point3::new(1.0, 2.0, 3.0)]).unwrap();
        assert_eq!(tree.nearest(&Point3::new(1.0, 2.0, 4.0)), (0, 1.0));
        assert_eq!(tree.k_nearest_vec(&Point3::origin(), 5).len(), 1);
        assert!(tree.k_nearest_vec(&Point3::origin(), 0).is_empty());
        let mut out = vec![7];
        tree.within_radius(&Point3::origin(), -1.0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn matches_brute_force() {
        let pts = random_points(2000, 1);
        let tree = KdTree::new(&pts).unwrap();
        let queries = random_points(100, 2);
        let mut knn = Vec::new();
        let mut near = Vec::new();
        for q in &queries {
            let mut brute: Vec<(usize, f64)> =
                pts.iter().enumerate().map(|(i, p)| (i, (p - q).norm())).collect();
            brute.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let (i, d) = tree.nearest(q);
            assert!((d - brute[0].1).abs() < 1e-12 && (pts[i] - q).norm() == d);
            tree.k_nearest(q, 7, &mut knn);
            assert_eq!(knn, brute[..7].to_vec());
            tree.within_radius(q, 0.1, &mut near);
            let mut expect: Vec<usize> = brute.iter().filter(|b| b.1 <= 0.1).map(|b| b.0).collect();
            expect.sort_unstable();
            assert_eq!(near, expect);
            let mut visited = Vec::new();
            tree.for_each_within(q, 0.1, |i| visited.push(i));
            visited.sort_unstable();
            assert_eq!(visited, expect);
            // A bounded nearest search agrees with the unbounded one whenever the answer is inside.
            let qa = [q.x, q.y, q.z];
            let unbounded = tree.tree.nearest(&qa);
            assert_eq!(tree.tree.nearest_below(&qa, unbounded.1.next_up()), unbounded);
            assert_eq!(tree.tree.nearest_below(&qa, unbounded.1), (u32::MAX, unbounded.1));
        }
    }

    /// Exact answers on inputs full of ties and degenerate cells: an integer grid (many equal
    /// distances, split values shared by whole planes), points on a line and on a plane.
    #[test]
    fn matches_brute_force_with_ties_and_degenerate_layouts() {
        let grid: Vec<_> = (0..1000)
            .map(|i| Point3::new((i % 10) as f64, ((i / 10) % 10) as f64, (i / 100) as f64))
            .collect();
        let line: Vec<_> = (0..500).map(|i| Point3::new(0.01 * i as f64, 0.0, 0.0)).collect();
        let plane: Vec<_> = random_points(700, 5).iter().map(|p| Point3::new(p.x, p.y, 0.25)).collect();
        let queries: Vec<_> = random_points(60, 9).iter().map(|p| p * 10.0 - Vector3::repeat(0.5)).collect();
        let (mut knn, mut near) = (Vec::new(), Vec::new());
        for pts in [grid, line, plane] {
            let tree = KdTree::new(&pts).unwrap();
            // Grid nodes themselves as queries hit exact zero distances and exact ties.
            for q in queries.iter().chain(pts.iter().step_by(37)) {
                let mut brute: Vec<(usize, f64)> =
                    pts.iter().enumerate().map(|(i, p)| (i, (p - q).norm())).collect();
                brute.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                assert_eq!(tree.nearest(q).1, brute[0].1);
                for k in [1, 6, 27] {
                    tree.k_nearest(q, k, &mut knn);
                    assert_eq!(knn, brute[..k].to_vec());
                }
                tree.within_radius(q, 1.0, &mut near);
                let mut expect: Vec<usize> = brute.iter().filter(|b| b.1 <= 1.0).map(|b| b.0).collect();
                expect.sort_unstable();
                assert_eq!(near, expect);
            }
        }
    }
}
