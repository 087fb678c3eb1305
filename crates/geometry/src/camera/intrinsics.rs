//! Pinhole intrinsics and camera poses in the optical frame convention.
//!
//! The camera frame has +z along the viewing direction, +x to the right of
//! the image and +y down. A camera-frame point `(X, Y, Z)` with `Z > 0`
//! projects to image coordinates `u = fx X / Z + cx`, `v = fy Y / Z + cy`,
//! where pixel `(col, row)` has its centre at `(u, v) = (col, row)` (the
//! OpenCV convention).

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{GeometryError, Result};

/// Largest accepted image side, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Pinhole camera intrinsics (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Image width (columns).
    pub width: u32,
    /// Image height (rows).
    pub height: u32,
    /// Focal length along x, in pixels.
    pub fx: f64,
    /// Focal length along y, in pixels.
    pub fy: f64,
    /// Principal point, x (pixels).
    pub cx: f64,
    /// Principal point, y (pixels).
    pub cy: f64,
}

impl Intrinsics {
    /// Intrinsics with square pixels and a centred principal point from a
    /// horizontal field of view in radians (in `(0, pi)`).
    ///
    /// ```
    /// use dexplan_geometry::camera::Intrinsics;
    /// let k = Intrinsics::from_hfov(640, 480, 90f64.to_radians()).unwrap();
    /// assert!((k.fx - 320.0).abs() < 1e-9 && k.fx == k.fy);
    /// assert_eq!((k.cx, k.cy), (319.5, 239.5));
    /// assert!(Intrinsics::from_hfov(0, 480, 1.0).is_err());
    /// ```
    pub fn from_hfov(width: u32, height: u32, hfov: f64) -> Result<Self> {
        if !(hfov > 0.0 && hfov < std::f64::consts::PI) {
            return Err(GeometryError::invalid(format!(
                "horizontal field of view must be in (0, pi) radians, got {hfov}"
            )));
        }
        let fx = width as f64 / 2.0 / (hfov / 2.0).tan();
        let k = Self {
            width,
            height,
            fx,
            fy: fx,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
        };
        k.validate()?;
        Ok(k)
    }

    /// A RealSense-D435-like depth camera: 640 x 480, 87 degree horizontal FOV.
    pub fn realsense_like() -> Self {
        Self::from_hfov(640, 480, 87f64.to_radians()).expect("constant intrinsics are valid")
    }

    /// Checks sizes (1..=16384 pixels) and that focal lengths are positive and
    /// finite and the principal point finite.
    pub fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 || self.width > MAX_IMAGE_SIDE || self.height > MAX_IMAGE_SIDE
        {
            return Err(GeometryError::invalid(format!(
                "image size must be 1..={MAX_IMAGE_SIDE} pixels per side, got {} x {}",
                self.width, self.height
            )));
        }
        if !(self.fx > 0.0 && self.fx.is_finite() && self.fy > 0.0 && self.fy.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "focal lengths must be positive and finite, got fx = {}, fy = {}",
                self.fx, self.fy
            )));
        }
        if !(self.cx.is_finite() && self.cy.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "principal point must be finite, got ({}, {})",
                self.cx, self.cy
            )));
        }
        Ok(())
    }

    /// Image coordinates of a camera-frame point, `None` behind the camera
    /// (`z <= 0`).
    pub fn project(&self, p_camera: &Point3<f64>) -> Option<(f64, f64)> {
        (p_camera.z > 0.0).then(|| {
            (self.fx * p_camera.x / p_camera.z + self.cx, self.fy * p_camera.y / p_camera.z + self.cy)
        })
    }

    /// The camera-frame point at depth `z` (along the optical axis) seen at
    /// image coordinates `(u, v)`.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        Point3::new((u - self.cx) * z / self.fx, (v - self.cy) * z / self.fy, z)
    }

    /// Number of pixels.
    pub fn num_pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// The `world_from_camera` pose of a camera at `eye` looking at `target`,
/// with image "up" (-y) as close to `up` as possible.
///
/// Fails if `eye == target`, `up` is parallel to the viewing direction, or a
/// value is not finite.
///
/// ```
/// use dexplan_geometry::camera::look_at;
/// use nalgebra::{Point3, Vector3};
/// let pose = look_at(Point3::new(0.0, 0.0, 1.0), Point3::origin(), Vector3::y()).unwrap();
/// // The optical axis (+z of the camera) points down the world -z axis.
/// assert!((pose * Vector3::z() + Vector3::z()).norm() < 1e-12);
/// assert!(look_at(Point3::origin(), Point3::origin(), Vector3::z()).is_err());
/// ```
pub fn look_at(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>) -> Result<Isometry3<f64>> {
    let forward = target - eye;
    let finite = forward.iter().chain(up.iter()).chain(eye.coords.iter()).all(|v| v.is_finite());
    let Some(z) = forward.try_normalize(1e-12).filter(|_| finite) else {
        return Err(GeometryError::invalid(format!(
            "look_at needs distinct, finite eye and target, got {eye:?} and {target:?}"
        )));
    };
    let Some(down) = (-(up - z * up.dot(&z))).try_normalize(1e-9) else {
        return Err(GeometryError::invalid(format!(
            "look_at: up vector {up:?} is zero or parallel to the viewing direction"
        )));
    };
    let x = down.cross(&z);
    let rotation = Rotation3::from_basis_unchecked(&[x, down, z]);
    Ok(Isometry3::from_parts(Translation3::from(eye.coords), UnitQuaternion::from_rotation_matrix(&rotation)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_projects_target_to_principal_point_and_up_to_top() {
        let k = Intrinsics::from_hfov(64, 48, 1.0).unwrap();
        let eye = Point3::new(0.5, -0.3, 0.4);
        let pose = look_at(eye, Point3::origin(), Vector3::z()).unwrap();
        let camera_from_world = pose.inverse();
        let (u, v) = k.project(&(camera_from_world * Point3::origin())).unwrap();
        assert!((u - k.cx).abs() < 1e-9 && (v - k.cy).abs() < 1e-9);
        // A point above the target appears higher in the image (smaller v).
        let (_, v_up) = k.project(&(camera_from_world * Point3::new(0.0, 0.0, 0.05))).unwrap();
        assert!(v_up < v);
        let p = Point3::new(0.01, -0.02, 0.3);
        let (u, v) = k.project(&p).unwrap();
        assert!((k.back_project(u, v, 0.3) - p).norm() < 1e-12);
    }

    #[test]
    fn degenerate_intrinsics_are_rejected() {
        let mut k = Intrinsics::from_hfov(64, 48, 1.0).unwrap();
        k.fx = f64::NAN;
        assert!(k.validate().is_err());
        k.fx = 10.0;
        k.cy = f64::INFINITY;
        assert!(k.validate().is_err());
        assert!(Intrinsics::from_hfov(64, 48, 0.0).is_err());
        assert!(Intrinsics::from_hfov(64, 48, f64::NAN).is_err());
        assert!(look_at(Point3::origin(), Point3::new(0.0, 0.0, 1.0), Vector3::z()).is_err());
    }
}
