//! Joint actuation: per-DOF position, velocity or torque control with
//! effort limits, realised as rapier joint motors (force-based, gains
//! sized per DOF from the articulated inertia).
//!
//! Commands are held between updates, so a controller can run at any rate
//! independent of the physics step (the thesis controllers of ch. 7-9 run
//! at 1 kHz or slower on top of MuJoCo's 0.5-2 ms steps): call
//! [`SimHand::set_command`] whenever the controller ticks.

use rapier3d_f64::prelude::*;

use crate::error::{Result, SimError};
use crate::hand::SimHand;
use crate::world::World;

/// A command for one actuated DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointCommand {
    /// Servo to a position (rad or m), effort-limited.
    Position(f64),
    /// Track a velocity (rad/s or m/s), effort-limited.
    Velocity(f64),
    /// Apply a torque or force (N m or N), clamped to the effort limit; the
    /// joint speeds up to at most its velocity limit (1 rad/s or 0.05 m/s
    /// when the URDF gives none).
    Torque(f64),
}

/// Position-servo gains: `k = max(m w^2, effort / saturation)`,
/// `d = 2 zeta sqrt(k m)` with `m` the DOF's articulated inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoGains {
    /// Servo bandwidth (Hz).
    pub hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Position error (rad or m, as `[revolute, prismatic]`) at which the
    /// servo reaches its effort limit: the servo is at least this stiff.
    pub saturation: [f64; 2],
}

impl Default for ServoGains {
    fn default() -> Self {
        Self { hz: 20.0, damping_ratio: 1.0, saturation: [0.1, 0.002] }
    }
}

/// Per-DOF motor parameters computed at build time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Servo {
    pub(crate) stiffness: f64,
    pub(crate) damping: f64,
}

impl SimHand {
    /// Sets the command of actuated DOF `dof`; it takes effect at the next step.
    pub fn set_command(&mut self, world: &mut World, dof: usize, command: JointCommand) -> Result<()> {
        let n = self.num_dofs();
        let slot = self
            .commands
            .get_mut(dof)
            .ok_or_else(|| SimError::invalid(format!("DOF {dof} out of range (hand has {n})")))?;
        let v = match command {
            JointCommand::Position(v) | JointCommand::Velocity(v) | JointCommand::Torque(v) => v,
        };
        if !v.is_finite() {
            return Err(SimError::invalid(format!("DOF {dof}: command {command:?} is not finite")));
        }
        *slot = command;
        self.apply_dof(world, dof)
    }

    /// The current command of every DOF.
    pub fn commands(&self) -> &[JointCommand] {
        &self.commands
    }

    pub(crate) fn apply_commands(&mut self, world: &mut World) -> Result<()> {
        if self.servos.is_empty() {
            self.size_servos(world)?;
        }
        for d in 0..self.num_dofs() {
            self.apply_dof(world, d)?;
        }
        Ok(())
    }

    fn size_servos(&mut self, world: &mut World) -> Result<()> {
        let g = self.settings.gains;
        let root = *world
            .physics
            .multibody_joints
            .rigid_body_link(self.root_body())
            .ok_or_else(|| SimError::invalid("hand root missing"))?;
        let mb = world
            .physics
            .multibody_joints
            .get_multibody_mut(root.multibody)
            .ok_or_else(|| SimError::invalid("hand multibody missing"))?;
        let inv = mb.dof_inverse_inertia(&world.physics.bodies);
        let mut servos = Vec::with_capacity(self.num_dofs());
        for d in 0..self.num_dofs() {
            let sj = &self.joints[self.dof_leader[d]];
            let (_, id) = world
                .physics
                .multibody_joints
                .get(sj.handle)
                .ok_or_else(|| SimError::invalid("joint missing"))?;
            let mb = world.physics.multibody_joints.get_multibody(root.multibody).expect("checked above");
            let a = mb.link(id).map(|l| l.assembly_id()).unwrap_or(0);
            let m = 1.0 / inv.get(a).copied().filter(|x| *x > 0.0 && x.is_finite()).unwrap_or(1.0);
            let w = std::f64::consts::TAU * g.hz;
            let sat = if sj.axis == JointAxis::LinX { g.saturation[1] } else { g.saturation[0] };
            let stiffness = (m * w * w).max(sj.effort / sat.max(1e-9));
            let damping = 2.0 * g.damping_ratio * (stiffness * m).sqrt();
            servos.push(Servo { stiffness, damping });
        }
        self.servos = servos;
        Ok(())
    }

    fn apply_dof(&mut self, world: &mut World, dof: usize) -> Result<()> {
        let sj = self.joints[self.dof_leader[dof]].clone();
        let servo = self.servos[dof];
        let (mb, id) = world
            .physics
            .multibody_joints
            .get_mut(sj.handle)
            .ok_or_else(|| SimError::invalid("joint missing"))?;
        let link = mb.link_mut(id).ok_or_else(|| SimError::invalid("joint link missing"))?;
        let data = &mut link.joint.data;
        data.set_motor_model(sj.axis, MotorModel::ForceBased);
        match self.commands[dof] {
            JointCommand::Position(target) => {
                data.set_motor(sj.axis, target, 0.0, servo.stiffness, servo.damping);
                data.set_motor_max_force(sj.axis, sj.effort);
            }
            JointCommand::Velocity(v) => {
                data.set_motor(sj.axis, 0.0, v, 0.0, servo.damping * 10.0);
                data.set_motor_max_force(sj.axis, sj.effort);
            }
            JointCommand::Torque(tau) => {
                let vmax = if sj.velocity > 0.0 {
                    sj.velocity
                } else if sj.axis == JointAxis::LinX {
                    0.05
                } else {
                    1.0
                };
                data.set_motor(sj.axis, 0.0, vmax * tau.signum(), 0.0, 1e6);
                data.set_motor_max_force(sj.axis, tau.abs().min(sj.effort));
            }
        }
        Ok(())
    }

    /// Estimated motor torque/force of every DOF (N m or N) from the motor
    /// law at the current state, clamped to the effort limit.
    pub fn dof_efforts(&self, world: &World, out: &mut [f64]) -> Result<()> {
        let n = self.num_dofs();
        if out.len() != n {
            return Err(SimError::invalid(format!("effort buffer must have {n} entries")));
        }
        for (d, slot) in out.iter_mut().enumerate() {
            let sj = &self.joints[self.dof_leader[d]];
            let (q, qd) = self.read_joint(world, sj)?;
            let s = self.servos[d];
            let raw = match self.commands[d] {
                JointCommand::Position(t) => s.stiffness * (t - q) - s.damping * qd,
                JointCommand::Velocity(v) => s.damping * 10.0 * (v - qd),
                JointCommand::Torque(t) => t,
            };
            *slot = raw.clamp(-sj.effort, sj.effort);
        }
        Ok(())
    }
}
