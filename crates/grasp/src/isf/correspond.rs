//! Correspondences of point-to-plane ICP ([`super::register`]): the nearest
//! target point of every source point, then the filter of Alg. 2 line 9
//! (thesis ch. 2): pairs farther than `max_distance` dropped, one pair per
//! target point, the closest, ties to the lowest source index.
//!
//! The nearest neighbours come from an exact voxel-grid search
//! ([`super::grid::NearestGrid`]) bounded by `max_distance`: a source point
//! with no target within it is an outlier without a full search. A k-d tree
//! answers only for a degenerate target (no grid) or, built on first use, for
//! a query the grid's rings do not settle. A source point that moved
//! less than its reuse margin since its last search keeps its answer (exact:
//! see the grid module), so converging iterations skip most searches. The
//! searches run on rayon's pool for sources of at least [`PARALLEL_MIN_POINTS`]
//! points after a pass that searched many of them, each after moving its
//! point by the last ICP step (one pass over the sources per iteration;
//! search-free passes run sequentially, rayon's dispatch would cost more);
//! every query is independent, the displacement is summed over fixed chunks
//! in order and the filtering (with the sum of the kept points, for the
//! centroid, and the caller's per-pair accumulation) is sequential, so the
//! result is identical at any thread count. Matching does not allocate.

use dexplan_geometry::KdTree;
use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;

use super::grid::{GridAnswer, NearestGrid};
use crate::error::Result;

/// Sources with at least this many points search their neighbours (and
/// accumulate the ICP normal equations) in parallel.
pub const PARALLEL_MIN_POINTS: usize = 2048;
/// Source points per rayon task.
pub(crate) const CHUNK: usize = 512;
/// A matching pass runs in parallel only after a pass that searched at
/// least this many points: a search-free pass over 10,000 points takes about
/// 120 us sequentially but 175-230 us on rayon's pool (dispatch and wake-up,
/// measured on a shared 2-core VM), while a search costs 0.3-2 us.
pub(crate) const PARALLEL_MIN_SEARCHES: usize = 1024;

/// The nearest-neighbour search over the target points.
enum Search<'t> {
    Grid(NearestGrid<'t>),
    Tree(KdTree),
}

/// Nearest-neighbour search and filtering state of one registration.
pub(crate) struct Matcher<'t> {
    targets: &'t [Point3<f64>],
    search: Search<'t>,
    max_distance: f64,
    max_d2: f64,
    parallel: bool,
    /// `(target, squared distance)` per source point (infinite: no target
    /// within `max_distance`).
    nearest: Vec<(u32, f64)>,
    /// Per source point: where it was last searched and its reuse margin.
    cache: Vec<(Point3<f64>, f64)>,
    /// Closest `(squared distance, source)` per target (`u32::MAX`: none yet).
    best: Vec<(f64, u32)>,
    /// Per chunk of sources: the summed squared displacement of the last
    /// move and the number of searches.
    shift: Vec<(f64, u32)>,
    /// Searches of the last pass (all points before the first).
    searched: usize,
    /// Kept `(source, target)` pairs, by source index.
    pub(crate) kept: Vec<(usize, usize)>,
    /// Sum of the kept source points (in source order).
    pub(crate) kept_sum: Vector3<f64>,
}

impl<'t> Matcher<'t> {
    /// Fails when the targets are unusable for a k-d tree (empty or
    /// non-finite).
    pub(crate) fn new(targets: &'t [Point3<f64>], max_distance: f64, sources: usize) -> Result<Self> {
        let search = match NearestGrid::new(targets) {
            Some(g) => Search::Grid(g),
            None => Search::Tree(KdTree::new(targets)?),
        };
        Ok(Self {
            targets,
            search,
            max_distance,
            max_d2: max_distance * max_distance,
            parallel: sources >= PARALLEL_MIN_POINTS,
            nearest: vec![(0, f64::INFINITY); sources],
            cache: vec![(Point3::origin(), -1.0); sources],
            best: vec![(f64::INFINITY, u32::MAX); targets.len()],
            shift: vec![(0.0, 0); sources.div_ceil(CHUNK)],
            searched: sources,
            kept: Vec::with_capacity(sources),
            kept_sum: Vector3::zeros(),
        })
    }

    /// Whether the per-point work runs on rayon's pool.
    pub(crate) fn parallel(&self) -> bool {
        self.parallel
    }

