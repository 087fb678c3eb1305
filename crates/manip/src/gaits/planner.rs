//! The finger-gait stage of the dual-stage framework (thesis Fig. 9.1) on any hand model.
//!
//! Every planner tick (thesis: 2 ms) evaluates `Q` (9.1) from the joint encoders and the tactile
//! contacts. With no gait running, a gait starts when every fingertip touches the object and
//! `Q < delta_Q`: the free finger is chosen by [`super::quality::select_free_finger`] (never one
//! whose release breaks force closure). While a gait runs, the free finger follows the LP (9.6)
//! through the velocity-force controller (9.7) along the measured surface normal; the gait ends
//! (the finger returns to the manipulation controller) once it has run `min_steps` ticks, is in
//! contact, and either `Qdot < delta` or `Q > delta_Q`. `delta_Q = Q_0 - (1 - delta_q_ratio) |Q_0|`
//! (`delta_q_ratio Q_0` for a positive `Q_0`), with `Q_0` the quality of the first tick: derived
//! from the hand and the object, not a constant.
//! The torques of the other fingers come from the manipulation controller, not from here.

use dexplan_geometry::robot::HandModel;
use nalgebra::{DMatrix, Isometry3, Matrix3xX, Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::quality::{
    FingerState, Quality, QualitySettings, grasp_quality, object_quality_gradient, select_free_finger,
};
use super::velocity::{
    PlannerInput, PlannerSettings, VelocityForceGains, VelocityPlanner, velocity_force_torque,
};
use crate::error::{ManipError, Result};

/// Settings of the gait stage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitSettings {
    /// Quality weights and the force-closure guard.
    pub quality: QualitySettings,
    /// The LP (9.6).
    pub planner: PlannerSettings,
    /// The velocity-force controller (9.7).
    pub gains: VelocityForceGains,
    /// `delta_Q / Q_0` for a positive `Q_0` (see the module docs).
    pub delta_q_ratio: f64,
    /// Ticks a gait runs before its termination test applies.
    pub min_steps: usize,
    /// An absolute `delta_Q` instead of the one derived from `Q_0` (`+inf`: start at once).
    pub delta_q: Option<f64>,
}

impl Default for GaitSettings {
    fn default() -> Self {
        Self {
            quality: QualitySettings::default(),
            planner: PlannerSettings::default(),
            gains: VelocityForceGains::default(),
            delta_q_ratio: 0.9,
            min_steps: 50,
            delta_q: None,
        }
    }
}

/// A tactile contact of one fingertip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipContact {
    /// Contact point (world, m).
    pub point: Point3<f64>,
    /// Unit normal into the object (world).
    pub normal: Vector3<f64>,
    /// Measured normal force (N).
    pub normal_force: f64,
}

/// What one tick decided.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaitTick {
    /// `Q` and its parts.
    pub quality: Quality,
    /// `delta_Q` of this run.
    pub threshold: f64,
    /// The finger gaiting after this tick (`None`: every finger is on the manipulation controller).
    pub free_finger: Option<usize>,
    /// `Qdot` of the LP (0 without a gait).
    pub quality_rate: f64,
    /// Whether the LP's tangency row had to be relaxed.
    pub relaxed: bool,
    /// A gait started this tick.
    pub started: bool,
    /// A gait ended this tick.
    pub ended: bool,
}

/// The gait stage (see the module docs). A tick allocates a few small per-finger vectors; the LP
/// inside it does not.
#[derive(Debug, Clone)]
pub struct GaitPlanner {
    model: HandModel,
    tips: Vec<(usize, Point3<f64>)>,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    settings: GaitSettings,
    lp: VelocityPlanner,
    threshold: Option<f64>,
    free: Option<usize>,
    steps: usize,
    qdot_prev: Vec<f64>,
    last_normal: Vector3<f64>,
    poses: Vec<Isometry3<f64>>,
    jac: Matrix3xX<f64>,
    kv_cap: Vec<f64>,
}

