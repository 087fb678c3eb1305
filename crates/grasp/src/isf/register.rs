//! Rigid point-to-plane ICP (thesis eqs. 2.3-2.5) with the ISF machinery:
//! nearest-neighbour correspondences with outlier/duplicate filtering (the
//! filter of Alg. 2 line 9: pairs farther than `max_distance` dropped, one pair
//! per target point, the closest, ties to the lowest source index), then the
//! IPFO palm step (eq. 2.10) with no finger DOF and no normal term, in one pass
//! over the matches, until the transform stops changing.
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
use nalgebra::{Matrix6, UnitQuaternion, Vector6};

use super::ipfo::MAX_STEP_ANGLE;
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
    /// Whether the last iteration moved the source by less than the tolerance
    /// (false when the iteration cap or a lack of correspondences ended it).
    pub converged: bool,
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
    let mut moved: Vec<Point3<f64>> = source.points().to_vec();
    let mut transform = Isometry3::identity();
    let mut iterations = 0;
    let mut converged = false;
    while iterations < settings.max_iterations {
        iterations += 1;
        matcher.matches(&moved);
        if matcher.kept.len() < 3 {
            break;
        }
        let m = palm_step(&moved, &matcher.kept, tree.points(), normals);
        let mut shift = 0.0;
        for p in &mut moved {
            let np = m * *p;
            shift += (np - *p).norm_squared();
            *p = np;
        }
        transform = m * transform;
        if (shift / moved.len() as f64).sqrt() < settings.tolerance {
            converged = true;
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
    Ok(Registration { transform, rmse, pairs: kept.len(), iterations, converged })
}

/// One IPFO palm step (eq. 2.10) without finger DOF or normal term (`alpha = 0`),
/// exactly what [`super::Ipfo::solve`] does for one iteration on these pairs, in
/// one pass over the matches (no per-pair records): rows
/// `a_i = [((x_i - c) x n_i)^T, n_i^T]`, `b_i = (q_i - x_i)^T n_i` about the
/// centroid `c` of the matched points, a negligible damping against degenerate
/// input, the rotation composed as `exp(r)`.
fn palm_step(
    moved: &[Point3<f64>],
    kept: &[(usize, usize)],
    targets: &[Point3<f64>],
    normals: &[Vector3<f64>],
) -> Isometry3<f64> {
    let n = kept.len() as f64;
    let c = kept.iter().fold(Vector3::zeros(), |acc, &(s, _)| acc + moved[s].coords) / n;
    let mut ata = Matrix6::<f64>::zeros();
    let mut atb = Vector6::<f64>::zeros();
    let mut radius2 = 0.0;
    for &(s, t) in kept {
        let x = moved[s].coords - c;
        let nq = normals[t];
        let a = x.cross(&nq);
        let row = Vector6::new(a.x, a.y, a.z, nq.x, nq.y, nq.z);
        let b = (targets[t].coords - moved[s].coords).dot(&nq);
        ata.ger(1.0, &row, &row, 1.0);
        atb.axpy(b, &row, 1.0);
        radius2 += x.norm_squared();
    }
    let (lt, lr) = (1e-9 * n + 1e-300, 1e-9 * radius2 + 1e-300);
    for k in 0..3 {
        ata[(k, k)] += lr;
        ata[(k + 3, k + 3)] += lt;
    }
    let Some(ch) = ata.cholesky() else { return Isometry3::identity() };
    let x = ch.solve(&atb);
    if !x.iter().all(|v| v.is_finite()) {
        return Isometry3::identity();
    }
    // The same small-angle trust region as IPFO.
    let r = Vector3::new(x[0], x[1], x[2]);
    let r = if r.norm() > MAX_STEP_ANGLE { r * (MAX_STEP_ANGLE / r.norm()) } else { r };
    let rot = UnitQuaternion::from_scaled_axis(r);
    let t = Vector3::new(x[3], x[4], x[5]);
    Isometry3::from_parts((c + t).into(), rot) * nalgebra::Translation3::from(-c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::isf::{FitPair, Ipfo, IpfoParams};

    #[test]
    fn palm_step_equals_one_ipfo_iteration() {
        let mut moved = Vec::new();
        let mut targets = Vec::new();
        let mut normals = Vec::new();
        for i in 0..200 {
            let f = i as f64;
            moved.push(Point3::new(
                (f * 0.37).sin() * 0.05,
                (f * 0.11).cos() * 0.04,
                (f * 0.23).sin() * 0.03,
            ));
            targets.push(moved[i] + Vector3::new(0.002, -0.001, 0.0015) * (f * 0.05).cos());
            normals.push(Vector3::new((f * 0.7).cos(), (f * 0.3).sin(), 0.5).normalize());
        }
        let kept: Vec<(usize, usize)> = (0..200).map(|i| (i, i)).collect();
        let fast = palm_step(&moved, &kept, &targets, &normals);
        let pairs: Vec<FitPair> = kept
            .iter()
            .map(|&(s, t)| FitPair {
                p: moved[s],
                u: Vector3::zeros(),
                np: Vector3::zeros(),
                q: targets[t],
                nq: normals[t],
            })
            .collect();
        let params = IpfoParams::single_rigid_step();
        let slow = Ipfo::new().solve(&pairs, &params).motion();
        for p in &moved {
            assert!((fast * p - slow * p).norm() < 1e-12);
        }
    }
}
