//! The arm of the insertion scenario, reduced to its kinematics: a
//! velocity-controlled 6-axis arm (the thesis experiment's "translational
//! velocities tracked by a low-level controller", §10.4). A commanded tool
//! velocity becomes joint velocities by damped least squares on the arm's
//! Jacobian, with an orientation servo that keeps the tool pointing down;
//! joints integrate at the physics step and stop at their limits. Forward
//! kinematics of the integrated joints is the flange pose that drives the
//! compliant wrist.

use dexplan_geometry::robot::{HandModel, RobotModel, Shape};
use nalgebra::{Isometry3, Matrix6, Matrix6xX, Point3, UnitQuaternion, Vector3, Vector6};

use crate::error::{Result, SimError};

/// Damping of the least-squares inverse (m): keeps joint rates bounded near singularities.
const DLS_DAMPING: f64 = 1e-3;

/// A velocity-driven arm: model, joint state and scratch buffers.
#[derive(Debug, Clone)]
pub(crate) struct Arm {
    robot: RobotModel,
    tool_link: usize,
    /// `tool_link_from_flange`: the flange (tool0) in the tool link's frame.
    link_from_flange: Isometry3<f64>,
    q: Vec<f64>,
    q_initial: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    poses: Vec<Isometry3<f64>>,
    jac: Matrix6xX<f64>,
}

impl Arm {
    /// Loads `arm` (built-in name or URDF path). The tool link is the deepest
    /// leaf of the kinematic tree; the flange sits at the top of its collision
    /// geometry along the link's z axis (UR5: tool0, d6 = 82.3 mm).
    pub(crate) fn load(arm: &str) -> Result<Self> {
        let model = HandModel::load(arm)?;
        let robot = model.robot().clone();
        let n = robot.num_dofs();
        if n < 6 {
            return Err(SimError::Robot {
                robot: robot.name().into(),
                message: format!("an insertion arm needs at least 6 actuated joints, this one has {n}"),
            });
        }
        let depth = |mut l: usize| {
            let mut d = 0;
            while let Some(p) = robot.parent_link(l) {
                d += 1;
                l = p;
            }
            d
        };
        let tool_link = (0..robot.num_links())
            .filter(|&l| robot.links()[l].child_joints.is_empty())
            .max_by_key(|&l| (depth(l), l))
            .unwrap_or(0);
        let top = robot.links()[tool_link]
            .collisions
            .iter()
            .map(|g| {
                let half = match &g.shape {
                    Shape::Box { half_extents } => half_extents.z,
                    Shape::Cylinder { length, .. } => length / 2.0,
                    Shape::Sphere { radius } => *radius,
                    Shape::Capsule { radius, length } => radius + length / 2.0,
                    _ => 0.0,
                };
                g.link_from_geometry.translation.z + half
            })
            .fold(0.0, f64::max);
        let (lower, upper) = robot.dof_limits();
        let q_initial: Vec<f64> = model.initial_q().iter().copied().collect();
        Ok(Self {
            tool_link,
            link_from_flange: Isometry3::translation(0.0, 0.0, top),
            q: q_initial.clone(),
            q_initial,
            lower,
            upper,
            poses: vec![Isometry3::identity(); robot.num_links()],
            jac: Matrix6xX::zeros(n),
            robot,
        })
    }

    /// Arm name.
    pub(crate) fn name(&self) -> &str {
        self.robot.name()
    }

    /// Joint positions.
    pub(crate) fn q(&self) -> &[f64] {
        &self.q
    }

    /// Sets the joints (clamped to their limits).
    pub(crate) fn set_q(&mut self, q: &[f64]) {
        for (i, v) in q.iter().enumerate().take(self.q.len()) {
            self.q[i] = v.clamp(self.lower[i], self.upper[i]);
        }
    }

    /// The sidecar's initial configuration (or the joint centres).
    pub(crate) fn initial_q(&self) -> &[f64] {
        &self.q_initial
    }

    /// `world_from_flange` at the current joints (arm base at the world origin).
    pub(crate) fn flange(&mut self) -> Result<Isometry3<f64>> {
        self.robot.link_poses(&Isometry3::identity(), &self.q, &mut self.poses)?;
        Ok(self.poses[self.tool_link] * self.link_from_flange)
    }

    /// One step of `dt` towards tool velocity `v` (world frame, of the point
    /// `flange * tool_point`) while servoing the flange orientation to
    /// `orientation` at rate `k_rot` (1/s). Joint rates are capped at `qd_max`.
    pub(crate) fn advance(
        &mut self,
        v: &Vector3<f64>,
        tool_point: &Point3<f64>,
        orientation: &UnitQuaternion<f64>,
        k_rot: f64,
        qd_max: f64,
        dt: f64,
    ) -> Result<()> {
        let flange = self.flange()?;
        let point_in_link = self.link_from_flange * tool_point;
        self.robot.point_jacobian(&self.poses, self.tool_link, &point_in_link, &mut self.jac)?;
        let rot_err = (orientation * flange.rotation.inverse()).scaled_axis();
        let twist = Vector6::new(v.x, v.y, v.z, k_rot * rot_err.x, k_rot * rot_err.y, k_rot * rot_err.z);
        let jjt: Matrix6<f64> = &self.jac * self.jac.transpose() + Matrix6::identity() * DLS_DAMPING.powi(2);
        let Some(chol) = jjt.cholesky() else {
            return Ok(());
        };
        let y = chol.solve(&twist);
        let qd = self.jac.transpose() * y;
        let peak = qd.amax();
        let scale = if peak > qd_max { qd_max / peak } else { 1.0 };
        for i in 0..self.q.len() {
            let next = self.q[i] + scale * qd[i] * dt;
            if next.is_finite() {
                self.q[i] = next.clamp(self.lower[i], self.upper[i]);
            }
        }
        Ok(())
    }

    /// Moves the joints so that `flange * tool_point` is at `target` with the
    /// flange at `orientation` (damped Gauss-Newton from the current joints);
    /// returns the remaining position (m) and orientation (rad) errors.
    pub(crate) fn solve_ik(
        &mut self,
        target: &Point3<f64>,
        tool_point: &Point3<f64>,
        orientation: &UnitQuaternion<f64>,
    ) -> Result<(f64, f64)> {
        for _ in 0..200 {
            let flange = self.flange()?;
            let dp = target - flange * tool_point;
            let dr = (orientation * flange.rotation.inverse()).scaled_axis();
            if dp.norm() < 1e-10 && dr.norm() < 1e-10 {
                break;
            }
            // The velocity servo at unit rate over unit time is a damped Gauss-Newton step.
            self.advance(&dp, tool_point, orientation, 1.0, 0.5, 1.0)?;
        }
        let flange = self.flange()?;
        let dr = (orientation * flange.rotation.inverse()).scaled_axis();
        Ok(((target - flange * tool_point).norm(), dr.norm()))
    }
}

/// The flange orientation that points the tool z axis straight down (world -z).
pub(crate) fn tool_down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}
