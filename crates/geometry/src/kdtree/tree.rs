//! The static 3-D k-d tree behind [`KdTree`](super::KdTree): median splits on the widest axis, small leaf
//! buckets, an implicit (pointer-free) node layout, and exact searches that prune inner nodes with the
//! incremental cell distance of Arya & Mount ("Algorithms for fast vector quantization", 1993) and
//! leaves with the tight bounding box of their points.
//!
//! Layout: the points are permuted so that every node covers a contiguous range `lo..hi` of `coords`;
//! node `i` has children `2i + 1` (range `lo..mid`) and `2i + 2` (range `mid..hi`) with
//! `mid = lo + (hi - lo) / 2`, so per node only the split (value and axis) and the bounding box of its
//! points are stored. A range of at most [`LEAF_SIZE`] points is a leaf. Searches recurse with the
//! squared distance from the query to the node's cell (`cell_d2`) and the per-axis offsets that make it
//! up, so a far child is skipped as soon as its cell is farther than the current bound. Object clouds
//! are surfaces, so a leaf's points fill a thin slab of its cell: its box skips many leaf scans the
//! cell would not (`bench isf`: 11 % fewer instructions). Pruning never changes an answer: a skipped
//! cell or box only holds points at least the current bound away, which no search would accept.
//! (Boxes at inner nodes as well cost more than they saved; an explicit stack instead of the
//! recursion saved under 1 %; a two-pass leaf scan, minimum first and its position only when it
//! beats the bound, cost 2 % more.)
//!
//! Searches allocate nothing: k-NN keeps its candidates in the caller's buffer.

/// Largest number of points in a leaf bucket: 32 measured best for nearest queries on 10k points here
/// (branch-free scans of contiguous per-axis arrays are cheaper than deeper descents), and still with
/// the leaf boxes (`bench isf`: 16 and 64 cost 2 % and 9 % more instructions).
const LEAF_SIZE: usize = 32;

/// Independent minima a leaf scan keeps (see `Nearest::leaf`).
const LANES: usize = 4;

/// Split of an inner node: points of the left child have `coord[axis] <= value`, right `>= value`.
#[derive(Debug, Clone, Copy, Default)]
struct Split {
    value: f64,
    axis: usize,
}

/// Static k-d tree over 3-D points with `u32` item indices.
#[derive(Debug, Clone)]
pub(super) struct Tree {
    /// Point coordinates in tree order, one array per axis (leaf scans vectorise).
    xs: Vec<f64>,
    /// y coordinates in tree order.
    ys: Vec<f64>,
    /// z coordinates in tree order.
    zs: Vec<f64>,
    /// Original index of each point in tree order.
    items: Vec<u32>,
    /// Splits of the inner nodes, indexed by implicit node id (leaf slots unused).
    splits: Vec<Split>,
    /// Bounding box of every node's points, indexed by implicit node id (unused slots empty).
    boxes: Vec<Aabb>,
}

/// Axis-aligned bounding box of a node's points.
#[derive(Debug, Clone, Copy)]
struct Aabb {
    min: [f64; 3],
    max: [f64; 3],
}

impl Default for Aabb {
    fn default() -> Self {
        Self { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] }
    }
}

impl Aabb {
    /// Squared distance from `q` to the box (0 inside): a lower bound of the squared distance to
    /// every point in it.
    #[inline]
    fn squared_distance(&self, q: &[f64; 3]) -> f64 {
        let mut d2 = 0.0;
        for ((&lo, &hi), &x) in self.min.iter().zip(&self.max).zip(q) {
            // Plain comparisons (one `maxsd` each; `f64::max` adds NaN handling). A NaN query
            // coordinate gives 0 here: the leaf is scanned and, its distances all NaN, finds nothing.
            let (below, above) = (lo - x, x - hi);
            let d = if below > above { below } else { above };
            let d = if d > 0.0 { d } else { 0.0 };
            d2 += d * d;
        }
        d2
    }
}

