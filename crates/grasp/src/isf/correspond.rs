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
//! points, each after moving its point by the last ICP step (one pass over
//! the sources per iteration); every query is independent, the displacement
//! is summed over fixed chunks in order and the filtering (with the sum of
//! the kept points, for the centroid) is sequential, so the result is
//! identical at any thread count. Matching does not allocate; the filter's
//! per-target slots carry the pass that wrote them, so they are never reset.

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

/// The closest source of a target in one matching pass.
#[derive(Debug, Clone, Copy)]
struct Slot {
    d2: f64,
    source: u32,
    /// The pass that wrote it; a slot of an older pass is empty.
    epoch: u32,
}

impl Slot {
    const STALE: Self = Self { d2: f64::INFINITY, source: u32::MAX, epoch: 0 };
}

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
    /// Closest source per target in this pass (stale slots: an older epoch).
    best: Vec<Slot>,
    /// Number of the current matching pass, for `best`.
    epoch: u32,
    /// Per chunk of sources: the summed squared displacement of the last move.
    shift: Vec<f64>,
    /// Kept `(source, target)` pairs, by source: the first `kept_len` entries
    /// (one entry per source is allocated).
    kept: Vec<(usize, usize)>,
    kept_len: usize,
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
            best: vec![Slot::STALE; targets.len()],
            epoch: 0,
            shift: vec![0.0; sources.div_ceil(CHUNK)],
            kept: vec![(0, 0); sources],
            kept_len: 0,
            kept_sum: Vector3::zeros(),
        })
    }

    /// The kept `(source, target)` pairs of the last pass, by source.
    pub(crate) fn kept(&self) -> &[(usize, usize)] {
        &self.kept[..self.kept_len]
    }

    /// The filter of Alg. 2 line 9 on the nearest targets of the sources.
    fn filter(&mut self, nearest: &[(u32, f64)], points: &[Point3<f64>]) {
        if self.epoch == u32::MAX {
            self.best.fill(Slot::STALE);
            self.epoch = 0;
        }
        self.epoch += 1;
        let (epoch, max_d2, best) = (self.epoch, self.max_d2, &mut self.best);
        for (s, &(t, d2)) in nearest.iter().enumerate() {
            // Sources come in increasing order, so `<` keeps the lowest source on ties.
            let slot = &mut best[t as usize];
            if d2 <= max_d2 && (slot.epoch != epoch || d2 < slot.d2) {
                *slot = Slot { d2, source: s as u32, epoch };
            }
        }
        // A source is kept when it holds its target's slot (an outlier never
        // claims one). Every source is written after the kept ones and counted
        // only when it wins: the test is a coin flip, so no branch (`&`, not
        // `&&`; 2.5x faster than a branch and a push, measured).
        let mut len = 0;
        for (s, &(t, _)) in nearest.iter().enumerate() {
            let slot = best[t as usize];
            self.kept[len] = (s, t as usize);
            len += ((slot.source == s as u32) & (slot.epoch == epoch)) as usize;
        }
        self.kept_len = len;
        self.kept_sum = self.kept[..len].iter().fold(Vector3::zeros(), |a, &(s, _)| a + points[s].coords);
    }

    /// Whether the per-point work runs on rayon's pool.
    pub(crate) fn parallel(&self) -> bool {
        self.parallel
    }

    /// The nearest neighbour of `p`, reusing the last one when `p` moved less
    /// than its margin.
    fn query(&self, p: &Point3<f64>, last: &mut (u32, f64), cache: &mut (Point3<f64>, f64)) {
        let (at, margin) = *cache;
        if margin > 0.0 && (p - at).norm_squared() < margin * margin {
            // Same nearest target (or still none within max_distance).
            if last.1.is_finite() {
                last.1 = (self.targets[last.0 as usize] - p).norm_squared();
            }
            return;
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
    }

    /// Moves `points` by `motion` (rotation matrix, translation; `None`: they
    /// stay), then fills `kept` with their filtered correspondences and
    /// `kept_sum` with the sum of the kept points. Returns the summed squared
    /// displacement of the move, added over fixed chunks in order.
    pub(crate) fn matches(
        &mut self,
        points: &mut [Point3<f64>],
        motion: Option<(&Matrix3<f64>, &Vector3<f64>)>,
    ) -> f64 {
        let mut nearest = std::mem::take(&mut self.nearest);
        let mut cache = std::mem::take(&mut self.cache);
        let mut shift = std::mem::take(&mut self.shift);
        let chunk = |dst: &mut [(u32, f64)], c: &mut [(Point3<f64>, f64)], src: &mut [Point3<f64>]| {
            let mut s = 0.0;
            for ((d, c), p) in dst.iter_mut().zip(c).zip(src) {
                if let Some((r, t)) = motion {
                    // A rotation matrix applies in 9 multiplications (a quaternion in ~30).
                    let np = Point3::from(r * p.coords + t);
                    s += (np - *p).norm_squared();
                    *p = np;
                }
                self.query(p, d, c);
            }
            s
        };
        if self.parallel {
            shift
                .par_iter_mut()
                .zip(nearest.par_chunks_mut(CHUNK))
                .zip(cache.par_chunks_mut(CHUNK))
                .zip(points.par_chunks_mut(CHUNK))
                .for_each(|(((s, dst), c), src)| *s = chunk(dst, c, src));
        } else {
            for (((s, dst), c), src) in shift
                .iter_mut()
                .zip(nearest.chunks_mut(CHUNK))
                .zip(cache.chunks_mut(CHUNK))
                .zip(points.chunks_mut(CHUNK))
            {
                *s = chunk(dst, c, src);
            }
        }
        let moved: f64 = shift.iter().sum();
        self.shift = shift;
        self.cache = cache;
        self.filter(&nearest, points);
        self.nearest = nearest;
        moved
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
        let mut matcher = Matcher::new(&targets, max_d, moved.len()).unwrap();
        assert!(matcher.parallel());
        let mut expected_points = moved.clone();
        for round in 0..6 {
            if round == 3 {
                // The next pass wraps the slots' pass counter around.
                matcher.epoch = u32::MAX;
            }
            let motion = (round > 0).then_some((&r, &t));
            let shift = matcher.matches(&mut moved, motion);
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
            assert_eq!(matcher.kept(), expected, "round {round}");
            let sum = expected.iter().fold(nalgebra::Vector3::zeros(), |a, &(s, _)| a + moved[s].coords);
            assert_eq!(matcher.kept_sum, sum);
        }
        // Every answer came from the grid: the outliers were proven beyond max_d.
        let Search::Grid(g) = &matcher.search else { panic!("no grid") };
        assert!(!g.used_tree());
    }
}
