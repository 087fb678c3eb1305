//! A `HandModel` as a rapier reduced-coordinate multibody: a fixed anchor,
//! a 3-DOF translational "arm" joint carrying the hand root, and one
//! revolute/prismatic joint per movable URDF joint with its limits; links
//! joined by fixed joints share one body. Mimic joints (the BarrettHand's
//! distal and spread couplings, thesis ch. 4-6) become rapier DOF
//! couplings `q_f = m q_l + c`, enforced by the solver.
//!
//! Masses: a link group with URDF inertials gets their total mass spread
//! over its colliders at uniform density (or a point mass at the URDF centre
//! of mass when it has no collider); groups without inertials use
//! [`HandSimSettings::density`]. The hand is gravity-compensated (gravity
//! scale 0), as by the arm of a real system; the object feels gravity.
//!
//! The palm orientation is fixed during a run (the arm joint is
//! translational); the arm's target positions are world-frame palm
//! positions. [`SimHand::build_fixed`] leaves the arm out and fixes the
//! hand root in place (8 instead of 11 multibody DOFs for the BarrettHand):
//! the lift test moves the palm by moving everything else
//! ([`crate::palm_frame`]). Control laws are in [`crate::control`].

use std::collections::HashMap;

use dexplan_geometry::robot::{HandConfig, HandModel, JointKind, Shape};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

use crate::control::{JointCommand, ServoGains};
use crate::convert::{iso_from, iso_to, point_to};
use crate::error::{Result, SimError};
use crate::world::{Material, World};

/// Settings of a simulated hand.
#[derive(Debug, Clone, PartialEq)]
pub struct HandSimSettings {
    /// Density (kg/m^3) of link groups without URDF inertials.
    pub density: f64,
    /// Surface material of the hand links.
    pub material: Material,
    /// Joint servo gains (acceleration-based, mass-independent).
    pub gains: ServoGains,
    /// Effort limit (N or N m) for joints whose URDF gives none.
    pub default_effort: f64,
    /// Natural frequency (Hz) of the arm's position servo.
    pub arm_hz: f64,
    /// Force limit (N) of each arm axis.
    pub arm_max_force: f64,
    /// Pad compliance of the soft-finger contacts of the lift test ([`crate::pad`]).
    pub pads: crate::pad::PadSettings,
    /// Largest force (N) a DOF's servo may push each of its fingertips with:
    /// the URDF effort is lowered to this force times the DOF's lever at the
    /// built configuration ([`crate::finger_force`]). `None` keeps the URDF
    /// efforts (torque-commanding controllers want those).
    pub max_fingertip_force: Option<f64>,
}

impl Default for HandSimSettings {
    fn default() -> Self {
        Self {
            density: 1000.0,
            material: Material { friction: 1.0, restitution: 0.0 },
            gains: ServoGains::default(),
            default_effort: 10.0,
            arm_hz: 20.0,
            arm_max_force: 1000.0,
            pads: crate::pad::PadSettings::default(),
            max_fingertip_force: None,
        }
    }
}

/// One simulated movable URDF joint.
#[derive(Debug, Clone)]
pub(crate) struct SimJoint {
    /// URDF joint index.
    pub(crate) joint: usize,
    /// The multibody link (child body) of the joint.
    pub(crate) handle: MultibodyJointHandle,
    /// Spatial axis of the coordinate (0 = LinX, 3 = AngX).
    pub(crate) axis: JointAxis,
    /// Driving actuated DOF, multiplier and offset.
    pub(crate) dof: usize,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
    /// Whether this joint is the DOF's driving joint (it carries the motor).
    pub(crate) leader: bool,
    /// Effort limit (N or N m).
    pub(crate) effort: f64,
    /// Velocity limit (rad/s or m/s), 0 when unknown.
    pub(crate) velocity: f64,
}

