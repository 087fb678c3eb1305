//! Soft-finger contacts: the torsional friction of compliant finger pads.
//!
//! The thesis verified its grasps in MuJoCo (ch. 2-6), whose soft-finger
//! contacts (`condim` 4 or 6) resist twisting about the contact normal.
//! rapier's contacts are points: a pad touching a curved surface touches it
//! at one point, nothing resists twisting about that normal, and a two-finger
//! grasp pivots about its grasp axis under the object's weight. Real pads are
//! rubber: pressed on the object they flatten into a patch whose friction
//! resists twisting.
//!
//! Model (Hertz contact, Johnson, *Contact Mechanics*, ch. 4 and 5): a pad of
//! curvature radius `rho` ([`pad_radius`]: a cylinder's, sphere's or
//! capsule's radius; a flat box or mesh pad is taken as rounded by its
//! smallest half-extent) pressed with normal force `N` onto a locally flat
//! object makes a patch of radius `a = (3 N rho / (4 E*))^(1/3)`, at most
//! `rho`, with `E*` the pad's plane-strain modulus ([`PadSettings`]). Its
//! friction resists twisting up to `T = (3 pi / 16) mu a N` (Hertz pressure,
//! full slip). A manifold of several rigid contact points spread over `d`
//! already resists about `mu N d / 2`; the pad adds the difference, so a
//! contact resists twisting by the larger of the two.
//!
//! Sticking is an elastic twist spring between pad and object, damped, stiff
//! enough to hold a gravity torque within milliradians yet stable as an
//! explicit force at the physics step (all pad springs on the object together:
//! natural frequency `0.4 / dt` on the object's inertia about the normal); it
//! saturates at `T`, after which the anchor slides (the pad slips). Torques are applied to the object
//! and, opposite, to the hand link, before every step.

use std::collections::HashMap;

use nalgebra::Vector3;
use rapier3d_f64::prelude::*;

use crate::convert::{point_from, vec_from, vec_to};
use crate::hand::SimHand;
use crate::world::{ObjectId, World};

/// Material of the hand's pads for the soft-finger model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PadSettings {
    /// Plane-strain modulus `E* = E / (1 - nu^2)` of the pad rubber (Pa);
    /// default 2.7 MPa: polyurethane or silicone gripper pads of about
    /// Shore 60A (E = 2 MPa, nu = 0.5). `None` = rigid point contacts.
    pub modulus: Option<f64>,
}

impl Default for PadSettings {
    fn default() -> Self {
        Self { modulus: Some(2.7e6) }
    }
}

/// Curvature radius (m) of a hand collider for the patch model: the radius of
/// a sphere, capsule or cylinder; the smallest half-extent of a box or mesh.
pub fn pad_radius(shape: &dexplan_geometry::robot::Shape) -> f64 {
    use dexplan_geometry::robot::Shape;
    match shape {
        Shape::Sphere { radius } | Shape::Capsule { radius, .. } | Shape::Cylinder { radius, .. } => *radius,
        Shape::Box { half_extents } => half_extents.min(),
        Shape::Mesh { mesh, .. } => mesh.aabb().map_or(0.0, |b| 0.5 * b.extent().min()),
    }
}

/// Patch radius (m) and largest twisting torque (N m) of a pad of curvature
/// radius `rho` pressed with `normal_force` (friction `mu`, modulus `modulus`).
pub fn patch(rho: f64, normal_force: f64, mu: f64, modulus: f64) -> (f64, f64) {
    if !(rho > 0.0 && normal_force > 0.0 && modulus > 0.0) {
        return (0.0, 0.0);
    }
    let a = (3.0 * normal_force * rho / (4.0 * modulus)).cbrt().min(rho);
    (a, 3.0 * std::f64::consts::PI / 16.0 * mu * a * normal_force)
}

/// A pad contact of this step: key, link body, normal, torque limit, relative
/// twist rate, object inertia about the normal.
type Found = ((ColliderHandle, ColliderHandle, usize), RigidBodyHandle, Vector3<f64>, f64, f64, f64);

/// One sticking pad contact: its twist (rad) since it last slipped.
#[derive(Debug, Clone, Copy)]
struct Twist {
    angle: f64,
    seen: bool,
}

/// The torsional friction of the pads of one hand on one object.
#[derive(Debug)]
pub(crate) struct PadFriction {
    modulus: f64,
    twists: HashMap<(ColliderHandle, ColliderHandle, usize), Twist>,
    /// Bodies torqued at the last step (their torques are reset first).
    torqued: Vec<RigidBodyHandle>,
    /// Sum of the pad torques on the object at the last step (N m, world).
    torque_on_object: Vector3<f64>,
}

impl PadFriction {
    /// `None` for rigid point contacts.
    pub(crate) fn new(settings: &PadSettings) -> Option<Self> {
        let modulus = settings.modulus.filter(|m| m.is_finite() && *m > 0.0)?;
        Some(Self {
            modulus,
            twists: HashMap::new(),
            torqued: Vec::new(),
            torque_on_object: Vector3::zeros(),
        })
    }

    /// Total pad torque on the object at the last step (N m, world frame).
    pub(crate) fn torque_on_object(&self) -> Vector3<f64> {
        self.torque_on_object
    }