impl Tree {
    /// Builds the tree. `points` must be non-empty with finite coordinates and at most `u32::MAX` entries
    /// (checked by the caller).
    pub(super) fn new(points: &[[f64; 3]]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let slots = node_slots(points.len());
        let mut splits = vec![Split::default(); slots];
        let mut boxes = vec![Aabb::default(); slots];
        build(points, &mut order, 0, &mut splits, &mut boxes);
        let axis = |a: usize| order.iter().map(|&i| points[i as usize][a]).collect();
        Self { xs: axis(0), ys: axis(1), zs: axis(2), items: order, splits, boxes }
    }

    /// Index and squared distance of the nearest point (ties: the first one met in tree order).
    #[inline]
    pub(super) fn nearest(&self, q: &[f64; 3]) -> (u32, f64) {
        let mut search = Nearest { best: (u32::MAX, f64::INFINITY) };
        self.search(0, 0, self.items.len(), q, [0.0; 3], 0.0, &mut search);
        search.best
    }

    /// The nearest point strictly closer than `bound_d2` (squared), or `(u32::MAX, bound_d2)` when
    /// there is none. The same traversal as [`Tree::nearest`], pruned by the bound from the start,
    /// so the answer is the same whenever it is below the bound.
    pub(super) fn nearest_below(&self, q: &[f64; 3], bound_d2: f64) -> (u32, f64) {
        let mut search = Nearest { best: (u32::MAX, bound_d2) };
        self.search(0, 0, self.items.len(), q, [0.0; 3], 0.0, &mut search);
        search.best
    }

    /// The `k` nearest points as `(item, squared distance)`, sorted by distance then item, into `out`.
    /// `k` must be at least 1 and at most the number of points.
    pub(super) fn k_nearest(&self, q: &[f64; 3], k: usize, out: &mut Vec<(u32, f64)>) {
        out.clear();
        self.search(0, 0, self.items.len(), q, [0.0; 3], 0.0, &mut KNearest { k, out });
    }

    /// Calls `visit(item)` for every point with squared distance at most `r2` (in tree order).
    pub(super) fn within(&self, q: &[f64; 3], r2: f64, visit: &mut impl FnMut(u32)) {
        self.search(0, 0, self.items.len(), q, [0.0; 3], 0.0, &mut Within { r2, visit });
    }

    /// The one traversal all searches share: near child first, far child only when its cell (at squared
    /// distance `cell_d2`, made of the per-axis `offsets`) can still hold an answer.
    #[allow(clippy::too_many_arguments)]
    fn search<S: Search>(
        &self,
        node: usize,
        lo: usize,
        hi: usize,
        q: &[f64; 3],
        mut offsets: [f64; 3],
        cell_d2: f64,
        s: &mut S,
    ) {
        if hi - lo <= LEAF_SIZE {
            // The leaf's own box is usually much tighter than its cell (surface points).
            if s.admits(self.boxes[node].squared_distance(q)) {
                s.leaf(self, lo..hi, q);
            }
            return;
        }
        let Split { value, axis } = self.splits[node];
        let mid = lo + (hi - lo) / 2;
        let diff = q[axis] - value;
        let (left, right) = ((2 * node + 1, lo, mid), (2 * node + 2, mid, hi));
        let (near, far) = if diff < 0.0 { (left, right) } else { (right, left) };
        self.search(near.0, near.1, near.2, q, offsets, cell_d2, s);
        let far_d2 = cell_d2 - offsets[axis] * offsets[axis] + diff * diff;
        if s.admits(far_d2) {
            offsets[axis] = diff;
            self.search(far.0, far.1, far.2, q, offsets, far_d2, s);
        }
    }

    /// Squared distance from point `j` (tree order) to `q`.
    #[inline]
    fn squared_distance(&self, j: usize, q: &[f64; 3]) -> f64 {
        let (dx, dy, dz) = (self.xs[j] - q[0], self.ys[j] - q[1], self.zs[j] - q[2]);
        dx * dx + dy * dy + dz * dz
    }
}

