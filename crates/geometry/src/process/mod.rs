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
