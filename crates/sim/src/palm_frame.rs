//! The moving palm frame of the lift test (issue 6 throughput): the hand's
//! root is fixed ([`SimHand::build_fixed`]) and the palm's commanded
//! translation is applied to everything else, with the opposite sign.
//!
//! The lift test of thesis ch. 2-6 only moves the palm along a prescribed
//! path (approach along the approach axis, lift +z, optional shake) at a
//! fixed orientation. In the palm's translating, non-rotating frame that is
//! the same physics with the hand on a fixed root: any scenery (ground or
//! table) would move along `-d(t)`, where `d(t)` is the palm displacement,
//! and every dynamic body feels gravity plus the uniform
//! fictitious force `-m a_palm(t)`. The fictitious force is applied exactly
//! in discrete form: with `v_k` the palm velocity over step `k`, each free
//! object's velocity changes by `-(v_k - v_(k-1))` and each dynamic hand link
//! gets the force `-m (v_k - v_(k-1)) / dt` for that step. Reported poses,
//! contact points and slip are mapped back to the world frame by adding
//! `d(t)`. Dropping the 3-DOF arm joint takes the BarrettHand multibody from
//! 11 to 8 DOFs; rapier rebuilds its mass matrix every substep.
//!
//! The palm path is the commanded target filtered by the model of the arm
//! servo ([`HandSimSettings::arm_hz`], critically damped, acceleration-based
//! as rapier's motor, integrated implicitly at the solver substep), so it
//! lags the target like the arm mode's palm does. Unlike the arm mode it
//! follows that path exactly, whatever the contact loads; the arm servo's
//! deflection under the grasp forces (well below 0.1 mm for the built-in
//! hands) is absent, and so is the hand's yielding to the scenery: a finger
//! pressed on the kinematic table meets unbounded resistance (a BarrettHand
//! closing on a sphere on the table squeezed it out with 2 kN), so the lift
//! test uses this frame only without a table: there is no scenery to move.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use rapier3d_f64::prelude::*;

use crate::convert::{vec_from, vec_to};
use crate::hand::{HandSimSettings, SimHand};
use crate::world::World;

/// Frame bookkeeping of a lift test run on a fixed-root hand.
#[derive(Debug, Clone)]
pub(crate) struct PalmFrame {
    /// World palm position at the start (the frame origin).
    start: Point3<f64>,
    /// Commanded world palm position.
    target: Point3<f64>,
    /// Modelled world palm position and velocity (the arm servo's state).
    pos: Point3<f64>,
    vel: Vector3<f64>,
    /// Palm velocity over the last step (discrete, `(p_k+1 - p_k) / dt`).
    step_vel: Vector3<f64>,
    /// Servo stiffness (1/s^2) and damping (1/s).
    k: f64,
    d: f64,
    dt: f64,
    substeps: usize,
    /// Dynamic hand bodies and their masses.
    links: Vec<(RigidBodyHandle, f64)>,
}

impl PalmFrame {
    /// The frame of `hand` (built with [`SimHand::build_fixed`]) in `world`,
    /// starting at rest at the palm's current position.
    pub(crate) fn new(world: &World, hand: &SimHand, settings: &HandSimSettings) -> Self {
        let start = Point3::from(hand.palm_pose(world).translation.vector);
        let root = hand.root_body();
        let mut links: Vec<(RigidBodyHandle, f64)> = Vec::new();
        for &h in &hand.link_body {
            if h != root && !links.iter().any(|(l, _)| *l == h) {
                links.push((h, world.physics.bodies[h].mass()));
            }
        }
        let w = std::f64::consts::TAU * settings.arm_hz;
        Self {
            start,
            target: start,
            pos: start,
            vel: Vector3::zeros(),
            step_vel: Vector3::zeros(),
            k: w * w,
            d: 2.0 * w,
            dt: world.settings.dt,
            substeps: world.settings.substeps,
            links,
        }
    }

    /// Sets the commanded world palm position (held until the next call).
    pub(crate) fn set_target(&mut self, target: &Point3<f64>) {
        self.target = *target;
    }

    /// Palm displacement `d(t)` from the start (world frame) after the last step.
    pub(crate) fn displacement(&self) -> Vector3<f64> {
        self.pos - self.start
    }

    /// Maps a pose of the simulated (palm) frame to the world frame.
    pub(crate) fn to_world(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        Translation3::from(self.displacement()) * pose
    }

    /// Advances the palm model by one step and applies the frame motion to
    /// the world: call right before [`World::step`].
    pub(crate) fn before_step(&mut self, world: &mut World) {
        let h = self.dt / self.substeps as f64;
        let old = self.pos;
        for _ in 0..self.substeps {
            // Implicit Euler of a = k (target - x) - d v, per axis.
            self.vel =
                (self.vel + (self.target - self.pos) * (h * self.k)) / (1.0 + h * self.d + h * h * self.k);
            self.pos += self.vel * h;
        }
        let v = (self.pos - old) / self.dt;
        let dv = v - self.step_vel;
        self.step_vel = v;
        let bodies = &mut world.physics.bodies;
        for (_, h) in &world.objects {
            if let Some(b) = bodies.get_mut(*h) {
                let lin = vec_from(b.linvel()) - dv;
                b.set_linvel(vec_to(&lin), true);
            }
        }
        let force = -dv / self.dt;
        for (h, m) in &self.links {
            if let Some(b) = bodies.get_mut(*h) {
                b.reset_forces(false);
                b.add_force(vec_to(&(force * *m)), true);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use dexplan_geometry::robot::HandModel;
    use nalgebra::Isometry3;

    use crate::hand::{HandSimSettings, SimHand};
    use crate::world::{World, WorldSettings};

    /// Multibody DOFs of the BarrettHand built with and without the arm.
    fn ndofs(fixed: bool) -> usize {
        let hand = HandModel::builtin("barrett-bh8-282").unwrap();
        let mut world = World::new(WorldSettings::default()).unwrap();
        let config = hand.initial_config(Isometry3::translation(0.0, 0.0, 0.5));
        let s = HandSimSettings::default();
        let sim = if fixed {
            SimHand::build_fixed(&mut world, &hand, &config, &s).unwrap()
        } else {
            SimHand::build(&mut world, &hand, &config, &s).unwrap()
        };
        world.step();
        let link = *world.physics.multibody_joints.rigid_body_link(sim.root_body()).unwrap();
        world.physics.multibody_joints.get_multibody(link.multibody).unwrap().ndofs()
    }

    #[test]
    fn the_fixed_root_drops_the_three_arm_dofs() {
        assert_eq!(ndofs(false), 11);
        assert_eq!(ndofs(true), 8);
    }
}
