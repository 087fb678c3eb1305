//! Continuous-control tasks as the learners see them: flat observation and
//! action vectors, a reward, and termination (goal reached) kept apart from
//! truncation (horizon), as the TD target needs. [`LegoTask`] wraps the
//! simulator's insertion scenario (thesis ch. 10.4); [`PointMass`] is the
//! 1-D double integrator the learner tests use.

use dexplan_sim::env::Env;
use dexplan_sim::scenarios::insertion::{InsertionEnv, InsertionScenario, OBSERVATION_DIM};

use crate::error::{AssemblyError, Result};

/// A per-step cost l(x, u) over observations and actions.
pub type CostFn = fn(&[f64], &[f64]) -> f64;

/// The outcome of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Reward r_t.
    pub reward: f64,
    /// The episode ended in a terminal state (no bootstrapping past it).
    pub terminated: bool,
    /// The episode hit its horizon.
    pub truncated: bool,
    /// The task's success criterion holds.
    pub success: bool,
}

/// A task with flat observations and actions in [-1, 1]^act_dim.
pub trait Task {
    /// Task name (written into policy files).
    fn name(&self) -> &str;
    /// Observation length.
    fn obs_dim(&self) -> usize;
    /// Action length.
    fn act_dim(&self) -> usize;
    /// Starts an episode from `seed`; writes the observation into `obs`.
    fn reset(&mut self, seed: u64, obs: &mut [f64]) -> Result<()>;
    /// Applies `action`; writes the next observation into `obs`.
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<Outcome>;
    /// A smooth model of the per-step cost l(x, u) over observations and
    /// actions, which the semi-supervisor expands (guided-DDPG); `None`: the
    /// task cannot be guided.
    fn supervisor_cost(&self) -> Option<CostFn> {
        None
    }
}

fn point_mass_cost(x: &[f64], u: &[f64]) -> f64 {
    x[0] * x[0] + 0.1 * x[1] * x[1] + 0.01 * u[0] * u[0]
}

/// The thesis cost l = 1e-4 ||a|| + ||FK(s) - p_tgt|| over the Lego task's
/// features (tip position in mm from the nominal target; distance in cm),
/// with the norms smoothed as sqrt(d^2 + alpha^2), alpha = 0.1 mm (the
/// clearance) and 0.01 action units, so the expansion has a Hessian.
fn lego_cost(x: &[f64], u: &[f64]) -> f64 {
    let d2: f64 = x[..3].iter().map(|v| v * v).sum();
    let a2: f64 = u.iter().map(|v| v * v).sum();
    0.1 * (d2 + 0.01).sqrt() + 1e-4 * (a2 + 1e-4).sqrt()
}

/// A point mass on a line between inelastic walls at +-2, x'' = 2u (|u| <= 1),
/// from x0 ~ U(-1, 1) at rest,
/// rewarded r = -(x^2 + 0.1 v^2 + 0.01 u^2) per step of 0.05 s for 50 steps.
/// The zero policy returns about -17 on average (x stays put).
#[derive(Debug, Clone, PartialEq)]
pub struct PointMass {
    x: f64,
    v: f64,
    t: usize,
    /// Episode length (steps).
    pub horizon: usize,
}

impl Default for PointMass {
    fn default() -> Self {
        Self { x: 0.0, v: 0.0, t: 0, horizon: 50 }
    }
}

impl Task for PointMass {
    fn name(&self) -> &str {
        "point-mass"
    }
    fn obs_dim(&self) -> usize {
        2
    }
    fn act_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64, obs: &mut [f64]) -> Result<()> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        self.x = rng.random_range(-1.0..1.0);
        self.v = 0.0;
        self.t = 0;
        obs.copy_from_slice(&[self.x, self.v]);
        Ok(())
    }
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<Outcome> {
        const DT: f64 = 0.05;
        let u = action.first().copied().unwrap_or(0.0);
        if !u.is_finite() {
            return Err(AssemblyError::invalid("point mass: action must be finite"));
        }
        let u = u.clamp(-1.0, 1.0);
        self.v += 2.0 * u * DT;
        self.x += self.v * DT;
        if self.x.abs() > 2.0 {
            self.x = self.x.clamp(-2.0, 2.0);
            self.v = 0.0;
        }
        self.t += 1;
        obs.copy_from_slice(&[self.x, self.v]);
        let reward = -point_mass_cost(&[self.x, self.v], &[u]);
        Ok(Outcome {
            reward,
            terminated: false,
            truncated: self.t >= self.horizon,
            success: self.x.abs() < 0.05 && self.v.abs() < 0.05,
        })
    }
    fn supervisor_cost(&self) -> Option<CostFn> {
        Some(point_mass_cost)
    }
}

/// Lego-like brick insertion (thesis ch. 10.4) over the simulator's [`InsertionEnv`].
pub struct LegoTask {
    env: InsertionEnv,
}

impl LegoTask {
    /// The task of a scenario (a task name from `InsertionScenario::task` plus a variant).
    pub fn new(scenario: InsertionScenario) -> Result<Self> {
        Ok(Self { env: scenario.build()? })
    }

    /// The named task and variant (`"nominal"` for none).
    pub fn named(task: &str, variant: &str) -> Result<Self> {
        Self::new(InsertionScenario::task(task)?.with_variant(variant)?)
    }

    /// The environment.
    pub fn env(&self) -> &InsertionEnv {
        &self.env
    }
}

impl Task for LegoTask {
    fn name(&self) -> &str {
        &self.env.scenario().task
    }
    fn obs_dim(&self) -> usize {
        OBSERVATION_DIM
    }
    fn act_dim(&self) -> usize {
        3
    }
    fn reset(&mut self, seed: u64, obs: &mut [f64]) -> Result<()> {
        let o = self.env.reset(seed)?;
        obs.copy_from_slice(&o.features());
        Ok(())
    }
    fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<Outcome> {
        if action.len() != 3 {
            return Err(AssemblyError::invalid(format!(
                "lego task: 3 action values expected, got {}",
                action.len()
            )));
        }
        let step = self.env.step(&[action[0], action[1], action[2]])?;
        obs.copy_from_slice(&step.observation.features());
        let success = step.observation.inserted;
        Ok(Outcome { reward: step.reward, terminated: success, truncated: step.done && !success, success })
    }
    fn supervisor_cost(&self) -> Option<CostFn> {
        Some(lego_cost)
    }
}
