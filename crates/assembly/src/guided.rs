//! Guided-DDPG (thesis ch. 10.3, Alg. 10): each epoch the semi-supervisor
//! ([`crate::supervisor`]) improves a linear-Gaussian trajectory
//! distribution starting from the linearised actor over `n_trajopt`
//! sub-iterations of `samples` rollouts each (every transition into R2), its
//! final trajectories go into the supervision buffer R1 as (s, a, Q^to) with
//! Q^to the discounted cost-to-go actually incurred, and then `n_ddpg`
//! exploration rollouts of the actor train critic and actor by (10.13) and
//! (10.14) with w_to = c / (c + N_roll); `n_ddpg` grows by `n_inc` per epoch.
//!
//! Deterministic for a seed; [`Checkpoint`]s written after every epoch hold
//! the whole learner state, and a run resumed from one continues bit for bit
//! as if it had never stopped.

use std::path::Path;

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::agent::{Agent, AgentSettings, AgentState, Algo, SupervisionBatch, gaussian};
use crate::controller::LinearGaussianController;
use crate::dynamics::Trajectories;
use crate::error::{AssemblyError, Result};
use crate::replay::{Batch, ReplayBuffer, SupervisionBuffer};
use crate::state::RngState;
use crate::supervisor::{Supervisor, SupervisorSettings};
use crate::task::{CostFn, Task};
use crate::train::{EpisodeStat, TrainReport};

/// Settings of guided-DDPG (defaults: the thesis's parameter list).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuidedSettings {
    /// Actor-critic settings (soft update 0.001, batch 64).
    pub agent: AgentSettings,
    /// Epochs EP (100).
    pub epochs: usize,
    /// Initial DDPG rollouts per epoch N_ddpg (21).
    pub n_ddpg: usize,
    /// Increase of N_ddpg per epoch N_inc (15).
    pub n_inc: usize,
    /// Trajectory-optimisation sub-iterations N_trajopt (3).
    pub n_trajopt: usize,
    /// Rollouts per sub-iteration and for R1 (the thesis does not state it; 5, GPS's usual).
    pub samples: usize,
    /// c of w_to = c / (c + N_roll) (default 100: on the Lego task c = 10 never reached 50%
    /// success within 400 rollouts over 3 seeds, c = 100 did on 2 of 3; the thesis found 1-10
    /// best, without our Q normalisation of the actor term).
    pub decay: f64,
    /// Capacity of R1 (2000).
    pub supervision_buffer: usize,
    /// Capacity of R2 (1e6).
    pub buffer: usize,
    /// Batch size N_to of the supervision terms (64).
    pub supervision_batch: usize,
    /// Exploration standard deviation of the linearised actor p_hat_theta (action units).
    pub controller_sigma: f64,
    /// The semi-supervisor.
    pub supervisor: SupervisorSettings,
}

impl Default for GuidedSettings {
    fn default() -> Self {
        Self {
            agent: AgentSettings::new(Algo::GuidedDdpg),
            epochs: 100,
            n_ddpg: 21,
            n_inc: 15,
            n_trajopt: 3,
            samples: 5,
            decay: 100.0,
            supervision_buffer: 2000,
            buffer: 1_000_000,
            supervision_batch: 64,
            controller_sigma: 0.3,
            supervisor: SupervisorSettings::default(),
        }
    }
}

/// When to stop (not part of the learning state: a resumed run may change it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Budget {
    /// Stop after this many rollouts in total (semi-supervisor's included).
    pub max_rollouts: usize,
    /// Stop once the actor succeeds this many times in a row (0: never).
    pub stop_after_successes: usize,
}

/// Schema tag of checkpoint files.
pub const CHECKPOINT_SCHEMA: &str = "dexplan.assembly-checkpoint/1";

/// The complete state of a guided-DDPG run at an epoch boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    schema: String,
    /// Task trained on.
    pub task: String,
    /// Seed of the run.
    pub seed: u64,
    /// Settings of the run.
    pub settings: GuidedSettings,
    /// The next epoch to run.
    pub epoch: usize,
    n_ddpg: usize,
    n_roll: usize,
    streak: usize,
    step_mult: f64,
    agent: AgentState,
    rng: RngState,
    r1: SupervisionBuffer,
    r2: ReplayBuffer,
    /// The learning curve so far.
    pub report: TrainReport,
}

