//! Primitive solids: box, cylinder, UV sphere, ellipsoid, capsule, torus and
//! superquadric. Each is centred at the origin (axis-aligned bounding box
//! centre), closed and outward-wound.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use nalgebra::{Point2, Point3, Vector3};

use super::builders::{extrude, parametric_periodic, parametric_with_poles, revolve};
use super::params::{
    BoxParams, CapsuleParams, CylinderParams, EllipsoidParams, SphereParams, SuperquadricParams, TorusParams,
};
use crate::error::Result;
use crate::mesh::Mesh;

/// The mesh translated so that its bounding-box centre is the origin.
pub(crate) fn centered(mesh: Mesh) -> Mesh {
    match mesh.aabb() {
        Some(b) => {
            mesh.transformed(&nalgebra::Isometry3::translation(-b.center().x, -b.center().y, -b.center().z))
        }
        None => mesh,
    }
}

/// Cosine and sine with values within 1e-15 of zero snapped to zero, so that
/// poles and seams land exactly on the axes.
fn cos_sin(a: f64) -> (f64, f64) {
    let snap = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
    (snap(a.cos()), snap(a.sin()))
}

/// A box with edge lengths `x`, `y`, `z` (12 triangles).
///
/// ```
/// use dexplan_geometry::shapes::{cuboid, BoxParams};
/// let b = cuboid(&BoxParams { x: 0.1, y: 0.2, z: 0.3 }).unwrap();
/// assert!((b.signed_volume() - 0.006).abs() < 1e-12);
/// ```
pub fn cuboid(p: &BoxParams) -> Result<Mesh> {
    p.validate()?;
    let (hx, hy) = (p.x / 2.0, p.y / 2.0);
    let rect = [Point2::new(-hx, -hy), Point2::new(hx, -hy), Point2::new(hx, hy), Point2::new(-hx, hy)];
    Ok(centered(extrude(&rect, p.z)?))
}

/// A cylinder along z (a regular `segments`-gon prism).
pub fn cylinder(p: &CylinderParams) -> Result<Mesh> {
    p.validate()?;
    let (r, h) = (p.radius, p.height / 2.0);
    revolve(&[(0.0, -h), (r, -h), (r, h), (0.0, h)], p.segments)
}

/// A UV sphere: `segments` meridians, `rings` latitude bands.
pub fn sphere(p: &SphereParams) -> Result<Mesh> {
    p.validate()?;
    unit_sphere(p.segments, p.rings, Vector3::repeat(p.radius))
}

/// An ellipsoid: a UV sphere scaled per axis.
pub fn ellipsoid(p: &EllipsoidParams) -> Result<Mesh> {
    p.validate()?;
    unit_sphere(p.segments, p.rings, Vector3::new(p.rx, p.ry, p.rz))
}

fn unit_sphere(segments: usize, rings: usize, radii: Vector3<f64>) -> Result<Mesh> {
    parametric_with_poles(segments, rings, |u, v| {
        let (ct, st) = cos_sin(TAU * u);
        let (cp, sp) = cos_sin(-FRAC_PI_2 + PI * v);
        Point3::new(radii.x * cp * ct, radii.y * cp * st, radii.z * sp)
    })
}

/// A capsule along z: cylinder of `length` with hemispherical ends.
pub fn capsule(p: &CapsuleParams) -> Result<Mesh> {
    p.validate()?;
    let (r, h, n) = (p.radius, p.length / 2.0, p.rings);
    let mut profile = vec![(0.0, -h - r)];
    for i in 1..=n {
        let (c, s) = cos_sin(-FRAC_PI_2 + FRAC_PI_2 * i as f64 / n as f64);
        profile.push((r * c, -h + r * s));
    }
    for i in 0..n {
        let (c, s) = cos_sin(FRAC_PI_2 * i as f64 / n as f64);
        profile.push((r * c, h + r * s));
    }
    profile.push((0.0, h + r));
    revolve(&profile, p.segments)
}

/// A torus about the z axis.
pub fn torus(p: &TorusParams) -> Result<Mesh> {
    p.validate()?;
    let (big, small) = (p.major_radius, p.minor_radius);
    parametric_periodic(p.segments, p.rings, |u, v| {
        let (ct, st) = cos_sin(TAU * u);
        let (cp, sp) = cos_sin(TAU * v);
        let rho = big + small * cp;
        Point3::new(rho * ct, rho * st, small * sp)
    })
}

/// Signed power `sign(x) |x|^e`.
fn spow(x: f64, e: f64) -> f64 {
    x.signum() * x.abs().powf(e)
}

/// A superquadric (superellipsoid) from the standard parametrisation
/// `x = rx C(eta)^e1 C(omega)^e2, y = ry C(eta)^e1 S(omega)^e2, z = rz S(eta)^e1`
/// with signed powers, latitude `eta` in `[-pi/2, pi/2]` and longitude `omega`.
pub fn superquadric(p: &SuperquadricParams) -> Result<Mesh> {
    p.validate()?;
    let (e1, e2) = (p.e1, p.e2);
    parametric_with_poles(p.segments, p.rings, |u, v| {
        let (co, so) = cos_sin(TAU * u);
        let (ce, se) = cos_sin(-FRAC_PI_2 + PI * v);
        let ring = spow(ce, e1);
        Point3::new(p.rx * ring * spow(co, e2), p.ry * ring * spow(so, e2), p.rz * spow(se, e1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_volume_is_that_of_its_prism() {
        let p = CylinderParams { radius: 0.03, height: 0.1, segments: 32 };
        let m = cylinder(&p).unwrap();
        let exact = 0.5 * 32.0 * 0.03f64.powi(2) * (TAU / 32.0).sin() * 0.1;
        assert!((m.signed_volume() - exact).abs() < 1e-12);
    }

    #[test]
    fn poles_lie_on_the_axis() {
        let m = sphere(&SphereParams::default()).unwrap();
        let on_axis = m.vertices().iter().filter(|v| v.x == 0.0 && v.y == 0.0).count();
        assert_eq!(on_axis, 2);
    }
}