/// A hand inside a [`World`].
#[derive(Debug, Clone)]
pub struct SimHand {
    pub(crate) model: HandModel,
    /// The arm joint (`None` for a hand built with a fixed root).
    pub(crate) arm: Option<MultibodyJointHandle>,
    /// Rapier body of every URDF link, and `body_from_link`.
    pub(crate) link_body: Vec<RigidBodyHandle>,
    pub(crate) body_from_link: Vec<Isometry3<f64>>,
    pub(crate) joints: Vec<SimJoint>,
    /// Leader joint (index into `joints`) of every DOF.
    pub(crate) dof_leader: Vec<usize>,
    pub(crate) collider_link: HashMap<ColliderHandle, usize>,
    /// Curvature radius of every hand collider ([`crate::pad::pad_radius`]).
    pub(crate) collider_radius: HashMap<ColliderHandle, f64>,
    pub(crate) world_from_anchor: Isometry3<f64>,
    pub(crate) commands: Vec<JointCommand>,
    pub(crate) servos: Vec<crate::control::Servo>,
    pub(crate) settings: HandSimSettings,
    /// Sum over the fingertips of the force the DOF servos can push them with (N).
    pub(crate) grip_force: f64,
}

pub(crate) fn shape_collider(shape: &Shape, link: &str) -> Result<(SharedShape, Isometry3<f64>)> {
    Ok(match shape {
        Shape::Box { half_extents: h } => (SharedShape::cuboid(h.x, h.y, h.z), Isometry3::identity()),
        Shape::Sphere { radius } => (SharedShape::ball(*radius), Isometry3::identity()),
        Shape::Capsule { radius, length } => {
            (SharedShape::capsule_z(length / 2.0, *radius), Isometry3::identity())
        }
        Shape::Cylinder { radius, length } => {
            // A convex prism of CYLINDER_SEGMENTS sides along z (URDF axis): parry's round
            // cylinder touches a flat or convex face at a single point, so a two-jaw grasp
            // pivots freely about the jaw axis; the prism's edges give line contacts with
            // friction against that rotation (issue 6: held fraction of curved-pad grasps).
            let (r, h) = (*radius, length / 2.0);
            let mut pts = Vec::with_capacity(2 * CYLINDER_SEGMENTS);
            for i in 0..CYLINDER_SEGMENTS {
                let a = std::f64::consts::TAU * i as f64 / CYLINDER_SEGMENTS as f64;
                for z in [-h, h] {
                    pts.push(Vector::new(r * a.cos(), r * a.sin(), z));
                }
            }
            let prism = SharedShape::convex_hull(&pts).ok_or_else(|| SimError::Robot {
                robot: String::new(),
                message: format!("link '{link}': degenerate cylinder (radius {r}, length {length})"),
            })?;
            (prism, Isometry3::identity())
        }
        Shape::Mesh { mesh, .. } => (crate::link_mesh::mesh_collider(mesh, link)?, Isometry3::identity()),
    })
}

/// Sides of the prism that stands in for a URDF cylinder (24: the flats lie within
/// 0.9% of the radius of the round surface).
const CYLINDER_SEGMENTS: usize = 24;

/// Rotation taking the x axis onto `axis`.
fn x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI))
}

impl SimHand {
    /// Builds the hand into `world` at `config` (palm pose and actuated DOFs);
    /// every DOF starts in position control holding `config.q`, the arm holds
    /// the palm where it is.
    pub fn build(
        world: &mut World,
        model: &HandModel,
        config: &HandConfig,
        settings: &HandSimSettings,
    ) -> Result<Self> {
        Self::build_with(world, model, config, settings, true)
    }

    /// Builds the hand like [`SimHand::build`] but without the arm: the hand
    /// root is a fixed body at `config.palm` (the palm cannot move;
    /// [`SimHand::set_palm_target`] fails). The multibody has only the
    /// finger DOFs, which makes every step cheaper (the mass matrix rebuilt
    /// every substep grows with the square of the DOF count).
    pub fn build_fixed(
        world: &mut World,
        model: &HandModel,
        config: &HandConfig,
        settings: &HandSimSettings,
    ) -> Result<Self> {
        Self::build_with(world, model, config, settings, false)
    }

