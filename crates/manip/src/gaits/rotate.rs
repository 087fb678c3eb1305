//! The lift-and-rotate task of thesis 9.4 on the cylinder scenario, the dual-stage framework
//! of Fig. 9.1 closed in the simulator: the spatial MIC architecture ([`crate::spatial`]) moves
//! the object along the reference (lift `lift` over `lift_time`, then rotate about z at
//! `rate`), and, with gaits on, the gait stage ([`super::GaitPlanner`]) frees one finger at a
//! time (never one whose release loses force closure), slides it along the surface with the
//! LP (9.6) and the velocity-force controller (9.7) while the others hold the object, and
//! returns it to the grasp. Without gaits the fingers run into their joint limits and the
//! rotation stalls.
//!
//! The gait hand-over takes a finger out of the force QP when its gait starts and back in when
//! it ends; the velocity term of (9.7) acts on the measured velocity error
//! ([`super::GaitPlanner::tick_measured`]).

use dexplan_sim::scenarios::{CylinderReadings, CylinderScenario};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::planner::{GaitPlanner, GaitSettings, TipContact, fingertip_points};
use super::quality::{FingerState, remaining_force_closure};
use crate::error::{ManipError, Result};
use crate::spatial::{SpatialController, SpatialSettings, pose_error};

/// Position error (m) beyond which the run counts as stalled.
pub const STALL_POSITION: f64 = 0.005;
/// Orientation error (rad) beyond which the run counts as stalled.
pub const STALL_ORIENTATION: f64 = 0.1;

/// Settings of one lift-and-rotate run.
#[derive(Debug, Clone, PartialEq)]
pub struct RotateSettings {
    /// The scenario (default: the cylinder with the contact ring 49 mm above the palm and the
    /// contacts turned -1.75 rad, so that the lifted grasp sits at the far end of the fingers'
    /// range in the rotation direction).
    pub scenario: CylinderScenario,
    /// The manipulation controller.
    pub controller: SpatialSettings,
    /// The gait stage.
    pub gait: GaitSettings,
    /// Whether the gait stage runs.
    pub gaits: bool,
    /// Lift along +z (m; thesis 11 mm).
    pub lift: f64,
    /// Duration of the lift (s).
    pub lift_time: f64,
    /// Rotation rate about +z after the lift (rad/s; thesis 0.2).
    pub rate: f64,
    /// Target rotation (rad; 2 pi).
    pub target: f64,
    /// Relative error of the true mass against the belief.
    pub mass_error: f64,
    /// Seed of the tactile noise.
    pub seed: u64,
}

impl Default for RotateSettings {
    fn default() -> Self {
        let ring = 0.049;
        let base = CylinderScenario::default();
        let z0 = ring + base.length / 2.0 - base.rim;
        let scenario = CylinderScenario {
            start: Isometry3::translation(0.0, 0.0, z0),
            goal: Isometry3::translation(0.0, 0.0, z0 + 0.011),
            pinwheel: -1.75,
            ..base
        };
        Self {
            scenario,
            controller: SpatialSettings::default(),
            gait: GaitSettings::default(),
            gaits: true,
            lift: 0.011,
            lift_time: 1.0,
            rate: 0.2,
            target: std::f64::consts::TAU,
            mass_error: 0.0,
            seed: 0,
        }
    }
}

impl RotateSettings {
    /// Reference pose and twist at time `t`: a smooth (cubic) lift, then rotation at `rate`.
    pub fn reference(&self, t: f64) -> (Isometry3<f64>, Vector6<f64>) {
        let s = (t / self.lift_time).clamp(0.0, 1.0);
        let lift = self.lift * s * s * (3.0 - 2.0 * s);
        let lift_rate =
            if t < self.lift_time { self.lift * 6.0 * s * (1.0 - s) / self.lift_time } else { 0.0 };
        let spin = (t - self.lift_time).max(0.0) * self.rate;
        let w = if t >= self.lift_time { self.rate } else { 0.0 };
        let start = self.scenario.start;
        let pose = Isometry3::from_parts(
            Translation3::from(start.translation.vector + Vector3::new(0.0, 0.0, lift)),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), spin) * start.rotation,
        );
        (pose, Vector6::new(0.0, 0.0, lift_rate, 0.0, 0.0, w))
    }

    /// The run's duration: the lift, the target rotation and 1 s more.
    pub fn horizon(&self) -> f64 {
        self.lift_time + self.target / self.rate + 1.0
    }
}

