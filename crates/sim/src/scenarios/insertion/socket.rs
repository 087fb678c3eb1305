//! Static socket geometry and the peg collider of the insertion scenario.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

use super::{InsertionScenario, PegShape};
use crate::convert::iso_to;
use crate::error::Result;
use crate::world::{Material, World};

/// Wall thickness around the hole (m): wide enough that a peg that misses
/// lands on the socket's top face, not beside it.
const WALL: f64 = 0.03;
/// Sides of the polygonal socket of a cylindrical peg.
const CYLINDER_SIDES: usize = 16;

/// Adds the socket: hole centred at `centre` (mouth at `centre.z`), open upwards.
pub(super) fn add_socket(world: &mut World, s: &InsertionScenario, centre: &Point3<f64>) -> Result<()> {
    let m = Material { friction: 0.3, restitution: 0.0 };
    let d = s.hole_depth;
    let half_c = s.clearance / 2.0;
    let at = |x: f64, y: f64, z: f64| Isometry3::translation(centre.x + x, centre.y + y, centre.z + z);
    match s.peg {
        PegShape::Brick { half_x, half_y } => {
            let (a, b) = (half_x + half_c, half_y + half_c);
            let x_wall = Vector3::new(WALL / 2.0, b + WALL, d / 2.0);
            if s.incomplete {
                let low = Vector3::new(WALL / 2.0, b + WALL, d / 4.0);
                world.add_static_box(&at(a + WALL / 2.0, 0.0, -0.75 * d), low, m)?;
            } else {
                world.add_static_box(&at(a + WALL / 2.0, 0.0, -d / 2.0), x_wall, m)?;
            }
            world.add_static_box(&at(-a - WALL / 2.0, 0.0, -d / 2.0), x_wall, m)?;
            let y_wall = Vector3::new(a, WALL / 2.0, d / 2.0);
            world.add_static_box(&at(0.0, b + WALL / 2.0, -d / 2.0), y_wall, m)?;
            world.add_static_box(&at(0.0, -b - WALL / 2.0, -d / 2.0), y_wall, m)?;
            let floor = Vector3::new(a + WALL, b + WALL, WALL / 2.0);
            world.add_static_box(&at(0.0, 0.0, -d - WALL / 2.0), floor, m)?;
        }
        PegShape::Cylinder { radius } => {
            let r = radius + half_c;
            let step = std::f64::consts::TAU / CYLINDER_SIDES as f64;
            let half_len = (r + WALL) * (step / 2.0).tan() + 1e-4;
            for k in 0..CYLINDER_SIDES {
                let theta = step * k as f64;
                let c = r + WALL / 2.0;
                let mut pose = at(c * theta.cos(), c * theta.sin(), -d / 2.0);
                pose.rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
                world.add_static_box(&pose, Vector3::new(WALL / 2.0, half_len, d / 2.0), m)?;
            }
            let floor = Vector3::new(r + WALL, r + WALL, WALL / 2.0);
            world.add_static_box(&at(0.0, 0.0, -d - WALL / 2.0), floor, m)?;
        }
    }
    Ok(())
}

/// Adds the peg as a dynamic body at `world_from_peg` (centre of the peg),
/// without gravity (the F/T sensor is tared) and with the holder's mass
/// properties; returns its handle.
pub(super) fn add_peg(
    world: &mut World,
    s: &InsertionScenario,
    world_from_peg: &Isometry3<f64>,
) -> RigidBodyHandle {
    let h = s.peg_height / 2.0;
    // Holder inertia: the peg's mass on a 5 cm stick (radius of gyration 3.2 cm).
    let inertia = s.peg_mass * 1e-3;
    let props = MassProperties::new(Vector::ZERO, s.peg_mass, Vector::new(inertia, inertia, inertia));
    let body = RigidBodyBuilder::dynamic().pose(iso_to(world_from_peg)).gravity_scale(0.0).can_sleep(false);
    let handle = world.physics.bodies.insert(body);
    let collider = match s.peg {
        PegShape::Brick { half_x, half_y } => ColliderBuilder::cuboid(half_x, half_y, h),
        PegShape::Cylinder { radius } => {
            ColliderBuilder::cylinder(h, radius).rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
        }
    }
    .mass_properties(props)
    .friction(0.3)
    .restitution(0.0);
    world.physics.colliders.insert_with_parent(collider, handle, &mut world.physics.bodies);
    handle
}