    fn build_with(
        world: &mut World,
        model: &HandModel,
        config: &HandConfig,
        settings: &HandSimSettings,
        with_arm: bool,
    ) -> Result<Self> {
        let robot = model.robot();
        let rerr = |message: String| SimError::Robot { robot: robot.name().to_string(), message };
        if config.q.len() != robot.num_dofs() {
            return Err(rerr(format!(
                "configuration has {} DOFs, the hand has {}",
                config.q.len(),
                robot.num_dofs()
            )));
        }
        if !config.q.iter().all(|v| v.is_finite())
            || !config.palm.to_homogeneous().iter().all(|v| v.is_finite())
        {
            return Err(rerr("configuration has a non-finite value".into()));
        }
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        model.link_poses(config, &mut poses)?;
        let world_from_root = model.world_from_root(config);
        let world_from_anchor = world_from_root;
        let n = robot.num_links();
        // Body groups: a link starts a body unless its parent joint is fixed.
        let mut owner = vec![0usize; n];
        let mut body_from_link = vec![Isometry3::identity(); n];
        for l in 1..n {
            let j = &robot.joints()[robot.links()[l].parent_joint.expect("non-root link has a parent joint")];
            if j.kind == JointKind::Fixed {
                owner[l] = owner[j.parent];
                body_from_link[l] = body_from_link[j.parent] * j.parent_from_joint;
            } else {
                owner[l] = l;
            }
        }
        let phys = &mut world.physics;
        let anchor =
            with_arm.then(|| phys.bodies.insert(RigidBodyBuilder::fixed().pose(iso_to(&world_from_anchor))));
        let mut body_of = vec![None; n];
        let mut collider_link = HashMap::new();
        let mut collider_radius = HashMap::new();
        for l in 0..n {
            if owner[l] != l {
                continue;
            }
            let members: Vec<usize> = (0..n).filter(|&m| owner[m] == l).collect();
            let world_from_body = poses[l];
            let builder =
                if l == 0 && !with_arm { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            let body = phys
                .bodies
                .insert(builder.pose(iso_to(&world_from_body)).gravity_scale(0.0).can_sleep(false));
            let mut parts = Vec::new();
            for &m in &members {
                for g in &robot.links()[m].collisions {
                    let (shape, geometry_from_shape) = shape_collider(&g.shape, &robot.links()[m].name)?;
                    let rho = crate::pad::pad_radius(&g.shape);
                    parts.push((
                        m,
                        shape,
                        body_from_link[m] * g.link_from_geometry * geometry_from_shape,
                        rho,
                    ));
                }
            }
            let volume: f64 = parts.iter().map(|(_, s, _, _)| s.mass_properties(1.0).mass()).sum();
            let urdf_mass: f64 =
                members.iter().filter_map(|&m| robot.links()[m].inertial.map(|i| i.mass)).sum();
            let has_inertial = members.iter().any(|&m| robot.links()[m].inertial.is_some());
            let density = if has_inertial && volume > 0.0 { urdf_mass / volume } else { settings.density };
            for (m, shape, pose, rho) in parts {
                let col = ColliderBuilder::new(shape)
                    .position(iso_to(&pose))
                    .density(density)
                    .friction(settings.material.friction)
                    .restitution(settings.material.restitution);
                let h = phys.colliders.insert_with_parent(col, body, &mut phys.bodies);
                collider_link.insert(h, m);
                collider_radius.insert(h, rho);
            }
            if volume <= 0.0 {
                // No collider: a point-like mass at the URDF centre of mass.
                let mass = if has_inertial { urdf_mass.max(1e-3) } else { 1e-2 };
                let com = members
                    .iter()
                    .find_map(|&m| robot.links()[m].inertial.map(|i| body_from_link[m] * i.center_of_mass))
                    .unwrap_or_else(Point3::origin);
                let r2 = 1e-4; // (1 cm)^2
                let mp = MassProperties::new(point_to(&com), mass, Vector::splat(0.4 * mass * r2));
                if let Some(b) = phys.bodies.get_mut(body) {
                    b.set_additional_mass_properties(mp, true);
                }
            }
            body_of[l] = Some(body);
        }
        let link_body: Vec<RigidBodyHandle> =
            (0..n).map(|l| body_of[owner[l]].expect("every group owner has a body")).collect();
        // Arm: anchor -> root body, three free translations.
        let mut arm = None;
        if let Some(anchor) = anchor {
            let mut arm_joint = GenericJointBuilder::new(JointAxesMask::ANG_AXES).build();
            let arm_k = (std::f64::consts::TAU * settings.arm_hz).powi(2);
            let arm_d = 2.0 * std::f64::consts::TAU * settings.arm_hz;
            for ax in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ] {
                arm_joint
                    .set_motor_position(ax, 0.0, arm_k, arm_d)
                    .set_motor_max_force(ax, settings.arm_max_force);
            }
            arm = Some(
                phys.multibody_joints
                    .insert(anchor, link_body[0], arm_joint, true)
                    .ok_or_else(|| rerr("cannot attach the hand root to the arm".into()))?,
            );
        }
        // Finger joints.
        let mut q_joints = vec![0.0; robot.num_joint_coords()];
        robot.expand_actuated(config.q.as_slice(), &mut q_joints)?;
        let mut joints = Vec::new();
        for (ji, j) in robot.joints().iter().enumerate() {
            if j.kind == JointKind::Fixed {
                continue;
            }
            let parent_body = link_body[j.parent];
            let child_body = link_body[j.child];
            let r = x_to(&j.axis.into_inner());
            let frame1 =
                body_from_link[j.parent] * j.parent_from_joint * Isometry3::from_parts(Default::default(), r);
            let frame2 = Isometry3::from_parts(Default::default(), r);
            let (mask, axis) = match j.kind {
                JointKind::Prismatic => (JointAxesMask::LOCKED_PRISMATIC_AXES, JointAxis::LinX),
                _ => (JointAxesMask::LOCKED_REVOLUTE_AXES, JointAxis::AngX),
            };
            let mut data = GenericJointBuilder::new(mask)
                .local_frame1(iso_to(&frame1))
                .local_frame2(iso_to(&frame2))
                .build();
            if j.lower.is_finite() && j.upper.is_finite() {
                data.set_limits(axis, [j.lower, j.upper]);
            }
            let c = j.coupling.ok_or_else(|| rerr(format!("joint '{}' has no coupling", j.name)))?;
            let leader = robot.dofs()[c.dof].joint == ji;
            let effort = if j.effort > 0.0 { j.effort } else { settings.default_effort };
            let handle = phys
                .multibody_joints
                .insert(parent_body, child_body, data, true)
                .ok_or_else(|| rerr(format!("joint '{}' closes a kinematic loop", j.name)))?;
            joints.push(SimJoint {
                joint: ji,
                handle,
                axis,
                dof: c.dof,
                multiplier: c.multiplier,
                offset: c.offset,
                leader,
                effort,
                velocity: j.velocity,
            });
        }
        let dof_leader: Vec<usize> = (0..robot.num_dofs())
            .map(|d| joints.iter().position(|sj| sj.leader && sj.dof == d))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| rerr("a DOF has no driving joint".into()))?;
        let levers = crate::finger_force::dof_levers(model, config.q.as_slice())?;
        if let Some(force) = settings.max_fingertip_force {
            for (&leader, &lever) in dof_leader.iter().zip(&levers) {
                if lever > 0.0 {
                    joints[leader].effort = joints[leader].effort.min(force * lever);
                }
            }
        }
        let efforts: Vec<f64> = dof_leader.iter().map(|&l| joints[l].effort).collect();
        let grip_force = crate::finger_force::grip_force(model, &levers, &efforts);
        // Couplings and initial joint coordinates.
        let link_id = |h: MultibodyJointHandle, phys: &PhysicsWorld| {
            phys.multibody_joints.get(h).map(|(_, id)| id).expect("inserted joint exists")
        };
        let root_link = phys
            .multibody_joints
            .rigid_body_link(link_body[0])
            .copied()
            .ok_or_else(|| rerr("a hand without movable joints needs the arm (SimHand::build)".into()))?;
        let mut couplings = Vec::new();
        for sj in &joints {
            if !sj.leader {
                let lead = &joints[dof_leader[sj.dof]];
                couplings.push(MultibodyDofCoupling {
                    link1: link_id(lead.handle, phys),
                    dof1: 0,
                    axis1: lead.axis as usize,
                    link2: link_id(sj.handle, phys),
                    dof2: 0,
                    axis2: sj.axis as usize,
                    coeff: sj.multiplier,
                    offset: sj.offset,
                });
            }
        }
        let ids: Vec<usize> = joints.iter().map(|sj| link_id(sj.handle, phys)).collect();
        let mb = phys
            .multibody_joints
            .get_multibody_mut(root_link.multibody)
            .ok_or_else(|| rerr("the hand multibody is missing".into()))?;
        mb.set_self_contacts_enabled(false);
        for c in couplings {
            mb.add_dof_coupling(c);
        }
        for (sj, id) in joints.iter().zip(&ids) {
            let coord =
                q_joints[robot.joints()[sj.joint].coordinate.expect("movable joint has a coordinate")];
            if let Some(link) = mb.link_mut(*id) {
                link.joint.apply_displacement(&[coord]);
            }
        }
        mb.forward_kinematics(&phys.bodies, true);
        mb.update_rigid_bodies(&mut phys.bodies, true);
        let commands = config.q.iter().map(|&q| JointCommand::Position(q)).collect();
        let mut hand = Self {
            model: model.clone(),
            arm,
            link_body,
            body_from_link,
            joints,
            dof_leader,
            collider_link,
            collider_radius,
            world_from_anchor,
            commands,
            servos: Vec::new(),
            settings: settings.clone(),
            grip_force,
        };
        hand.apply_commands(world)?;
        Ok(hand)
    }

    /// The hand model.
    pub fn model(&self) -> &HandModel {
        &self.model
    }

    /// Sum over the fingertips of the force the DOF servos can push them
    /// with at the built configuration (N): each DOF's effort limit (after
    /// [`HandSimSettings::max_fingertip_force`]) over its lever, once per
    /// finger it moves.
    pub fn grip_force(&self) -> f64 {
        self.grip_force
    }

    /// URDF link owning a collider, if it belongs to this hand.
    pub fn collider_link(&self, collider: ColliderHandle) -> Option<usize> {
        self.collider_link.get(&collider).copied()
    }

    /// Curvature radius (m) of a hand collider for the soft-finger model (0 for unknown colliders).
    pub(crate) fn collider_pad_radius(&self, collider: ColliderHandle) -> f64 {
        self.collider_radius.get(&collider).copied().unwrap_or(0.0)
    }

    /// `world_from_link` of every URDF link, from the simulated bodies.
    pub fn link_poses(&self, world: &World, out: &mut [Isometry3<f64>]) -> Result<()> {
        if out.len() != self.link_body.len() {
            return Err(SimError::invalid(format!(
                "{} pose slots for {} links",
                out.len(),
                self.link_body.len()
            )));
        }
        for (l, slot) in out.iter_mut().enumerate() {
            let b = world
                .physics
                .bodies
                .get(self.link_body[l])
                .ok_or_else(|| SimError::invalid("hand body missing"))?;
            *slot = iso_from(b.position()) * self.body_from_link[l];
        }
        Ok(())
    }

    /// Current `world_from_palm`.
    pub fn palm_pose(&self, world: &World) -> Isometry3<f64> {
        let palm = self.model.palm_link();
        let b = &world.physics.bodies[self.link_body[palm]];
        iso_from(b.position()) * self.body_from_link[palm]
    }

    /// Commands the arm to put the palm origin at `world_palm_position`
    /// (the palm keeps its initial orientation). Fails for a hand built
    /// with [`SimHand::build_fixed`].
    pub fn set_palm_target(&mut self, world: &mut World, world_palm_position: &Point3<f64>) -> Result<()> {
        if !world_palm_position.iter().all(|v| v.is_finite()) {
            return Err(SimError::invalid("palm target is not finite"));
        }
        let arm = self.arm.ok_or_else(|| SimError::invalid("the hand has a fixed root and no arm"))?;
        // root = anchor * T(coords), palm = root * root_from_palm: coords = anchor^-1 * (palm_target - R root_from_palm.t)
        let world_from_root_rot = self.world_from_anchor.rotation;
        let palm_offset = world_from_root_rot * self.model.root_from_palm().translation.vector;
        let root_target = world_palm_position - palm_offset;
        let coords = self.world_from_anchor.inverse_transform_point(&root_target);
        let (k, d) = (
            (std::f64::consts::TAU * self.settings.arm_hz).powi(2),
            2.0 * std::f64::consts::TAU * self.settings.arm_hz,
        );
        let (mb, id) =
            world.physics.multibody_joints.get_mut(arm).ok_or_else(|| SimError::invalid("arm missing"))?;
        let link = mb.link_mut(id).ok_or_else(|| SimError::invalid("arm link missing"))?;
        for (i, ax) in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ].into_iter().enumerate() {
            link.joint.data.set_motor_position(ax, coords[i], k, d);
        }
        Ok(())
    }

    /// Number of actuated DOFs.
    pub fn num_dofs(&self) -> usize {
        self.dof_leader.len()
    }

    /// Joint coordinate (rad or m) and velocity of every movable URDF joint,
    /// in `RobotModel::movable_joints` order.
    pub fn joint_state(&self, world: &World, q: &mut [f64], qd: &mut [f64]) -> Result<()> {
        let nj = self.joints.len();
        if q.len() != nj || qd.len() != nj {
            return Err(SimError::invalid(format!("joint state buffers must have {nj} entries")));
        }
        for (k, sj) in self.joints.iter().enumerate() {
            let (qk, qdk) = self.read_joint(world, sj)?;
            q[k] = qk;
            qd[k] = qdk;
        }
        Ok(())
    }

    pub(crate) fn read_joint(&self, world: &World, sj: &SimJoint) -> Result<(f64, f64)> {
        let (mb, id) = world
            .physics
            .multibody_joints
            .get(sj.handle)
            .ok_or_else(|| SimError::invalid("joint missing"))?;
        let link = mb.link(id).ok_or_else(|| SimError::invalid("joint link missing"))?;
        let q = link.joint.coords()[sj.axis as usize];
        let qd = mb.joint_velocity(link).get(0).copied().unwrap_or(0.0);
        Ok((q, qd))
    }

    /// Actuated DOF positions and velocities (each DOF's driving joint).
    pub fn dof_state(&self, world: &World, q: &mut [f64], qd: &mut [f64]) -> Result<()> {
        let n = self.num_dofs();
        if q.len() != n || qd.len() != n {
            return Err(SimError::invalid(format!("DOF state buffers must have {n} entries")));
        }
        for d in 0..n {
            let (a, b) = self.read_joint(world, &self.joints[self.dof_leader[d]])?;
            q[d] = a;
            qd[d] = b;
        }
        Ok(())
    }

    /// Palm linear velocity (world frame).
    pub fn palm_velocity(&self, world: &World) -> Vector3<f64> {
        crate::convert::vec_from(world.physics.bodies[self.link_body[self.model.palm_link()]].linvel())
    }

    pub(crate) fn root_body(&self) -> RigidBodyHandle {
        self.link_body[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urdf_cylinders_become_prisms_on_the_round_surface() {
        let (r, length) = (0.006, 0.012);
        let (shape, pose) = shape_collider(&Shape::Cylinder { radius: r, length }, "pad").unwrap();
        assert_eq!(pose, Isometry3::identity());
        let poly = shape.as_convex_polyhedron().expect("a convex polyhedron");
        let pts = poly.points();
        assert_eq!(pts.len(), 2 * CYLINDER_SEGMENTS);
        for p in pts {
            assert!(((p.x * p.x + p.y * p.y).sqrt() - r).abs() < 1e-12, "{p:?} off the round surface");
            assert!((p.z.abs() - length / 2.0).abs() < 1e-12, "{p:?} off the end caps");
        }
        let volume = shape.mass_properties(1.0).mass();
        let round = std::f64::consts::PI * r * r * length;
        assert!(volume < round && volume > 0.98 * round, "prism volume {volume} vs {round}");
    }
}
