//! Sensors: tactile contacts per link (points, normals, normal and
//! tangential forces: the 1-D distributive tactile sensing of thesis
//! ch. 7-9), a wrist force/torque sensor, object pose ("vision" of ch. 7-9)
//! and optional seeded noise.
//!
//! Forces are read from the contacts the solver used in the last step
//! (each manifold's solver contacts, not every manifold point: stale points
//! keep old impulses). Normal force = accumulated normal impulse / dt; the
//! friction impulse stored is that of the last substep, hence scaled by the
//! substep count. Worlds use rapier's per-contact Coulomb friction model so
//! that every contact carries its own friction force (the default model
//! shares one value per group of 4 points). With the default 3 substeps the
//! hand-object forces of a held box balance its weight to 1e-9 relative
//! (test `tactile_forces_balance_gravity_while_held`); with a single substep
//! the readout includes stabilisation impulses and is not reliable.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{Rng, RngExt};
use rapier3d_f64::prelude::*;

use crate::convert::{point_from, vec_from};
use crate::hand::SimHand;
use crate::world::{ObjectId, World};

/// What a hand link touches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contactee {
    /// A free object.
    Object(ObjectId),
    /// Another link of the same hand (URDF link index).
    HandLink(usize),
    /// Static scenery (ground, table, bin) or an unknown body.
    Static,
}

/// One tactile contact on a hand link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TactileContact {
    /// URDF link index of the touched link.
    pub link: usize,
    /// What it touches.
    pub other: Contactee,
    /// Contact point (world frame).
    pub point: Point3<f64>,
    /// Unit contact normal pointing into the link (the direction of the
    /// normal force on the link), world frame.
    pub normal: Vector3<f64>,
    /// Normal force on the link (N, >= 0).
    pub normal_force: f64,
    /// Friction force on the link (N, world frame, orthogonal to `normal`).
    pub tangential_force: Vector3<f64>,
}

impl TactileContact {
    /// Total contact force on the link (N, world frame).
    pub fn force(&self) -> Vector3<f64> {
        self.normal * self.normal_force + self.tangential_force
    }
}

/// A force/torque pair.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3<f64>,
    /// Torque (N m) about the stated reference point.
    pub torque: Vector3<f64>,
}

/// Fills `out` with the tactile contacts of `hand` from the last step
/// (cleared first; reuse the vector across steps to avoid allocation).
pub fn tactile_contacts(world: &World, hand: &SimHand, out: &mut Vec<TactileContact>) {
    out.clear();
    let dt = world.settings.dt;
    let substeps = world.settings.substeps as f64;
    let bodies = &world.physics.bodies;
    let object_of = |c: ColliderHandle| {
        let parent = world.physics.colliders.get(c).and_then(|c| c.parent());
        match parent {
            Some(b) if world.objects.iter().any(|(_, h)| *h == b) => Contactee::Object(ObjectId(b)),
            _ => Contactee::Static,
        }
    };
    for pair in world.physics.narrow_phase.contact_pairs() {
        let l1 = hand.collider_link(pair.collider1);
        let l2 = hand.collider_link(pair.collider2);
        if l1.is_none() && l2.is_none() {
            continue;
        }
        for m in pair.solver_manifolds() {
            let n = vec_from(m.data.normal);
            for c in &m.data.solver_contacts {
                let k = c.contact_indices()[0] as usize;
                let Some(p) = m.points.get(k) else { continue };
                let fn_mag = (p.data.impulse / dt).max(0.0);
                // Last substep's friction impulse on collider 1's body, as a force.
                let ft1 = vec_from(p.data.warmstart_tangent_world) * (substeps / dt);
                let (a, b) = m.data.solver_contact_world_points(c, bodies);
                let point = point_from((a + b) * 0.5);
                if let Some(link) = l1 {
                    let other = l2.map_or_else(|| object_of(pair.collider2), Contactee::HandLink);
                    out.push(TactileContact {
                        link,
                        other,
                        point,
                        normal: -n,
                        normal_force: fn_mag,
                        tangential_force: ft1,
                    });
                }
                if let Some(link) = l2 {
                    let other = l1.map_or_else(|| object_of(pair.collider1), Contactee::HandLink);
                    out.push(TactileContact {
                        link,
                        other,
                        point,
                        normal: n,
                        normal_force: fn_mag,
                        tangential_force: -ft1,
                    });
                }
            }
        }
    }
}

/// Sum of the normal force magnitudes per link (`out` has one slot per URDF link).
pub fn link_normal_forces(contacts: &[TactileContact], out: &mut [f64]) {
    out.iter_mut().for_each(|f| *f = 0.0);
    for c in contacts {
        if let Some(slot) = out.get_mut(c.link) {
            *slot += c.normal_force;
        }
    }
}

/// Wrist force/torque: the external contact wrench on the hand about the
/// palm origin, in the palm frame (the quasi-static reading of a wrist
/// sensor on a gravity-compensated hand; hand-internal contacts cancel).
pub fn wrist_wrench(contacts: &[TactileContact], world_from_palm: &Isometry3<f64>) -> Wrench {
    let o = world_from_palm.translation.vector;
    let mut w = Wrench::default();
    for c in contacts.iter().filter(|c| !matches!(c.other, Contactee::HandLink(_))) {
        let f = c.force();
        w.force += f;
        w.torque += (c.point.coords - o).cross(&f);
    }
    let r = world_from_palm.rotation.inverse();
    Wrench { force: r * w.force, torque: r * w.torque }
}

/// Standard deviations of additive Gaussian sensor noise (0 = exact).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorNoise {
    /// Joint encoder noise (rad or m).
    pub joint_position: f64,
    /// Joint velocity noise (rad/s or m/s).
    pub joint_velocity: f64,
    /// Tactile normal-force noise (N), applied per contact, result clamped at 0.
    pub force: f64,
    /// Object position noise (m).
    pub object_position: f64,
    /// Object orientation noise (rad, about a random axis).
    pub object_rotation: f64,
}

fn gauss(rng: &mut impl Rng) -> f64 {
    // Box-Muller; u1 in (0, 1].
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl SensorNoise {
    /// Adds noise to joint readings in place.
    pub fn joints(&self, q: &mut [f64], qd: &mut [f64], rng: &mut impl Rng) {
        for v in q.iter_mut() {
            *v += self.joint_position * gauss(rng);
        }
        for v in qd.iter_mut() {
            *v += self.joint_velocity * gauss(rng);
        }
    }

    /// Adds noise to tactile normal forces in place.
    pub fn tactile(&self, contacts: &mut [TactileContact], rng: &mut impl Rng) {
        for c in contacts {
            c.normal_force = (c.normal_force + self.force * gauss(rng)).max(0.0);
        }
    }

    /// A noisy copy of an object pose.
    pub fn object_pose(&self, pose: &Isometry3<f64>, rng: &mut impl Rng) -> Isometry3<f64> {
        let dp = Vector3::new(gauss(rng), gauss(rng), gauss(rng)) * self.object_position;
        let axis = Vector3::new(gauss(rng), gauss(rng), gauss(rng));
        let rot = nalgebra::UnitQuaternion::from_scaled_axis(
            axis.try_normalize(1e-12).unwrap_or(Vector3::x()) * self.object_rotation * gauss(rng),
        );
        Isometry3::from_parts((pose.translation.vector + dp).into(), rot * pose.rotation)
    }
}
