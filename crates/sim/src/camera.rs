//! A ray-cast depth camera over a simulated [`World`]: every pixel of a
//! pinhole camera casts one ray against all colliders (free objects, bins,
//! tables, the ground), so the result is an unsegmented clutter cloud like a
//! real depth sensor's, with exact surface normals and, per point, which body
//! was hit.
//!
//! The thesis plans on single-view clouds of cluttered bins taken by an
//! oblique depth camera (ch. 2, Fig. 2.8; ch. 6 clutter pipeline). Depth noise
//! follows the axial model of `geometry::camera` (sigma = a + b z^2 along the
//! optical axis), drawn per valid pixel in row-major order from the seed, so
//! the same world, camera and seed give a bit-identical cloud.

use std::collections::HashMap;

use dexplan_geometry::PointCloud;
use dexplan_geometry::camera::{DepthCamera, DepthNoise};
use dexplan_geometry::random::rng_from_seed;
use nalgebra::Point3;
use rand::{Rng, RngExt};
use rapier3d_f64::prelude::*;

use crate::convert::{point_to, vec_from, vec_to};
use crate::error::{Result, SimError};
use crate::world::World;

/// What a camera ray hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SurfaceId {
    /// A free object: its index in [`World::objects`] order.
    Object(usize),
    /// A fixed collider (ground, table, bin wall): its rank among the fixed
    /// colliders in the order they were added (e.g. 0 = the ground slab when
    /// it was added first).
    Fixed(usize),
}

/// A ray-cast cloud: points with camera-facing unit normals, and the surface
/// each point lies on (same order).
#[derive(Debug, Clone)]
pub struct RayCloud {
    /// World-frame points and normals.
    pub cloud: PointCloud,
    /// The surface hit by the ray of each point.
    pub hits: Vec<SurfaceId>,
}

/// Which surface every collider of `world` belongs to.
fn surface_map(world: &World) -> HashMap<ColliderHandle, SurfaceId> {
    let objects: HashMap<RigidBodyHandle, usize> =
        world.objects.iter().enumerate().map(|(i, (_, h))| (*h, i)).collect();
    let mut fixed = 0;
    let mut map = HashMap::new();
    for (handle, collider) in world.physics.colliders.iter() {
        let object = collider.parent().and_then(|b| objects.get(&b).copied());
        let id = match object {
            Some(i) => SurfaceId::Object(i),
            None => {
                fixed += 1;
                SurfaceId::Fixed(fixed - 1)
            }
        };
        map.insert(handle, id);
    }
    map
}

pub(crate) fn check_noise(noise: &DepthNoise) -> Result<()> {
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    if ok(noise.sigma_base) && ok(noise.sigma_quadratic) {
        Ok(())
    } else {
        Err(SimError::invalid(format!(
            "depth noise coefficients must be finite and non-negative, got a = {}, b = {}",
            noise.sigma_base, noise.sigma_quadratic
        )))
    }
}

/// A standard normal sample (Box-Muller).
fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The depth camera's view of `world`: one ray per pixel (row-major), hits
/// within the camera's working range kept, depth noise from `seed` added
/// along the optical axis (a noisy depth outside the range drops the pixel),
/// points back-projected to the world frame. Normals are the hit collider's
/// surface normals, flipped to face the camera.
///
/// The world must have been stepped at least once since bodies were added
/// (the query structure is built by `step`).
pub fn ray_cast_cloud(
    world: &World,
    camera: &DepthCamera,
    noise: &DepthNoise,
    seed: u64,
) -> Result<RayCloud> {
    check_noise(noise)?;
    let k = camera.intrinsics();
    let world_from_camera = camera.world_from_camera();
    let (min_range, max_range) = camera.range();
    let surfaces = surface_map(world);
    let eye = vec_to(&world_from_camera.translation.vector);
    let query = world.physics.query_pipeline();
    let mut rng = rng_from_seed(seed);
    let n = k.num_pixels();
    let (mut points, mut normals, mut hits) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    for row in 0..k.height {
        for col in 0..k.width {
            // Unnormalised direction with unit optical-axis component: the time of impact is the depth z.
            let d_camera = k.back_project(col as f64, row as f64, 1.0).coords;
            let d_world = world_from_camera.rotation * d_camera;
            let ray = Ray::new(eye, vec_to(&d_world));
            let Some((handle, hit)) = query.cast_ray_and_get_normal(&ray, max_range, true) else { continue };
            let z = hit.time_of_impact;
            if z < min_range {
                continue;
            }
            let z_noisy = z + noise.sigma(z) * gaussian(&mut rng);
            if !(min_range..=max_range).contains(&z_noisy) {
                continue;
            }
            let Some(surface) = surfaces.get(&handle) else { continue };
            let p = world_from_camera * k.back_project(col as f64, row as f64, z_noisy);
            let nrm = vec_from(hit.normal).try_normalize(1e-12).unwrap_or(-d_world.normalize());
            points.push(p);
            normals.push(if nrm.dot(&d_world) > 0.0 { -nrm } else { nrm });
            hits.push(*surface);
        }
    }
    let cloud = PointCloud::with_normals(points, normals)?;
    Ok(RayCloud { cloud, hits })
}

