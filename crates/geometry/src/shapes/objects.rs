//! Everyday and toy objects at grasping scale: mug, bottle, L-bracket,
//! screwdriver, dumbbell, U-block (staple), cross and star plates.
//!
//! Revolved and extruded objects are single closed surfaces. The mug is the
//! union of two closed parts (body and handle) whose volumes overlap where
//! the handle's ends are embedded in the wall: the union is *not*
//! boolean-merged, so the mesh is closed part by part (every edge still has
//! exactly two opposite triangles) but has interior faces inside the wall,
//! and its `signed_volume` counts the overlap twice. That is harmless for
//! surface sampling and depth rendering (hidden faces never win the
//! z-buffer), which is what these objects are for.
//!
//! All objects are centred at their bounding-box centre with their natural
//! "up" along +z (mug opening, bottle cap, screwdriver tip, U opening).

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{Isometry3, Point2, Point3, Vector3};

use super::builders::{extrude, revolve, swept_tube};
use super::params::{
    BottleParams, CrossParams, DumbbellParams, LBracketParams, MugParams, ScrewdriverParams, StarParams,
    UBlockParams,
};
use super::primitives::centered;
use crate::error::Result;
use crate::mesh::Mesh;

/// Number of profile steps of a bottle shoulder.
const SHOULDER_STEPS: usize = 8;

/// A mug: revolved shell (outer wall, rim, inner wall, inner bottom) plus a
/// C-shaped tube handle on the +x side whose straight ends start in the middle
/// of the wall. See the module docs on the (non-merged) union.
pub fn mug(p: &MugParams) -> Result<Mesh> {
    p.validate()?;
    let (ro, ri, h, b) = (p.outer_radius, p.outer_radius - p.wall, p.height, p.bottom);
    let body = revolve(&[(0.0, 0.0), (ro, 0.0), (ro, h), (ri, h), (ri, b), (0.0, b)], p.segments)?;
    let (zc, rh) = (h / 2.0, p.handle_radius);
    let x0 = ro - p.wall / 2.0;
    let x1 = ro + p.handle_thickness;
    let mut path = vec![Point3::new(x0, 0.0, zc - rh)];
    let steps = (p.segments / 2).max(4);
    for i in 0..=steps {
        let a = -FRAC_PI_2 + PI * i as f64 / steps as f64;
        path.push(Point3::new(x1 + rh * a.cos(), 0.0, zc + rh * a.sin()));
    }
    path.push(Point3::new(x0, 0.0, zc + rh));
    let handle = swept_tube(&path, p.handle_thickness, (p.segments / 2).max(8))?;
    Ok(centered(body.merged(&handle)?))
}

/// A bottle: revolved profile of a cylindrical body, a cosine-shaped
/// shoulder, a cylindrical neck and a (possibly wider) cap.
pub fn bottle(p: &BottleParams) -> Result<Mesh> {
    p.validate()?;
    let (rb, rn, rc) = (p.body_radius, p.neck_radius, p.cap_radius);
    let mut z = p.body_height;
    let mut profile = vec![(0.0, 0.0), (rb, 0.0), (rb, z)];
    for i in 1..=SHOULDER_STEPS {
        let t = i as f64 / SHOULDER_STEPS as f64;
        profile.push((rn + (rb - rn) * 0.5 * (1.0 + (PI * t).cos()), z + t * p.shoulder_height));
    }
    z += p.shoulder_height + p.neck_height;
    profile.push((rn, z));
    profile.push((rc, z));
    z += p.cap_height;
    profile.push((rc, z));
    profile.push((0.0, z));
    Ok(centered(revolve(&profile, p.segments)?))
}

/// Rotation taking the polygon plane (xy) to the xz plane: polygon y becomes
/// world z, the extrusion direction becomes -y.
fn polygon_to_xz() -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * FRAC_PI_2)
}

fn polygon(points: &[(f64, f64)]) -> Vec<Point2<f64>> {
    points.iter().map(|&(x, y)| Point2::new(x, y)).collect()
}

