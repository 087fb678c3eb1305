//! Exact nearest-neighbour search on a uniform voxel grid, for the
//! correspondence step of point-to-plane ICP ([`super::register`], thesis
//! eqs. 2.3-2.5, Alg. 2 line 9) on large clouds.
//!
//! The target points are bucketed into cubic cells of side `h` (compressed
//! rows: one offset per cell, the points copied in cell order). A query scans
//! shells of cells around its own, ring `r` being the cells at Chebyshev
//! distance `r`. After ring `r` every point closer than
//! `reach = (r + s) h` has been seen, where `s h` is the query's distance to
//! the nearest face of its own cell, so a best distance within `reach` is the
//! exact nearest neighbour. Rows and cells farther from the query than the
//! second-best distance found so far are skipped (they cannot change the
//! answer or the margin below).
//!
//! Correspondences farther than ICP's `max_distance` are outliers, so the
//! search stops as soon as `reach` exceeds it: no point within `max_distance`
//! ([`GridAnswer::Beyond`]). Queries outside the grid's box start from the
//! nearest interior cell (projection onto the box does not increase any
//! coordinate distance, so the rings stay exact), and a query farther from the
//! box than `max_distance` is answered without a scan. Only a query unsettled
//! after [`MAX_RING`] rings asks a k-d tree, built on first use; a registration
//! whose clouds overlap never builds it. Ties go to the lowest target index,
//! as in the k-d tree. Cell side: `(volume / (1.4 n))^(1/3)` of the padded
//! bounding box, a few points per occupied cell on a surface cloud (the
//! 10,000-point ICP benchmark ran in the fewest instructions with 1-1.4 n
//! cells: 124.2 M whole run, against 126.0 M with 2 n and 131.2 M with 3 n).
//! Queries do not allocate.
//!
//! Every answer carries a *reuse margin*: a query point that moves by less
//! than it keeps its answer. For a nearest neighbour it is half the gap
//! between the nearest and a lower bound of the second-nearest distance
//! (triangle inequality); for [`GridAnswer::Beyond`] it is the distance
//! between the proven lower bound and `max_distance`. ICP skips the search for
//! points that barely move between iterations, with exact results.

use std::sync::OnceLock;

use dexplan_geometry::KdTree;
use dexplan_geometry::kdtree::MAX_COORDINATE;
use nalgebra::Point3;

/// Most cells a grid may have (memory bound, 4 bytes each).
const MAX_CELLS: usize = 1 << 22;
/// Widest shell of cells a query scans before the k-d tree answers: ring `r`
/// settles distances up to at least `r h`.
pub const MAX_RING: usize = 8;
/// Relative guard on the distance bounds (rounding of the cell coordinates).
const GUARD: f64 = 1e-9;

/// The answer of [`NearestGrid::nearest_within`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GridAnswer {
    /// The exact nearest point (it may still be farther than `max_distance`).
    Nearest {
        /// Index of the point in the slice the grid was built from.
        index: usize,
        /// Its squared distance to the query (m^2).
        d2: f64,
        /// Moving the query by less than this keeps the same nearest point (m; 0: no guarantee).
        margin: f64,
    },
    /// No point lies within `max_distance` of the query.
    Beyond {
        /// Moving the query by less than this keeps it so (m).
        margin: f64,
    },
}

/// A voxel grid over a fixed set of points, with a lazily built k-d tree for
/// the rare query the rings do not settle.
#[derive(Debug)]
pub struct NearestGrid<'p> {
    points: &'p [Point3<f64>],
    tree: OnceLock<KdTree>,
    origin: Point3<f64>,
    h: f64,
    inv_h: f64,
    dims: [usize; 3],
    /// `starts[c]..starts[c + 1]` indexes `sorted`/`items` for cell `c`.
    starts: Vec<u32>,
    /// The points in cell order (contiguous scans).
    sorted: Vec<[f64; 3]>,
    /// Original index of each entry of `sorted`.
    items: Vec<u32>,
}

