//! The insertion scenario as an [`Env`]: reset places the socket below the
//! arm's initial flange and the peg above the hole (seeded lateral spread);
//! a step integrates the arm's joints under a Cartesian velocity command and
//! the peg under the wrist spring and the contacts.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::prelude::RigidBodyHandle;

use super::InsertionScenario;
use super::arm::{Arm, tool_down};
use super::socket::{add_peg, add_socket};
use crate::convert::{iso_from, vec_to};
use crate::env::{Env, Step};
use crate::error::{Result, SimError};
use crate::sensors::Wrench;
use crate::world::World;

/// Length of [`InsertionObservation::features`].
pub const OBSERVATION_DIM: usize = 9;
/// Length of an action (Cartesian velocity, world x, y, z).
pub const ACTION_DIM: usize = 3;

/// Length of the 3-D printed stick between flange and peg (m; thesis experiment).
const STICK: f64 = 0.05;
/// Orientation servo rate of the arm (1/s).
const K_ROT: f64 = 50.0;
/// Bandwidth of the wrist compliance (1/s): stiffness over damping.
const COMPLIANCE_BANDWIDTH: f64 = 200.0;
/// Cost distance unit (m): the thesis's ||FK(s) - p_tgt|| in centimetres.
const COST_UNIT: f64 = 0.01;
/// Feature scales: position (m), force (N), torque (N m).
const FEATURE_SCALES: [f64; 3] = [0.001, 10.0, 0.5];

/// What the environment reports after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct InsertionObservation {
    /// Simulated time (s).
    pub time: f64,
    /// Control steps taken in this episode.
    pub steps: usize,
    /// Peg tip (bottom centre) in the world frame: FK(s).
    pub tip: Point3<f64>,
    /// Peg tip relative to the nominal target (what the policy sees; the
    /// true hole may be offset).
    pub tip_from_nominal: Vector3<f64>,
    /// Distance of the tip from the true target p_tgt (m).
    pub distance: f64,
    /// `world_from_peg` (peg centre).
    pub peg_pose: Isometry3<f64>,
    /// Wrist F/T: the wrench the peg applies to the sensor (world axes,
    /// torque about the peg centre; tared for the peg's weight).
    pub wrench: Wrench,
    /// Arm joints (rad).
    pub q: Vec<f64>,
    /// The peg tip is within tolerance of full depth in the hole.
    pub inserted: bool,
    /// Height of the hole's mouth above the target (m): the hole depth.
    pub mouth_height: f64,
}

impl InsertionObservation {
    /// The learner's state vector: tip from the nominal target (mm), force
    /// (per 10 N), torque (per 0.5 N m), each clamped to [-10, 10].
    pub fn features(&self) -> [f64; OBSERVATION_DIM] {
        let mut out = [0.0; OBSERVATION_DIM];
        for k in 0..3 {
            out[k] = self.tip_from_nominal[k] / FEATURE_SCALES[0];
            out[3 + k] = self.wrench.force[k] / FEATURE_SCALES[1];
            out[6 + k] = self.wrench.torque[k] / FEATURE_SCALES[2];
        }
        out.map(|v| if v.is_finite() { v.clamp(-10.0, 10.0) } else { 0.0 })
    }
}

struct Episode {
    world: World,
    peg: RigidBodyHandle,
    nominal_target: Point3<f64>,
    target: Point3<f64>,
    steps: usize,
    wrench: Wrench,
}

/// The insertion scenario as an [`Env`] (action: unit Cartesian velocity).
pub struct InsertionEnv {
    scenario: InsertionScenario,
    arm: Arm,
    /// Initial joints of the arm (sidecar pose).
    q_home: Vec<f64>,
    /// `flange_from_peg`: peg centre on the stick, peg axes world-aligned when the tool points down.
    flange_from_peg: Isometry3<f64>,
    /// The peg tip in the flange frame.
    tip_in_flange: Point3<f64>,
    episode: Option<Episode>,
}