/// Distance (m) from `point` to the surface of `surface` (for a free object,
/// the nearest of its colliders); `None` if the world has no such surface.
pub fn surface_distance(world: &World, surface: SurfaceId, point: &Point3<f64>) -> Option<f64> {
    let p = point_to(point);
    surface_map(world)
        .into_iter()
        .filter(|(_, s)| *s == surface)
        .filter_map(|(h, _)| world.physics.colliders.get(h))
        .map(|c| c.shape().distance_to_point(c.position(), p, false))
        .reduce(f64::min)
}

#[cfg(test)]
mod tests {
    use dexplan_geometry::camera::{Intrinsics, look_at};
    use nalgebra::{Isometry3, Vector3};

    use super::*;
    use crate::object::ObjectShape;
    use crate::world::{Material, WorldSettings};

    fn box_on_ground() -> World {
        let mut w = World::new(WorldSettings::default()).unwrap();
        w.add_ground(0.0, Material::default());
        let shape = ObjectShape::cuboid(Vector3::new(0.05, 0.05, 0.05)).unwrap();
        w.add_object("box", &shape, &Isometry3::translation(0.0, 0.0, 0.05), 0.1, Material::default())
            .unwrap();
        w.step();
        w
    }

    #[test]
    fn top_down_camera_sees_box_top_at_exact_depth_and_ground_around_it() {
        let w = box_on_ground();
        let pose = look_at(Point3::new(0.0, 0.0, 0.6), Point3::origin(), Vector3::y()).unwrap();
        let cam = DepthCamera::new(Intrinsics::from_hfov(40, 30, 0.6).unwrap(), pose).unwrap();
        let rc = ray_cast_cloud(&w, &cam, &DepthNoise::NONE, 1).unwrap();
        assert_eq!(rc.cloud.len(), 40 * 30, "every pixel hits the box or the ground");
        let normals = rc.cloud.normals().unwrap();
        let mut on_box = 0;
        for ((p, n), s) in rc.cloud.points().iter().zip(normals).zip(&rc.hits) {
            assert!((n - Vector3::z()).norm() < 1e-6, "top faces and ground face up: {n:?}");
            match s {
                SurfaceId::Object(0) => {
                    on_box += 1;
                    assert!((p.z - 0.1).abs() < 2e-3, "box top at z = 0.1, got {}", p.z);
                }
                SurfaceId::Fixed(0) => assert!(p.z.abs() < 1e-9),
                other => panic!("unexpected surface {other:?}"),
            }
            assert!(surface_distance(&w, *s, p).unwrap() < 2e-3);
        }
        // The box top (10 cm) at 0.5 m fills tan-angle 0.1 of the 2 tan(0.3) = 0.62 wide view.
        assert!(on_box > 20 && on_box < 40 * 30 / 2, "{on_box}");
    }

    #[test]
    fn noise_is_seeded_and_bad_noise_is_an_error() {
        let w = box_on_ground();
        let pose = look_at(Point3::new(0.3, 0.0, 0.5), Point3::origin(), Vector3::z()).unwrap();
        let cam = DepthCamera::new(Intrinsics::from_hfov(24, 18, 0.8).unwrap(), pose).unwrap();
        let noise = DepthNoise { sigma_base: 0.002, sigma_quadratic: 0.0 };
        let a = ray_cast_cloud(&w, &cam, &noise, 7).unwrap();
        let b = ray_cast_cloud(&w, &cam, &noise, 7).unwrap();
        let c = ray_cast_cloud(&w, &cam, &noise, 8).unwrap();
        assert_eq!(a.cloud.points(), b.cloud.points());
        assert_ne!(a.cloud.points(), c.cloud.points());
        let bad = DepthNoise { sigma_base: f64::NAN, sigma_quadratic: 0.0 };
        assert!(ray_cast_cloud(&w, &cam, &bad, 1).is_err());
    }
}