    /// Computes and applies the pad torques from the contacts of the last
    /// step; call right before [`World::step`].
    pub(crate) fn before_step(&mut self, world: &mut World, hand: &SimHand, obj: ObjectId) {
        let dt = world.settings.dt;
        let phys = &mut world.physics;
        for h in self.torqued.drain(..) {
            if let Some(b) = phys.bodies.get_mut(h) {
                b.reset_torques(false);
            }
        }
        self.torque_on_object = Vector3::zeros();
        self.twists.values_mut().for_each(|t| t.seen = false);
        let Some(object) = phys.bodies.get(obj.0) else { return };
        let w_obj = vec_from(object.angvel());
        let inv_inertia = object.mass_properties().effective_world_inv_inertia;
        // Pad contacts: (key, link body, normal, torque limit, relative twist rate, object inertia about n).
        let mut found: Vec<Found> = Vec::new();
        for pair in phys.narrow_phase.contact_pairs() {
            let pad = match (hand.collider_link(pair.collider1), hand.collider_link(pair.collider2)) {
                (Some(_), None) => pair.collider1,
                (None, Some(_)) => pair.collider2,
                _ => continue,
            };
            let other = if pad == pair.collider1 { pair.collider2 } else { pair.collider1 };
            if phys.colliders.get(other).and_then(|c| c.parent()) != Some(obj.0) {
                continue;
            }
            let Some(link_body) = phys.colliders.get(pad).and_then(|c| c.parent()) else { continue };
            let rho = hand.collider_pad_radius(pad);
            for (k, m) in pair.solver_manifolds().iter().enumerate() {
                let mut normal_force = 0.0;
                let mut points = [Vector3::zeros(); 8];
                let mut np = 0;
                for c in &m.data.solver_contacts {
                    let Some(p) = m.points.get(c.contact_indices()[0] as usize) else { continue };
                    normal_force += (p.data.impulse / dt).max(0.0);
                    if np < points.len() {
                        let (a, b) = m.data.solver_contact_world_points(c, &phys.bodies);
                        points[np] = point_from((a + b) * 0.5).coords;
                        np += 1;
                    }
                }
                let mu = m.data.friction;
                let mut spread: f64 = 0.0;
                for i in 0..np {
                    for j in i + 1..np {
                        spread = spread.max((points[i] - points[j]).norm());
                    }
                }
                let (_, patch_torque) = patch(rho, normal_force, mu, self.modulus);
                let limit = (patch_torque - 0.5 * mu * normal_force * spread).max(0.0);
                let n = vec_from(m.data.normal);
                let inv = vec_from(inv_inertia * vec_to(&n)).dot(&n);
                if limit <= 0.0 || !(inv > 0.0 && inv.is_finite()) {
                    continue;
                }
                let w_link = phys.bodies.get(link_body).map_or(Vector3::zeros(), |b| vec_from(b.angvel()));
                let omega = (w_obj - w_link).dot(&n);
                found.push(((pair.collider1, pair.collider2, k), link_body, n, limit, omega, 1.0 / inv));
            }
        }
        // The springs of all pad contacts act on the object together: each gets 1/count of the
        // stiffness and damping that keep the explicit update stable (0.4 / dt natural frequency).
        let count = found.len().max(1) as f64;
        let mut torques: Vec<(RigidBodyHandle, Vector3<f64>)> = Vec::with_capacity(2 * found.len());
        for (key, link_body, n, limit, omega, inertia) in found {
            let stiffness = inertia * (0.4 / dt).powi(2) / count;
            let damping = 0.4 * inertia / dt / count;
            let twist = self.twists.entry(key).or_insert(Twist { angle: 0.0, seen: true });
            twist.seen = true;
            twist.angle += omega * dt;
            if stiffness * twist.angle.abs() > limit {
                twist.angle = limit / stiffness * twist.angle.signum();
            }
            let tau = (-stiffness * twist.angle - damping * omega).clamp(-limit, limit);
            torques.push((obj.0, n * tau));
            torques.push((link_body, -n * tau));
            self.torque_on_object += n * tau;
        }
        self.twists.retain(|_, t| t.seen);
        for (h, t) in torques {
            if let Some(b) = phys.bodies.get_mut(h) {
                b.add_torque(vec_to(&t), true);
                if !self.torqued.contains(&h) {
                    self.torqued.push(h);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_patch_grows_with_the_cube_root_of_the_load_and_is_capped_by_the_pad() {
        let (a1, t1) = patch(0.006, 20.0, 0.9, 2.7e6);
        // Hertz: a = (3 N rho / 4 E*)^(1/3) = (3 * 20 * 0.006 / 1.08e7)^(1/3) = 3.22 mm.
        assert!((a1 - 3.2183e-3).abs() < 1e-6, "{a1}");
        // An eight times softer pad: twice the patch, twice the torque at the same load.
        let (a_hard, t_hard) = patch(0.02, 20.0, 0.9, 2.7e6);
        let (a_soft, t_soft) = patch(0.02, 20.0, 0.9, 2.7e6 / 8.0);
        assert!((a_soft / a_hard - 2.0).abs() < 1e-9 && (t_soft / t_hard - 2.0).abs() < 1e-9);
        // Eight times the load on a large pad: twice the patch, sixteen times the torque.
        let (a_big, t_big) = patch(0.1, 20.0, 0.9, 2.7e6);
        let (a_big8, t_big8) = patch(0.1, 160.0, 0.9, 2.7e6);
        assert!((a_big8 / a_big - 2.0).abs() < 1e-9 && (t_big8 / t_big - 16.0).abs() < 1e-9);
        assert!((t1 - 3.0 * std::f64::consts::PI / 16.0 * 0.9 * a1 * 20.0).abs() < 1e-12);
        let (capped, _) = patch(0.001, 1e4, 0.9, 2.7e6);
        assert_eq!(capped, 0.001);
        assert_eq!(patch(0.006, 0.0, 0.9, 2.7e6), (0.0, 0.0));
    }
}