impl Checkpoint {
    /// Writes the checkpoint (to a temporary file, then renamed into place).
    pub fn save(&self, path: &Path) -> Result<()> {
        let err = |m: String| AssemblyError::Policy { file: path.display().to_string(), message: m };
        let text = serde_json::to_string(self).map_err(|e| err(format!("cannot encode: {e}")))?;
        let tmp = path.with_extension("partial");
        std::fs::write(&tmp, text).map_err(|e| err(format!("cannot write: {e}")))?;
        std::fs::rename(&tmp, path).map_err(|e| err(format!("cannot write: {e}")))
    }

    /// Reads a checkpoint file.
    pub fn load(path: &Path) -> Result<Self> {
        let err = |m: String| AssemblyError::Policy { file: path.display().to_string(), message: m };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| err(format!("not a JSON checkpoint ({e})")))?;
        if value.get("schema").and_then(|v| v.as_str()) != Some(CHECKPOINT_SCHEMA) {
            return Err(err(format!("not a {CHECKPOINT_SCHEMA} file")));
        }
        serde_json::from_value(value).map_err(|e| err(format!("corrupt checkpoint: {e}")))
    }
}

struct Run<'a> {
    task: &'a mut dyn Task,
    settings: &'a GuidedSettings,
    seed: u64,
    cost: CostFn,
    agent: Agent,
    rng: ChaCha8Rng,
    r1: SupervisionBuffer,
    r2: ReplayBuffer,
    report: TrainReport,
    streak: usize,
    n_roll: usize,
    obs: Vec<f64>,
    next: Vec<f64>,
    act: Vec<f64>,
}

enum Sampler<'c> {
    Actor(f64),
    Controller(&'c LinearGaussianController),
}

/// One rollout's record: states, controls (as applied), rewards.
struct Rollout {
    states: Vec<DVector<f64>>,
    controls: Vec<DVector<f64>>,
    rewards: Vec<f64>,
}

