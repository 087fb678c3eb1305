//! The planar manipulation scenario of thesis ch. 7.3 / 8.5: the two-finger
//! 4-DOF hand (`planar-two-finger`, palm up, fingers in the world x-z plane)
//! holds a 0.5 kg box between its hemispherical fingertips; the box is
//! constrained to the vertical plane (x, z translation, rotation about y),
//! as in the thesis ("the simulation constrained the motion of the object
//! into vertical plane"). The hand is torque-driven.
//!
//! The thesis moves the object from (139 mm, 0 mm, 0 deg) to (150 mm, -10 mm,
//! 5 deg) in its MuJoCo world frame, whose origin it does not give. Here the
//! same displacement (+11 mm along the approach axis, -10 mm across, +5 deg)
//! starts from a pose the hand reaches with bent fingers (85 mm above the
//! palm). The start configuration comes from inverse kinematics of the
//! fingertip spheres onto the box's sides, derived from the hand model.

use dexplan_geometry::robot::HandModel;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

pub use super::fingertip_hand::Fingertip;
use super::fingertip_hand::{FingertipHand, fingertip_spheres, reach_targets};
use crate::env::{Env, Step};
use crate::error::{Result, SimError};
use crate::object::ObjectShape;
use crate::sensors::TactileContact;
use crate::world::{Material, World, WorldSettings};

/// A pose in the world x-z plane: position (m) and rotation about world +y (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PlanarPose {
    /// World x (m).
    pub x: f64,
    /// World z (m, up).
    pub z: f64,
    /// Rotation about world +y (rad).
    pub theta: f64,
}

impl PlanarPose {
    /// A pose from `[x, z, theta]`.
    pub fn from_array(v: [f64; 3]) -> Self {
        Self { x: v[0], z: v[1], theta: v[2] }
    }

    /// `[x, z, theta]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.x, self.z, self.theta]
    }

    /// The spatial pose (translation `(x, 0, z)`, rotation `theta` about +y).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, 0.0, self.z),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.theta),
        )
    }
}

/// The planar part of a spatial pose (rotation read about +y).
pub fn planar_pose(pose: &Isometry3<f64>) -> PlanarPose {
    let r = pose.rotation.to_rotation_matrix();
    let m = r.matrix();
    PlanarPose { x: pose.translation.x, z: pose.translation.z, theta: m[(0, 2)].atan2(m[(0, 0)]) }
}

/// The planar scenario as data. `Default` is the thesis task.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarScenario {
    /// Hand name or URDF path (default `planar-two-finger`).
    pub hand: String,
    /// Half extents of the box (m; x across the fingers, y out of plane, z up).
    pub half_extents: Vector3<f64>,
    /// True object mass (kg; thesis "approximately 0.5 kg").
    pub mass: f64,
    /// Friction coefficient of the box surface (the thesis simulation used 1).
    pub friction: f64,
    /// Start pose of the box (world frame, palm at the origin, approach +z).
    pub start: PlanarPose,
    /// Goal pose (start + thesis displacement (+11 mm up, -10 mm across, +5 deg)).
    pub goal: PlanarPose,
    /// Fingertip penetration at the start (m): the fingers touch the box at once.
    pub preload: f64,
    /// Physics settings (default 1 ms steps; the thesis used 2 ms in MuJoCo).
    pub world: WorldSettings,
    /// Controller period (s; default 2 ms = 500 Hz).
    pub control_period: f64,
    /// Episode length (s).
    pub horizon: f64,
    /// Viscous damping of every hand joint (N m s/rad; default 0, the thesis' ideal joints;
    /// rapier's multibody default would be 0.1).
    pub joint_damping: f64,
}

impl Default for PlanarScenario {
    fn default() -> Self {
        let start = PlanarPose { x: 0.0, z: 0.085, theta: 0.0 };
        Self {
            hand: "planar-two-finger".into(),
            half_extents: Vector3::new(0.025, 0.02, 0.02),
            mass: 0.5,
            friction: 1.0,
            start,
            goal: PlanarPose { x: start.x - 0.010, z: start.z + 0.011, theta: 5f64.to_radians() },
            preload: 2e-4,
            world: WorldSettings::default(),
            control_period: 2e-3,
            horizon: 6.0,
            joint_damping: 0.0,
        }
    }
}

