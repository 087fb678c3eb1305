//! Rigid point-to-plane ICP (thesis eqs. 2.3-2.5) with the ISF machinery:
//! nearest-neighbour correspondences with outlier/duplicate filtering (the
//! filter of Alg. 2 line 9: pairs farther than `max_distance` dropped, one pair
//! per target point, the closest, ties to the lowest source index), then the
//! IPFO palm step with no finger DOF and no normal term, until the transform
//! stops changing.
//!
//! The nearest neighbours come from an exact voxel-grid search
//! ([`super::grid::NearestGrid`], k-d tree fallback). A source point that moved
//! less than its reuse margin since its last search keeps its neighbour (exact:
//! see the grid module), so converging iterations skip most searches. The
//! searches run on rayon's pool for sources of at least [`PARALLEL_MIN_POINTS`]
//! points; every query is independent and the filtering is sequential, so the
//! result is identical at any thread count. The iterations do not allocate.

use dexplan_geometry::{KdTree, PointCloud};
use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;

use super::grid::NearestGrid;
use super::ipfo::{FitPair, Ipfo, IpfoParams};
use crate::error::{GraspError, Result};

/// Sources with at least this many points search their neighbours in parallel.
pub const PARALLEL_MIN_POINTS: usize = 2048;
/// Source points per rayon task.
const CHUNK: usize = 512;

/// Settings of [`register`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegisterSettings {
    /// Pairs farther apart are outliers (m).
    pub max_distance: f64,
    /// Maximum ICP iterations.
    pub max_iterations: usize,
    /// Stop when an iteration moves the source less than this (RMS, m).
    pub tolerance: f64,
}

impl Default for RegisterSettings {
    fn default() -> Self {
        Self { max_distance: 0.05, max_iterations: 100, tolerance: 1e-7 }
    }
}

/// Result of [`register`].
#[derive(Debug, Clone, PartialEq)]
pub struct Registration {
    /// `target_from_source`.
    pub transform: Isometry3<f64>,
    /// RMS point-to-plane distance of the final correspondences (m).
    pub rmse: f64,
    /// Final number of correspondences.
    pub pairs: usize,
    /// Iterations run.
    pub iterations: usize,
}

/// Nearest-neighbour search and filtering state of one registration.
struct Matcher<'t> {
    tree: &'t KdTree,
    grid: Option<NearestGrid<'t>>,
    max_d2: f64,
    parallel: bool,
    /// `(target, squared distance)` per source point.
    nearest: Vec<(u32, f64)>,
    /// Per source point: where it was last searched and its reuse margin.
    cache: Vec<(Point3<f64>, f64)>,
    /// Closest source per target (`u32::MAX`: none yet).
    best: Vec<u32>,
    /// Kept `(source, target)` pairs, by source index.
    kept: Vec<(usize, usize)>,
}

impl<'t> Matcher<'t> {
    fn new(tree: &'t KdTree, max_distance: f64, sources: usize) -> Self {
        Self {
            tree,
            grid: NearestGrid::new(tree),
            max_d2: max_distance * max_distance,
            parallel: sources >= PARALLEL_MIN_POINTS,
            nearest: vec![(0, 0.0); sources],
            cache: vec![(Point3::origin(), -1.0); sources],
            best: vec![u32::MAX; tree.len()],
            kept: Vec::with_capacity(sources),
        }
    }

    /// The nearest neighbour of `p`, reusing the last one when `p` moved less
    /// than its margin.
    fn query(&self, p: &Point3<f64>, last: &mut (u32, f64), cache: &mut (Point3<f64>, f64)) {
        let (at, margin) = *cache;
        if margin > 0.0 && (p - at).norm_squared() < margin * margin {
            last.1 = (self.tree.points()[last.0 as usize] - p).norm_squared();
            return;
        }
        let (i, d2, m) = match &self.grid {
            Some(g) => g.nearest_with_margin(p),
            None => {
                let (i, d2) = self.tree.nearest_squared(p);
                (i, d2, 0.0)
            }
        };
        *last = (i as u32, d2);
        *cache = (*p, m);
    }