/// Time series and summary of one run (`"schema": "dexplan.gait_run/1"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaitRunResult {
    /// Schema tag.
    pub schema: String,
    /// Scenario name (`rotate-cylinder`).
    pub scenario: String,
    /// Whether the gait stage ran.
    pub gaits: bool,
    /// Tick times (s), every 10th control tick.
    pub time: Vec<f64>,
    /// Object rotation about z, unwrapped (rad).
    pub rotation: Vec<f64>,
    /// Reference rotation about z (rad).
    pub reference_rotation: Vec<f64>,
    /// Position error norm (m).
    pub position_error: Vec<f64>,
    /// Orientation error norm (rad).
    pub orientation_error: Vec<f64>,
    /// Grasp quality `Q` (9.1) (NaN without gaits).
    pub quality: Vec<f64>,
    /// Free finger (-1: every finger holds).
    pub free_finger: Vec<i32>,
    /// Fingers reading a contact.
    pub fingers_in_contact: Vec<usize>,
    /// Joint angles at every sample (rad).
    pub q: Vec<Vec<f64>>,
    /// Gaits started.
    pub gaits_started: usize,
    /// Gaits where the remaining grasp was not in force closure at release (must be 0).
    pub unsafe_releases: usize,
    /// Largest rotation reached (rad).
    pub max_rotation: f64,
    /// Largest position error after the lift (m; thesis 1.6 mm).
    pub max_position_error: f64,
    /// Largest orientation error after the lift (rad; thesis 0.019).
    pub max_orientation_error: f64,
    /// Time the tracking first failed after the lift (position error above 5 mm or orientation
    /// error above 0.1 rad: the fingers cannot follow the reference any more), if it did.
    pub stall_time: Option<f64>,
    /// Rotation at the stall (rad).
    pub stall_rotation: Option<f64>,
    /// Whether the object left the hand.
    pub grasp_lost: bool,
    /// Whether the target rotation was reached without losing the object.
    pub reached_target: bool,
}

fn yaw(q: &UnitQuaternion<f64>) -> f64 {
    let m = q.to_rotation_matrix();
    m[(1, 0)].atan2(m[(0, 0)])
}

/// `Q` (9.1) of the start grasp: the IK configuration with every contact where its fingertip
/// sphere touches the cylinder. A gait starts whenever the grasp has become worse than that.
pub fn start_quality(env: &dexplan_sim::scenarios::CylinderEnv, gait: &GaitSettings) -> Result<f64> {
    let hand = env.hand();
    let robot = hand.robot();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    robot.link_poses(&Isometry3::identity(), env.initial_q(), &mut poses)?;
    let (q_min, q_max) = robot.dof_limits();
    let axis = env.scenario().start.translation.vector;
    let states: Vec<FingerState> = hand
        .fingers()
        .iter()
        .zip(env.fingertips())
        .map(|(f, t)| {
            let c = poses[t.link] * t.centre;
            let radial = Vector3::new(c.x - axis.x, c.y - axis.y, 0.0).normalize();
            FingerState {
                q: f.dofs.iter().map(|&d| env.initial_q()[d]).collect(),
                q_min: f.dofs.iter().map(|&d| q_min[d]).collect(),
                q_max: f.dofs.iter().map(|&d| q_max[d]).collect(),
                tip: c - radial * t.radius,
                normal: Some(-radial),
            }
        })
        .collect();
    Ok(super::quality::grasp_quality(&states, &gait.quality)?.total)
}

