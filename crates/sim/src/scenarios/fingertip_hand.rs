//! What the in-hand manipulation scenarios ([`super::planar`], [`super::cylinder`]) share: a
//! fixed-root, torque-driven hand whose fingertips are spheres, holding one object; the start
//! configuration by inverse kinematics of the fingertip centres; and the running world (torques
//! in, joint and tactile readings out).

use dexplan_geometry::robot::{HandConfig, HandModel, Shape};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3xX, Point3, Vector3};

use crate::JointCommand;
use crate::error::{Result, SimError};
use crate::hand::{HandSimSettings, SimHand};
use crate::scenarios::planar::PlanarReadings;
use crate::sensors::{Contactee, tactile_contacts};
use crate::world::{ObjectId, World};

/// A fingertip sphere: link, centre in the link frame, radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fingertip {
    /// URDF link index.
    pub link: usize,
    /// Sphere centre (link frame).
    pub centre: Point3<f64>,
    /// Sphere radius (m).
    pub radius: f64,
}

/// The fingertip sphere of every finger of `model` (`scenario` names the scenario in errors).
pub(crate) fn fingertip_spheres(model: &HandModel, scenario: &str) -> Result<Vec<Fingertip>> {
    let robot = model.robot();
    let mut out = Vec::new();
    for f in model.fingers() {
        let link = &robot.links()[f.tip];
        let sphere = link.collisions.iter().find_map(|g| match g.shape {
            Shape::Sphere { radius } => Some((g.link_from_geometry.translation.vector.into(), radius)),
            _ => None,
        });
        let (centre, radius) = sphere.ok_or_else(|| SimError::Robot {
            robot: robot.name().into(),
            message: format!(
                "fingertip link '{}' has no sphere collision (the {scenario} scenario needs one)",
                link.name
            ),
        })?;
        out.push(Fingertip { link: f.tip, centre, radius });
    }
    Ok(out)
}

/// Damped Gauss-Newton inverse kinematics of the fingertip sphere centres onto `targets` (world =
/// palm frame), from `q`: at most `iterations` steps, each scaled so no DOF moves more than
/// `max_step` (rad; infinite: full steps). The configuration once the residual is below 1e-10 m,
/// `None` when it does not get there.
pub(crate) fn reach_targets(
    model: &HandModel,
    tips: &[Fingertip],
    targets: &[Point3<f64>],
    mut q: Vec<f64>,
    iterations: usize,
    max_step: f64,
) -> Result<Option<Vec<f64>>> {
    let robot = model.robot();
    let n = robot.num_dofs();
    let m = 3 * tips.len();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    let mut jac = Matrix3xX::zeros(n);
    let mut jall = DMatrix::zeros(m, n);
    let mut err = DVector::zeros(m);
    for _ in 0..iterations {
        robot.link_poses(&Isometry3::identity(), &q, &mut poses)?;
        for (i, t) in tips.iter().enumerate() {
            robot.point_jacobian_translational(&poses, t.link, &t.centre, &mut jac)?;
            jall.rows_mut(3 * i, 3).copy_from(&jac);
            err.rows_mut(3 * i, 3).copy_from(&(targets[i] - poses[t.link] * t.centre));
        }
        if err.norm() < 1e-10 {
            return Ok(Some(q));
        }
        let jjt = &jall * jall.transpose() + DMatrix::identity(m, m) * 1e-8;
        let step = jall.transpose() * jjt.lu().solve(&err).unwrap_or_else(|| err.clone());
        let scale = (max_step / step.amax().max(1e-300)).min(1.0);
        for (qi, d) in q.iter_mut().zip(step.iter()) {
            *qi += scale * d;
        }
    }
    Ok(None)
}

/// A scenario's hand, start configuration and running world.
pub(crate) struct FingertipHand {
    pub(crate) model: HandModel,
    pub(crate) fingertips: Vec<Fingertip>,
    pub(crate) q0: Vec<f64>,
    state: Option<(World, SimHand, ObjectId)>,
    /// The environment's name, for "call reset first".
    name: &'static str,
}