/// An L-bracket: the L profile (horizontal leg along x, vertical leg along z)
/// extruded along y.
pub fn l_bracket(p: &LBracketParams) -> Result<Mesh> {
    p.validate()?;
    let (lx, lz, t) = (p.length_x, p.length_z, p.thickness);
    let l = polygon(&[(0.0, 0.0), (lx, 0.0), (lx, t), (t, t), (t, lz), (0.0, lz)]);
    Ok(centered(extrude(&l, p.width)?.transformed(&polygon_to_xz())))
}

/// A screwdriver-like composite along z, as one revolved profile: handle
/// cylinder, thin shaft and a tip tapering to 35 % of the shaft radius.
pub fn screwdriver(p: &ScrewdriverParams) -> Result<Mesh> {
    p.validate()?;
    let (rh, rs) = (p.handle_radius, p.shaft_radius);
    let (z1, z2) = (p.handle_length, p.handle_length + p.shaft_length);
    let z3 = z2 + p.tip_length;
    let profile = [(0.0, 0.0), (rh, 0.0), (rh, z1), (rs, z1), (rs, z2), (0.35 * rs, z3), (0.0, z3)];
    Ok(centered(revolve(&profile, p.segments)?))
}

/// A dumbbell along z: two balls whose centres are `separation` apart, joined
/// by a bar; one revolved profile (concave where bar meets ball).
pub fn dumbbell(p: &DumbbellParams) -> Result<Mesh> {
    p.validate()?;
    let (r, rb, half) = (p.ball_radius, p.bar_radius, p.separation / 2.0);
    // Latitude where a ball's surface has radius rb, on the side facing the bar.
    let phi = (rb / r).acos();
    let n = p.rings;
    let mut profile = vec![(0.0, -half - r)];
    for i in 1..=n {
        let a = -FRAC_PI_2 + (FRAC_PI_2 + phi) * i as f64 / n as f64;
        profile.push((r * a.cos(), -half + r * a.sin()));
    }
    for i in 0..n {
        let a = -phi + (FRAC_PI_2 + phi) * i as f64 / n as f64;
        profile.push((r * a.cos(), half + r * a.sin()));
    }
    profile.push((0.0, half + r));
    revolve(&profile, p.segments)
}

/// A U-shaped block (staple): U profile in the xz plane, opening up,
/// extruded along y.
pub fn u_block(p: &UBlockParams) -> Result<Mesh> {
    p.validate()?;
    let (w, h, t) = (p.width, p.height, p.thickness);
    let u = polygon(&[(0.0, 0.0), (w, 0.0), (w, h), (w - t, h), (w - t, t), (t, t), (t, h), (0.0, h)]);
    Ok(centered(extrude(&u, p.depth)?.transformed(&polygon_to_xz())))
}

/// A plus-shaped plate in the xy plane, extruded along z.
pub fn cross(p: &CrossParams) -> Result<Mesh> {
    p.validate()?;
    let (a, s) = (p.arm_width / 2.0, p.span / 2.0);
    let c = polygon(&[
        (a, -s),
        (a, -a),
        (s, -a),
        (s, a),
        (a, a),
        (a, s),
        (-a, s),
        (-a, a),
        (-s, a),
        (-s, -a),
        (-a, -a),
        (-a, -s),
    ]);
    Ok(centered(extrude(&c, p.thickness)?))
}

/// A star plate in the xy plane (first point along +y), extruded along z.
pub fn star(p: &StarParams) -> Result<Mesh> {
    p.validate()?;
    let n = 2 * p.points;
    let outline: Vec<Point2<f64>> = (0..n)
        .map(|k| {
            let r = if k % 2 == 0 { p.outer_radius } else { p.inner_radius };
            let a = FRAC_PI_2 + PI * k as f64 / p.points as f64;
            Point2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    Ok(centered(extrude(&outline, p.thickness)?))
}