impl Run<'_> {
    fn reset_seed(&self) -> u64 {
        self.seed.wrapping_mul(1_000_003).wrapping_add(self.report.episodes.len() as u64)
    }

    /// A semi-supervisor rollout; every transition goes into R2.
    fn sample(&mut self, sampler: &Sampler<'_>) -> Result<Rollout> {
        let s = self.reset_seed();
        self.task.reset(s, &mut self.obs)?;
        let a = self.task.act_dim();
        let mut r = Rollout {
            states: vec![DVector::from_column_slice(&self.obs)],
            controls: vec![],
            rewards: vec![],
        };
        let mut stat = EpisodeStat { ret: 0.0, steps: 0, success: false, supervised: true };
        let mut xi = vec![0.0; a];
        loop {
            xi.iter_mut().for_each(|v| *v = gaussian(&mut self.rng));
            match sampler {
                Sampler::Actor(sigma) => {
                    self.agent.act(&self.obs, &mut self.act)?;
                    self.act.iter_mut().zip(&xi).for_each(|(u, e)| *u += sigma * e);
                }
                Sampler::Controller(c) => {
                    let x = DVector::from_column_slice(&self.obs);
                    self.act.copy_from_slice(c.sample(stat.steps, &x, &xi)?.as_slice());
                }
            }
            self.act.iter_mut().for_each(|u| *u = u.clamp(-1.0, 1.0));
            let out = self.transition()?;
            self.r2.push(&self.obs, &self.act, out.reward, &self.next, out.terminated);
            std::mem::swap(&mut self.obs, &mut self.next);
            r.controls.push(DVector::from_column_slice(&self.act));
            r.states.push(DVector::from_column_slice(&self.obs));
            r.rewards.push(out.reward);
            stat.ret += out.reward;
            stat.steps += 1;
            if out.terminated || out.truncated {
                stat.success = out.success;
                break;
            }
        }
        self.report.episodes.push(stat);
        Ok(r)
    }

    fn transition(&mut self) -> Result<crate::task::Outcome> {
        let out = self.task.step(&self.act, &mut self.next)?;
        self.report.env_steps += 1;
        if !out.reward.is_finite() || !self.next.iter().all(|v| v.is_finite()) {
            return Err(AssemblyError::Sim(format!(
                "task '{}' returned a non-finite transition",
                self.task.name()
            )));
        }
        Ok(out)
    }

    /// `samples` rollouts padded to a common horizon (a finished episode stays in its last state).
    fn sample_batch(
        &mut self,
        sampler: &Sampler<'_>,
        budget: &Budget,
    ) -> Result<Option<(Trajectories, Vec<Rollout>)>> {
        let mut rolls = Vec::new();
        for _ in 0..self.settings.samples {
            if self.report.episodes.len() >= budget.max_rollouts {
                return Ok(None);
            }
            rolls.push(self.sample(sampler)?);
        }
        let horizon = rolls.iter().map(|r| r.controls.len()).max().unwrap_or(0);
        let mut data = Trajectories::default();
        for r in &rolls {
            let (mut xs, mut us) = (r.states.clone(), r.controls.clone());
            let last = xs[xs.len() - 1].clone();
            while us.len() < horizon {
                us.push(DVector::zeros(self.task.act_dim()));
                xs.push(last.clone());
            }
            data.states.push(xs);
            data.controls.push(us);
        }
        Ok(Some((data, rolls)))
    }

    /// The semi-supervisor phase (Alg. 10 lines 4-11). `false`: the budget ran out.
    fn supervise(&mut self, supervisor: &mut Supervisor, budget: &Budget) -> Result<bool> {
        supervisor.restart();
        let sigma = self.settings.controller_sigma;
        let Some((mut data, _)) = self.sample_batch(&Sampler::Actor(sigma), budget)? else {
            return Ok(false);
        };
        let means = data.mean_states();
        let horizon = data.controls[0].len();
        let mut reference =
            LinearGaussianController::linearize(self.agent.actor(), &means[..horizon], sigma)?;
        let mut p = reference.clone();
        for it in 0..self.settings.n_trajopt {
            p = supervisor.update(&data, &reference, &self.cost)?.controller;
            if it + 1 < self.settings.n_trajopt {
                let Some((d, _)) = self.sample_batch(&Sampler::Controller(&p), budget)? else {
                    return Ok(false);
                };
                // Successive sub-iterations stay near the previous distribution (10.11).
                data = pad_or_cut(d, p.horizon());
                reference = p.clone();
            }
        }
        let Some((_, rolls)) = self.sample_batch(&Sampler::Controller(&p), budget)? else { return Ok(false) };
        let gamma = self.settings.agent.gamma;
        for r in &rolls {
            let mut q = 0.0;
            let mut qs = vec![0.0; r.rewards.len()];
            for t in (0..r.rewards.len()).rev() {
                q = r.rewards[t] + gamma * q;
                qs[t] = q;
            }
            for ((x, u), q) in r.states.iter().zip(&r.controls).zip(&qs) {
                self.r1.push(x.as_slice(), u.as_slice(), *q);
            }
        }
        Ok(true)
    }

    /// One actor rollout with guided learning at every step (Alg. 10 lines 13-21).
    fn ddpg_rollout(&mut self, batch: &mut Batch, sup: &mut SupervisionBatch) -> Result<EpisodeStat> {
        let s = self.reset_seed();
        self.task.reset(s, &mut self.obs)?;
        let w_to = self.settings.decay / (self.settings.decay + self.n_roll as f64);
        self.n_roll += 1;
        let mut stat = EpisodeStat { ret: 0.0, steps: 0, success: false, supervised: false };
        let n = self.settings.agent.batch_size;
        loop {
            self.agent.explore(&self.obs, &mut self.act)?;
            let out = self.transition()?;
            self.r2.push(&self.obs, &self.act, out.reward, &self.next, out.terminated);
            std::mem::swap(&mut self.obs, &mut self.next);
            stat.ret += out.reward;
            stat.steps += 1;
            if self.r2.len() >= n {
                self.r2.sample(n, &mut self.rng, batch);
                self.r1.sample(self.settings.supervision_batch, &mut self.rng, sup);
                self.agent.update_supervised(batch, Some((sup, w_to)))?;
            }
            if out.terminated || out.truncated {
                stat.success = out.success;
                break;
            }
        }
        self.report.episodes.push(stat);
        self.streak = if stat.success { self.streak + 1 } else { 0 };
        Ok(stat)
    }
}

fn pad_or_cut(mut d: Trajectories, horizon: usize) -> Trajectories {
    for (xs, us) in d.states.iter_mut().zip(&mut d.controls) {
        us.truncate(horizon);
        xs.truncate(horizon + 1);
        let (m, last) = (us.first().map_or(0, |u| u.len()), xs[xs.len() - 1].clone());
        while us.len() < horizon {
            us.push(DVector::zeros(m));
            xs.push(last.clone());
        }
    }
    d
}