impl<'p> NearestGrid<'p> {
    /// Buckets `points`. `None` when they are unusable for a grid (empty,
    /// all coincident, a coordinate non-finite or beyond
    /// [`MAX_COORDINATE`], too many points or cells); use a k-d tree then.
    pub fn new(points: &'p [Point3<f64>]) -> Option<Self> {
        let n = points.len();
        if n == 0 || n > u32::MAX as usize {
            return None;
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            if !p.coords.iter().all(|v| v.abs() <= MAX_COORDINATE) {
                return None;
            }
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
        let h = (pad.x * pad.y * pad.z / (1.4 * n as f64)).cbrt();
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
            points,
            tree: OnceLock::new(),
            origin,
            h,
            inv_h: 1.0 / h,
            dims,
            starts: vec![0; cells + 1],
            sorted: vec![[0.0; 3]; n],
            items: vec![0; n],
        };
        let cell_of: Vec<usize> = points.iter().map(|p| grid.index(grid.bucket(p))).collect();
        for &c in &cell_of {
            grid.starts[c + 1] += 1;
        }
        for c in 0..cells {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            let slot = fill[c] as usize;
            grid.items[slot] = i as u32;
            grid.sorted[slot] = [points[i].x, points[i].y, points[i].z];
            fill[c] += 1;
        }
        Some(grid)
    }

    /// The cell side (m).
    pub fn cell_size(&self) -> f64 {
        self.h
    }

