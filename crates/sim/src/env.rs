//! A small environment interface for the manipulation (ch. 7-9) and
//! assembly (ch. 10) scenarios: reset with a seed, step with an action at
//! the controller rate, observe, and a reward hook. [`GraspEnv`] implements
//! it for the lift scenario: a hand around an object whose pose is
//! perturbed by the seed, resting on a table; actions are DOF position targets and a palm
//! displacement; the default reward is the object's height gain.

use dexplan_geometry::robot::{HandConfig, HandModel};
use nalgebra::{DVector, Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Result, SimError};
use crate::hand::{HandSimSettings, SimHand};
use crate::sensors::{Contactee, TactileContact, tactile_contacts};
use crate::world::{Material, ObjectId, World, WorldSettings};
use crate::{JointCommand, ObjectShape};

/// One transition.
#[derive(Debug, Clone, PartialEq)]
pub struct Step<O> {
    /// Observation after the action.
    pub observation: O,
    /// Reward of the transition.
    pub reward: f64,
    /// Whether the episode ended.
    pub done: bool,
}

/// A simulated scenario driven at a controller rate.
pub trait Env {
    /// Action type.
    type Action;
    /// Observation type.
    type Observation;
    /// Starts a new episode; all randomness derives from `seed`.
    fn reset(&mut self, seed: u64) -> Result<Self::Observation>;
    /// Applies `action` for one control period.
    fn step(&mut self, action: &Self::Action) -> Result<Step<Self::Observation>>;
    /// The current observation.
    fn observation(&self) -> Result<Self::Observation>;
    /// Reward hook: the reward of reaching `observation` (override per task).
    fn reward(&self, observation: &Self::Observation) -> f64;
}

/// Action of [`GraspEnv`].
#[derive(Debug, Clone, PartialEq)]
pub struct GraspAction {
    /// Position target of every actuated DOF.
    pub q_target: DVector<f64>,
    /// Palm target displacement from the start pose (world frame, m).
    pub palm_offset: Vector3<f64>,
}

/// Observation of [`GraspEnv`].
#[derive(Debug, Clone, PartialEq)]
pub struct GraspObservation {
    /// Simulated time (s).
    pub time: f64,
    /// Actuated DOF positions.
    pub q: DVector<f64>,
    /// Actuated DOF velocities.
    pub qd: DVector<f64>,
    /// `world_from_object`.
    pub object_pose: Isometry3<f64>,
    /// Total normal force between hand and object (N).
    pub grip_force: f64,
}

/// The lift scenario as an [`Env`].
pub struct GraspEnv {
    hand: HandModel,
    config: HandConfig,
    shape: ObjectShape,
    object_pose: Isometry3<f64>,
    mass: f64,
    /// Standard deviation of the seeded object position perturbation (m).
    pub position_noise: f64,
    /// Control period (s).
    pub control_period: f64,
    /// Episode length (s).
    pub horizon: f64,
    world_settings: WorldSettings,
    state: Option<(World, SimHand, ObjectId, f64)>,
    contacts: Vec<TactileContact>,
}

impl GraspEnv {
    /// A scenario: `hand` at `config`, a free object of `mass` at `object_pose`.
    pub fn new(
        hand: HandModel,
        config: HandConfig,
        shape: ObjectShape,
        object_pose: Isometry3<f64>,
        mass: f64,
    ) -> Self {
        Self {
            hand,
            config,
            shape,
            object_pose,
            mass,
            position_noise: 0.001,
            control_period: 0.01,
            horizon: 2.0,
            world_settings: WorldSettings::default(),
            state: None,
            contacts: Vec::new(),
        }
    }

    fn state(&self) -> Result<&(World, SimHand, ObjectId, f64)> {
        self.state
            .as_ref()
            .ok_or_else(|| SimError::invalid("GraspEnv: call reset before step or observation"))
    }
}

impl Env for GraspEnv {
    type Action = GraspAction;
    type Observation = GraspObservation;

    fn reset(&mut self, seed: u64) -> Result<GraspObservation> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut pose = self.object_pose;
        for k in 0..3 {
            pose.translation.vector[k] += self.position_noise * (2.0 * rng.random::<f64>() - 1.0);
        }
        let mut world = World::new(self.world_settings.clone())?;
        // A table under the object's lowest point.
        let (lo, hi) = self.shape.local_bounds();
        let zmin = (0..8)
            .map(|i| {
                let c = Point3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                (pose * c).z
            })
            .fold(f64::INFINITY, f64::min);
        world.add_ground(zmin, Material::default());
        let obj = world.add_object("object", &self.shape, &pose, self.mass, Material::default())?;
        let hand = SimHand::build(&mut world, &self.hand, &self.config, &HandSimSettings::default())?;
        let z0 = pose.translation.z;
        self.state = Some((world, hand, obj, z0));
        self.observation()
    }

    fn step(&mut self, action: &GraspAction) -> Result<Step<GraspObservation>> {
        let start = Point3::from(self.config.palm.translation.vector);
        let (world, hand, _, _) =
            self.state.as_mut().ok_or_else(|| SimError::invalid("GraspEnv: call reset first"))?;
        if action.q_target.len() != hand.num_dofs() {
            return Err(SimError::invalid(format!(
                "action has {} DOF targets, the hand has {}",
                action.q_target.len(),
                hand.num_dofs()
            )));
        }
        for (d, &t) in action.q_target.iter().enumerate() {
            hand.set_command(world, d, JointCommand::Position(t))?;
        }
        hand.set_palm_target(world, &(start + action.palm_offset))?;
        let n = ((self.control_period / world.settings().dt).round() as usize).max(1);
        for _ in 0..n {
            world.step();
        }
        let observation = self.observation()?;
        let reward = self.reward(&observation);
        Ok(Step { done: observation.time >= self.horizon, observation, reward })
    }

    fn observation(&self) -> Result<GraspObservation> {
        let (world, hand, obj, _) = self.state()?;
        let n = hand.num_dofs();
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        hand.dof_state(world, &mut q, &mut qd)?;
        let mut contacts = self.contacts.clone();
        tactile_contacts(world, hand, &mut contacts);
        let grip_force =
            contacts.iter().filter(|c| c.other == Contactee::Object(*obj)).map(|c| c.normal_force).sum();
        Ok(GraspObservation {
            time: world.time(),
            q: DVector::from_vec(q),
            qd: DVector::from_vec(qd),
            object_pose: world.object_pose(*obj).ok_or_else(|| SimError::invalid("object vanished"))?,
            grip_force,
        })
    }

    fn reward(&self, observation: &GraspObservation) -> f64 {
        let z0 = self.state.as_ref().map_or(0.0, |s| s.3);
        observation.object_pose.translation.z - z0
    }
}
