//! Collision check `f_col` of Alg. 3 for the whole gripper.
//!
//! Every collision element of every link (palm, finger bodies, pads) is
//! checked against the object and scene points. Broad phase: a k-d tree ball
//! query around the element's oriented bounding box
//! ([`dexplan_geometry::robot::LinkBox`]). Narrow phase: a point collides when
//! it lies inside the element shrunk by the tolerance on every side (so points
//! touching a contact pad, which lies on the element's boundary, do not
//! count). Primitive elements (box, cylinder, sphere, capsule) are tested
//! exactly ([`Solid`]); meshes by their bounding box. With
//! `exact_collision = false` (the default) every element is its bounding box
//! (a 6 mm-radius cylindrical pad became a 12 mm cube whose edges
//! reach up to 2.5 mm beyond the pad, so a pad that rolled by ~10 degrees
//! about its own axis on a flat face, or crossed a convex surface, counted as
//! colliding although the pad itself does not penetrate; that margin makes
//! the grasps hold more often in the simulator, see `IsfSettings::exact_collision`).

use dexplan_geometry::robot::{HandConfig, HandModel, LinkBox, Shape};
use dexplan_geometry::{KdTree, OrientedBox};
use nalgebra::{Isometry3, Point3};

use super::fit::{IsfHand, IsfWorkspace};
use crate::error::Result;

/// An element's exact primitive shape, centred on its frame (URDF conventions:
/// cylinder and capsule axes along z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// Box with these half extents.
    Box {
        /// Half sizes along x, y, z (m).
        half: nalgebra::Vector3<f64>,
    },
    /// Cylinder about z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the length (m).
        half_length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// Capsule about z: all points within `radius` of the segment `z in [-half_length, half_length]`.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the length of the cylindrical part (m).
        half_length: f64,
    },
}

impl Solid {
    /// The solid of a primitive shape; `None` for meshes.
    pub fn of(shape: &Shape) -> Option<Self> {
        match *shape {
            Shape::Box { half_extents } => Some(Self::Box { half: half_extents }),
            Shape::Cylinder { radius, length } => Some(Self::Cylinder { radius, half_length: 0.5 * length }),
            Shape::Sphere { radius } => Some(Self::Sphere { radius }),
            Shape::Capsule { radius, length } => Some(Self::Capsule { radius, half_length: 0.5 * length }),
            Shape::Mesh { .. } => None,
        }
    }

    /// Whether `p` (element frame) lies inside the solid shrunk by `t` on every side.
    pub fn contains_shrunk(&self, p: &Point3<f64>, t: f64) -> bool {
        match *self {
            Self::Box { half } => (0..3).all(|k| p[k].abs() < half[k] - t),
            Self::Cylinder { radius, half_length } => {
                let r = radius - t;
                r > 0.0 && p.z.abs() < half_length - t && p.x * p.x + p.y * p.y < r * r
            }
            Self::Sphere { radius } => {
                let r = radius - t;
                r > 0.0 && p.coords.norm_squared() < r * r
            }
            Self::Capsule { radius, half_length } => {
                let r = radius - t;
                let z = p.z.clamp(-half_length, half_length);
                r > 0.0 && p.x * p.x + p.y * p.y + (p.z - z) * (p.z - z) < r * r
            }
        }
    }
}

/// Number of points of `tree` inside any of the boxes shrunk by `tolerance`
/// (a point inside several boxes counts once per box).
pub fn points_inside_boxes(boxes: &[OrientedBox], tree: &KdTree, tolerance: f64) -> usize {
    let mut count = 0;
    for b in boxes {
        let inner = b.inflated(-tolerance);
        if inner.half_extents.min() <= 0.0 {
            continue;
        }
        tree.for_each_within(&inner.center(), inner.half_extents.norm(), |i| {
            count += usize::from(inner.contains(&tree.points()[i]));
        });
    }
    count
}

