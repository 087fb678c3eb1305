//! Signed distance functions (negative inside) of the random objects:
//! primitives, unions, smooth (polynomial smooth-min) blends, differences and
//! star-shaped blobs with a random smooth radius. Blob and blend values are
//! not exact distances, only their sign and zero set matter to the mesher
//! ([`super::mesher`]), which interpolates the zero crossing along grid edges.

use nalgebra::{Point3, UnitQuaternion, Vector3};

/// A solid primitive in its own pose.
#[derive(Debug, Clone)]
pub(crate) enum Prim {
    /// Ellipsoid with semi-axes `radii` (a sphere when equal).
    Ellipsoid { radii: Vector3<f64> },
    /// Box with half extents `half`, edges rounded by `round`.
    RoundBox { half: Vector3<f64>, round: f64 },
    /// Segment from `-half_length z` to `+half_length z`, radius `radius`.
    Capsule { half_length: f64, radius: f64 },
    /// Cylinder along z (flat ends).
    Cylinder { radius: f64, half_height: f64 },
    /// Torus about z.
    Torus { major: f64, minor: f64 },
}

/// One low-frequency term of a blob's radius: `amplitude sin(direction . u + phase)`.
#[derive(Debug, Clone)]
pub(crate) struct Wave {
    pub direction: Vector3<f64>,
    pub phase: f64,
    pub amplitude: f64,
}

/// A node of the solid's expression tree.
#[derive(Debug, Clone)]
pub(crate) enum Node {
    /// A primitive at `centre` rotated by `rotation`.
    Prim { prim: Prim, centre: Point3<f64>, rotation: UnitQuaternion<f64> },
    /// A star-shaped blob: radius `radius (1 + sum of waves(u))` along unit direction `u`,
    /// scaled per axis by `stretch` (in the blob's rotated frame).
    Blob {
        centre: Point3<f64>,
        rotation: UnitQuaternion<f64>,
        radius: f64,
        stretch: Vector3<f64>,
        waves: Vec<Wave>,
    },
    /// Union (minimum).
    Union(Vec<Node>),
    /// Smooth union with blend radius `k` (polynomial smooth minimum).
    Blend(Vec<Node>, f64),
    /// `a` minus `b`.
    Difference(Box<Node>, Box<Node>),
}

impl Prim {
    fn sdf(&self, p: &Vector3<f64>) -> f64 {
        match self {
            Prim::Ellipsoid { radii } => {
                // Scaled-sphere approximation: exact on the surface, sign-correct everywhere.
                let q = p.component_div(radii);
                (q.norm() - 1.0) * radii.min()
            }
            Prim::RoundBox { half, round } => {
                let q = p.abs() - (half - Vector3::repeat(*round));
                let outside = q.map(|v| v.max(0.0)).norm();
                outside + q.max().min(0.0) - round
            }
            Prim::Capsule { half_length, radius } => {
                let z = p.z.clamp(-half_length, *half_length);
                (p - Vector3::new(0.0, 0.0, z)).norm() - radius
            }
            Prim::Cylinder { radius, half_height } => {
                let d = [(p.x * p.x + p.y * p.y).sqrt() - radius, p.z.abs() - half_height];
                d[0].max(d[1]).min(0.0) + (d[0].max(0.0).powi(2) + d[1].max(0.0).powi(2)).sqrt()
            }
            Prim::Torus { major, minor } => {
                let ring = (p.x * p.x + p.y * p.y).sqrt() - major;
                (ring * ring + p.z * p.z).sqrt() - minor
            }
        }
    }

    /// Radius of a ball about the primitive's centre containing it.
    fn reach(&self) -> f64 {
        match self {
            Prim::Ellipsoid { radii } => radii.max(),
            Prim::RoundBox { half, .. } => half.norm(),
            Prim::Capsule { half_length, radius } => half_length + radius,
            Prim::Cylinder { radius, half_height } => radius.hypot(*half_height),
            Prim::Torus { major, minor } => major + minor,
        }
    }
}

/// Polynomial smooth minimum of `a` and `b` with blend radius `k` (Quilez).
fn smooth_min(a: f64, b: f64, k: f64) -> f64 {
    let h = (0.5 + 0.5 * (b - a) / k).clamp(0.0, 1.0);
    b + (a - b) * h - k * h * (1.0 - h)
}