    /// Whether a query needed the k-d tree (built on first use).
    pub fn used_tree(&self) -> bool {
        self.tree.get().is_some()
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

    /// Index of the nearest point and its squared distance (exact, any query).
    pub fn nearest_squared(&self, q: &Point3<f64>) -> (usize, f64) {
        match self.nearest_within(q, f64::INFINITY) {
            GridAnswer::Nearest { index, d2, .. } => (index, d2),
            // Only a non-finite query has nothing within an infinite distance.
            GridAnswer::Beyond { .. } => self.tree().nearest_squared(q),
        }
    }

    /// The nearest point of `q` if one lies within `max_distance` (m), with
    /// the reuse margin. A non-finite query is [`GridAnswer::Beyond`] with a
    /// zero margin.
    #[inline]
    pub fn nearest_within(&self, q: &Point3<f64>, max_distance: f64) -> GridAnswer {
        // Grid coordinates of the query, its cell (clamped to the interior)
        // and its distance to the interior box (grid units).
        let mut u = [0.0; 3];
        let mut c = [0usize; 3];
        let mut slack = 0.5f64;
        let mut outside2 = 0.0;
        for k in 0..3 {
            let v = (q[k] - self.origin[k]) * self.inv_h;
            let top = (self.dims[k] - 1) as f64;
            u[k] = v;
            if v >= 1.0 && v < top {
                // Truncation is the floor here (v >= 1), without a libm call.
                c[k] = v as usize;
                let f = v - c[k] as f64;
                slack = slack.min(f).min(1.0 - f);
            } else if v < 1.0 {
                outside2 += (1.0 - v) * (1.0 - v);
                c[k] = 1;
            } else if v >= top {
                outside2 += (v - top) * (v - top);
                c[k] = self.dims[k] - 2;
            } else {
                return GridAnswer::Beyond { margin: 0.0 };
            }
        }
        if outside2 > 0.0 {
            slack = 0.0;
            let box_d = outside2.sqrt() * self.h * (1.0 - GUARD);
            if box_d > max_distance {
                return GridAnswer::Beyond { margin: box_d - max_distance };
            }
        }
        let mut best = Best { index: u32::MAX, d2: f64::INFINITY, second_d2: f64::INFINITY };
        for ring in 1..=MAX_RING {
            if ring == 1 {
                self.scan_block(q, &u, c, &mut best);
            } else {
                self.scan_shell(q, &u, c, ring, &mut best);
            }
            let reach = (ring as f64 + slack) * self.h * (1.0 - GUARD);
            if best.d2 <= reach * reach {
                // Every point within `reach` was seen, so the true second
                // distance is at least min(second found, reach).
                let second = best.second_d2.sqrt().min(reach);
                let margin = 0.5 * (second - best.d2.sqrt()).max(0.0);
                return GridAnswer::Nearest { index: best.index as usize, d2: best.d2, margin };
            }
            if reach > max_distance {
                return GridAnswer::Beyond { margin: reach - max_distance };
            }
        }
        let (index, d2) = self.tree().nearest_squared(q);
        if d2 > max_distance * max_distance {
            GridAnswer::Beyond { margin: 0.0 }
        } else {
            GridAnswer::Nearest { index, d2, margin: 0.0 }
        }
    }

    fn tree(&self) -> &KdTree {
        self.tree.get_or_init(|| {
            // `new` accepted the points under the tree's own conditions
            // (non-empty, finite, within MAX_COORDINATE, u32 indices).
            KdTree::new(self.points).expect("grid points satisfy the k-d tree's conditions")
        })
    }

    /// Scans the 3 x 3 x 3 block around cell `c` (ring 1; `c` is an interior
    /// cell, so the block lies in the grid): the query's own row first, then
    /// the other eight rows unless their slab is farther from the query
    /// (grid coordinates `u`) than the second-best distance so far.
    #[inline(always)]
    fn scan_block(&self, q: &Point3<f64>, u: &[f64; 3], c: [usize; 3], best: &mut Best) {
        let [nx, ny, _] = self.dims;
        let row = |z: usize, y: usize| (z * ny + y) * nx + c[0] - 1;
        self.scan_cells(q, row(c[2], c[1]), row(c[2], c[1]) + 3, best);
        // Squared gaps (cells) to the slabs at offsets -1, 0, +1 (0 is a
        // lower bound for a query outside the grid).
        let gaps = |k: usize| {
            let f = u[k] - c[k] as f64;
            [f.max(0.0), 0.0, (1.0 - f).max(0.0)].map(|g| g * g)
        };
        let (gy, gz) = (gaps(1), gaps(2));
        let scale = self.inv_h * self.inv_h * (1.0 + GUARD);
        for (dz, &gap_z) in gz.iter().enumerate() {
            for (dy, &gap_y) in gy.iter().enumerate() {
                if (dz == 1 && dy == 1) || gap_z + gap_y > best.second_d2 * scale {
                    continue;
                }
                let at = row(c[2] + dz - 1, c[1] + dy - 1);
                self.scan_cells(q, at, at + 3, best);
            }
        }
    }

    /// Scans the cells at Chebyshev distance exactly `ring` from cell `c`
    /// (`ring >= 2`), clamped to the grid
    /// (cells outside it hold no points), skipping rows and
    /// cells farther from `q` (grid coordinates `u`) than the second-best
    /// distance found so far.
    #[inline(never)]
    fn scan_shell(&self, q: &Point3<f64>, u: &[f64; 3], c: [usize; 3], ring: usize, best: &mut Best) {
        let [nx, ny, nz] = self.dims;
        let r = ring as isize;
        // Offsets of the query inside its cell (outside [0, 1) only for a
        // query outside the grid).
        let f = [0, 1, 2].map(|k| u[k] - c[k] as f64);
        let scale = self.inv_h * self.inv_h * (1.0 + GUARD);
        // The offsets in `-r..=r` along axis `k` that stay in the grid and
        // whose slabs lie within `w` cells of the query (a wider range when
        // `w` is infinite or the query is outside the grid).
        let span = |k: usize, w: f64, n: usize| {
            // Truncation: the floor for >= 0, else a wider range.
            let lo = (-r).max(-((w + 1.0 - f[k]) as isize)).max(-(c[k] as isize));
            let hi = r.min((f[k] + w) as isize).min((n - 1 - c[k]) as isize);
            (lo, hi)
        };
        // Squared distance (cells) from the query to the slab at offset `d`.
        let gap2 = |k: usize, d: isize| {
            let g = if d > 0 {
                d as f64 - f[k]
            } else if d < 0 {
                f[k] - (d + 1) as f64
            } else {
                (-f[k]).max(f[k] - 1.0)
            };
            if g > 0.0 { g * g } else { 0.0 }
        };
        // Points farther than the second-best distance cannot change the
        // answer or the margin; that distance only shrinks during the scan.
        let (z_lo, z_hi) = span(2, (best.second_d2 * scale).sqrt(), nz);
        for dz in z_lo..=z_hi {
            let gz = gap2(2, dz);
            let limit = best.second_d2 * scale;
            if gz > limit {
                continue;
            }
            let (y_lo, y_hi) = span(1, (limit - gz).sqrt(), ny);
            let z = (c[2] as isize + dz) as usize;
            for dy in y_lo..=y_hi {
                let gyz = gz + gap2(1, dy);
                let limit = best.second_d2 * scale;
                if gyz > limit {
                    continue;
                }
                let row = (z * ny + (c[1] as isize + dy) as usize) * nx;
                let x0 = c[0] as isize;
                if dy.abs() == r || dz.abs() == r {
                    // A whole row of the shell: contiguous cells along x.
                    let (a, b) = span(0, (limit - gyz).sqrt(), nx);
                    if a <= b {
                        self.scan_cells(q, row + (x0 + a) as usize, row + (x0 + b) as usize + 1, best);
                    }
                } else {
                    // Inside rows: only the two end cells belong to the shell.
                    for d in [-r, r] {
                        let x = x0 + d;
                        if (0..nx as isize).contains(&x) && gyz + gap2(0, d) <= limit {
                            self.scan_cells(q, row + x as usize, row + x as usize + 1, best);
                        }
                    }
                }
            }
        }
    }

    /// Scans the points of cells `from..to` (row-major indices).
    #[inline(always)]
    fn scan_cells(&self, q: &Point3<f64>, from: usize, to: usize, best: &mut Best) {
        let (a, b) = (self.starts[from] as usize, self.starts[to] as usize);
        for slot in a..b {
            let p = self.sorted[slot];
            let (dx, dy, dz) = (p[0] - q.x, p[1] - q.y, p[2] - q.z);
            let d2 = dx * dx + dy * dy + dz * dz;
            if d2 <= best.d2 {
                let i = self.items[slot];
                if d2 < best.d2 || i < best.index {
                    best.second_d2 = best.d2;
                    best.index = i;
                    best.d2 = d2;
                } else {
                    best.second_d2 = d2;
                }
            } else if d2 < best.second_d2 {
                best.second_d2 = d2;
            }
        }
    }
}

/// Running nearest and second-nearest squared distances of a grid query.
struct Best {
    index: u32,
    d2: f64,
    second_d2: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::random::{DexRng, rng_for_item};
    use nalgebra::Vector3;
    use rand::RngExt;

