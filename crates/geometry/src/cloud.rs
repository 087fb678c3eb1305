//! `PointCloud`: positions with optional unit normals.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::bounds::Aabb;
use crate::error::{GeometryError, Result};

/// Normals shorter than this are rejected as zero.
const MIN_NORMAL_NORM: f64 = 1e-12;
/// Normals whose length is within this of 1 count as unit and are kept as given.
const UNIT_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// A point cloud: positions (m) and optional unit normals.
///
/// Invariants, checked by every constructor: all coordinates are finite; when
/// present, there is exactly one normal per point and each has unit length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    points: Vec<Point3<f64>>,
    normals: Option<Vec<Vector3<f64>>>,
}

impl PointCloud {
    /// A cloud without normals. Fails on a non-finite coordinate.
    ///
    /// ```
    /// use dexplan_geometry::PointCloud;
    /// use nalgebra::Point3;
    /// let c = PointCloud::new(vec![Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).unwrap();
    /// assert_eq!(c.len(), 2);
    /// assert!(PointCloud::new(vec![Point3::new(f64::NAN, 0.0, 0.0)]).is_err());
    /// ```
    pub fn new(points: Vec<Point3<f64>>) -> Result<Self> {
        check_finite_points(&points)?;
        Ok(Self { points, normals: None })
    }

    /// A cloud with normals; normals are normalised to unit length.
    /// Fails on mismatched lengths, non-finite values or zero-length normals.
    pub fn with_normals(points: Vec<Point3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self> {
        check_finite_points(&points)?;
        let normals = normalized(normals, points.len())?;
        Ok(Self { points, normals: Some(normals) })
    }

    /// Replaces (or sets) the normals; see [`PointCloud::with_normals`].
    pub fn set_normals(self, normals: Vec<Vector3<f64>>) -> Result<Self> {
        let normals = normalized(normals, self.points.len())?;
        Ok(Self { points: self.points, normals: Some(normals) })
    }

    /// The same points without normals.
    pub fn without_normals(self) -> Self {
        Self { points: self.points, normals: None }
    }

    /// Positions.
    pub fn points(&self) -> &[Point3<f64>] {
        &self.points
    }

    /// Unit normals, if the cloud has them.
    pub fn normals(&self) -> Option<&[Vector3<f64>]> {
        self.normals.as_deref()
    }

    /// Whether the cloud carries normals.
    pub fn has_normals(&self) -> bool {
        self.normals.is_some()
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Positions and normals, consuming the cloud.
    pub fn into_parts(self) -> (Vec<Point3<f64>>, Option<Vec<Vector3<f64>>>) {
        (self.points, self.normals)
    }

    /// Axis-aligned bounds, `None` for an empty cloud.
    pub fn aabb(&self) -> Option<Aabb> {
        Aabb::of_points(&self.points)
    }

    /// Mean position, `None` for an empty cloud.
    pub fn centroid(&self) -> Option<Point3<f64>> {
        if self.points.is_empty() {
            return None;
        }
        let sum = self.points.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords);
        Some(Point3::from(sum / self.points.len() as f64))
    }

    /// The cloud moved rigidly: `world_from_cloud * p`, normals rotated.
    pub fn transformed(&self, world_from_cloud: &Isometry3<f64>) -> Self {
        let points = self.points.iter().map(|p| world_from_cloud * p).collect();
        let normals =
            self.normals.as_ref().map(|ns| ns.iter().map(|n| world_from_cloud.rotation * n).collect());
        Self { points, normals }
    }

    /// The cloud scaled uniformly about the origin (e.g. millimetres to metres with 0.001).
    pub fn scaled(&self, factor: f64) -> Result<Self> {
        if !factor.is_finite() || factor <= 0.0 {
            return Err(GeometryError::invalid(format!(
                "scale factor must be positive and finite, got {factor}"
            )));
        }
        let points = self.points.iter().map(|p| Point3::from(p.coords * factor)).collect();
        Ok(Self { points, normals: self.normals.clone() })
    }

    /// The points at `indices` (in that order), with their normals.
    /// Fails if an index is out of range.
    pub fn select(&self, indices: &[usize]) -> Result<Self> {
        if let Some(&bad) = indices.iter().find(|&&i| i >= self.points.len()) {
            return Err(GeometryError::invalid(format!(
                "point index {bad} out of range for a cloud of {} points",
                self.points.len()
            )));
        }
        let points = indices.iter().map(|&i| self.points[i]).collect();
        let normals = self.normals.as_ref().map(|ns| indices.iter().map(|&i| ns[i]).collect());
        Ok(Self { points, normals })
    }

    /// The points for which `keep(index)` is true, in order.
    pub fn filter_indices(&self, mut keep: impl FnMut(usize) -> bool) -> Self {
        let indices: Vec<usize> = (0..self.points.len()).filter(|&i| keep(i)).collect();
        self.select(&indices).expect("indices come from the cloud's own range")
    }

    /// This cloud followed by `other`. Normals are kept only if both have them.
    pub fn concat(&self, other: &PointCloud) -> Self {
        let mut points = self.points.clone();
        points.extend_from_slice(&other.points);
        let normals = match (&self.normals, &other.normals) {
            (Some(a), Some(b)) => {
                let mut n = a.clone();
                n.extend_from_slice(b);
                Some(n)
            }
            _ => None,
        };
        Self { points, normals }
    }

    /// Positions as `[x, y, z]` arrays (the layout KD-trees and numpy use).
    pub fn to_arrays(&self) -> Vec<[f64; 3]> {
        self.points.iter().map(|p| [p.x, p.y, p.z]).collect()
    }
}

fn check_finite_points(points: &[Point3<f64>]) -> Result<()> {
    match points.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
        Some(i) => Err(GeometryError::invalid(format!(
            "point {i} has a non-finite coordinate ({}, {}, {})",
            points[i].x, points[i].y, points[i].z
        ))),
        None => Ok(()),
    }
}