impl PlanarScenario {
    /// Checks the values.
    pub fn validate(&self) -> Result<()> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SimError::invalid(format!(
                    "planar scenario: {what} must be positive and finite, got {v}"
                )))
            }
        };
        pos(self.mass, "mass")?;
        pos(self.control_period, "control_period")?;
        pos(self.horizon, "horizon")?;
        if !(self.joint_damping.is_finite() && self.joint_damping >= 0.0) {
            return Err(SimError::invalid(format!(
                "planar scenario: joint_damping {} must be >= 0",
                self.joint_damping
            )));
        }
        for k in 0..3 {
            pos(self.half_extents[k], "half extent")?;
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(SimError::invalid(format!(
                "planar scenario: friction {} must be >= 0",
                self.friction
            )));
        }
        let all = self.start.to_array().into_iter().chain(self.goal.to_array()).chain([self.preload]);
        if !all.into_iter().all(f64::is_finite) {
            return Err(SimError::invalid("planar scenario: start, goal and preload must be finite"));
        }
        Ok(())
    }

    /// Builds the environment (reset with seed 0).
    pub fn build(&self) -> Result<PlanarEnv> {
        self.validate()?;
        let model = HandModel::load(&self.hand)?;
        let fingertips = fingertip_spheres(&model, "planar")?;
        if fingertips.len() != 2 {
            return Err(SimError::Robot {
                robot: model.robot().name().into(),
                message: format!("the planar scenario needs two fingers, the hand has {}", fingertips.len()),
            });
        }
        let q0 = start_configuration(&model, &fingertips, self)?;
        let hand = FingertipHand::new(model, fingertips, q0, "PlanarEnv");
        let mut env = PlanarEnv { scenario: self.clone(), hand };
        env.reset(0)?;
        Ok(env)
    }
}

/// Damped Gauss-Newton IK: fingertip sphere centres onto the box sides.
fn start_configuration(model: &HandModel, tips: &[Fingertip], s: &PlanarScenario) -> Result<Vec<f64>> {
    let robot = model.robot();
    let n = robot.num_dofs();
    let world_from_object = s.start.to_isometry();
    let mut poses = vec![Isometry3::identity(); robot.num_links()];
    // Elbows out: proximal joints tilt outwards, distal joints bend back in.
    let q: Vec<f64> = (0..n).map(|d| if d % 2 == 0 { -0.5 } else { 1.2 }).collect();
    robot.link_poses(&Isometry3::identity(), &q, &mut poses)?;
    let targets: Vec<Point3<f64>> = tips
        .iter()
        .map(|t| {
            let side = (poses[t.link] * t.centre).x - s.start.x;
            let dx = side.signum() * (s.half_extents.x + t.radius - s.preload);
            world_from_object * Point3::new(dx, 0.0, 0.0)
        })
        .collect();
    if let Some(q) = reach_targets(model, tips, &targets, q, 100, f64::INFINITY)? {
        return Ok(q);
    }
    Err(SimError::Robot {
        robot: robot.name().into(),
        message: format!("the fingertips cannot reach the box sides at the start pose {:?}", s.start),
    })
}

/// Sensor readings of one control tick (buffers reused across ticks).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanarReadings {
    /// Simulated time (s).
    pub time: f64,
    /// Joint encoders: DOF positions (rad).
    pub q: Vec<f64>,
    /// DOF velocities (rad/s).
    pub qd: Vec<f64>,
    /// Motor torques (N m).
    pub efforts: Vec<f64>,
    /// Object pose from "vision" (`world_from_object`).
    pub object_pose: Isometry3<f64>,
    /// Tactile contacts between the hand and the object.
    pub contacts: Vec<TactileContact>,
}

impl PlanarReadings {
    /// Empty readings sized for `dofs` DOFs (capacity for 64 contacts).
    pub fn new(dofs: usize) -> Self {
        Self {
            time: 0.0,
            q: vec![0.0; dofs],
            qd: vec![0.0; dofs],
            efforts: vec![0.0; dofs],
            object_pose: Isometry3::identity(),
            contacts: Vec::with_capacity(64),
        }
    }
}

/// The planar scenario as a torque-driven [`Env`].
pub struct PlanarEnv {
    scenario: PlanarScenario,
    hand: FingertipHand,
}

impl PlanarEnv {
    /// The scenario.
    pub fn scenario(&self) -> &PlanarScenario {
        &self.scenario
    }

    /// The hand model.
    pub fn hand(&self) -> &HandModel {
        &self.hand.model
    }

    /// The fingertip spheres, one per finger.
    pub fn fingertips(&self) -> &[Fingertip] {
        &self.hand.fingertips
    }

    /// The start configuration (fingertips on the box sides).
    pub fn initial_q(&self) -> &[f64] {
        &self.hand.q0
    }

    /// The world (after [`Env::reset`]).
    pub fn world(&self) -> Option<&World> {
        self.hand.world()
    }

    /// Sets every DOF's torque (N m), held until the next call.
    pub fn apply_torques(&mut self, tau: &[f64]) -> Result<()> {
        self.hand.apply_torques(tau)
    }

