//! Rigid point-to-plane ICP (thesis eqs. 2.3-2.5) with the ISF machinery:
//! filtered nearest-neighbour correspondences ([`super::correspond`]), then
//! the IPFO palm step (eq. 2.10) with no finger DOF and no normal term, in one
//! pass over the matches, until the transform stops changing.
//!
//! An iteration is two passes: the matching pass moves every source point by
//! the previous step and searches its neighbour; the palm step sums the normal
//! equations over the kept pairs about their centroid (summed in source order
//! by the filter). Large sources (at least [`PARALLEL_MIN_POINTS`] points)
//! run both passes on rayon's pool. Every parallel sum is taken over fixed
//! chunks of [`CHUNK`] points and the chunk sums are added in order, the same
//! arithmetic on the sequential path, so the result is identical at any
//! thread count. The iterations do not allocate.

use dexplan_geometry::PointCloud;
use dexplan_geometry::parallel::on_pool;
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, UnitQuaternion, Vector3, Vector6};
use rayon::prelude::*;

pub use super::correspond::PARALLEL_MIN_POINTS;
use super::correspond::{CHUNK, Matcher};
use super::ipfo::MAX_STEP_ANGLE;
use crate::error::{GraspError, Result};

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

/// Aligns `source` to `target` (which needs normals) starting from the identity.
/// A large source runs on rayon's pool ([`dexplan_geometry::parallel::on_pool`]:
/// two parallel loops per iteration).
pub fn register(
    source: &PointCloud,
    target: &PointCloud,
    settings: &RegisterSettings,
) -> Result<Registration> {
    if source.len() >= PARALLEL_MIN_POINTS {
        on_pool(|| register_here(source, target, settings))
    } else {
        register_here(source, target, settings)
    }
}

/// [`register`] on the calling thread.
fn register_here(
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
    let targets = target.points();
    let mut matcher = Matcher::new(targets, settings.max_distance, source.len())?;
    let parallel = matcher.parallel();
    let mut scratch = ChunkSums::new(source.len());
    let mut moved: Vec<Point3<f64>> = source.points().to_vec();
    let mut transform = Isometry3::identity();
    let mut iterations = 0;
    let mut converged = false;
    // Each step is applied by the next matching pass, which moves the points
    // as it searches their neighbours.
    let mut step: Option<(Matrix3<f64>, Vector3<f64>)> = None;
    loop {
        let shift = matcher.matches(&mut moved, step.as_ref().map(|(r, t)| (r, t)));
        if step.is_some() && (shift / moved.len() as f64).sqrt() < settings.tolerance {
            converged = true;
            break;
        }
        if iterations == settings.max_iterations {
            break;
        }
        iterations += 1;
        if matcher.kept().len() < 3 {
            break;
        }
        let c = matcher.kept_sum / matcher.kept().len() as f64;
        let pairs = Pairs { moved: &moved, kept: matcher.kept(), targets, normals };
        let m = palm_step(&pairs, &c, parallel, &mut scratch);
        step = Some((m.rotation.to_rotation_matrix().into_inner(), m.translation.vector));
        transform = m * transform;
    }
    let kept = matcher.kept();
    if kept.is_empty() {
        return Err(GraspError::invalid(format!(
            "registration found no correspondences within {} m; the clouds do not overlap (raise max_distance)",
            settings.max_distance
        )));
    }
    let s: f64 = kept.iter().map(|&(s, t)| (moved[s] - targets[t]).dot(&normals[t]).powi(2)).sum();
    let rmse = (s / kept.len() as f64).sqrt();
    Ok(Registration { transform, rmse, pairs: kept.len(), iterations, converged })
}

/// The matched pairs of one iteration.
struct Pairs<'a> {
    moved: &'a [Point3<f64>],
    kept: &'a [(usize, usize)],
    targets: &'a [Point3<f64>],
    normals: &'a [Vector3<f64>],
}

/// Sums of the palm-step normal equations over a run of pairs: the upper
/// triangle of `A^T A` (row-major), `A^T b` and the squared radius about the
/// centroid.
#[derive(Debug, Clone, Copy)]
struct NormalSums {
    ata: [f64; 21],
    atb: [f64; 6],
    radius2: f64,
}