    fn unit(rng: &mut DexRng) -> Vector3<f64> {
        Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
            .normalize()
    }

    fn sphere(n: usize, seed: u64) -> Vec<Point3<f64>> {
        let mut rng = rng_for_item(seed, 0);
        (0..n).map(|_| Point3::from(unit(&mut rng) * 0.05)).collect()
    }

    /// Checks one bounded answer against the k-d tree, and that moving the
    /// query by just under the margin keeps it. Returns the answer.
    fn check(grid: &NearestGrid, tree: &KdTree, q: &Point3<f64>, max_d: f64, rng: &mut DexRng) -> GridAnswer {
        let pts = tree.points();
        let td = tree.nearest_squared(q).1;
        let answer = grid.nearest_within(q, max_d);
        match answer {
            GridAnswer::Nearest { index, d2, margin } => {
                assert_eq!(d2, td, "query {q:?}");
                assert_eq!(d2, (pts[index] - q).norm_squared());
                assert!(margin >= 0.0);
                if margin > 0.0 {
                    let moved = q + unit(rng) * margin * 0.999;
                    assert_eq!(tree.nearest_squared(&moved).1, (pts[index] - moved).norm_squared(), "{q:?}");
                }
            }
            GridAnswer::Beyond { margin } => {
                assert!(td > max_d * max_d, "a point at {} within {max_d} of {q:?}", td.sqrt());
                let moved = q + unit(rng) * margin * 0.999;
                assert!(tree.nearest_squared(&moved).1 > max_d * max_d, "{q:?} moved");
            }
        }
        answer
    }

    #[test]
    fn grid_matches_the_tree_on_and_off_the_surface() {
        // Points on a sphere; queries near it, far from it and outside the grid.
        let pts = sphere(3000, 7);
        let mut rng = rng_for_item(7, 1);
        let tree = KdTree::new(&pts).unwrap();
        let grid = NearestGrid::new(&pts).unwrap();
        for k in 0..4000 {
            let s = [0.002, 0.01, 0.08, 0.5][k % 4];
            let q = pts[k % pts.len()] + unit(&mut rng) * s * rng.random::<f64>();
            let (gi, gd) = grid.nearest_squared(&q);
            assert_eq!(gd, tree.nearest_squared(&q).1, "query {k}");
            assert_eq!(gd, (pts[gi] - q).norm_squared());
        }
        // Unbounded queries half a metre away need the tree.
        assert!(grid.used_tree());
    }