/// What a search does in a leaf and which cells it still needs to visit.
trait Search {
    /// Considers the points `range` (tree order) of a leaf.
    fn leaf(&mut self, tree: &Tree, range: std::ops::Range<usize>, q: &[f64; 3]);
    /// Whether a cell at squared distance `cell_d2` can hold an answer.
    fn admits(&self, cell_d2: f64) -> bool;
}

/// Nearest-point search: the best `(item, squared distance)` so far.
struct Nearest {
    best: (u32, f64),
}

impl Search for Nearest {
    #[inline]
    fn leaf(&mut self, tree: &Tree, range: std::ops::Range<usize>, q: &[f64; 3]) {
        // Branch-free minimum over the bucket in four independent lanes (they vectorise; the
        // slices need no bounds checks). Each lane keeps its first minimum below the bound; the
        // smallest (distance, position) over the lanes is then the first minimum in bucket order,
        // exactly what a sequential strict-`<` scan finds. The item lookup happens once.
        let start = range.start;
        let (xs, ys, zs) = (&tree.xs[range.clone()], &tree.ys[range.clone()], &tree.zs[range]);
        let mut lane_d2 = [self.best.1; LANES];
        let mut lane_at = [usize::MAX; LANES];
        let chunks = xs.chunks_exact(LANES).zip(ys.chunks_exact(LANES)).zip(zs.chunks_exact(LANES));
        for (c, ((cx, cy), cz)) in chunks.enumerate() {
            for l in 0..LANES {
                let (dx, dy, dz) = (cx[l] - q[0], cy[l] - q[1], cz[l] - q[2]);
                let d2 = dx * dx + dy * dy + dz * dz;
                let closer = d2 < lane_d2[l];
                lane_d2[l] = if closer { d2 } else { lane_d2[l] };
                lane_at[l] = if closer { c * LANES + l } else { lane_at[l] };
            }
        }
        for j in xs.len() / LANES * LANES..xs.len() {
            let (dx, dy, dz) = (xs[j] - q[0], ys[j] - q[1], zs[j] - q[2]);
            let d2 = dx * dx + dy * dy + dz * dz;
            if d2 < lane_d2[0] {
                (lane_d2[0], lane_at[0]) = (d2, j);
            }
        }
        let (mut best_d2, mut best_at) = (lane_d2[0], lane_at[0]);
        for l in 1..LANES {
            if lane_d2[l] < best_d2 || (lane_d2[l] == best_d2 && lane_at[l] < best_at) {
                (best_d2, best_at) = (lane_d2[l], lane_at[l]);
            }
        }
        if best_at != usize::MAX {
            self.best = (tree.items[start + best_at], best_d2);
        }
    }

    #[inline]
    fn admits(&self, cell_d2: f64) -> bool {
        cell_d2 < self.best.1
    }
}

/// k-NN search: candidates in `out` sorted by (distance, item); the worst is the last.
struct KNearest<'a> {
    k: usize,
    out: &'a mut Vec<(u32, f64)>,
}

impl Search for KNearest<'_> {
    fn leaf(&mut self, tree: &Tree, range: std::ops::Range<usize>, q: &[f64; 3]) {
        let k = self.k;
        for j in range {
            let candidate = (tree.items[j], tree.squared_distance(j, q));
            let full = self.out.len() == k;
            if full && !precedes(candidate, self.out[k - 1]) {
                continue;
            }
            if full {
                self.out.pop();
            }
            let at = self.out.partition_point(|&o| precedes(o, candidate));
            self.out.insert(at, candidate);
        }
    }

    #[inline]
    fn admits(&self, cell_d2: f64) -> bool {
        // `<=`: a point at exactly the current worst distance may still win on its smaller index.
        self.out.len() < self.k || cell_d2 <= self.out[self.k - 1].1
    }
}

