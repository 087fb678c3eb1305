//! Exact nearest-neighbour search on a uniform voxel grid, for the
//! correspondence step of point-to-plane ICP ([`super::register`], thesis
//! eqs. 2.3-2.5) on large clouds.
//!
//! The target points are bucketed into cubic cells of side `h` (compressed
//! rows: one offset per cell, point indices sorted by cell). A query scans the
//! 27 cells around its own; when the best distance found is at most `h`, every
//! point closer than it lies in those cells, so the answer is the exact nearest
//! neighbour. Otherwise (queries far from the surface or outside the grid) the
//! k-d tree answers. Ties go to the lowest target index on the grid path. Cell
//! side: `(volume / (4 n))^(1/3)` of the padded bounding box, a few points per
//! occupied cell on a surface cloud. Queries do not allocate.
//!
//! [`NearestGrid::nearest_with_margin`] also returns a *reuse margin*: half
//! the gap between the nearest and the second-nearest distance (a lower bound
//! of it). A query point that moves by less than the margin keeps the same
//! nearest neighbour (triangle inequality), which lets ICP skip the search for
//! points that barely move between iterations, with exact results.

use dexplan_geometry::KdTree;
use nalgebra::Point3;

/// Most cells a grid may have (memory bound, 4 bytes each).
const MAX_CELLS: usize = 1 << 22;

