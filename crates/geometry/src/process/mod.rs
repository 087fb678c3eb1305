//! Point-cloud processing: the cleaning steps between a raw scan and a planner.
//!
//! - [`normals`]: normal estimation by k-NN principal component analysis, with
//!   viewpoint or consistent outward orientation (MST propagation).
//! - [`downsample`]: voxel-grid downsampling (per-voxel means).
//! - [`outliers`]: statistical outlier removal on mean k-NN distances.
//! - [`crop`]: cropping to an axis-aligned or oriented box.
//! - [`plane`]: RANSAC plane (table) segmentation with least-squares refinement.
//!
//! Every function takes a `&PointCloud` and returns new data; nothing mutates
//! the input. Parameters are validated up front and reported as
//! [`GeometryError::InvalidInput`](crate::GeometryError::InvalidInput).

pub mod crop;
pub mod downsample;
pub mod normals;
pub mod outliers;
pub mod plane;

pub use crop::{crop_aabb, crop_oriented_box};
pub use downsample::{voxel_downsample, voxel_downsample_with_map};
pub use normals::{NormalOrientation, estimate_normals, estimate_normals_with_tree};
pub use outliers::statistical_outlier_removal;
pub use plane::{Plane, PlaneSegmentation, RansacSettings, segment_plane};

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

use crate::error::{GeometryError, Result};

/// Fails unless `value` is finite and strictly positive.
pub(crate) fn check_positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(GeometryError::invalid(format!("{name} must be positive and finite, got {value}")))
    }
}

/// Fails on `k = 0`.
pub(crate) fn check_k(name: &str, k: usize) -> Result<()> {
    if k == 0 { Err(GeometryError::invalid(format!("{name} must be at least 1, got 0"))) } else { Ok(()) }
}

/// Relative eigenvalue below which a neighbourhood direction counts as flat.
const DEGENERATE_RATIO: f64 = 1e-12;

/// Best-fit plane normal of the points at `indices` (smallest-eigenvalue
/// eigenvector of their covariance), always finite and unit length.
///
/// Degenerate sets get a defined answer: collinear points give a unit vector
/// perpendicular to their line (the one closest to the axis least aligned with
/// it); coincident points (or an empty set) give +z.
pub(crate) fn pca_normal(
    points: &[Point3<f64>],
    indices: impl Iterator<Item = usize> + Clone,
) -> Vector3<f64> {
    let mut n = 0usize;
    let mut sum = Vector3::zeros();
    for i in indices.clone() {
        sum += points[i].coords;
        n += 1;
    }
    if n == 0 {
        return Vector3::z();
    }
    let mean = sum / n as f64;
    let mut cov = Matrix3::zeros();
    for i in indices {
        let d = points[i].coords - mean;
        cov += d * d.transpose();
    }
    normal_from_covariance(&cov)
}

