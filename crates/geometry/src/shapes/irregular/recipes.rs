//! The random recipes of each family, in a unit frame (longest side about 1;
//! the caller rescales). Parts of unions and blends are placed so that each
//! overlaps the one before it, and walls are at least 6 % of the size, so
//! that the mesher's grid resolves every solid as one piece.

use std::f64::consts::{PI, TAU};

use nalgebra::{Point3, Quaternion, UnitQuaternion, Vector3};
use rand::{Rng, RngExt};

use super::sdf::{Node, Prim, Wave};

/// The families, in the order `seed mod 7` picks them.
pub const FAMILIES: [&str; 7] = ["blob", "union", "blend", "thin", "flat", "long", "hollow"];
/// Smallest drawn size (longest side, m).
pub const MIN_SIZE: f64 = 0.02;
/// Largest drawn size (longest side, m).
pub const MAX_SIZE: f64 = 0.15;

/// The solid of `family` and its drawn size (m, log-uniform in `[MIN_SIZE, MAX_SIZE]`).
pub(crate) fn draw(family: &str, rng: &mut impl Rng) -> (Node, f64) {
    let size = (MIN_SIZE.ln() + rng.random::<f64>() * (MAX_SIZE / MIN_SIZE).ln()).exp();
    let node = match family {
        "blob" => {
            let stretch = Vector3::new(1.0, rng.random_range(0.6..1.0), rng.random_range(0.45..1.0));
            blob(rng, stretch, 0.3)
        }
        "union" => parts(rng, 2..5, 0.3..0.8, None),
        "blend" => {
            let k = rng.random_range(0.05..0.15);
            parts(rng, 2..6, 0.6..1.2, Some(k))
        }
        "thin" => thin(rng),
        "flat" => flat(rng),
        "long" => long(rng),
        _ => hollow(rng),
    };
    (node, size)
}

/// A uniformly distributed rotation (Shoemake).
fn rotation(rng: &mut impl Rng) -> UnitQuaternion<f64> {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    UnitQuaternion::from_quaternion(Quaternion::new(
        a * (TAU * u2).sin(),
        a * (TAU * u2).cos(),
        b * (TAU * u3).sin(),
        b * (TAU * u3).cos(),
    ))
}

fn unit(rng: &mut impl Rng) -> Vector3<f64> {
    rotation(rng) * Vector3::z()
}

/// A star-shaped blob of radius 0.5 stretched by `stretch` with 3-6 waves of
/// total amplitude at most `bumpiness`.
fn blob(rng: &mut impl Rng, stretch: Vector3<f64>, bumpiness: f64) -> Node {
    let n = rng.random_range(3..7);
    let waves = (0..n)
        .map(|_| Wave {
            direction: unit(rng) * rng.random_range(1.5..4.0),
            phase: rng.random_range(0.0..TAU),
            amplitude: bumpiness / n as f64 * rng.random_range(0.4..1.0),
        })
        .collect();
    Node::Blob { centre: Point3::origin(), rotation: rotation(rng), radius: 0.5, stretch, waves }
}

/// A random primitive with sizes 0.15-0.45 and the radius of a ball it contains about its centre.
fn primitive(rng: &mut impl Rng) -> (Prim, f64) {
    let mut r = || rng.random_range(0.15..0.45);
    let (a, b, c) = (r(), r(), r());
    match rng.random_range(0..4) {
        0 => (Prim::Ellipsoid { radii: Vector3::new(a, b, c) }, a.min(b).min(c)),
        1 => (Prim::RoundBox { half: Vector3::new(a, b, c), round: 0.2 * a.min(b).min(c) }, a.min(b).min(c)),
        2 => (Prim::Capsule { half_length: a, radius: 0.6 * b }, 0.6 * b),
        _ => (Prim::Cylinder { radius: 0.8 * b, half_height: a }, (0.8 * b).min(a)),
    }
}

/// 2-5 (or `count`) primitives, each centred `offset` times its predecessor's
/// inner radius away from it in a random direction: a union, or a blend of radius `k`.
fn parts(
    rng: &mut impl Rng,
    count: std::ops::Range<usize>,
    offset: std::ops::Range<f64>,
    blend: Option<f64>,
) -> Node {
    let n = rng.random_range(count);
    let mut nodes = Vec::with_capacity(n);
    let (mut centre, mut inner) = (Point3::origin(), 0.0);
    for i in 0..n {
        let (prim, r) = primitive(rng);
        if i > 0 {
            centre += unit(rng) * inner * rng.random_range(offset.clone());
        }
        inner = r;
        nodes.push(Node::Prim { prim, centre, rotation: rotation(rng) });
    }
    match blend {
        Some(k) => Node::Blend(nodes, k),
        None => Node::Union(nodes),
    }
}

fn at(prim: Prim, centre: Point3<f64>, rotation: UnitQuaternion<f64>) -> Node {
    Node::Prim { prim, centre, rotation }
}

