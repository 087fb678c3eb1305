//! Oriented bounding boxes and the point-box signed distance.
//!
//! The collision penalties of thesis ch. 5 (eq. 5.8-5.10) and ch. 6 (eq. 6.4b,
//! Fig. 6.5) cover the hand with `N_b` boxes (ch. 6 used `N_b = 7`) and test
//! object points for inclusion; the penalty uses the signed distance of an
//! object point to a box: negative inside (minus the distance to the nearest
//! face), positive outside (Euclidean distance to the box).
//!
//! A box is a pose (`world_from_box`, the box centre and axes) and half
//! extents along its local x, y and z. [`OrientedBox::from_points`] fits the
//! axes by principal component analysis of the points and then takes the
//! exact extents of the points along those axes, so every input point is
//! inside (or on) the box.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{GeometryError, Result};

/// An oriented box: centre and axes given by a pose, sizes by half extents (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrientedBox {
    /// `world_from_box`: the box centre is the translation, its axes the rotation's columns.
    pub pose: Isometry3<f64>,
    /// Half the box size along its local x, y, z axes (non-negative).
    pub half_extents: Vector3<f64>,
}

impl OrientedBox {
    /// A box from its pose and half extents. Fails on negative or non-finite
    /// half extents or a non-finite pose.
    ///
    /// ```
    /// use dexplan_geometry::obb::OrientedBox;
    /// use nalgebra::{Isometry3, Point3, Vector3};
    /// let b = OrientedBox::new(Isometry3::identity(), Vector3::new(1.0, 2.0, 3.0)).unwrap();
    /// assert!(b.contains(&Point3::new(0.5, -1.5, 2.9)));
    /// assert!((b.signed_distance(&Point3::new(0.0, 0.0, 0.0)) + 1.0).abs() < 1e-12);
    /// assert!((b.signed_distance(&Point3::new(4.0, 0.0, 0.0)) - 3.0).abs() < 1e-12);
    /// ```
    pub fn new(pose: Isometry3<f64>, half_extents: Vector3<f64>) -> Result<Self> {
        if !half_extents.iter().all(|h| h.is_finite() && *h >= 0.0) {
            return Err(GeometryError::invalid(format!(
                "box half extents must be finite and non-negative, got {:?}",
                half_extents.as_slice()
            )));
        }
        let finite = pose.translation.vector.iter().all(|v| v.is_finite())
            && pose.rotation.coords.iter().all(|v| v.is_finite());
        if !finite {
            return Err(GeometryError::invalid("box pose has a non-finite value"));
        }
        Ok(Self { pose, half_extents })
    }

    /// An axis-aligned box (identity rotation) around `center`.
    pub fn axis_aligned(center: Point3<f64>, half_extents: Vector3<f64>) -> Result<Self> {
        Self::new(
            Isometry3::from_parts(Translation3::from(center.coords), UnitQuaternion::identity()),
            half_extents,
        )
    }

    /// The box centre in the world frame.
    pub fn center(&self) -> Point3<f64> {
        Point3::from(self.pose.translation.vector)
    }