/// Normal from a (scaled) covariance matrix; see [`pca_normal`].
pub(crate) fn normal_from_covariance(cov: &Matrix3<f64>) -> Vector3<f64> {
    if let Some(n) = smallest_eigenvector_closed_form(cov) {
        return n;
    }
    let eig = SymmetricEigen::new(*cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let (l_mid, l_max) = (eig.eigenvalues[order[1]], eig.eigenvalues[order[2]]);
    if !(l_max.is_finite() && l_max > 0.0) {
        return Vector3::z();
    }
    let normal = if l_mid <= DEGENERATE_RATIO * l_max {
        // Collinear: any direction perpendicular to the principal axis.
        perpendicular(&eig.eigenvectors.column(order[2]).into_owned())
    } else {
        eig.eigenvectors.column(order[0]).into_owned()
    };
    let norm = normal.norm();
    if norm.is_finite() && norm > 0.0 { normal / norm } else { Vector3::z() }
}

/// Unit eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix by the
/// closed-form (trigonometric) eigenvalues and a cross product of two rows of
/// `A - lambda I`, about 5x faster than the iterative solver. `None` when the
/// smallest eigenvalue is (nearly) repeated or the residual check fails; the
/// caller then uses the iterative solver, which also handles those cases.
fn smallest_eigenvector_closed_form(a: &Matrix3<f64>) -> Option<Vector3<f64>> {
    let p1 = a[(0, 1)].powi(2) + a[(0, 2)].powi(2) + a[(1, 2)].powi(2);
    let q = a.trace() / 3.0;
    let p2 = (a[(0, 0)] - q).powi(2) + (a[(1, 1)] - q).powi(2) + (a[(2, 2)] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if !(p.is_finite() && p > 0.0) {
        return None;
    }
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let l_max = q + 2.0 * p * phi.cos();
    let l_min = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
    let l_mid = 3.0 * q - l_max - l_min;
    let scale = l_max.abs().max(f64::MIN_POSITIVE);
    // A repeated smallest eigenvalue (collinear or isotropic neighbourhoods) has no unique vector.
    if l_mid - l_min <= 1e-6 * scale {
        return None;
    }
    let m = a - Matrix3::identity() * l_min;
    let (r0, r1, r2) = (m.row(0).transpose(), m.row(1).transpose(), m.row(2).transpose());
    let candidates = [r0.cross(&r1), r0.cross(&r2), r1.cross(&r2)];
    let best = candidates.iter().max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))?;
    let norm = best.norm();
    if !(norm.is_finite() && norm > 0.0) {
        return None;
    }
    let v = best / norm;
    let residual = (a * v - v * l_min).norm();
    if residual <= 1e-9 * scale { Some(v) } else { None }
}

/// A unit vector perpendicular to `axis` (deterministic choice).
pub(crate) fn perpendicular(axis: &Vector3<f64>) -> Vector3<f64> {
    let a = axis.abs();
    let helper = if a.x <= a.y && a.x <= a.z {
        Vector3::x()
    } else if a.y <= a.z {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let p = axis.cross(&helper);
    let norm = p.norm();
    if norm.is_finite() && norm > 0.0 { p / norm } else { Vector3::z() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_matches_iterative_solver() {
        let mut rng = crate::random::rng_from_seed(4);
        use rand::RngExt;
        let mut used = 0;
        for _ in 0..2000 {
            let m = Matrix3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            // Covariance-like (positive semi-definite) with a spread of conditioning.
            let squash = Matrix3::from_diagonal(&Vector3::new(
                1.0,
                rng.random_range(0.0..1.0),
                rng.random_range(0.0..0.1),
            ));
            let a = m * squash * m.transpose();
            let eig = SymmetricEigen::new(a);
            let i = eig.eigenvalues.imin();
            let expect = eig.eigenvectors.column(i).into_owned();
            if let Some(v) = smallest_eigenvector_closed_form(&a) {
                used += 1;
                assert!((v.dot(&expect).abs() - 1.0).abs() < 1e-6, "{a} {v} {expect}");
            }
        }
        assert!(used > 1900, "closed form used only {used} times");
    }

    #[test]
    fn pca_normal_cases() {
        let plane = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
        ];
        let n = pca_normal(&plane, 0..4);
        assert!((n.z.abs() - 1.0).abs() < 1e-12);
        let line = [Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 1.0, 0.0), Point3::new(2.0, 2.0, 0.0)];
        let n = pca_normal(&line, 0..3);
        assert!((n.norm() - 1.0).abs() < 1e-12);
        assert!(n.dot(&Vector3::new(1.0, 1.0, 0.0)).abs() < 1e-9);
        let same = [Point3::new(1.0, 2.0, 3.0); 5];
        assert_eq!(pca_normal(&same, 0..5), Vector3::z());
        assert_eq!(pca_normal(&same, 0..0), Vector3::z());
        assert!(check_positive("voxel", -1.0).is_err());
        assert!(check_positive("voxel", f64::NAN).is_err());
        assert!(check_k("k", 0).unwrap_err().to_string().contains("k must be"));
    }
}