/// Radius search: every point within squared distance `r2` goes to `visit`.
struct Within<'a, F> {
    r2: f64,
    visit: &'a mut F,
}

impl<F: FnMut(u32)> Search for Within<'_, F> {
    fn leaf(&mut self, tree: &Tree, range: std::ops::Range<usize>, q: &[f64; 3]) {
        for j in range {
            if tree.squared_distance(j, q) <= self.r2 {
                (self.visit)(tree.items[j]);
            }
        }
    }

    #[inline]
    fn admits(&self, cell_d2: f64) -> bool {
        cell_d2 <= self.r2
    }
}

/// Order of k-NN candidates: by squared distance, ties by item index.
#[inline]
fn precedes(a: (u32, f64), b: (u32, f64)) -> bool {
    a.1 < b.1 || (a.1 == b.1 && a.0 < b.0)
}

/// Number of node slots the implicit layout needs for `n` points.
fn node_slots(n: usize) -> usize {
    fn max_id(node: usize, n: usize) -> usize {
        if n <= LEAF_SIZE { node } else { max_id(2 * node + 2, n - n / 2).max(max_id(2 * node + 1, n / 2)) }
    }
    max_id(0, n) + 1
}

/// Recursively splits `order` (the points of `node`) at its median on the widest axis, recording
/// every node's bounding box.
fn build(points: &[[f64; 3]], order: &mut [u32], node: usize, splits: &mut [Split], boxes: &mut [Aabb]) {
    let n = order.len();
    let mut min = [f64::INFINITY; 3];
    let mut max = [f64::NEG_INFINITY; 3];
    for &i in order.iter() {
        let p = &points[i as usize];
        for a in 0..3 {
            min[a] = min[a].min(p[a]);
            max[a] = max[a].max(p[a]);
        }
    }
    boxes[node] = Aabb { min, max };
    if n <= LEAF_SIZE {
        return;
    }
    let axis = (0..3).max_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b]))).unwrap_or(0);
    let mid = n / 2;
    order.select_nth_unstable_by(mid, |&i, &j| points[i as usize][axis].total_cmp(&points[j as usize][axis]));
    splits[node] = Split { value: points[order[mid] as usize][axis], axis };
    let (left, right) = order.split_at_mut(mid);
    build(points, left, 2 * node + 1, splits, boxes);
    build(points, right, 2 * node + 2, splits, boxes);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lane-parallel leaf scan returns what a sequential strict-`<` scan returns: the first
    /// minimum in bucket order below the bound, also among exact ties (integer grid) and for
    /// every bucket length up to `LEAF_SIZE`.
    #[test]
    fn leaf_scan_matches_the_sequential_scan_with_ties() {
        let points: Vec<[f64; 3]> =
            (0..512).map(|i| [(i % 8) as f64, ((i / 8) % 8) as f64, (i / 64) as f64]).collect();
        let tree = Tree::new(&points);
        let queries = [[3.5, 3.5, 3.5], [0.0, 0.0, 0.0], [2.5, 7.0, 1.0], [9.0, -1.0, 4.5]];
        for q in &queries {
            for lo in (0..points.len()).step_by(7) {
                for len in 1..=LEAF_SIZE.min(points.len() - lo) {
                    for bound in [f64::INFINITY, 2.0, 0.25, 0.0] {
                        let mut fast = Nearest { best: (u32::MAX, bound) };
                        fast.leaf(&tree, lo..lo + len, q);
                        let mut expect = (u32::MAX, bound);
                        for j in lo..lo + len {
                            let d2 = tree.squared_distance(j, q);
                            if d2 < expect.1 {
                                expect = (tree.items[j], d2);
                            }
                        }
                        assert_eq!(fast.best, expect, "q {q:?} range {lo}..{} bound {bound}", lo + len);
                    }
                }
            }
        }
    }
}
