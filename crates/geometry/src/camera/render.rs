//! Z-buffer rasterisation of a mesh into a depth image, depth noise and
//! single-view scanning.
//!
//! Triangles are moved into the camera frame, clipped against a near plane
//! (Sutherland-Hodgman, at `min(min_range, 1 mm)`), projected and scanned
//! over their pixel bounding box; a pixel centre is covered when its three
//! barycentric coordinates are non-negative (no gaps on shared edges). Depth
//! is interpolated perspective-correctly (`1/z` is linear in the image) and
//! the nearest surface wins. Depth is the camera-frame `z` (distance along
//! the optical axis, as RealSense/Kinect depth images store it), not the ray
//! length. Surfaces nearer than `min_range` or farther than `max_range` give
//! no return; they still occlude what lies behind them, as on a real sensor.
//!
//! Noise is additive Gaussian along the optical axis with a depth-dependent
//! standard deviation `sigma(z) = a + b z^2` (structured-light and stereo
//! sensors degrade quadratically with distance; Nguyen et al. 2012 fit Kinect
//! axial noise with a quadratic of this kind). The defaults, `a = 1 mm`,
//! `b = 2 mm/m^2`, give 1.5 mm at 0.5 m and 3 mm at 1 m.

use nalgebra::{Isometry3, Point3};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::image::DepthImage;
use super::intrinsics::Intrinsics;
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Result};
use crate::mesh::Mesh;
use crate::random::{DexRng, rng_from_seed};

/// Triangle id of a pixel with no surface.
const NO_HIT: u32 = u32::MAX;
/// Near clipping plane never farther than this (m).
const MAX_CLIP_NEAR: f64 = 1e-3;

/// Depth noise model `sigma(z) = a + b z^2` (metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DepthNoise {
    /// `a`: depth-independent standard deviation (m).
    pub sigma_base: f64,
    /// `b`: quadratic coefficient (1/m), so `b z^2` is in metres.
    pub sigma_quadratic: f64,
}

impl Default for DepthNoise {
    fn default() -> Self {
        Self { sigma_base: 0.001, sigma_quadratic: 0.002 }
    }
}

impl DepthNoise {
    /// No noise.
    pub const NONE: DepthNoise = DepthNoise { sigma_base: 0.0, sigma_quadratic: 0.0 };

    /// Standard deviation at depth `z`.
    pub fn sigma(&self, z: f64) -> f64 {
        self.sigma_base + self.sigma_quadratic * z * z
    }

    fn validate(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if ok(self.sigma_base) && ok(self.sigma_quadratic) {
            Ok(())
        } else {
            Err(GeometryError::invalid(format!(
                "depth noise coefficients must be finite and non-negative, got a = {}, b = {}",
                self.sigma_base, self.sigma_quadratic
            )))
        }
    }
}

/// A simulated depth camera: intrinsics, pose and working range, validated
/// on construction (so it is built with [`DepthCamera::new`], not deserialised).
#[derive(Debug, Clone, PartialEq)]
pub struct DepthCamera {
    intrinsics: Intrinsics,
    world_from_camera: Isometry3<f64>,
    min_range: f64,
    max_range: f64,
}

impl DepthCamera {
    /// A camera with a 0.1-5 m working range (RealSense-like). Fails on
    /// invalid intrinsics or a non-finite pose.
    pub fn new(intrinsics: Intrinsics, world_from_camera: Isometry3<f64>) -> Result<Self> {
        intrinsics.validate()?;
        let t = &world_from_camera.translation.vector;
        let q = world_from_camera.rotation.coords;
        if !t.iter().chain(q.iter()).all(|v| v.is_finite()) {
            return Err(GeometryError::invalid("camera pose is not finite"));
        }
        Ok(Self { intrinsics, world_from_camera, min_range: 0.1, max_range: 5.0 })
    }

    /// The same camera returning depth only in `[min_range, max_range]`
    /// (metres, `0 < min_range < max_range`, finite).
    pub fn with_range(mut self, min_range: f64, max_range: f64) -> Result<Self> {
        if !(min_range > 0.0 && min_range < max_range && max_range.is_finite()) {
            return Err(GeometryError::invalid(format!(
                "depth range must satisfy 0 < min < max < inf, got [{min_range}, {max_range}]"
            )));
        }
        self.min_range = min_range;
        self.max_range = max_range;
        Ok(self)
    }

    /// Intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// Pose of the camera (optical frame) in the world.
    pub fn world_from_camera(&self) -> &Isometry3<f64> {
        &self.world_from_camera
    }