fn normalized(mut normals: Vec<Vector3<f64>>, expected: usize) -> Result<Vec<Vector3<f64>>> {
    if normals.len() != expected {
        return Err(GeometryError::invalid(format!("{} normals given for {expected} points", normals.len())));
    }
    for (i, n) in normals.iter_mut().enumerate() {
        let norm = n.norm();
        if !norm.is_finite() || norm < MIN_NORMAL_NORM {
            return Err(GeometryError::invalid(format!(
                "normal {i} is zero or non-finite ({}, {}, {})",
                n.x, n.y, n.z
            )));
        }
        // Leave normals that are unit to rounding untouched, so that stored
        // clouds round-trip bit for bit.
        if (norm - 1.0).abs() > UNIT_TOLERANCE {
            *n /= norm;
        }
    }
    Ok(normals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_are_normalised_and_checked() {
        let c = PointCloud::with_normals(vec![Point3::origin()], vec![Vector3::new(0.0, 0.0, 2.0)]).unwrap();
        assert!((c.normals().unwrap()[0].norm() - 1.0).abs() < 1e-15);
        assert!(PointCloud::with_normals(vec![Point3::origin()], vec![Vector3::zeros()]).is_err());
        assert!(PointCloud::with_normals(vec![Point3::origin()], vec![]).is_err());
    }

    #[test]
    fn select_and_concat_keep_normals_aligned() {
        let c = PointCloud::with_normals(
            vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0)],
            vec![Vector3::x(), Vector3::y()],
        )
        .unwrap();
        let s = c.select(&[1]).unwrap();
        assert_eq!(s.points()[0].x, 1.0);
        assert_eq!(s.normals().unwrap()[0], Vector3::y());
        assert!(c.select(&[2]).is_err());
        let both = c.concat(&s);
        assert_eq!(both.len(), 3);
        assert_eq!(both.normals().unwrap()[2], Vector3::y());
        assert!(!c.concat(&c.clone().without_normals()).has_normals());
    }

    #[test]
    fn transform_rotates_normals() {
        let c = PointCloud::with_normals(vec![Point3::new(1.0, 0.0, 0.0)], vec![Vector3::x()]).unwrap();
        let iso = Isometry3::new(Vector3::new(0.0, 0.0, 1.0), Vector3::z() * std::f64::consts::FRAC_PI_2);
        let t = c.transformed(&iso);
        assert!((t.points()[0] - Point3::new(0.0, 1.0, 1.0)).norm() < 1e-12);
        assert!((t.normals().unwrap()[0] - Vector3::y()).norm() < 1e-12);
    }
}
