//! Rigid point-to-plane ICP (thesis eqs. 2.3-2.5) with the ISF machinery:
//! filtered nearest-neighbour correspondences ([`super::correspond`]), then
//! the IPFO palm step (eq. 2.10) with no finger DOF and no normal term, in one
//! pass over the matches, until the transform stops changing.
//!
//! An iteration is one matching pass: it moves every source point by the
//! previous step, refreshes its neighbour and, in its sequential filter loop,
//! sums the palm-step normal equations over the kept pairs (in source order).
//! The rows are summed about a reference point (the last centroid, moved by
//! the last step) and shifted exactly to the centroid of the kept points
//! afterwards, so no second pass over the pairs is needed. Only the searches
//! of large sources run on rayon's pool (see [`super::correspond`]); the
//! arithmetic is the same on every path, so the result is identical at any
//! thread count. The iterations do not allocate.

use super::correspond::Matcher;
pub use super::correspond::PARALLEL_MIN_POINTS;
use super::ipfo::MAX_STEP_ANGLE;
use crate::error::{GraspError, Result};
use dexplan_geometry::PointCloud;
use nalgebra::{Isometry3, Matrix3, Matrix6, Point3, UnitQuaternion, Vector3, Vector6};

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
    let targets = target.points();
    let mut matcher = Matcher::new(targets, settings.max_distance, source.len())?;
    let mut moved: Vec<Point3<f64>> = source.points().to_vec();
    let mut transform = Isometry3::identity();
    let mut iterations = 0;
    let mut converged = false;
    // Each step is applied by the next matching pass, which moves the points
    // as it searches their neighbours.
    let mut step: Option<(Matrix3<f64>, Vector3<f64>)> = None;
    let mut reference = moved.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / moved.len().max(1) as f64;
    loop {
        let mut sums = NormalSums::ZERO;
        let r = reference;
        let shift = matcher.matches(&mut moved, step.as_ref().map(|(r, t)| (r, t)), |_, t, p| {
            sums.add_pair(p, &targets[t], &normals[t], &r)
        });
        if step.is_some() && (shift / moved.len() as f64).sqrt() < settings.tolerance {
            converged = true;
            break;
        }
        if iterations == settings.max_iterations {
            break;
        }
        iterations += 1;
        let n = matcher.kept.len();
        if n < 3 {
            break;
        }
        let c = matcher.kept_sum / n as f64;
        let m = palm_step(&sums, n, &r, &c);
        step = Some((m.rotation.to_rotation_matrix().into_inner(), m.translation.vector));
        transform = m * transform;
        reference = (m * Point3::from(c)).coords;
    }
    let kept = &matcher.kept;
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

/// Sums of the palm-step normal equations over the kept pairs, about a
/// reference point `r`: the upper triangle of `A^T A` (row-major), `A^T b`
/// and the squared radius `sum |x - r|^2`.
#[derive(Debug, Clone, Copy)]
struct NormalSums {
    ata: [f64; 21],
    atb: [f64; 6],
    radius2: f64,
}

impl NormalSums {
    const ZERO: Self = Self { ata: [0.0; 21], atb: [0.0; 6], radius2: 0.0 };

    /// Adds the row of source point `p` matched to target `q` with normal
    /// `nq`: `a = [((p - r) x nq)^T, nq^T]`, `b = (q - p)^T nq`.
    #[inline(always)]
    fn add_pair(&mut self, p: &Point3<f64>, q: &Point3<f64>, nq: &Vector3<f64>, r: &Vector3<f64>) {
        let x = p.coords - r;
        let a = x.cross(nq);
        let b = (q - p).dot(nq);
        let row = [a.x, a.y, a.z, nq.x, nq.y, nq.z];
        let mut k = 0;
        for i in 0..6 {
            for j in i..6 {
                self.ata[k] += row[i] * row[j];
                k += 1;
            }
            self.atb[i] += row[i] * b;
        }
        self.radius2 += x.norm_squared();
    }
}

/// One IPFO palm step (eq. 2.10) without finger DOF or normal term (`alpha = 0`),
/// exactly what [`super::Ipfo::solve`] does for one iteration on the same
/// pairs: rows `a_i = [((x_i - c) x n_i)^T, n_i^T]`, `b_i = (q_i - x_i)^T n_i`
/// about the centroid `c` of the `n` matched points, a negligible damping
/// against degenerate input, the rotation composed as `exp(r)`.
///
/// `sums` hold the rows about `r` instead; with `d = r - c`, the row about
/// `c` is `T` times the row about `r`, `T = [[I, [d]x], [0, I]]`, so
/// `A_c^T A_c = T A_r^T A_r T^T`, `A_c^T b = T A_r^T b` and
/// `sum |x - c|^2 = sum |x - r|^2 - n |d|^2` (exact up to rounding).
fn palm_step(sums: &NormalSums, n: usize, r: &Vector3<f64>, c: &Vector3<f64>) -> Isometry3<f64> {
    let mut about_r = Matrix6::<f64>::zeros();
    let mut k = 0;
    for i in 0..6 {
        for j in i..6 {
            about_r[(i, j)] = sums.ata[k];
            about_r[(j, i)] = sums.ata[k];
            k += 1;
        }
    }
    let d = r - c;
    let mut shift = Matrix6::<f64>::identity();
    shift.fixed_view_mut::<3, 3>(0, 3).copy_from(&d.cross_matrix());
    let mut ata = shift * about_r * shift.transpose();
    let atb = shift * Vector6::from_column_slice(&sums.atb);
    let c = *c;
    let radius2 = (sums.radius2 - n as f64 * d.norm_squared()).max(0.0);
    let (lt, lr) = (1e-9 * n as f64 + 1e-300, 1e-9 * radius2 + 1e-300);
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
        let c = moved.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / moved.len() as f64;
        // About the centroid itself and about references a few mm and 10 cm off it.
        let steps: Vec<Isometry3<f64>> =
            [Vector3::zeros(), Vector3::new(0.003, -0.002, 0.001), Vector3::new(0.1, 0.05, -0.07)]
                .iter()
                .map(|off| {
                    let r = c + off;
                    let mut sums = NormalSums::ZERO;
                    for &(s, t) in &kept {
                        sums.add_pair(&moved[s], &targets[t], &normals[t], &r);
                    }
                    palm_step(&sums, kept.len(), &r, &c)
                })
                .collect();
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
        for fast in &steps {
            for p in &moved {
                assert!((fast * p - slow * p).norm() < 1e-12, "{}", (fast * p - slow * p).norm());
            }
        }
    }
}