    #[test]
    fn bounded_queries_are_exact_or_provably_beyond() {
        let pts = sphere(3000, 8);
        let mut rng = rng_for_item(8, 1);
        let tree = KdTree::new(&pts).unwrap();
        let grid = NearestGrid::new(&pts).unwrap();
        let h = grid.cell_size();
        let (mut near, mut beyond) = (0, 0);
        for k in 0..6000 {
            // Inside, near and outside the sphere and its grid; bounds of
            // 0.3-7 cells (always settled on the grid), then up to 12 cells.
            let q = Point3::from(unit(&mut rng) * 0.05 * (0.2 + 1.6 * rng.random::<f64>()));
            let widest = if k < 3000 { MAX_RING as f64 - 1.0 } else { 12.0 };
            let max_d = h * (0.3 + (widest - 0.3) * rng.random::<f64>());
            match check(&grid, &tree, &q, max_d, &mut rng) {
                GridAnswer::Nearest { .. } => near += 1,
                GridAnswer::Beyond { .. } => beyond += 1,
            }
            if k == 2999 {
                assert!(!grid.used_tree());
            }
        }
        assert!(near > 1000 && beyond > 1000, "{near} nearest, {beyond} beyond");
    }

    #[test]
    fn queries_far_outside_the_box_are_beyond_without_a_scan() {
        let pts = sphere(500, 9);
        let grid = NearestGrid::new(&pts).unwrap();
        let q = Point3::new(0.3, 0.0, 0.0);
        // The box ends at x = 0.05 + h: at least 0.25 - h - 0.02 to spare.
        let GridAnswer::Beyond { margin } = grid.nearest_within(&q, 0.02) else { panic!("not beyond") };
        assert!(margin > 0.2 && margin < 0.25, "{margin}");
        assert!(!grid.used_tree());
        let nan = Point3::new(f64::NAN, 0.0, 0.0);
        assert_eq!(grid.nearest_within(&nan, 0.02), GridAnswer::Beyond { margin: 0.0 });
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
        let grid = NearestGrid::new(&pts).unwrap();
        let mut reused = 0;
        for k in 0..3000 {
            let q = pts[k % pts.len()] + Vector3::new(0.001, -0.0007, 0.0004);
            if let GridAnswer::Nearest { margin, .. } = check(&grid, &tree, &q, 0.05, &mut rng) {
                reused += usize::from(margin > 0.0);
            }
        }
        assert!(reused > 2000, "{reused}");
    }

    #[test]
    fn outer_rings_answer_exactly_with_valid_margins() {
        // Points on a sphere; queries inside it, 0.5-7 cell sides below the
        // surface, need rings 2-7: all on the grid.
        let pts = sphere(3000, 11);
        let mut rng = rng_for_item(11, 1);
        let tree = KdTree::new(&pts).unwrap();
        let grid = NearestGrid::new(&pts).unwrap();
        let h = grid.cell_size();
        let (mut by_ring, mut with_margin) = ([0usize; 9], 0);
        for _ in 0..2000 {
            let q = Point3::from(unit(&mut rng) * (0.05 - h * (0.5 + 6.5 * rng.random::<f64>())));
            let GridAnswer::Nearest { d2, margin, .. } = check(&grid, &tree, &q, 0.05, &mut rng) else {
                panic!("beyond 5 cm inside a 5 cm sphere")
            };
            by_ring[((d2.sqrt() / h).ceil() as usize).min(8)] += 1;
            with_margin += usize::from(margin > 0.0);
        }
        assert!(by_ring[2..=7].iter().all(|&n| n > 100), "queries per ring {by_ring:?}");
        assert!(with_margin > 1900, "{with_margin}");
        assert!(!grid.used_tree());
    }

    #[test]
    fn degenerate_clouds_have_no_grid() {
        let same = vec![Point3::new(1.0, 2.0, 3.0); 10];
        assert!(NearestGrid::new(&same).is_none());
        assert!(NearestGrid::new(&[]).is_none());
        assert!(NearestGrid::new(&[Point3::origin(), Point3::new(f64::INFINITY, 0.0, 0.0)]).is_none());
        // A planar cloud still gets a grid and exact answers.
        let plane: Vec<_> =
            (0..400).map(|i| Point3::new((i % 20) as f64 * 0.001, (i / 20) as f64 * 0.001, 0.0)).collect();
        let tree = KdTree::new(&plane).unwrap();
        let grid = NearestGrid::new(&plane).unwrap();
        let q = Point3::new(0.0104, 0.0031, 0.0002);
        assert_eq!(grid.nearest_squared(&q).1, tree.nearest_squared(&q).1);
    }
}