    /// Working range `(min, max)` in metres.
    pub fn range(&self) -> (f64, f64) {
        (self.min_range, self.max_range)
    }

    /// The noise-free depth image of a mesh given in world coordinates.
    pub fn render(&self, mesh: &Mesh) -> DepthImage {
        self.render_with_ids(mesh).0
    }

    /// Depth image plus, per pixel, the index of the triangle seen there
    /// (`u32::MAX` where there is no return).
    fn render_with_ids(&self, mesh: &Mesh) -> (DepthImage, Vec<u32>) {
        let k = &self.intrinsics;
        let n = k.num_pixels();
        let camera_from_world = self.world_from_camera.inverse();
        let verts: Vec<Point3<f64>> = mesh.vertices().iter().map(|p| camera_from_world * p).collect();
        let mut zbuf = vec![f64::INFINITY; n];
        let mut ids = vec![NO_HIT; n];
        let near = self.min_range.min(MAX_CLIP_NEAR);
        for (t, tri) in mesh.triangles().iter().enumerate() {
            let p = tri.map(|i| verts[i as usize]);
            let (poly, len) = clip_near(p, near);
            for j in 1..len.saturating_sub(1) {
                rasterise(k, [poly[0], poly[j], poly[j + 1]], t as u32, &mut zbuf, &mut ids);
            }
        }
        let mut depth = vec![0.0f32; n];
        for ((d, z), id) in depth.iter_mut().zip(&zbuf).zip(ids.iter_mut()) {
            if *z >= self.min_range && *z <= self.max_range {
                *d = *z as f32;
            } else {
                *id = NO_HIT;
            }
        }
        (DepthImage::from_valid_parts(k.width, k.height, depth), ids)
    }
}

/// Sutherland-Hodgman clipping of a triangle to `z >= near`; returns up to 4
/// polygon vertices and their count.
fn clip_near(p: [Point3<f64>; 3], near: f64) -> ([Point3<f64>; 4], usize) {
    let mut out = [Point3::origin(); 4];
    let mut len = 0;
    for i in 0..3 {
        let (a, b) = (p[i], p[(i + 1) % 3]);
        let (a_in, b_in) = (a.z >= near, b.z >= near);
        if a_in {
            out[len] = a;
            len += 1;
        }
        if a_in != b_in {
            let s = (near - a.z) / (b.z - a.z);
            out[len] = a + (b - a) * s;
            len += 1;
        }
    }
    (out, len)
}

/// Scan-converts one camera-frame triangle (all `z >= near > 0`).
fn rasterise(k: &Intrinsics, p: [Point3<f64>; 3], t: u32, zbuf: &mut [f64], ids: &mut [u32]) {
    let proj = p.map(|q| (k.fx * q.x / q.z + k.cx, k.fy * q.y / q.z + k.cy, 1.0 / q.z));
    let [(ua, va, ia), (ub, vb, ib), (uc, vc, ic)] = proj;
    let area = (ub - ua) * (vc - va) - (uc - ua) * (vb - va);
    if area.is_nan() || area.abs() <= 1e-12 {
        return;
    }
    let (w, h) = (k.width as f64, k.height as f64);
    let col_lo = ua.min(ub).min(uc).ceil().max(0.0);
    let col_hi = ua.max(ub).max(uc).floor().min(w - 1.0);
    let row_lo = va.min(vb).min(vc).ceil().max(0.0);
    let row_hi = va.max(vb).max(vc).floor().min(h - 1.0);
    if !(col_lo <= col_hi && row_lo <= row_hi) {
        return;
    }
    let inv_area = 1.0 / area;
    let width = k.width as usize;
    for row in row_lo as usize..=row_hi as usize {
        let v = row as f64;
        for col in col_lo as usize..=col_hi as usize {
            let u = col as f64;
            let w0 = ((ub - u) * (vc - v) - (uc - u) * (vb - v)) * inv_area;
            let w1 = ((uc - u) * (va - v) - (ua - u) * (vc - v)) * inv_area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < -1e-12 {
                continue;
            }
            let inv_z = w0 * ia + w1 * ib + w2.max(0.0) * ic;
            if inv_z.is_nan() || inv_z <= 0.0 {
                continue;
            }
            let z = 1.0 / inv_z;
            let i = row * width + col;
            if z < zbuf[i] {
                zbuf[i] = z;
                ids[i] = t;
            }
        }
    }
}

/// Standard normal samples by the Box-Muller transform, using both values of
/// each pair.
struct Gaussian {
    rng: DexRng,
    spare: Option<f64>,
}