    /// Fills `kept` with the filtered correspondences of `points`.
    fn matches(&mut self, points: &[Point3<f64>]) {
        let mut nearest = std::mem::take(&mut self.nearest);
        let mut cache = std::mem::take(&mut self.cache);
        if self.parallel {
            nearest
                .par_chunks_mut(CHUNK)
                .zip(cache.par_chunks_mut(CHUNK))
                .zip(points.par_chunks(CHUNK))
                .for_each(|((dst, c), src)| {
                    for ((d, c), p) in dst.iter_mut().zip(c).zip(src) {
                        self.query(p, d, c);
                    }
                });
        } else {
            for ((d, c), p) in nearest.iter_mut().zip(cache.iter_mut()).zip(points) {
                self.query(p, d, c);
            }
        }
        self.cache = cache;
        self.kept.clear();
        for (s, &(t, d2)) in nearest.iter().enumerate() {
            if d2 > self.max_d2 {
                continue;
            }
            let slot = &mut self.best[t as usize];
            // Sources come in increasing order, so `<` keeps the lowest source on ties.
            if *slot == u32::MAX || d2 < nearest[*slot as usize].1 {
                *slot = s as u32;
            }
        }
        for (s, &(t, d2)) in nearest.iter().enumerate() {
            if d2 <= self.max_d2 && self.best[t as usize] == s as u32 {
                self.kept.push((s, t as usize));
            }
        }
        for &(_, t) in &self.kept {
            self.best[t] = u32::MAX;
        }
        self.nearest = nearest;
    }
}

/// Aligns `source` to `target` (which needs normals) starting from the identity.
pub fn register(
    source: &PointCloud,
    target: &PointCloud,
    settings: &RegisterSettings,
) -> Result<Registration> {
    let normals = target.normals().ok_or_else(|| {
        GraspError::invalid("point-to-plane registration needs normals on the target cloud")
    })?;
    if !(settings.max_distance.is_finite() && settings.max_distance > 0.0) {
        return Err(GraspError::invalid("registration: max_distance must be > 0"));
    }
    let tree = KdTree::new(target.points())?;
    let mut matcher = Matcher::new(&tree, settings.max_distance, source.len());
    let mut pairs = Vec::with_capacity(source.len());
    let mut moved: Vec<Point3<f64>> = source.points().to_vec();
    let mut transform = Isometry3::identity();
    let mut ipfo = Ipfo::new();
    let params = IpfoParams {
        alpha: 0.0,
        delta_e: 0.0,
        max_iterations: 1,
        dq_range: [0.0, 0.0],
        max_translation: f64::INFINITY,
        damping: 1e-9,
        max_rotation: f64::INFINITY,
    };
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        iterations += 1;
        matcher.matches(&moved);
        pairs.clear();
        pairs.extend(matcher.kept.iter().map(|&(s, t)| FitPair {
            p: moved[s],
            u: Vector3::zeros(),
            np: Vector3::zeros(),
            q: tree.points()[t],
            nq: normals[t],
        }));
        if pairs.len() < 3 {
            break;
        }
        let m = ipfo.solve(&pairs, &params).motion();
        let mut shift = 0.0;
        for p in &mut moved {
            let np = m * *p;
            shift += (np - *p).norm_squared();
            *p = np;
        }
        transform = m * transform;
        if (shift / moved.len() as f64).sqrt() < settings.tolerance {
            break;
        }
    }
    matcher.matches(&moved);
    let kept = &matcher.kept;
    if kept.is_empty() {
        return Err(GraspError::invalid(format!(
            "registration found no correspondences within {} m; the clouds do not overlap (raise max_distance)",
            settings.max_distance
        )));
    }
    let s: f64 = kept.iter().map(|&(s, t)| (moved[s] - tree.points()[t]).dot(&normals[t]).powi(2)).sum();
    let rmse = (s / kept.len() as f64).sqrt();
    Ok(Registration { transform, rmse, pairs: kept.len(), iterations })
}