/// Trains guided-DDPG on `task`, from scratch or from `resume`; writes a
/// checkpoint to `checkpoint` after every epoch; `on_episode(index, stat)`
/// after every rollout (the semi-supervisor's flagged `supervised`).
pub fn train_guided(
    task: &mut dyn Task,
    settings: &GuidedSettings,
    seed: u64,
    budget: Budget,
    resume: Option<Checkpoint>,
    checkpoint: Option<&Path>,
    mut on_episode: impl FnMut(usize, &EpisodeStat),
) -> Result<(Agent, TrainReport)> {
    let start = std::time::Instant::now();
    let cost = task.supervisor_cost().ok_or_else(|| {
        AssemblyError::invalid(format!("task '{}' has no cost model for the semi-supervisor", task.name()))
    })?;
    if settings.samples == 0 || settings.n_trajopt == 0 || settings.decay.is_nan() || settings.decay <= 0.0 {
        return Err(AssemblyError::invalid("guided-DDPG: samples, n_trajopt and c must be positive"));
    }
    let (o, a) = (task.obs_dim(), task.act_dim());
    let mut supervisor = Supervisor::new(settings.supervisor)?;
    let mut run = Run {
        settings,
        seed,
        cost,
        agent: Agent::new(o, a, settings.agent.clone(), seed)?,
        rng: ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 2),
        r1: SupervisionBuffer::new(o, a, settings.supervision_buffer),
        r2: ReplayBuffer::new(o, a, settings.buffer),
        report: TrainReport { episodes: Vec::new(), env_steps: 0, updates: 0, seconds: 0.0 },
        streak: 0,
        n_roll: 0,
        obs: vec![0.0; o],
        next: vec![0.0; o],
        act: vec![0.0; a],
        task,
    };
    let (mut epoch, mut n_ddpg) = (0, settings.n_ddpg);
    if let Some(c) = resume {
        if c.task != run.task.name() || c.seed != seed || &c.settings != settings {
            return Err(AssemblyError::invalid(format!(
                "the checkpoint is of task '{}' seed {} with other settings; cannot resume task '{}' seed {seed}",
                c.task,
                c.seed,
                run.task.name()
            )));
        }
        run.agent.restore(&c.agent)?;
        run.rng = c.rng.restore()?;
        supervisor.set_step_mult(c.step_mult);
        (run.r1, run.r2, run.report) = (c.r1, c.r2, c.report);
        (run.streak, run.n_roll, epoch, n_ddpg) = (c.streak, c.n_roll, c.epoch, c.n_ddpg);
        for (i, e) in run.report.episodes.iter().enumerate() {
            on_episode(i, e);
        }
    }
    let prior_seconds = run.report.seconds;
    let (mut batch, mut sup) = (Batch::default(), SupervisionBatch::default());
    let done = |r: &Run<'_>| {
        r.report.episodes.len() >= budget.max_rollouts
            || (budget.stop_after_successes > 0 && r.streak >= budget.stop_after_successes)
    };
    'epochs: while epoch < settings.epochs && !done(&run) {
        let before = run.report.episodes.len();
        let complete = run.supervise(&mut supervisor, &budget)?;
        for i in before..run.report.episodes.len() {
            on_episode(i, &run.report.episodes[i]);
        }
        if !complete {
            break;
        }
        for _ in 0..n_ddpg {
            if done(&run) {
                break 'epochs;
            }
            let stat = run.ddpg_rollout(&mut batch, &mut sup)?;
            on_episode(run.report.episodes.len() - 1, &stat);
        }
        epoch += 1;
        n_ddpg += settings.n_inc;
        if let Some(path) = checkpoint {
            run.report.updates = run.agent.updates();
            run.report.seconds = prior_seconds + start.elapsed().as_secs_f64();
            Checkpoint {
                schema: CHECKPOINT_SCHEMA.to_string(),
                task: run.task.name().to_string(),
                seed,
                settings: settings.clone(),
                epoch,
                n_ddpg,
                n_roll: run.n_roll,
                streak: run.streak,
                step_mult: supervisor.step_mult(),
                agent: run.agent.state(),
                rng: RngState::of(&run.rng),
                r1: run.r1.clone(),
                r2: run.r2.clone(),
                report: run.report.clone(),
            }
            .save(path)?;
        }
    }
    run.report.updates = run.agent.updates();
    run.report.seconds = prior_seconds + start.elapsed().as_secs_f64();
    Ok((run.agent, run.report))
}