/// Runs the lift-and-rotate task (see the module docs).
pub fn run_rotate(settings: &RotateSettings) -> Result<GaitRunResult> {
    let s = settings;
    if !(s.rate.is_finite() && s.rate > 0.0 && s.lift_time > 0.0 && s.target > 0.0 && s.lift.is_finite()) {
        return Err(ManipError::invalid("rotate: rate, lift_time and target must be positive, lift finite"));
    }
    let nominal = s.controller.nominal_mass;
    let mut scenario = s.scenario.clone();
    scenario.mass = nominal * (1.0 + s.mass_error);
    scenario.horizon = s.horizon();
    let mut env = scenario.build()?;
    env.reset(s.seed)?;
    let period = scenario.control_period;
    let mut ctl =
        SpatialController::new(env.hand(), env.fingertips(), Isometry3::identity(), period, s.controller)?;
    let hand = env.hand().clone();
    let mut gait = s.gait;
    if gait.delta_q.is_none() {
        gait.delta_q = Some(start_quality(&env, &gait)?);
    }
    let mut planner = GaitPlanner::new(&hand, &fingertip_points(&hand), gait)?;
    let mut poses = vec![Isometry3::identity(); hand.robot().num_links()];
    hand.robot().link_poses(&Isometry3::identity(), env.initial_q(), &mut poses)?;
    let m_h = crate::dynamics::hand_inertia(hand.robot(), &poses)?;
    planner.set_velocity_gain_caps((0..hand.num_dofs()).map(|d| 0.5 * m_h[(d, d)] / period).collect())?;
    let nf = hand.fingers().len();
    let (q_min, q_max) = hand.robot().dof_limits();
    let steps = (scenario.horizon / period).round() as usize;
    let mut r = CylinderReadings::new(hand.num_dofs());
    let mut res = GaitRunResult {
        schema: "dexplan.gait_run/1".into(),
        scenario: "rotate-cylinder".into(),
        gaits: s.gaits,
        time: Vec::new(),
        rotation: Vec::new(),
        reference_rotation: Vec::new(),
        position_error: Vec::new(),
        orientation_error: Vec::new(),
        quality: Vec::new(),
        free_finger: Vec::new(),
        fingers_in_contact: Vec::new(),
        q: Vec::new(),
        gaits_started: 0,
        unsafe_releases: 0,
        max_rotation: 0.0,
        max_position_error: 0.0,
        max_orientation_error: 0.0,
        stall_time: None,
        stall_rotation: None,
        grasp_lost: false,
        reached_target: false,
    };
    let mut tau = vec![0.0; hand.num_dofs()];
    let mut contacts: Vec<Option<TipContact>> = vec![None; nf];
    let (mut rotation, mut last_yaw) = (0.0, yaw(&scenario.start.rotation));
    let mut short = 0usize;
    let patience = (0.2 / period).ceil() as usize;
    let start_z = scenario.start.translation.z;
    for k in 0..=steps {
        env.read(&mut r)?;
        let t = r.time;
        let (reference, twist) = s.reference(t);
        tau.copy_from_slice(ctl.tick(&r, &reference, &twist)?);
        let mut quality = f64::NAN;
        let mut free = None;
        if s.gaits && t >= s.lift_time {
            let tips = ctl.contacts();
            let touching = ctl.in_contact();
            for f in 0..nf {
                let force: f64 = r
                    .contacts
                    .iter()
                    .filter(|c| c.link == env.fingertips()[f].link)
                    .map(|c| c.normal_force)
                    .sum();
                contacts[f] = touching[f].then(|| TipContact {
                    point: tips[f].point,
                    normal: tips[f].normal,
                    normal_force: force,
                });
            }
            let gt = planner.tick_measured(&r.q, Some(&r.qd), &contacts, &mut tau)?;
            quality = gt.quality.total;
            free = gt.free_finger;
            if gt.started
                && let Some(f) = gt.free_finger
            {
                res.gaits_started += 1;
                let rest: Vec<FingerState> = (0..nf)
                    .filter(|&g| g != f)
                    .map(|g| FingerState {
                        q: hand.fingers()[g].dofs.iter().map(|&d| r.q[d]).collect(),
                        q_min: hand.fingers()[g].dofs.iter().map(|&d| q_min[d]).collect(),
                        q_max: hand.fingers()[g].dofs.iter().map(|&d| q_max[d]).collect(),
                        tip: tips[g].point,
                        normal: contacts[g].map(|c| c.normal),
                    })
                    .collect();
                let refs: Vec<&FingerState> = rest.iter().collect();
                if !remaining_force_closure(&refs, s.gait.quality.mu)? {
                    res.unsafe_releases += 1;
                }
            }
            ctl.set_free(free)?;
        }
        let y = yaw(&r.object_pose.rotation);
        let mut d = y - last_yaw;
        d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        rotation += d;
        last_yaw = y;
        res.max_rotation = res.max_rotation.max(rotation);
        let e = pose_error(&reference, &r.object_pose);
        let (ep, er) = (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm());
        if t >= s.lift_time {
            res.max_position_error = res.max_position_error.max(ep);
            res.max_orientation_error = res.max_orientation_error.max(er);
            if (ep > STALL_POSITION || er > STALL_ORIENTATION) && res.stall_time.is_none() {
                res.stall_time = Some(t);
                res.stall_rotation = Some(rotation);
            }
        }
        if k % 10 == 0 {
            res.time.push(t);
            res.rotation.push(rotation);
            res.reference_rotation.push((t - s.lift_time).max(0.0) * s.rate);
            res.position_error.push(ep);
            res.orientation_error.push(er);
            res.quality.push(quality);
            res.free_finger.push(free.map_or(-1, |f| f as i32));
            res.fingers_in_contact.push(ctl.last().fingers_in_contact);
            res.q.push(r.q.clone());
        }
        let in_grasp = ctl.grasp_fingers().iter().filter(|&&f| ctl.in_contact()[f]).count();
        short = if in_grasp < 3 { short + 1 } else { 0 };
        let dropped = (r.object_pose.translation.z - start_z) < -0.02 || ep > 0.03;
        if dropped || short > patience {
            res.grasp_lost = true;
            break;
        }
        if k < steps {
            env.apply_torques(&tau)?;
            env.advance()?;
        }
    }
    res.reached_target = !res.grasp_lost && res.max_rotation >= s.target - 1e-9;
    Ok(res)
}