impl NormalSums {
    const ZERO: Self = Self { ata: [0.0; 21], atb: [0.0; 6], radius2: 0.0 };

    #[inline]
    fn add_row(&mut self, row: &[f64; 6], b: f64, radius2: f64) {
        let mut k = 0;
        for i in 0..6 {
            for j in i..6 {
                self.ata[k] += row[i] * row[j];
                k += 1;
            }
            self.atb[i] += row[i] * b;
        }
        self.radius2 += radius2;
    }

    fn add(&mut self, o: &Self) {
        self.ata.iter_mut().zip(&o.ata).for_each(|(a, b)| *a += b);
        self.atb.iter_mut().zip(&o.atb).for_each(|(a, b)| *a += b);
        self.radius2 += o.radius2;
    }
}

/// Per-chunk partial sums, allocated once per registration.
struct ChunkSums {
    normal: Vec<NormalSums>,
}

impl ChunkSums {
    fn new(points: usize) -> Self {
        let chunks = points.div_ceil(CHUNK).max(1);
        Self { normal: vec![NormalSums::ZERO; chunks] }
    }
}

/// `out[k] = f(chunk k of items)`, on rayon's pool when `parallel`.
fn per_chunk<T: Sync, O: Send>(items: &[T], out: &mut [O], parallel: bool, f: impl Fn(&[T]) -> O + Sync) {
    let out = &mut out[..items.len().div_ceil(CHUNK)];
    if parallel {
        out.par_iter_mut().zip(items.par_chunks(CHUNK)).for_each(|(o, c)| *o = f(c));
    } else {
        out.iter_mut().zip(items.chunks(CHUNK)).for_each(|(o, c)| *o = f(c));
    }
}

/// One IPFO palm step (eq. 2.10) without finger DOF or normal term (`alpha = 0`),
/// exactly what [`super::Ipfo::solve`] does for one iteration on these pairs, in
/// one pass over the matches (no per-pair records): rows
/// `a_i = [((x_i - c) x n_i)^T, n_i^T]`, `b_i = (q_i - x_i)^T n_i` about the
/// centroid `c` of the matched points (given), a negligible damping against degenerate
/// input, the rotation composed as `exp(r)`.
fn palm_step(pairs: &Pairs, c: &Vector3<f64>, parallel: bool, scratch: &mut ChunkSums) -> Isometry3<f64> {
    let Pairs { moved, kept, targets, normals } = *pairs;
    let n = kept.len() as f64;
    let c = *c;
    let chunks = kept.len().div_ceil(CHUNK);
    per_chunk(kept, &mut scratch.normal, parallel, |chunk| {
        let mut sums = NormalSums::ZERO;
        for &(s, t) in chunk {
            let x = moved[s].coords - c;
            let nq = normals[t];
            let a = x.cross(&nq);
            let b = (targets[t].coords - moved[s].coords).dot(&nq);
            sums.add_row(&[a.x, a.y, a.z, nq.x, nq.y, nq.z], b, x.norm_squared());
        }
        sums
    });
    let mut sums = NormalSums::ZERO;
    scratch.normal[..chunks].iter().for_each(|p| sums.add(p));
    let mut ata = Matrix6::<f64>::zeros();
    let mut k = 0;
    for i in 0..6 {
        for j in i..6 {
            ata[(i, j)] = sums.ata[k];
            ata[(j, i)] = sums.ata[k];
            k += 1;
        }
    }
    let atb = Vector6::from_column_slice(&sums.atb);
    let (lt, lr) = (1e-9 * n + 1e-300, 1e-9 * sums.radius2 + 1e-300);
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
        let pairs = Pairs { moved: &moved, kept: &kept, targets: &targets, normals: &normals };
        let c = moved.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / moved.len() as f64;
        let fast = palm_step(&pairs, &c, false, &mut ChunkSums::new(moved.len()));
        let par = palm_step(&pairs, &c, true, &mut ChunkSums::new(moved.len()));
        assert_eq!(fast, par, "identical arithmetic on both paths");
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
