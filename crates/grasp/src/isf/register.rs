//! Rigid point-to-plane ICP (thesis eqs. 2.3-2.5) with the ISF machinery:
//! nearest-neighbour correspondences with outlier/duplicate filtering, then the
//! IPFO palm step with no finger DOF and no normal term, until the transform
//! stops changing.

use dexplan_geometry::{CorrespondenceFilter, Correspondences, KdTree, PointCloud};
use nalgebra::{Isometry3, Point3, Vector3};

use super::ipfo::{FitPair, Ipfo, IpfoParams};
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
    let filter = CorrespondenceFilter {
        max_distance: settings.max_distance,
        remove_duplicates: true,
        ..Default::default()
    };
    let mut corr = Correspondences::new();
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
    };
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        iterations += 1;
        tree.correspondences(&moved, &filter, &mut corr)?;
        pairs.clear();
        pairs.extend(corr.pairs().iter().map(|c| FitPair {
            p: moved[c.source],
            u: Vector3::zeros(),
            np: Vector3::zeros(),
            q: tree.points()[c.target],
            nq: normals[c.target],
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
    tree.correspondences(&moved, &filter, &mut corr)?;
    let rmse = if corr.is_empty() {
        f64::INFINITY
    } else {
        let s: f64 = corr
            .pairs()
            .iter()
            .map(|c| (moved[c.source] - tree.points()[c.target]).dot(&normals[c.target]).powi(2))
            .sum();
        (s / corr.len() as f64).sqrt()
    };
    if !rmse.is_finite() {
        return Err(GraspError::invalid(format!(
            "registration found no correspondences within {} m; the clouds do not overlap (raise max_distance)",
            settings.max_distance
        )));
    }
    Ok(Registration { transform, rmse, pairs: corr.len(), iterations })
}