impl InsertionEnv {
    /// Validates the scenario, loads the arm and resets with seed 0.
    pub fn new(scenario: InsertionScenario) -> Result<Self> {
        scenario.validate()?;
        let arm = Arm::load(&scenario.arm)?;
        let h = scenario.peg_height;
        let flange_from_peg = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, STICK + h / 2.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        let q_home = arm.initial_q().to_vec();
        let mut env = Self {
            scenario,
            arm,
            q_home,
            flange_from_peg,
            tip_in_flange: Point3::new(0.0, 0.0, STICK + h),
            episode: None,
        };
        env.reset(0)?;
        Ok(env)
    }

    /// The scenario.
    pub fn scenario(&self) -> &InsertionScenario {
        &self.scenario
    }

    /// The arm's name.
    pub fn arm_name(&self) -> &str {
        self.arm.name()
    }

    /// Whether the episode hit its horizon (truncation, as opposed to success).
    pub fn truncated(&self) -> bool {
        self.episode.as_ref().is_some_and(|e| e.steps >= self.scenario.horizon)
    }

    /// The true target p_tgt: the tip at full depth in the (possibly offset) hole.
    pub fn target(&self) -> Option<Point3<f64>> {
        self.episode.as_ref().map(|e| e.target)
    }

    /// The thesis cost l = 1e-4 ||a|| + ||FK(s) - p_tgt|| (distance in cm).
    pub fn cost(observation: &InsertionObservation, action: &[f64; ACTION_DIM]) -> f64 {
        let a = action.iter().map(|v| v * v).sum::<f64>().sqrt();
        1e-4 * a + observation.distance / COST_UNIT
    }

    fn episode(&self) -> Result<&Episode> {
        self.episode.as_ref().ok_or_else(|| SimError::invalid("InsertionEnv: call reset first"))
    }
}

impl Env for InsertionEnv {
    type Action = [f64; ACTION_DIM];
    type Observation = InsertionObservation;

    fn reset(&mut self, seed: u64) -> Result<InsertionObservation> {
        let s = &self.scenario;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.arm.set_q(&self.q_home);
        let home = self.arm.flange()?;
        let mouth_nominal = Point3::from(home.translation.vector - Vector3::new(0.0, 0.0, s.reach_below));
        let mouth = mouth_nominal + Vector3::new(s.hole_offset.x, s.hole_offset.y, 0.0);
        let spread = s.start_spread;
        let start = mouth_nominal
            + Vector3::new(
                spread * (2.0 * rng.random::<f64>() - 1.0),
                spread * (2.0 * rng.random::<f64>() - 1.0),
                s.start_height,
            );
        let (pos_err, rot_err) = self.arm.solve_ik(&start, &self.tip_in_flange, &tool_down())?;
        if pos_err > 1e-6 || rot_err > 1e-6 {
            return Err(SimError::Robot {
                robot: self.arm.name().into(),
                message: format!(
                    "the arm cannot reach the start pose {start} with the tool down (error {pos_err:.2e} m, {rot_err:.2e} rad)"
                ),
            });
        }
        let mut world = World::new(s.world.clone())?;
        add_socket(&mut world, s, &mouth)?;
        let flange = self.arm.flange()?;
        let peg = add_peg(&mut world, s, &(flange * self.flange_from_peg));
        let depth = Vector3::new(0.0, 0.0, s.hole_depth);
        self.episode = Some(Episode {
            world,
            peg,
            nominal_target: mouth_nominal - depth,
            target: mouth - depth,
            steps: 0,
            wrench: Wrench::default(),
        });
        self.observation()
    }