    /// Steps the physics for one control period.
    pub fn advance(&mut self) -> Result<()> {
        self.hand.advance(self.scenario.control_period)
    }

    /// Fills `out` with the current readings (no allocation once `out` has
    /// the right sizes and enough contact capacity).
    pub fn read(&self, out: &mut PlanarReadings) -> Result<()> {
        self.hand.read(out)
    }

    /// Object linear and angular velocity (world frame; ground truth, for logs).
    pub fn object_velocity(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        self.hand.object_velocity()
    }

    /// `world_from_link` of every URDF link of the simulated hand.
    pub fn link_poses(&self, out: &mut [Isometry3<f64>]) -> Result<()> {
        self.hand.link_poses(out)
    }
}

impl Env for PlanarEnv {
    type Action = Vec<f64>;
    type Observation = PlanarReadings;

    /// Rebuilds the world at the start pose (the scenario has no randomness:
    /// `seed` is accepted for the interface).
    fn reset(&mut self, _seed: u64) -> Result<PlanarReadings> {
        let s = &self.scenario;
        let mut world = World::new(s.world.clone())?;
        let shape = ObjectShape::cuboid(s.half_extents)?;
        let material = Material { friction: s.friction, restitution: 0.0 };
        let obj = world.add_object("box", &shape, &s.start.to_isometry(), s.mass, material)?;
        if let Some(b) = world.physics.bodies.get_mut(obj.0) {
            b.set_locked_axes(
                LockedAxes::TRANSLATION_LOCKED_Y
                    | LockedAxes::ROTATION_LOCKED_X
                    | LockedAxes::ROTATION_LOCKED_Z,
                true,
            );
        }
        self.hand.start(world, obj, s.joint_damping)?;
        self.observation()
    }

    fn step(&mut self, action: &Vec<f64>) -> Result<Step<PlanarReadings>> {
        self.apply_torques(action)?;
        self.advance()?;
        let observation = self.observation()?;
        let reward = self.reward(&observation);
        Ok(Step { done: observation.time >= self.scenario.horizon - 1e-12, observation, reward })
    }

    fn observation(&self) -> Result<PlanarReadings> {
        let mut r = PlanarReadings::new(self.hand.q0.len());
        self.read(&mut r)?;
        Ok(r)
    }

    /// Minus the pose error to the goal (m; rotation weighted by the box half width).
    fn reward(&self, observation: &PlanarReadings) -> f64 {
        let p = planar_pose(&observation.object_pose);
        let g = self.scenario.goal;
        let w = self.scenario.half_extents.x;
        -((p.x - g.x).powi(2) + (p.z - g.z).powi(2) + (w * (p.theta - g.theta)).powi(2)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_pose_round_trip() {
        let p = PlanarPose { x: 0.01, z: -0.2, theta: 0.3 };
        let q = planar_pose(&p.to_isometry());
        assert!((q.x - p.x).abs() < 1e-15 && (q.z - p.z).abs() < 1e-15 && (q.theta - p.theta).abs() < 1e-12);
    }

    #[test]
    fn start_configuration_puts_the_tips_on_the_box_sides() {
        let s = PlanarScenario::default();
        let env = s.build().unwrap();
        let robot = env.hand().robot();
        let mut poses = vec![Isometry3::identity(); robot.num_links()];
        robot.link_poses(&Isometry3::identity(), env.initial_q(), &mut poses).unwrap();
        let mut xs: Vec<f64> = env.fingertips().iter().map(|t| (poses[t.link] * t.centre).x).collect();
        xs.sort_by(f64::total_cmp);
        let reach = s.half_extents.x + env.fingertips()[0].radius - s.preload;
        assert!((xs[0] + reach).abs() < 1e-8 && (xs[1] - reach).abs() < 1e-8, "{xs:?}");
        // Elbows out: each distal joint (the distal link's origin) lies outside its finger base.
        for t in env.fingertips() {
            let elbow = poses[t.link].translation.x;
            assert!(elbow.abs() > 0.03 + 1e-3, "elbow at x = {elbow}");
        }
    }

    #[test]
    fn unheld_box_falls_and_readings_have_the_hand_dofs() {
        let mut env = PlanarScenario::default().build().unwrap();
        let mut r = PlanarReadings::new(4);
        for _ in 0..50 {
            env.apply_torques(&[0.0; 4]).unwrap();
            env.advance().unwrap();
        }
        env.read(&mut r).unwrap();
        assert_eq!(r.q.len(), 4);
        let p = planar_pose(&r.object_pose);
        assert!(p.z < 0.085 - 1e-3, "the box should slide down without squeeze: z = {}", p.z);
        assert!(p.theta.abs() < 0.2 && r.object_pose.translation.y.abs() < 1e-9, "planar lock");
    }
}