    /// The box volume (m^3).
    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }

    /// The eight corners in the world frame.
    pub fn corners(&self) -> [Point3<f64>; 8] {
        let h = self.half_extents;
        std::array::from_fn(|i| {
            let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
            let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
            let sz = if i & 4 == 0 { -1.0 } else { 1.0 };
            self.pose * Point3::new(sx * h.x, sy * h.y, sz * h.z)
        })
    }

    /// Whether `p` (world frame) is inside the box or on its boundary.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let local = self.pose.inverse_transform_point(p);
        (0..3).all(|k| local[k].abs() <= self.half_extents[k])
    }

    /// The same box grown by `margin` on every side (shrunk for a negative
    /// margin, never below zero size). Used for the `d_check` inflation of Fig. 6.5.
    pub fn inflated(&self, margin: f64) -> Self {
        let h = self.half_extents.map(|h| (h + margin).max(0.0));
        Self { pose: self.pose, half_extents: h }
    }

    /// Signed distance of `p` (world frame): negative inside (minus the
    /// distance to the nearest face), positive outside (Euclidean distance to
    /// the box), zero on the boundary.
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        let local = self.pose.inverse_transform_point(p);
        let d = local.coords.abs() - self.half_extents;
        let outside = d.map(|v| v.max(0.0)).norm();
        let inside = d.x.max(d.y).max(d.z).min(0.0);
        outside + inside
    }

    /// The point of the box surface closest to `p` and the outward unit
    /// normal of the face it lies on (world frame). For a point inside, the
    /// nearest face is used (the projection of Fig. 6.5(a)).
    pub fn closest_surface_point(&self, p: &Point3<f64>) -> (Point3<f64>, Vector3<f64>) {
        let local = self.pose.inverse_transform_point(p);
        let h = self.half_extents;
        let inside = (0..3).all(|k| local[k].abs() <= h[k]);
        let mut q = local;
        let mut normal = Vector3::zeros();
        if inside {
            // Nearest face: the axis with the smallest slack.
            let mut best = 0;
            for k in 1..3 {
                if h[k] - local[k].abs() < h[best] - local[best].abs() {
                    best = k;
                }
            }
            let s = if local[best] >= 0.0 { 1.0 } else { -1.0 };
            q[best] = s * h[best];
            normal[best] = s;
        } else {
            for k in 0..3 {
                q[k] = local[k].clamp(-h[k], h[k]);
            }
            let diff = local - q;
            let n = diff.norm();
            normal = if n > 0.0 { diff / n } else { Vector3::z() };
        }
        (self.pose * q, self.pose.rotation * normal)
    }

    /// The box carried by a rigid motion: `new_world_from_box = motion * world_from_box`.
    pub fn transformed(&self, motion: &Isometry3<f64>) -> Self {
        Self { pose: motion * self.pose, half_extents: self.half_extents }
    }

    /// The tightest box with the given axes (`frame`, world_from_box rotation
    /// and any origin) containing all `points`; its centre is placed at the
    /// middle of the extents. Fails on an empty slice or non-finite points.
    pub fn from_points_in_frame(frame: &UnitQuaternion<f64>, points: &[Point3<f64>]) -> Result<Self> {
        if points.is_empty() {
            return Err(GeometryError::invalid("cannot fit a box to zero points"));
        }
        if points.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(GeometryError::invalid("cannot fit a box to non-finite points"));
        }
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in points {
            let local = frame.inverse_transform_vector(&p.coords);
            lo = lo.inf(&local);
            hi = hi.sup(&local);
        }
        let center_local = (lo + hi) * 0.5;
        let center = frame * center_local;
        Self::new(Isometry3::from_parts(Translation3::from(center), *frame), (hi - lo) * 0.5)
    }

    /// A box fitted to `points`: axes from principal component analysis (the
    /// eigenvectors of the covariance, largest variance first on x), extents
    /// exact along those axes, so every point is contained. Degenerate input
    /// (one point, collinear or coplanar points) gives a box with zero extent
    /// along the missing directions. Fails on an empty slice or non-finite points.
    ///
    /// ```
    /// use dexplan_geometry::obb::OrientedBox;
    /// use nalgebra::Point3;
    /// let pts: Vec<_> = (0..20).map(|i| Point3::new(i as f64 * 0.1, i as f64 * 0.1, 0.0)).collect();
    /// let b = OrientedBox::from_points(&pts).unwrap();
    /// assert!(pts.iter().all(|p| b.signed_distance(p) <= 1e-9));
    /// assert!(b.volume() < 1e-12);
    /// ```
    pub fn from_points(points: &[Point3<f64>]) -> Result<Self> {
        if points.is_empty() {
            return Err(GeometryError::invalid("cannot fit a box to zero points"));
        }
        if points.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
            return Err(GeometryError::invalid("cannot fit a box to non-finite points"));
        }
        let n = points.len() as f64;
        let mean = points.iter().fold(Vector3::zeros(), |acc, p| acc + p.coords) / n;
        let mut cov = Matrix3::zeros();
        for p in points {
            let d = p.coords - mean;
            cov += d * d.transpose();
        }
        cov /= n;
        let eig = cov.symmetric_eigen();
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let x = eig.eigenvectors.column(order[0]).normalize();
        let mut y = eig.eigenvectors.column(order[1]).into_owned();
        y -= x * x.dot(&y);
        let y = if y.norm() > 1e-12 { y.normalize() } else { any_orthogonal(&x) };
        let z = x.cross(&y);
        let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
        let frame = UnitQuaternion::from_rotation_matrix(&rot);
        Self::from_points_in_frame(&frame, points)
    }
}

