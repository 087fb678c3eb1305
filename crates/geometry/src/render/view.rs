//! `View`: a pinhole camera pose for rendering, given or chosen
//! automatically so that a set of points fills the image.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::camera::{Intrinsics, look_at};
use crate::error::{GeometryError, Result};

/// Horizontal field of view of automatically framed views (40 degrees).
pub const AUTO_HFOV: f64 = 40.0 * std::f64::consts::PI / 180.0;

/// Default viewing direction of automatic framing, from the target towards
/// the eye: oblique, from the front-right and above (world z up).
pub const DEFAULT_DIRECTION: Vector3<f64> = Vector3::new(1.0, -0.8, 0.9);

/// A camera for rendering: intrinsics and the `world_from_camera` pose (optical frame, +z forward).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Pinhole intrinsics; the image size is the render size.
    pub intrinsics: Intrinsics,
    /// Camera pose in the world.
    pub world_from_camera: Isometry3<f64>,
    camera_from_world: Isometry3<f64>,
}

impl View {
    /// A view from explicit intrinsics and pose. Fails for invalid intrinsics.
    pub fn new(intrinsics: Intrinsics, world_from_camera: Isometry3<f64>) -> Result<Self> {
        intrinsics.validate()?;
        Ok(Self { intrinsics, world_from_camera, camera_from_world: world_from_camera.inverse() })
    }

    /// A `width x height` view looking at the bounding sphere of `points`
    /// from `direction` (target towards eye), far enough that the sphere fits
    /// the smaller field of view with a 10% margin; image up is world +z
    /// (world +y when looking straight along z).
    ///
    /// Fails for no points, a non-finite point or direction, or a zero direction.
    ///
    /// ```
    /// use dexplan_geometry::render::{View, DEFAULT_DIRECTION};
    /// use nalgebra::Point3;
    /// let pts = [Point3::new(-0.1, 0.0, 0.0), Point3::new(0.1, 0.05, 0.02)];
    /// let view = View::framing(&pts, 200, 100, &DEFAULT_DIRECTION).unwrap();
    /// for p in &pts {
    ///     let (u, v, _) = view.project(p).unwrap();
    ///     assert!(u > 0.0 && u < 199.0 && v > 0.0 && v < 99.0);
    /// }
    /// ```
    pub fn framing(
        points: &[Point3<f64>],
        width: u32,
        height: u32,
        direction: &Vector3<f64>,
    ) -> Result<Self> {
        if points.is_empty() {
            return Err(GeometryError::invalid("cannot frame a view on no points"));
        }
        if let Some(p) = points.iter().find(|p| !p.coords.iter().all(|c| c.is_finite())) {
            return Err(GeometryError::invalid(format!("cannot frame a view on a non-finite point {p:?}")));
        }
        let Some(dir) = direction.try_normalize(1e-12).filter(|d| d.iter().all(|c| c.is_finite())) else {
            return Err(GeometryError::invalid(format!(
                "view direction must be finite and non-zero, got {direction:?}"
            )));
        };
        let intrinsics = Intrinsics::from_hfov(width, height, AUTO_HFOV)?;
        let (mut lo, mut hi) = (points[0].coords, points[0].coords);
        for p in points {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        let center = Point3::from((lo + hi) / 2.0);
        let radius = points.iter().map(|p| (p - center).norm()).fold(0.0, f64::max).max(1e-3);
        let vfov = 2.0 * (height as f64 / 2.0 / intrinsics.fy).atan();
        let half = AUTO_HFOV.min(vfov) / 2.0;
        let distance = 1.1 * radius / half.sin();
        let eye = center + dir * distance;
        let up = if dir.cross(&Vector3::z()).norm() > 1e-6 { Vector3::z() } else { Vector3::y() };
        Self::new(intrinsics, look_at(eye, center, up)?)
    }

    /// Image coordinates and depth `(u, v, z)` of a world point, `None` behind the camera.
    pub fn project(&self, p_world: &Point3<f64>) -> Option<(f64, f64, f64)> {
        let p = self.camera_from_world * p_world;
        self.intrinsics.project(&p).map(|(u, v)| (u, v, p.z))
    }

    /// A world point in the camera frame.
    pub fn to_camera(&self, p_world: &Point3<f64>) -> Point3<f64> {
        self.camera_from_world * p_world
    }

    /// A world direction in the camera frame.
    pub fn dir_to_camera(&self, v_world: &Vector3<f64>) -> Vector3<f64> {
        self.camera_from_world.rotation * v_world
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_point_projects_to_expected_pixel() {
        let k = Intrinsics::from_hfov(101, 101, 90f64.to_radians()).unwrap();
        let pose = look_at(Point3::new(0.0, 0.0, 1.0), Point3::origin(), Vector3::y()).unwrap();
        let view = View::new(k, pose).unwrap();
        let (u, v, z) = view.project(&Point3::origin()).unwrap();
        assert!((u - 50.0).abs() < 1e-9 && (v - 50.0).abs() < 1e-9 && (z - 1.0).abs() < 1e-12);
        // fx = 50.5 px; world +y is image up (-v), 0.5 m at 1 m depth is 25.25 px.
        let (u, v, _) = view.project(&Point3::new(0.0, 0.5, 0.0)).unwrap();
        assert!((u - 50.0).abs() < 1e-9 && (v - (50.0 - 25.25)).abs() < 1e-9, "{u} {v}");
        assert!(view.project(&Point3::new(0.0, 0.0, 2.0)).is_none(), "behind the camera");
    }

    #[test]
    fn framing_rejects_bad_input_and_looks_down_when_asked() {
        assert!(View::framing(&[], 10, 10, &DEFAULT_DIRECTION).is_err());
        assert!(View::framing(&[Point3::new(f64::NAN, 0.0, 0.0)], 10, 10, &DEFAULT_DIRECTION).is_err());
        assert!(View::framing(&[Point3::origin()], 10, 10, &Vector3::zeros()).is_err());
        assert!(View::framing(&[Point3::origin()], 0, 10, &DEFAULT_DIRECTION).is_err());
        // Straight down along -z works (up falls back to y) and centres the target.
        let view = View::framing(&[Point3::new(1.0, 2.0, 0.0)], 11, 11, &Vector3::z()).unwrap();
        let (u, v, _) = view.project(&Point3::new(1.0, 2.0, 0.0)).unwrap();
        assert!((u - 5.0).abs() < 1e-9 && (v - 5.0).abs() < 1e-9);
    }
}