/// A voxel grid over the points of a k-d tree.
#[derive(Debug)]
pub struct NearestGrid<'t> {
    tree: &'t KdTree,
    origin: Point3<f64>,
    inv_h: f64,
    h2: f64,
    dims: [usize; 3],
    /// `starts[c]..starts[c + 1]` indexes `items` for cell `c`.
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl<'t> NearestGrid<'t> {
    /// Buckets the tree's points. `None` when the cloud is degenerate for a
    /// grid (all points coincide or too many cells); use the tree then.
    pub fn new(tree: &'t KdTree) -> Option<Self> {
        let pts = tree.points();
        let n = pts.len();
        let (mut lo, mut hi) = (pts[0], pts[0]);
        for p in pts {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let ext = hi - lo;
        let diag = ext.norm();
        if !(diag.is_finite() && diag > 0.0) {
            return None;
        }
        // Pad thin extents so a planar cloud still has a volume.
        let pad = ext.map(|e| e.max(diag * 0.02));
        let h = (pad.x * pad.y * pad.z / (4.0 * n as f64)).cbrt();
        if !(h.is_finite() && h > 0.0) {
            return None;
        }
        let origin = lo - nalgebra::Vector3::repeat(h);
        let dims = [0, 1, 2].map(|k| ((ext[k] + 2.0 * h) / h).ceil() as usize + 1);
        let cells = dims[0].checked_mul(dims[1])?.checked_mul(dims[2])?;
        if cells > MAX_CELLS {
            return None;
        }
        let mut grid = Self {
            tree,
            origin,
            inv_h: 1.0 / h,
            h2: h * h,
            dims,
            starts: vec![0; cells + 1],
            items: vec![0; n],
        };
        let cell_of: Vec<usize> = pts.iter().map(|p| grid.cell(p).map_or(0, |c| grid.index(c))).collect();
        for &c in &cell_of {
            grid.starts[c + 1] += 1;
        }
        for c in 0..cells {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            grid.items[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Some(grid)
    }

    fn cell(&self, p: &Point3<f64>) -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for k in 0..3 {
            let v = ((p[k] - self.origin[k]) * self.inv_h).floor();
            if !(v >= 1.0 && v < (self.dims[k] - 1) as f64) {
                return None;
            }
            c[k] = v as usize;
        }
        Some(c)
    }

    fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// Index of the nearest target point and its squared distance (exact).
    #[inline]
    pub fn nearest_squared(&self, q: &Point3<f64>) -> (usize, f64) {
        let (i, d2, _) = self.nearest_with_margin(q);
        (i, d2)
    }

    /// Nearest target point, its squared distance and the reuse margin (m;
    /// 0 when the k-d tree had to answer).
    #[inline]
    pub fn nearest_with_margin(&self, q: &Point3<f64>) -> (usize, f64, f64) {
        if let Some(c) = self.cell(q) {
            let pts = self.tree.points();
            let (mut best, mut best_d2, mut second_d2) = (usize::MAX, f64::INFINITY, f64::INFINITY);
            for dz in 0..3 {
                for dy in 0..3 {
                    let row = self.index([c[0] - 1, c[1] + dy - 1, c[2] + dz - 1]);
                    // The three cells along x are contiguous.
                    let (a, b) = (self.starts[row] as usize, self.starts[row + 3] as usize);
                    for &i in &self.items[a..b] {
                        let d2 = (pts[i as usize] - q).norm_squared();
                        if d2 < best_d2 || (d2 == best_d2 && (i as usize) < best) {
                            second_d2 = best_d2;
                            best = i as usize;
                            best_d2 = d2;
                        } else if d2 < second_d2 {
                            second_d2 = d2;
                        }
                    }
                }
            }
            if best_d2 <= self.h2 {
                // Every point within h is in the block, so the true second
                // distance is at least min(second found, h).
                let second = second_d2.min(self.h2).sqrt();
                return (best, best_d2, 0.5 * (second - best_d2.sqrt()).max(0.0));
            }
        }
        let (i, d2) = self.tree.nearest_squared(q);
        (i, d2, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::random::rng_for_item;
    use rand::RngExt;

    #[test]
    fn grid_matches_the_tree_on_and_off_the_surface() {
        // Points on a sphere; queries near it, far from it and outside the grid.
        let mut rng = rng_for_item(7, 0);
        let mut sphere = Vec::new();
        for _ in 0..3000 {
            let v = nalgebra::Vector3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            );
            sphere.push(Point3::from(v.normalize() * 0.05));
        }
        let tree = KdTree::new(&sphere).unwrap();
        let grid = NearestGrid::new(&tree).unwrap();
        for k in 0..4000 {
            let s = [0.002, 0.01, 0.08, 0.5][k % 4];
            let q = sphere[k % sphere.len()]
                + nalgebra::Vector3::new(
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                    rng.random::<f64>() - 0.5,
                ) * s;
            let (gi, gd) = grid.nearest_squared(&q);
            let (_, td) = tree.nearest_squared(&q);
            assert_eq!(gd, td, "query {k}");
            assert_eq!(gd, (sphere[gi] - q).norm_squared());
        }
    }

    #[test]
    fn points_moved_less_than_the_margin_keep_their_nearest_neighbour() {
        let mut rng = rng_for_item(9, 0);
        let pts: Vec<_> = (0..2000)
            .map(|_| {
                Point3::new(rng.random::<f64>() * 0.1, rng.random::<f64>() * 0.1, rng.random::<f64>() * 0.01)
            })
            .collect();
        let tree = KdTree::new(&pts).unwrap();
        let grid = NearestGrid::new(&tree).unwrap();
        let mut reused = 0;
        for k in 0..3000 {
            let q = pts[k % pts.len()] + nalgebra::Vector3::new(0.001, -0.0007, 0.0004);
            let (i, _, margin) = grid.nearest_with_margin(&q);
            assert!(margin >= 0.0);
            let dir =
                nalgebra::Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, 0.3).normalize();
            let moved = q + dir * margin * 0.999;
            if margin > 0.0 {
                reused += 1;
                let (_, d2) = tree.nearest_squared(&moved);
                assert_eq!(d2, (pts[i] - moved).norm_squared(), "query {k}");
            }
        }
        assert!(reused > 2000, "{reused}");
    }

    #[test]
    fn degenerate_clouds_have_no_grid() {
        let same = vec![Point3::new(1.0, 2.0, 3.0); 10];
        assert!(NearestGrid::new(&KdTree::new(&same).unwrap()).is_none());
        // A planar cloud still gets a grid and exact answers.
        let plane: Vec<_> =
            (0..400).map(|i| Point3::new((i % 20) as f64 * 0.001, (i / 20) as f64 * 0.001, 0.0)).collect();
        let tree = KdTree::new(&plane).unwrap();
        let grid = NearestGrid::new(&tree).unwrap();
        let q = Point3::new(0.0104, 0.0031, 0.0002);
        assert_eq!(grid.nearest_squared(&q).1, tree.nearest_squared(&q).1);
    }
}