impl GaitPlanner {
    /// A planner for `model`; `tip_points[f]` is finger `f`'s fingertip point in its tip link's
    /// frame (e.g. the fingertip sphere centre).
    pub fn new(model: &HandModel, tip_points: &[Point3<f64>], settings: GaitSettings) -> Result<Self> {
        let fingers = model.fingers();
        if tip_points.len() != fingers.len() || fingers.len() < 2 {
            return Err(ManipError::invalid(format!(
                "gait planner: hand '{}' has {} fingers, {} tip points given (need >= 2)",
                model.robot().name(),
                fingers.len(),
                tip_points.len()
            )));
        }
        if !(settings.delta_q_ratio.is_finite() && settings.delta_q_ratio > 0.0)
            || settings.delta_q.is_some_and(|v| v.is_nan())
        {
            return Err(ManipError::invalid(format!(
                "gait planner: delta_q_ratio {} must be finite and > 0",
                settings.delta_q_ratio
            )));
        }
        let (q_min, q_max) = model.robot().dof_limits();
        let n = model.num_dofs();
        Ok(Self {
            tips: fingers.iter().zip(tip_points).map(|(f, p)| (f.tip, *p)).collect(),
            model: model.clone(),
            q_min,
            q_max,
            lp: VelocityPlanner::new(settings.planner)?,
            settings,
            threshold: None,
            free: None,
            steps: 0,
            qdot_prev: Vec::new(),
            last_normal: Vector3::z(),
            poses: vec![Isometry3::identity(); model.robot().num_links()],
            jac: Matrix3xX::zeros(n),
            kv_cap: Vec::new(),
        })
    }

    /// Upper bounds of `K_v` per DOF for [`Self::tick_measured`] (e.g. `I_ii / (2 T)` of a
    /// discrete velocity loop at period `T`: a light distal link cannot take the thesis gain at
    /// 2 ms without the loop going unstable). Empty: no bound.
    pub fn set_velocity_gain_caps(&mut self, caps: Vec<f64>) -> Result<()> {
        if !(caps.is_empty() || caps.len() == self.model.num_dofs())
            || caps.iter().any(|c| c.is_nan() || *c < 0.0)
        {
            return Err(ManipError::invalid(format!(
                "gait planner: {} K_v caps for {} DOFs (need one >= 0 per DOF)",
                caps.len(),
                self.model.num_dofs()
            )));
        }
        self.kv_cap = caps;
        Ok(())
    }

    /// The finger currently gaiting.
    pub fn free_finger(&self) -> Option<usize> {
        self.free
    }

    /// The fingers' states from encoders `q` and `contacts` (one entry per finger).
    pub fn finger_states(&mut self, q: &[f64], contacts: &[Option<TipContact>]) -> Result<Vec<FingerState>> {
        let fingers = self.model.fingers();
        if q.len() != self.model.num_dofs() || contacts.len() != fingers.len() {
            return Err(ManipError::invalid(format!(
                "gait planner: {} joint angles and {} contact slots for a hand with {} DOFs and {} fingers",
                q.len(),
                contacts.len(),
                self.model.num_dofs(),
                fingers.len()
            )));
        }
        self.model.robot().link_poses(&Isometry3::identity(), q, &mut self.poses)?;
        Ok(fingers
            .iter()
            .zip(contacts)
            .zip(&self.tips)
            .map(|((f, c), (link, p))| FingerState {
                q: f.dofs.iter().map(|&d| q[d]).collect(),
                q_min: f.dofs.iter().map(|&d| self.q_min[d]).collect(),
                q_max: f.dofs.iter().map(|&d| self.q_max[d]).collect(),
                tip: c.map_or_else(|| self.poses[*link] * p, |c| c.point),
                normal: c.map(|c| c.normal),
            })
            .collect())
    }

    /// One planner tick: decides the gait and writes the free finger's torques (9.7) into
    /// `tau` at that finger's DOFs (other entries untouched). `q` is in the palm frame the
    /// contacts are given in.
    pub fn tick(&mut self, q: &[f64], contacts: &[Option<TipContact>], tau: &mut [f64]) -> Result<GaitTick> {
        self.tick_measured(q, None, contacts, tau)
    }