    fn step(&mut self, action: &[f64; ACTION_DIM]) -> Result<Step<InsertionObservation>> {
        if !action.iter().all(|v| v.is_finite()) {
            return Err(SimError::invalid(format!("insertion action must be finite, got {action:?}")));
        }
        let s = &self.scenario;
        let ep = self.episode.as_mut().ok_or_else(|| SimError::invalid("InsertionEnv: call reset first"))?;
        let v = Vector3::from_iterator(action.iter().map(|a| a.clamp(-1.0, 1.0) * s.max_speed));
        let dt = ep.world.settings().dt;
        let n = ((s.control_period / dt).round() as usize).max(1);
        let down = tool_down();
        let (k, kr) = (s.stiffness, s.rot_stiffness);
        let max_deflection = s.max_force / k;
        for _ in 0..n {
            // Force limit (the arm controller's guard): no motion that deflects the wrist further
            // once the spring force reaches `max_force`.
            let deflection = -ep.wrench.force / k;
            let mut v_arm = v;
            if deflection.norm() > max_deflection {
                let d = deflection.normalize();
                let along = v_arm.dot(&d);
                if along > 0.0 {
                    v_arm -= d * along;
                }
            }
            self.arm.advance(&v_arm, &self.tip_in_flange, &down, K_ROT, 3.15, dt)?;
            let target = self.arm.flange()? * self.flange_from_peg;
            let body = ep
                .world
                .physics
                .bodies
                .get_mut(ep.peg)
                .ok_or_else(|| SimError::invalid("insertion: the peg vanished"))?;
            let pose = iso_from(body.position());
            let dx = target.translation.vector - pose.translation.vector;
            let dr = (target.rotation * pose.rotation.inverse()).scaled_axis();
            // First-order compliance: the wrist's spring-damper with its
            // bandwidth (stable at any stiffness); contacts then correct the velocity.
            body.set_linvel(vec_to(&(v_arm + dx * COMPLIANCE_BANDWIDTH)), true);
            body.set_angvel(vec_to(&(dr * COMPLIANCE_BANDWIDTH)), true);
            ep.wrench = Wrench { force: -dx * k, torque: -dr * kr };
            ep.world.step();
        }
        ep.steps += 1;
        let observation = self.observation()?;
        let reward = -Self::cost(&observation, action);
        let done = observation.inserted || observation.steps >= self.scenario.horizon;
        Ok(Step { observation, reward, done })
    }

    fn observation(&self) -> Result<InsertionObservation> {
        let ep = self.episode()?;
        let body = ep
            .world
            .physics
            .bodies
            .get(ep.peg)
            .ok_or_else(|| SimError::invalid("insertion: the peg vanished"))?;
        let peg_pose = iso_from(body.position());
        let tip = peg_pose * Point3::new(0.0, 0.0, -self.scenario.peg_height / 2.0);
        let distance = (tip - ep.target).norm();
        let lateral = ((tip.x - ep.target.x).powi(2) + (tip.y - ep.target.y).powi(2)).sqrt();
        let tol = self.scenario.success_tolerance;
        let inserted = tip.z - ep.target.z < tol && lateral < tol;
        Ok(InsertionObservation {
            time: ep.world.time(),
            steps: ep.steps,
            tip,
            tip_from_nominal: tip - ep.nominal_target,
            distance,
            peg_pose,
            wrench: ep.wrench,
            q: self.arm.q().to_vec(),
            inserted,
            mouth_height: self.scenario.hole_depth,
        })
    }

    fn reward(&self, observation: &InsertionObservation) -> f64 {
        -observation.distance / COST_UNIT
    }
}

/// A scripted baseline: servo the tip over the nominal hole (gain 1/mm),
/// then push down at half speed once centred within 20 µm (or already in
/// the hole). Blind to hole offsets; used by tests and `dexplan bench env`.
pub fn scripted_servo(observation: &InsertionObservation) -> [f64; ACTION_DIM] {
    let p = observation.tip_from_nominal;
    let lateral = (p.x * p.x + p.y * p.y).sqrt();
    let in_hole = p.z < observation.mouth_height;
    let down = if lateral < 2e-5 || in_hole { -0.5 } else { 0.0 };
    [(-1e3 * p.x).clamp(-1.0, 1.0), (-1e3 * p.y).clamp(-1.0, 1.0), down]
}