    /// The nearest neighbour of `p`, reusing the last one when `p` moved less
    /// than its margin. Returns whether it searched.
    #[inline(always)]
    fn query(&self, p: &Point3<f64>, last: &mut (u32, f64), cache: &mut (Point3<f64>, f64)) -> bool {
        let (at, margin) = *cache;
        if margin > 0.0 && (p - at).norm_squared() < margin * margin {
            // Same nearest target (or still none within max_distance).
            if last.1.is_finite() {
                last.1 = (self.targets[last.0 as usize] - p).norm_squared();
            }
            return false;
        }
        let (i, d2, m) = match &self.search {
            Search::Grid(g) => match g.nearest_within(p, self.max_distance) {
                GridAnswer::Nearest { index, d2, margin } => (index as u32, d2, margin),
                GridAnswer::Beyond { margin } => (0, f64::INFINITY, margin),
            },
            Search::Tree(t) => {
                let (i, d2) = t.nearest_squared(p);
                (i as u32, d2, 0.0)
            }
        };
        *last = (i, d2);
        *cache = (*p, m);
        true
    }

    /// Claims target `t` for source `s` if it is the closest so far (sources
    /// come in increasing order, so `<` keeps the lowest source on ties).
    #[inline(always)]
    fn claim(best: &mut [(f64, u32)], max_d2: f64, s: usize, (t, d2): (u32, f64)) {
        let slot = &mut best[t as usize];
        if d2 <= max_d2 && d2 < slot.0 {
            *slot = (d2, s as u32);
        }
    }

    /// Moves `points` by `motion` (rotation matrix, translation; `None`: they
    /// stay), then fills `kept` with their filtered correspondences and
    /// `kept_sum` with the sum of the kept points, calling `on_pair(source,
    /// target, point)` for every kept pair in source order. Returns the
    /// summed squared displacement of the move, added over fixed chunks in
    /// order.
    ///
    /// The move-and-search pass runs on rayon's pool only when the source is
    /// large and the previous call searched at least [`PARALLEL_MIN_SEARCHES`]
    /// points (the dispatch costs more than a search-free pass); the
    /// sequential path also claims the targets in the same loop. Both paths do
    /// the same arithmetic, so the choice never changes a result.
    pub(crate) fn matches(
        &mut self,
        points: &mut [Point3<f64>],
        motion: Option<(&Matrix3<f64>, &Vector3<f64>)>,
        mut on_pair: impl FnMut(usize, usize, &Point3<f64>),
    ) -> f64 {
        let mut nearest = std::mem::take(&mut self.nearest);
        let mut cache = std::mem::take(&mut self.cache);
        let mut shift = std::mem::take(&mut self.shift);
        let mut best = std::mem::take(&mut self.best);
        // Moves point `p` and refreshes its answer; `(displacement^2, searched)`.
        let step = |d: &mut (u32, f64), c: &mut (Point3<f64>, f64), p: &mut Point3<f64>| {
            let mut s = 0.0;
            if let Some((r, t)) = motion {
                // A rotation matrix applies in 9 multiplications (a quaternion in ~30).
                let np = Point3::from(r * p.coords + t);
                s = (np - *p).norm_squared();
                *p = np;
            }
            (s, self.query(p, d, c))
        };
        let parallel = self.parallel && self.searched >= PARALLEL_MIN_SEARCHES;
        if parallel {
            shift
                .par_iter_mut()
                .zip(nearest.par_chunks_mut(CHUNK))
                .zip(cache.par_chunks_mut(CHUNK))
                .zip(points.par_chunks_mut(CHUNK))
                .for_each(|(((s, dst), c), src)| {
                    *s = (0.0, 0);
                    for ((d, c), p) in dst.iter_mut().zip(c).zip(src) {
                        let (d2, searched) = step(d, c, p);
                        s.0 += d2;
                        s.1 += u32::from(searched);
                    }
                });
            for (s, &n) in nearest.iter().enumerate() {
                Self::claim(&mut best, self.max_d2, s, n);
            }
        } else {
            let mut s = 0;
            for (((sum, dst), c), src) in shift
                .iter_mut()
                .zip(nearest.chunks_mut(CHUNK))
                .zip(cache.chunks_mut(CHUNK))
                .zip(points.chunks_mut(CHUNK))
            {
                *sum = (0.0, 0);
                for ((d, c), p) in dst.iter_mut().zip(c).zip(src) {
                    let (d2, searched) = step(d, c, p);
                    sum.0 += d2;
                    sum.1 += u32::from(searched);
                    Self::claim(&mut best, self.max_d2, s, *d);
                    s += 1;
                }
            }
        }
        let moved: f64 = shift.iter().map(|s| s.0).sum();
        self.searched = shift.iter().map(|s| s.1 as usize).sum();
        self.shift = shift;
        self.cache = cache;
        self.kept.clear();
        // An outlier never claimed a slot, so it cannot be its slot's source;
        // a winner's slot is reset as soon as it is taken (each target has one).
        self.kept_sum = Vector3::zeros();
        for (s, &(t, _)) in nearest.iter().enumerate() {
            let slot = &mut best[t as usize];
            if slot.1 == s as u32 {
                *slot = (f64::INFINITY, u32::MAX);
                self.kept.push((s, t as usize));
                self.kept_sum += points[s].coords;
                on_pair(s, t as usize, &points[s]);
            }
        }
        self.nearest = nearest;
        self.best = best;
        moved
    }