/// Whether the gripper at `config` penetrates the object or any scene tree
/// deeper than `tolerance`; returns the number of penetrating points (a point
/// inside two elements counts twice). `exact`: primitives by their exact
/// shape, else every element by its bounding box.
pub fn gripper_collision(
    hand: &IsfHand,
    config: &HandConfig,
    trees: &[&KdTree],
    tolerance: f64,
    exact: bool,
    ws: &mut IsfWorkspace,
) -> Result<usize> {
    hand.posed_boxes(config, ws)?;
    let mut count = 0;
    for (k, b) in ws.boxes.iter().enumerate() {
        let solid = hand.solids()[k].filter(|_| exact);
        let Some((link_from_element, solid)) = solid else {
            count += trees
                .iter()
                .map(|t| points_inside_boxes(std::slice::from_ref(b), t, tolerance))
                .sum::<usize>();
            continue;
        };
        let inner = b.inflated(-tolerance);
        if inner.half_extents.min() <= 0.0 {
            continue;
        }
        let element_from_world = (ws.poses[hand.link_of_box(k)] * link_from_element).inverse();
        for t in trees {
            t.for_each_within(&inner.center(), inner.half_extents.norm(), |i| {
                count += usize::from(solid.contains_shrunk(&(element_from_world * t.points()[i]), tolerance));
            });
        }
    }
    Ok(count)
}

/// One box per collision element of every link (visual elements for links
/// without collision geometry): tight boxes for primitives, a PCA fit of the
/// vertices for meshes. Finer than one box per link, so a box never covers the
/// space between a pad and the finger body. Alongside, each primitive's exact
/// solid (in the element frame) for [`super::collision`].
#[allow(clippy::type_complexity)]
pub(super) fn element_boxes(
    hand: &HandModel,
) -> Result<(Vec<LinkBox>, Vec<Option<(Isometry3<f64>, Solid)>>)> {
    let mut out = Vec::new();
    let mut solids = Vec::new();
    for (l, link) in hand.robot().links().iter().enumerate() {
        let geoms = if link.collisions.is_empty() { &link.visuals } else { &link.collisions };
        for g in geoms {
            let pts = g.shape.hull_points();
            if pts.is_empty() {
                continue;
            }
            let local = match g.shape {
                dexplan_geometry::robot::Shape::Mesh { .. } => OrientedBox::from_points(&pts)?,
                _ => OrientedBox::from_points_in_frame(&nalgebra::UnitQuaternion::identity(), &pts)?,
            };
            out.push(LinkBox { link: l, in_link: local.transformed(&g.link_from_geometry) });
            solids.push(Solid::of(&g.shape).map(|s| (g.link_from_geometry, s)));
        }
    }
    Ok((out, solids))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cylinder_excludes_its_bounding_box_corners() {
        let c = Solid::Cylinder { radius: 0.006, half_length: 0.006 };
        assert!(c.contains_shrunk(&Point3::new(0.004, 0.0, 0.004), 0.001));
        // A box corner region: inside the 12 mm cube, 2 mm outside the cylinder.
        assert!(!c.contains_shrunk(&Point3::new(0.0055, 0.0055, 0.0), 0.001));
        // Within the tolerance of the surface: not a collision.
        assert!(!c.contains_shrunk(&Point3::new(0.0055, 0.0, 0.0), 0.001));
        assert!(!c.contains_shrunk(&Point3::new(0.0, 0.0, 0.0055), 0.001));
    }

    #[test]
    fn sphere_capsule_and_box_shrink_by_the_tolerance() {
        let s = Solid::Sphere { radius: 0.01 };
        assert!(s.contains_shrunk(&Point3::new(0.0085, 0.0, 0.0), 0.001));
        assert!(!s.contains_shrunk(&Point3::new(0.0095, 0.0, 0.0), 0.001));
        let cap = Solid::Capsule { radius: 0.005, half_length: 0.01 };
        assert!(cap.contains_shrunk(&Point3::new(0.0, 0.0, 0.013), 0.001));
        assert!(!cap.contains_shrunk(&Point3::new(0.003, 0.0, 0.013), 0.001));
        let b = Solid::Box { half: nalgebra::Vector3::new(0.01, 0.02, 0.03) };
        assert!(b.contains_shrunk(&Point3::new(0.0085, 0.0185, 0.0285), 0.001));
        assert!(!b.contains_shrunk(&Point3::new(0.0095, 0.0, 0.0), 0.001));
        assert!(!Solid::Sphere { radius: 0.001 }.contains_shrunk(&Point3::origin(), 0.002));
    }
}