    /// As [`Self::tick`]; with measured joint velocities `qd` the velocity term of (9.7) acts on
    /// the velocity error, `K_v (qdot_des - qdot)` (a velocity servo on a torque-driven hand
    /// without joint damping, where `K_v qdot_des` alone would accelerate the finger).
    pub fn tick_measured(
        &mut self,
        q: &[f64],
        qd: Option<&[f64]>,
        contacts: &[Option<TipContact>],
        tau: &mut [f64],
    ) -> Result<GaitTick> {
        if qd.is_some_and(|v| v.len() != q.len()) {
            return Err(ManipError::invalid(format!(
                "gait planner: {} joint velocities for {} DOFs",
                qd.map_or(0, <[f64]>::len),
                q.len()
            )));
        }
        if tau.len() != q.len() {
            return Err(ManipError::invalid(format!(
                "gait planner: {} torques for {} DOFs",
                tau.len(),
                q.len()
            )));
        }
        let states = self.finger_states(q, contacts)?;
        let quality = grasp_quality(&states, &self.settings.quality)?;
        let ratio = self.settings.delta_q_ratio;
        let derived = quality.total - (1.0 - ratio) * quality.total.abs();
        let threshold = *self.threshold.get_or_insert(self.settings.delta_q.unwrap_or(derived));
        let mut tick = GaitTick {
            quality,
            threshold,
            free_finger: self.free,
            quality_rate: 0.0,
            relaxed: false,
            started: false,
            ended: false,
        };
        if self.free.is_none() {
            let all_touch = states.iter().all(|s| s.normal.is_some());
            if (!all_touch || quality.total < threshold)
                && let Some(k) = select_free_finger(&states, &self.settings.quality)?
            {
                self.free = Some(k);
                self.steps = 0;
                self.qdot_prev.clear();
                self.qdot_prev.resize(states[k].q.len(), 0.0);
                self.last_normal = states[k].normal.unwrap_or(self.last_normal);
                tick.started = true;
            }
        }
        let Some(k) = self.free else { return Ok(tick) };
        let finger = &self.model.fingers()[k];
        let (link, _) = self.tips[k];
        let tip_world = states[k].tip;
        let point_in_link = self.poses[link].inverse() * tip_world;
        self.model.robot().point_jacobian_translational(&self.poses, link, &point_in_link, &mut self.jac)?;
        let jk = DMatrix::from_fn(3, finger.dofs.len(), |r, c| self.jac[(r, finger.dofs[c])]);
        if let Some(n) = states[k].normal {
            self.last_normal = n;
        }
        let others: Vec<Point3<f64>> =
            states.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, s)| s.tip).collect();
        let input = PlannerInput {
            jacobian: &jk,
            normal: self.last_normal,
            quality_gradient: object_quality_gradient(&others, &tip_world),
            q: &states[k].q,
            q_min: &states[k].q_min,
            q_max: &states[k].q_max,
            qdot_prev: &self.qdot_prev,
        };
        let mut qdot = vec![0.0; jk.ncols()];
        let step = self.lp.step(&input, &mut qdot)?;
        let f_act = contacts[k].map_or(0.0, |c| c.normal_force);
        let mut tau_k = vec![0.0; jk.ncols()];
        let command: Vec<f64> = match qd {
            Some(v) => {
                let k_v = self.settings.gains.k_v;
                qdot.iter()
                    .zip(&finger.dofs)
                    .map(|(d, &j)| {
                        let scale = match self.kv_cap.get(j) {
                            Some(&cap) if k_v > cap => cap / k_v,
                            _ => 1.0,
                        };
                        scale * (d - v[j])
                    })
                    .collect()
            }
            None => qdot.clone(),
        };
        velocity_force_torque(&self.settings.gains, &jk, &self.last_normal, &command, f_act, &mut tau_k)?;
        for (i, &d) in finger.dofs.iter().enumerate() {
            tau[d] = tau_k[i];
        }
        self.qdot_prev.copy_from_slice(&qdot);
        self.steps += 1;
        tick.quality_rate = step.quality_rate;
        tick.relaxed = step.relaxed;
        if self.steps >= self.settings.min_steps
            && states[k].normal.is_some()
            && (step.quality_rate < self.settings.planner.delta || quality.total > threshold)
        {
            self.free = None;
            tick.ended = true;
        }
        tick.free_finger = Some(k);
        Ok(tick)
    }

    /// The last planned joint velocity of the free finger (`qdot_des`, rad/s).
    pub fn planned_velocity(&self) -> &[f64] {
        &self.qdot_prev
    }
}

/// Fingertip points of every finger (tip-link frame): the centre of the tip link's sphere
/// collision if it has one, else the link origin.
pub fn fingertip_points(model: &HandModel) -> Vec<Point3<f64>> {
    model
        .fingers()
        .iter()
        .map(|f| {
            model.robot().links()[f.tip]
                .collisions
                .iter()
                .find_map(|g| match g.shape {
                    dexplan_geometry::robot::Shape::Sphere { .. } => {
                        Some(Point3::from(g.link_from_geometry.translation.vector))
                    }
                    _ => None,
                })
                .unwrap_or_else(Point3::origin)
        })
        .collect()
}