impl Node {
    /// The signed distance (or a sign-correct stand-in) at `p`.
    pub(crate) fn sdf(&self, p: &Point3<f64>) -> f64 {
        match self {
            Node::Prim { prim, centre, rotation } => {
                prim.sdf(&rotation.inverse_transform_vector(&(p - centre)))
            }
            Node::Blob { centre, rotation, radius, stretch, waves } => {
                let local = rotation.inverse_transform_vector(&(p - centre)).component_div(stretch);
                let r = local.norm();
                if r < 1e-12 {
                    return -radius * stretch.min();
                }
                let u = local / r;
                let shape = 1.0
                    + waves.iter().map(|w| w.amplitude * (w.direction.dot(&u) + w.phase).sin()).sum::<f64>();
                (r - radius * shape) * stretch.min()
            }
            Node::Union(children) => children.iter().map(|c| c.sdf(p)).fold(f64::INFINITY, f64::min),
            Node::Blend(children, k) => {
                let mut it = children.iter().map(|c| c.sdf(p));
                let first = it.next().unwrap_or(f64::INFINITY);
                it.fold(first, |a, b| smooth_min(a, b, *k))
            }
            Node::Difference(a, b) => a.sdf(p).max(-b.sdf(p)),
        }
    }

    /// An axis-aligned box `(min, max)` containing the solid.
    pub(crate) fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let ball = |c: &Point3<f64>, r: f64| (c - Vector3::repeat(r), c + Vector3::repeat(r));
        match self {
            Node::Prim { prim, centre, .. } => ball(centre, prim.reach()),
            Node::Blob { centre, radius, stretch, waves, .. } => {
                let shape = 1.0 + waves.iter().map(|w| w.amplitude.abs()).sum::<f64>();
                ball(centre, radius * shape * stretch.max())
            }
            Node::Union(children) | Node::Blend(children, _) => {
                let pad = if let Node::Blend(_, k) = self { *k } else { 0.0 };
                let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
                let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
                for c in children {
                    let (a, b) = c.bounds();
                    lo = lo.inf(&a);
                    hi = hi.sup(&b);
                }
                (lo - Vector3::repeat(pad), hi + Vector3::repeat(pad))
            }
            Node::Difference(a, _) => a.bounds(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(prim: Prim) -> Node {
        Node::Prim { prim, centre: Point3::new(0.1, 0.0, 0.0), rotation: UnitQuaternion::identity() }
    }

    #[test]
    fn primitives_vanish_on_their_surface() {
        let c = Point3::new(0.1, 0.0, 0.0);
        let cases = [
            (at(Prim::Ellipsoid { radii: Vector3::new(0.3, 0.2, 0.1) }), c + Vector3::new(0.0, 0.2, 0.0)),
            (
                at(Prim::RoundBox { half: Vector3::new(0.3, 0.2, 0.1), round: 0.02 }),
                c + Vector3::new(0.3, 0.0, 0.0),
            ),
            (at(Prim::Capsule { half_length: 0.2, radius: 0.05 }), c + Vector3::new(0.0, 0.0, 0.25)),
            (at(Prim::Cylinder { radius: 0.1, half_height: 0.2 }), c + Vector3::new(0.1, 0.0, 0.1)),
            (at(Prim::Torus { major: 0.2, minor: 0.05 }), c + Vector3::new(0.25, 0.0, 0.0)),
        ];
        for (node, p) in &cases {
            assert!(node.sdf(p).abs() < 1e-12, "{node:?} at {p}: {}", node.sdf(p));
            assert!(node.sdf(&c) < 0.0 || matches!(node, Node::Prim { prim: Prim::Torus { .. }, .. }));
            let (lo, hi) = node.bounds();
            assert!(
                p.coords
                    .iter()
                    .zip(lo.coords.iter().zip(hi.coords.iter()))
                    .all(|(v, (l, h))| l <= v && v <= h)
            );
        }
    }

    #[test]
    fn difference_and_blend_follow_their_parts() {
        let ball = |x: f64, r: f64| Node::Prim {
            prim: Prim::Ellipsoid { radii: Vector3::repeat(r) },
            centre: Point3::new(x, 0.0, 0.0),
            rotation: UnitQuaternion::identity(),
        };
        let hollow = Node::Difference(Box::new(ball(0.0, 0.5)), Box::new(ball(0.0, 0.3)));
        assert!(hollow.sdf(&Point3::origin()) > 0.0);
        assert!(hollow.sdf(&Point3::new(0.4, 0.0, 0.0)) < 0.0);
        let blend = Node::Blend(vec![ball(-0.3, 0.25), ball(0.3, 0.25)], 0.1);
        // The blend fills the waist between the balls that the plain union leaves open.
        let union = Node::Union(vec![ball(-0.3, 0.25), ball(0.3, 0.25)]);
        let waist = Point3::new(0.0, 0.0, 0.0);
        assert!(blend.sdf(&waist) < union.sdf(&waist));
    }
}
