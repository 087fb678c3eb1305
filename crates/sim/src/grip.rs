//! What the hand does to the object at the end of a lift test: the contact
//! forces and the net wrench of the hand on the object about its centre of
//! mass, read from the tactile contacts ([`crate::sensors`]). Reported so a
//! lift verdict can be compared with another simulator's contact by contact
//! (`bench/lift_vs_mujoco.py`).

use nalgebra::{Point3, Vector3};

use crate::sensors::{Contactee, TactileContact};
use crate::world::ObjectId;

/// Hand-object contact forces and the hand's wrench on the object.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct GripReading {
    /// Hand-object contact points the solver used.
    pub contacts: usize,
    /// Sum of the normal forces (N).
    pub normal_force: f64,
    /// Sum of the friction force magnitudes (N).
    pub friction_force: f64,
    /// Net force of the hand on the object (N, world frame).
    pub force_on_object: [f64; 3],
    /// Net torque of the hand on the object about its centre of mass (N m, world frame).
    pub torque_on_object: [f64; 3],
    /// Normal force per touching hand link (URDF link index, N), by link index.
    pub link_normal_forces: Vec<(usize, f64)>,
}

impl GripReading {
    /// The reading of the contacts of `contacts` with object `obj`, whose centre of mass is `com`.
    pub fn from_contacts(contacts: &[TactileContact], obj: ObjectId, com: &Point3<f64>) -> Self {
        let mut r = Self::default();
        let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
        for c in contacts.iter().filter(|c| c.other == Contactee::Object(obj) && c.normal_force > 0.0) {
            r.contacts += 1;
            r.normal_force += c.normal_force;
            r.friction_force += c.tangential_force.norm();
            // The contact force on the link is minus the force on the object.
            let f = -c.force();
            force += f;
            torque += (c.point - com).cross(&f);
            match r.link_normal_forces.iter_mut().find(|(l, _)| *l == c.link) {
                Some(slot) => slot.1 += c.normal_force,
                None => r.link_normal_forces.push((c.link, c.normal_force)),
            }
        }
        r.link_normal_forces.sort_by_key(|(l, _)| *l);
        r.force_on_object = force.into();
        r.torque_on_object = torque.into();
        r
    }
}