    /// Points the last [`Self::matches`] searched (the others reused their answer).
    pub(crate) fn searched(&self) -> usize {
        self.searched
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dexplan_geometry::random::rng_for_item;
    use rand::RngExt;

    /// The filter of Alg. 2 line 9 by brute force: exact nearest target,
    /// pairs within `max_d`, one per target (the closest, lowest source on ties).
    fn brute_force(sources: &[Point3<f64>], targets: &[Point3<f64>], max_d: f64) -> Vec<(usize, usize)> {
        let tree = KdTree::new(targets).unwrap();
        let nearest: Vec<_> = sources.iter().map(|p| tree.nearest_squared(p)).collect();
        let mut kept = Vec::new();
        for (s, &(t, d2)) in nearest.iter().enumerate() {
            let beaten = nearest
                .iter()
                .enumerate()
                .any(|(o, &(ot, od2))| ot == t && (od2 < d2 || (od2 == d2 && o < s)));
            if d2 <= max_d * max_d && !beaten {
                kept.push((s, t));
            }
        }
        kept
    }

    #[test]
    fn matching_equals_the_brute_force_filter_while_the_points_move() {
        // A noisy sphere as the target; the source: another sample of it, a
        // few points far inside (outliers), moved a little every round.
        let mut rng = rng_for_item(21, 0);
        let mut unit = || {
            nalgebra::Vector3::new(
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
                rng.random::<f64>() - 0.5,
            )
            .normalize()
        };
        let targets: Vec<_> = (0..PARALLEL_MIN_POINTS + 700).map(|_| Point3::from(unit() * 0.05)).collect();
        let mut moved: Vec<_> = (0..PARALLEL_MIN_POINTS + 300)
            .map(|i| {
                Point3::from(unit() * if i % 50 == 0 { 0.01 } else { 0.05 + 0.004 * (i % 7) as f64 / 7.0 })
            })
            .collect();
        let max_d = 0.003;
        let step = nalgebra::Isometry3::new(
            nalgebra::Vector3::new(0.0004, -0.0002, 0.0001),
            nalgebra::Vector3::new(0.004, 0.002, -0.003),
        );
        let (r, t) = (step.rotation.to_rotation_matrix().into_inner(), step.translation.vector);
        // Then tiny steps: most answers are reused and the pass runs sequentially.
        let tiny =
            nalgebra::Isometry3::new(nalgebra::Vector3::new(1e-7, 0.0, -2e-7), nalgebra::Vector3::zeros());
        let (tr, tt) = (tiny.rotation.to_rotation_matrix().into_inner(), tiny.translation.vector);
        let mut matcher = Matcher::new(&targets, max_d, moved.len()).unwrap();
        assert!(matcher.parallel());
        let mut expected_points = moved.clone();
        let mut paths = [0; 2];
        for round in 0..10 {
            let (r, t) = if round < 6 { (&r, &t) } else { (&tr, &tt) };
            let motion = (round > 0).then_some((r, t));
            paths[usize::from(matcher.searched() >= PARALLEL_MIN_SEARCHES)] += 1;
            let mut pairs = Vec::new();
            let shift = matcher.matches(&mut moved, motion, |s, t, p| pairs.push((s, t, *p)));
            if round > 0 {
                let mut s = 0.0;
                for p in &mut expected_points {
                    let np = Point3::from(r * p.coords + t);
                    s += (np - *p).norm_squared();
                    *p = np;
                }
                assert!((shift - s).abs() <= 1e-12 * s, "round {round}: shift {shift} vs {s}");
            }
            assert_eq!(moved, expected_points);
            let expected = brute_force(&moved, &targets, max_d);
            assert!(expected.len() > 500 && expected.len() < moved.len() - 40, "{}", expected.len());
            assert_eq!(matcher.kept, expected, "round {round}");
            let reported: Vec<_> = pairs
                .iter()
                .map(|&(s, t, p)| {
                    assert_eq!(p, moved[s]);
                    (s, t)
                })
                .collect();
            assert_eq!(reported, expected);
            let sum = expected.iter().fold(nalgebra::Vector3::zeros(), |a, &(s, _)| a + moved[s].coords);
            assert_eq!(matcher.kept_sum, sum);
        }
        assert!(paths[0] >= 2 && paths[1] >= 2, "sequential, parallel passes: {paths:?}");
        // Every answer came from the grid: the outliers were proven beyond max_d.
        let Search::Grid(g) = &matcher.search else { panic!("no grid") };
        assert!(!g.used_tree());
    }
}
