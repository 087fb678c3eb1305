//! Exact nearest-neighbour search on a uniform voxel grid, for the
//! correspondence step of point-to-plane ICP ([`super::register`], thesis
//! eqs. 2.3-2.5) on large clouds.
//!
//! The target points are bucketed into cubic cells of side `h` (compressed
//! rows: one offset per cell, point indices sorted by cell). A query scans the
//! 27 cells around its own; when the best distance found is at most `h`, every
//! point closer than it lies in those cells, so the answer is the exact nearest
//! neighbour. Otherwise it scans the next shells of cells (ring `r` settles
//! distances up to `r h`; the first ICP iterations of a displaced source need
//! them) and, beyond ring 3 or outside the grid, the k-d tree
//! answers. Ties go to the lowest target index on the grid path. Cell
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
/// Widest shell of cells a query scans before the k-d tree answers: ring `r`
/// answers exactly when the nearest point is within `r h`.
const MAX_RING: usize = 3;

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
        let cell_of: Vec<usize> = pts.iter().map(|p| grid.index(grid.bucket(p))).collect();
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
            let v = (p[k] - self.origin[k]) * self.inv_h;
            if !(v >= 1.0 && v < (self.dims[k] - 1) as f64) {
                return None;
            }
            // Truncation is the floor here (v >= 1), without a libm call.
            c[k] = v as usize;
        }
        Some(c)
    }

    /// The cell a target point is stored in: its own, clamped to the
    /// interior (a point on the bounding box can round to just outside it).
    fn bucket(&self, p: &Point3<f64>) -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let v = (p[k] - self.origin[k]) * self.inv_h;
            (v.max(1.0) as usize).min(self.dims[k] - 2)
        })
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
            let mut best = Best { index: usize::MAX, d2: f64::INFINITY, second_d2: f64::INFINITY };
            for ring in 1..=MAX_RING {
                self.scan_shell(q, c, ring, &mut best);
                let reach2 = self.h2 * (ring * ring) as f64;
                if best.d2 <= reach2 {
                    // Every point within ring * h is in the block, so the true
                    // second distance is at least min(second found, ring * h).
                    let second = best.second_d2.min(reach2).sqrt();
                    return (best.index, best.d2, 0.5 * (second - best.d2.sqrt()).max(0.0));
                }
            }
        }
        let (i, d2) = self.tree.nearest_squared(q);
        (i, d2, 0.0)
    }

    /// Scans the cells at Chebyshev distance exactly `ring` from cell `c`
    /// (for `ring == 1`, the whole 3 x 3 x 3 block), clamped to the grid
    /// (cells outside it hold no points).
    #[inline]
    fn scan_shell(&self, q: &Point3<f64>, c: [usize; 3], ring: usize, best: &mut Best) {
        let r = ring as isize;
        let lim = |k: usize| (self.dims[k] - 1) as isize;
        let at = |k: usize, d: isize| c[k] as isize + d;
        let x_lo = at(0, -r).max(0);
        let x_hi = at(0, r).min(lim(0));
        for dz in -r..=r {
            let z = at(2, dz);
            if z < 0 || z > lim(2) {
                continue;
            }
            for dy in -r..=r {
                let y = at(1, dy);
                if y < 0 || y > lim(1) {
                    continue;
                }
                let row = (z as usize * self.dims[1] + y as usize) * self.dims[0];
                if ring == 1 || dy.abs() == r || dz.abs() == r {
                    // A whole row of the shell: contiguous cells along x.
                    self.scan_cells(q, row + x_lo as usize, row + x_hi as usize + 1, best);
                } else {
                    // Inside rows: only the two end cells belong to the shell.
                    for x in [at(0, -r), at(0, r)] {
                        if (0..=lim(0)).contains(&x) {
                            self.scan_cells(q, row + x as usize, row + x as usize + 1, best);
                        }
                    }
                }
            }
        }
    }

    /// Scans the points of cells `from..to` (row-major indices).
    #[inline]
    fn scan_cells(&self, q: &Point3<f64>, from: usize, to: usize, best: &mut Best) {
        let pts = self.tree.points();
        let (a, b) = (self.starts[from] as usize, self.starts[to] as usize);
        for &i in &self.items[a..b] {
            let d2 = (pts[i as usize] - q).norm_squared();
            if d2 < best.d2 || (d2 == best.d2 && (i as usize) < best.index) {
                best.second_d2 = best.d2;
                best.index = i as usize;
                best.d2 = d2;
            } else if d2 < best.second_d2 {
                best.second_d2 = d2;
            }
        }
    }
}

/// Running nearest and second-nearest squared distances of a grid query.
struct Best {
    index: usize,
    d2: f64,
    second_d2: f64,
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
    fn outer_rings_answer_exactly_with_valid_margins() {
        // Points on a sphere; queries inside it, 0.5-4 cell sides below the
        // surface, need rings 2-3 (and the tree beyond).
        let mut rng = rng_for_item(11, 0);
        let unit = |rng: &mut dexplan_geometry::random::DexRng| {
            nalgebra::Vector3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            )
            .normalize()
        };
        let pts: Vec<_> = (0..3000).map(|_| Point3::from(unit(&mut rng) * 0.05)).collect();
        let tree = KdTree::new(&pts).unwrap();
        let grid = NearestGrid::new(&tree).unwrap();
        let h = grid.h2.sqrt();
        let (mut by_ring, mut outer_grid) = ([0usize; 5], 0);
        for k in 0..2000 {
            let q = Point3::from(unit(&mut rng) * (0.05 - h * (0.5 + 3.5 * rng.random::<f64>())));
            let (i, d2, margin) = grid.nearest_with_margin(&q);
            assert_eq!(d2, tree.nearest_squared(&q).1, "query {k}");
            assert_eq!(d2, (pts[i] - q).norm_squared());
            let ring = ((d2.sqrt() / h).ceil() as usize).min(4);
            by_ring[ring] += 1;
            // Only the grid path gives a margin: rings 2 and 3 answered these.
            if (2..=3).contains(&ring) && margin > 0.0 {
                outer_grid += 1;
            }
            if margin > 0.0 {
                let moved = q + unit(&mut rng) * margin * 0.999;
                assert_eq!(tree.nearest_squared(&moved).1, (pts[i] - moved).norm_squared(), "query {k}");
            }
        }
        assert!(by_ring[2] > 200 && by_ring[3] > 200, "queries per ring {by_ring:?}");
        assert!(outer_grid > (by_ring[2] + by_ring[3]) * 9 / 10, "{outer_grid} of {by_ring:?}");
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