/// Thin plates (thickness 6-10 % of the length): a rounded plate, a disc, or a bent plate.
fn thin(rng: &mut impl Rng) -> Node {
    let t = rng.random_range(0.03..0.05);
    let width = rng.random_range(0.15..0.4);
    let plate =
        |half_x: f64, width: f64| Prim::RoundBox { half: Vector3::new(half_x, width, t), round: 0.8 * t };
    match rng.random_range(0..3) {
        0 => at(plate(0.5, width), Point3::origin(), UnitQuaternion::identity()),
        1 => at(Prim::Cylinder { radius: 0.5, half_height: t }, Point3::origin(), UnitQuaternion::identity()),
        _ => {
            // Two plates meeting at their ends at 30-120 degrees (a bracket).
            let bend = rng.random_range(PI / 6.0..2.0 * PI / 3.0);
            let half = rng.random_range(0.25..0.4);
            let second = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), bend);
            Node::Union(vec![
                at(plate(half, width), Point3::new(-half + t, 0.0, 0.0), UnitQuaternion::identity()),
                at(plate(half, width), Point3::from(second * Vector3::new(half - t, 0.0, 0.0)), second),
            ])
        }
    }
}

/// Flat shapes (thickness 20-45 % of the length): a bumpy slab-like blob or a rounded slab.
fn flat(rng: &mut impl Rng) -> Node {
    let depth = rng.random_range(0.2..0.45);
    if rng.random::<bool>() {
        let stretch = Vector3::new(1.0, rng.random_range(0.5..1.0), depth);
        let mut b = blob(rng, stretch, 0.15);
        if let Node::Blob { rotation, .. } = &mut b {
            *rotation = UnitQuaternion::identity();
        }
        b
    } else {
        let half = Vector3::new(0.5, rng.random_range(0.2..0.45), depth / 2.0);
        at(
            Prim::RoundBox { half, round: rng.random_range(0.2..0.6) * depth / 2.0 },
            Point3::origin(),
            UnitQuaternion::identity(),
        )
    }
}

/// Long shapes (length 3-8 times the diameter): a rod of 1-4 capsule
/// segments bent by up to 50 degrees per joint, blended at the joints.
fn long(rng: &mut impl Rng) -> Node {
    let radius = rng.random_range(0.06..0.16);
    let n = rng.random_range(1..5);
    let seg = 1.0 / n as f64;
    let (mut p, mut dir) = (Point3::origin(), Vector3::x());
    let mut nodes = Vec::with_capacity(n);
    for _ in 0..n {
        let end = p + dir * seg;
        let mid = p + dir * (seg / 2.0);
        let rot =
            UnitQuaternion::rotation_between(&Vector3::z(), &dir).unwrap_or_else(UnitQuaternion::identity);
        let r = radius * rng.random_range(0.8..1.2);
        nodes.push(at(Prim::Capsule { half_length: seg / 2.0, radius: r }, mid, rot));
        let bend = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(dir.cross(&unit(rng)).try_normalize(1e-9).unwrap_or(Vector3::y())),
            rng.random_range(0.0..0.87),
        );
        dir = bend * dir;
        p = end;
    }
    Node::Blend(nodes, 0.5 * radius)
}

/// Hollow shapes: an open cup, an open tube, a bowl or a ring (walls 7-12 % of the size).
fn hollow(rng: &mut impl Rng) -> Node {
    let w = rng.random_range(0.07..0.12);
    let radius = rng.random_range(0.3..0.5);
    let half_height = rng.random_range(0.25..0.5);
    let id = UnitQuaternion::identity();
    let cylinder = |r: f64, h: f64, z: f64| {
        at(Prim::Cylinder { radius: r, half_height: h }, Point3::new(0.0, 0.0, z), id)
    };
    match rng.random_range(0..4) {
        0 => Node::Difference(
            Box::new(cylinder(radius, half_height, 0.0)),
            Box::new(cylinder(radius - w, half_height, w)),
        ),
        1 => Node::Difference(
            Box::new(cylinder(radius, half_height, 0.0)),
            Box::new(cylinder(radius - w, half_height + 0.1, 0.0)),
        ),
        2 => {
            let ball = |r: f64| at(Prim::Ellipsoid { radii: Vector3::repeat(r) }, Point3::origin(), id);
            let top = at(
                Prim::RoundBox { half: Vector3::repeat(radius + 0.1), round: 0.0 },
                Point3::new(0.0, 0.0, radius + 0.1 - 0.3 * radius),
                id,
            );
            Node::Difference(
                Box::new(Node::Difference(Box::new(ball(radius)), Box::new(ball(radius - w)))),
                Box::new(top),
            )
        }
        _ => at(
            Prim::Torus { major: radius, minor: rng.random_range(0.08..0.14) },
            Point3::origin(),
            rotation(rng),
        ),
    }
}