impl Gaussian {
    fn new(seed: u64) -> Self {
        Self { rng: rng_from_seed(seed), spare: None }
    }

    fn sample(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        let u1: f64 = 1.0 - self.rng.random::<f64>(); // (0, 1]
        let u2: f64 = self.rng.random::<f64>();
        let radius = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(radius * s);
        radius * c
    }
}

/// Adds noise to every valid pixel in row-major order; pixels pushed out of
/// `[min, max]` become no-returns (their id is cleared).
fn add_noise(image: &mut DepthImage, ids: &mut [u32], noise: &DepthNoise, range: (f64, f64), seed: u64) {
    let mut gaussian = Gaussian::new(seed);
    image.map_valid(|i, z| {
        let noisy = z + noise.sigma(z) * gaussian.sample();
        if noisy >= range.0 && noisy <= range.1 {
            Some(noisy)
        } else {
            ids[i] = NO_HIT;
            None
        }
    });
}

impl DepthCamera {
    /// The depth image of `mesh` with Gaussian noise `noise` drawn from `seed`.
    pub fn render_noisy(&self, mesh: &Mesh, noise: &DepthNoise, seed: u64) -> Result<DepthImage> {
        noise.validate()?;
        let (mut image, mut ids) = self.render_with_ids(mesh);
        add_noise(&mut image, &mut ids, noise, self.range(), seed);
        Ok(image)
    }
}

/// A realistic single-view partial cloud of `mesh` (world frame): the mesh is
/// rendered by `camera`, depth noise is added (deterministic for `seed`) and
/// valid pixels are back-projected in row-major order. Each point carries the
/// unit normal of the triangle it hit, flipped if needed to face the camera.
/// A mesh outside the view gives an empty cloud.
///
/// ```
/// use dexplan_geometry::camera::{look_at, scan, DepthCamera, DepthNoise, Intrinsics};
/// use dexplan_geometry::shapes::{sphere, SphereParams};
/// use nalgebra::{Point3, Vector3};
/// let ball = sphere(&SphereParams { radius: 0.05, ..Default::default() }).unwrap();
/// let pose = look_at(Point3::new(0.0, 0.0, 0.5), Point3::origin(), Vector3::y()).unwrap();
/// let camera = DepthCamera::new(Intrinsics::from_hfov(64, 48, 0.8).unwrap(), pose).unwrap();
/// let cloud = scan(&ball, &camera, &DepthNoise::NONE, 1).unwrap();
/// assert!(cloud.len() > 50);
/// assert!(cloud.points().iter().all(|p| p.z > 0.0)); // only the near half
/// ```
pub fn scan(mesh: &Mesh, camera: &DepthCamera, noise: &DepthNoise, seed: u64) -> Result<PointCloud> {
    noise.validate()?;
    let (mut image, mut ids) = camera.render_with_ids(mesh);
    add_noise(&mut image, &mut ids, noise, camera.range(), seed);
    let k = camera.intrinsics();
    let pose = camera.world_from_camera();
    let eye = Point3::from(pose.translation.vector);
    let mut points = Vec::with_capacity(image.num_valid());
    let mut normals = Vec::with_capacity(image.num_valid());
    for (i, &id) in ids.iter().enumerate() {
        if id == NO_HIT {
            continue;
        }
        let z = f64::from(image.depth()[i]);
        let (col, row) = (i % k.width as usize, i / k.width as usize);
        let p = pose * k.back_project(col as f64, row as f64, z);
        let to_eye = eye - p;
        let n = mesh.face_normal(id as usize).unwrap_or_else(|| to_eye.normalize());
        normals.push(if n.dot(&to_eye) < 0.0 { -n } else { n });
        points.push(p);
    }
    PointCloud::with_normals(points, normals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_near_side_only() {
        let tri = [Point3::new(0.0, 0.0, -1.0), Point3::new(1.0, 0.0, 1.0), Point3::new(0.0, 1.0, 1.0)];
        let (poly, len) = clip_near(tri, 0.5);
        assert_eq!(len, 4);
        assert!(poly[..len].iter().all(|p| p.z >= 0.5 - 1e-12));
        let behind = tri.map(|p| Point3::new(p.x, p.y, -2.0));
        assert_eq!(clip_near(behind, 0.5).1, 0);
    }

    #[test]
    fn gaussian_has_unit_variance() {
        let mut g = Gaussian::new(3);
        let xs: Vec<f64> = (0..20000).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.05, "{mean} {var}");
        // The two values of a pair are independent.
        let lag1 = xs.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (xs.len() - 1) as f64;
        assert!(lag1.abs() < 0.03, "{lag1}");
    }
}