impl FingertipHand {
    pub(crate) fn new(
        model: HandModel,
        fingertips: Vec<Fingertip>,
        q0: Vec<f64>,
        name: &'static str,
    ) -> Self {
        Self { model, fingertips, q0, state: None, name }
    }

    /// Adds the hand to `world` (which holds `obj`) at the start configuration, torque-driven with
    /// zero torques and `joint_damping`, and makes it the running world.
    pub(crate) fn start(&mut self, mut world: World, obj: ObjectId, joint_damping: f64) -> Result<()> {
        let config = HandConfig { palm: Isometry3::identity(), q: DVector::from_column_slice(&self.q0) };
        let mut hand = SimHand::build_fixed(&mut world, &self.model, &config, &HandSimSettings::default())?;
        for d in 0..hand.num_dofs() {
            hand.set_command(&mut world, d, JointCommand::Torque(0.0))?;
        }
        for j in &hand.joints {
            if let Some((mb, _)) = world.physics.multibody_joints.get_mut(j.handle) {
                mb.damping_mut().fill(joint_damping);
            }
        }
        self.state = Some((world, hand, obj));
        Ok(())
    }

    /// The world (after a reset).
    pub(crate) fn world(&self) -> Option<&World> {
        self.state.as_ref().map(|s| &s.0)
    }

    pub(crate) fn parts(&self) -> Result<&(World, SimHand, ObjectId)> {
        self.state.as_ref().ok_or_else(|| SimError::invalid(format!("{}: call reset first", self.name)))
    }

    pub(crate) fn parts_mut(&mut self) -> Result<&mut (World, SimHand, ObjectId)> {
        let name = self.name;
        self.state.as_mut().ok_or_else(|| SimError::invalid(format!("{name}: call reset first")))
    }

    /// Sets every DOF's torque (N m), held until the next call.
    pub(crate) fn apply_torques(&mut self, tau: &[f64]) -> Result<()> {
        let (world, hand, _) = self.parts_mut()?;
        if tau.len() != hand.num_dofs() {
            return Err(SimError::invalid(format!("{} torques for {} DOFs", tau.len(), hand.num_dofs())));
        }
        for (d, &t) in tau.iter().enumerate() {
            hand.set_command(world, d, JointCommand::Torque(t))?;
        }
        Ok(())
    }

    /// Steps the physics for one control `period` (s).
    pub(crate) fn advance(&mut self, period: f64) -> Result<()> {
        let (world, _, _) = self.parts_mut()?;
        let n = ((period / world.settings().dt).round() as usize).max(1);
        for _ in 0..n {
            world.step();
        }
        Ok(())
    }

    /// Fills `out` with the current readings, the contacts with the object only (no allocation
    /// once `out` has the right sizes and enough contact capacity).
    pub(crate) fn read(&self, out: &mut PlanarReadings) -> Result<()> {
        let (world, hand, obj) = self.parts()?;
        let n = hand.num_dofs();
        if out.q.len() != n {
            out.q.resize(n, 0.0);
            out.qd.resize(n, 0.0);
            out.efforts.resize(n, 0.0);
        }
        out.time = world.time();
        hand.dof_state(world, &mut out.q, &mut out.qd)?;
        hand.dof_efforts(world, &mut out.efforts)?;
        out.object_pose = world.object_pose(*obj).ok_or_else(|| SimError::invalid("object vanished"))?;
        tactile_contacts(world, hand, &mut out.contacts);
        out.contacts.retain(|c| c.other == Contactee::Object(*obj));
        Ok(())
    }

    /// Object linear and angular velocity (world frame; ground truth, for logs).
    pub(crate) fn object_velocity(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.state.as_ref().and_then(|(w, _, o)| w.object_velocity(*o))
    }

    /// `world_from_link` of every URDF link of the simulated hand.
    pub(crate) fn link_poses(&self, out: &mut [Isometry3<f64>]) -> Result<()> {
        let (world, hand, _) = self.parts()?;
        hand.link_poses(world, out)
    }
}