/// A unit vector orthogonal to the unit vector `v`.
pub(crate) fn any_orthogonal(v: &Vector3<f64>) -> Vector3<f64> {
    let other = if v.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    v.cross(&other).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_distance_inside_outside_and_corner() {
        let pose = Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.3, -0.2, 0.9));
        let b = OrientedBox::new(pose, Vector3::new(0.5, 1.0, 2.0)).unwrap();
        assert!((b.signed_distance(&b.center()) + 0.5).abs() < 1e-12);
        let face_out = pose * Point3::new(1.5, 0.5, 1.0);
        assert!((b.signed_distance(&face_out) - 1.0).abs() < 1e-12);
        let corner_out = pose * Point3::new(1.5, 2.0, 2.0);
        assert!((b.signed_distance(&corner_out) - 2f64.sqrt()).abs() < 1e-12);
        let diag = pose * Point3::new(0.5 + 3.0, 1.0 + 4.0, 0.0);
        assert!((b.signed_distance(&diag) - 5.0).abs() < 1e-12);
        assert!(b.contains(&(pose * Point3::new(0.49, -0.99, 1.99))));
        assert!(!b.contains(&(pose * Point3::new(0.51, 0.0, 0.0))));
    }

    #[test]
    fn closest_point_inside_projects_to_nearest_face() {
        let b = OrientedBox::axis_aligned(Point3::origin(), Vector3::new(1.0, 2.0, 3.0)).unwrap();
        let (q, n) = b.closest_surface_point(&Point3::new(0.8, 0.1, 0.0));
        assert_eq!(q, Point3::new(1.0, 0.1, 0.0));
        assert_eq!(n, Vector3::x());
        let (q, n) = b.closest_surface_point(&Point3::new(0.0, -5.0, 0.0));
        assert_eq!(q, Point3::new(0.0, -2.0, 0.0));
        assert_eq!(n, -Vector3::y());
    }

    #[test]
    fn pca_fit_recovers_rotated_box() {
        let pose = Isometry3::new(Vector3::new(0.1, 0.0, -0.2), Vector3::new(0.5, 0.4, -0.3));
        let truth = OrientedBox::new(pose, Vector3::new(0.3, 0.1, 0.05)).unwrap();
        let b = OrientedBox::from_points(&truth.corners()).unwrap();
        assert!((b.volume() - truth.volume()).abs() < 1e-9);
        assert!((b.center() - truth.center()).norm() < 1e-9);
        let mut h: Vec<f64> = b.half_extents.iter().copied().collect();
        h.sort_by(f64::total_cmp);
        assert!((h[0] - 0.05).abs() < 1e-9 && (h[2] - 0.3).abs() < 1e-9);
    }

    #[test]
    fn degenerate_and_invalid_inputs() {
        assert!(OrientedBox::from_points(&[]).is_err());
        let single = OrientedBox::from_points(&[Point3::new(1.0, 1.0, 1.0)]).unwrap();
        assert_eq!(single.volume(), 0.0);
        assert!(single.signed_distance(&Point3::new(1.0, 1.0, 1.0)).abs() < 1e-12);
        assert!(OrientedBox::new(Isometry3::identity(), Vector3::new(-1.0, 1.0, 1.0)).is_err());
        let inflated = single.inflated(0.1);
        assert!((inflated.signed_distance(&Point3::new(1.0, 1.0, 1.0)) + 0.1).abs() < 1e-12);
    }

    #[test]
    fn transformed_moves_distances_with_the_box() {
        let b = OrientedBox::axis_aligned(Point3::origin(), Vector3::new(1.0, 1.0, 1.0)).unwrap();
        let m = Isometry3::new(Vector3::new(5.0, 0.0, 0.0), Vector3::new(0.0, 0.0, 1.0));
        let t = b.transformed(&m);
        let p = Point3::new(0.3, -2.0, 0.4);
        assert!((b.signed_distance(&p) - t.signed_distance(&(m * p))).abs() < 1e-12);
    }
}
