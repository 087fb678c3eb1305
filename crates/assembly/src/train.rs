//! The training and evaluation loops (thesis Alg. 10's DDPG part, lines
//! 12-22): exploration rollouts into the replay buffer, one learning step per
//! environment step after a warm-up of uniformly random actions; episode
//! returns and successes form the learning curve. Deterministic for a seed
//! (one thread; every random draw from seeded ChaCha8 streams).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::agent::{Agent, AgentSettings};
use crate::error::{AssemblyError, Result};
use crate::replay::{Batch, ReplayBuffer};
use crate::task::Task;

/// Settings of a training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainSettings {
    /// Learner settings.
    pub agent: AgentSettings,
    /// Training episodes (rollouts).
    pub episodes: usize,
    /// Env steps of uniformly random actions before learning starts.
    pub warmup_steps: usize,
    /// Replay buffer capacity (thesis R2: 1e6).
    pub buffer: usize,
    /// Stop early once this many consecutive episodes succeed (0: never).
    pub stop_after_successes: usize,
}

impl TrainSettings {
    /// Defaults around `agent`: 300 episodes, 1000 warm-up steps, a 1e6 buffer.
    pub fn new(agent: AgentSettings) -> Self {
        Self { agent, episodes: 300, warmup_steps: 1000, buffer: 1_000_000, stop_after_successes: 0 }
    }
}

/// One episode of the learning curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStat {
    /// Undiscounted return.
    pub ret: f64,
    /// Env steps.
    pub steps: usize,
    /// Whether the task's success criterion held at the end.
    pub success: bool,
    /// A semi-supervisor rollout (guided-DDPG), not one of the actor's.
    #[serde(default)]
    pub supervised: bool,
}

/// The outcome of training.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// Per-episode statistics.
    pub episodes: Vec<EpisodeStat>,
    /// Total env steps.
    pub env_steps: usize,
    /// Learning updates.
    pub updates: u64,
    /// Wall time (s).
    pub seconds: f64,
}

impl TrainReport {
    /// The rollout count (1-based, every rollout counted, the
    /// semi-supervisor's too) after which the actor's success rate over its
    /// last `window` rollouts reached `rate`, if it did.
    pub fn rollouts_to_success_rate(&self, window: usize, rate: f64) -> Option<usize> {
        let w = window.max(1);
        let mut last: std::collections::VecDeque<bool> = std::collections::VecDeque::new();
        for (i, e) in self.episodes.iter().enumerate().filter(|(_, e)| !e.supervised) {
            last.push_back(e.success);
            if last.len() > w {
                last.pop_front();
            }
            if last.len() == w && last.iter().filter(|s| **s).count() as f64 >= rate * w as f64 {
                return Some(i + 1);
            }
        }
        None
    }
}

/// Trains a learner on `task`; `on_episode(index, stat)` is called after each episode.
pub fn train(
    task: &mut dyn Task,
    settings: &TrainSettings,
    seed: u64,
    mut on_episode: impl FnMut(usize, &EpisodeStat),
) -> Result<(Agent, TrainReport)> {
    let start = std::time::Instant::now();
    let (o, a) = (task.obs_dim(), task.act_dim());
    let mut agent = Agent::new(o, a, settings.agent.clone(), seed)?;
    let mut buffer = ReplayBuffer::new(o, a, settings.buffer);
    let mut rng = ChaCha8Rng::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 1);
    let mut batch = Batch::default();
    let (mut obs, mut next, mut act) = (vec![0.0; o], vec![0.0; o], vec![0.0; a]);
    let mut report = TrainReport { episodes: Vec::new(), env_steps: 0, updates: 0, seconds: 0.0 };
    let mut streak = 0;
    for ep in 0..settings.episodes {
        task.reset(seed.wrapping_mul(1_000_003).wrapping_add(ep as u64), &mut obs)?;
        let mut stat = EpisodeStat { ret: 0.0, steps: 0, success: false, supervised: false };
        loop {
            if report.env_steps < settings.warmup_steps {
                act.iter_mut().for_each(|v| *v = rng.random_range(-1.0..1.0));
            } else {
                agent.explore(&obs, &mut act)?;
            }
            let out = task.step(&act, &mut next)?;
            if !out.reward.is_finite() || !next.iter().all(|v| v.is_finite()) {
                return Err(AssemblyError::Sim(format!(
                    "task '{}' returned a non-finite transition",
                    task.name()
                )));
            }
            buffer.push(&obs, &act, out.reward, &next, out.terminated);
            obs.copy_from_slice(&next);
            report.env_steps += 1;
            stat.ret += out.reward;
            stat.steps += 1;
            if report.env_steps >= settings.warmup_steps && buffer.len() >= settings.agent.batch_size {
                buffer.sample(settings.agent.batch_size, &mut rng, &mut batch);
                agent.update(&batch)?;
            }
            if out.terminated || out.truncated {
                stat.success = out.success;
                break;
            }
        }
        on_episode(ep, &stat);
        report.episodes.push(stat);
        streak = if stat.success { streak + 1 } else { 0 };
        if settings.stop_after_successes > 0 && streak >= settings.stop_after_successes {
            break;
        }
    }
    report.updates = agent.updates();
    report.seconds = start.elapsed().as_secs_f64();
    Ok((agent, report))
}

/// Result of evaluating a deterministic policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Episodes run.
    pub episodes: usize,
    /// Successful episodes.
    pub successes: usize,
    /// Mean undiscounted return.
    pub mean_return: f64,
    /// Mean episode length (steps).
    pub mean_steps: f64,
}

impl EvalReport {
    /// successes / episodes.
    pub fn success_rate(&self) -> f64 {
        self.successes as f64 / self.episodes.max(1) as f64
    }
}

/// Runs `episodes` deterministic episodes of `actor` on `task` with reset
/// seeds `seed, seed + 1, ...`.
pub fn evaluate(
    task: &mut dyn Task,
    actor: &dexplan_nn::Mlp,
    episodes: usize,
    seed: u64,
) -> Result<EvalReport> {
    let (o, a) = (task.obs_dim(), task.act_dim());
    if actor.inputs() != o || actor.outputs() != a {
        return Err(AssemblyError::invalid(format!(
            "the policy maps {} inputs to {} outputs; task '{}' has {o} observations and {a} actions",
            actor.inputs(),
            actor.outputs(),
            task.name()
        )));
    }
    let mut ws = actor.workspace(1);
    let (mut obs, mut next) = (vec![0.0; o], vec![0.0; o]);
    let mut report = EvalReport { episodes, successes: 0, mean_return: 0.0, mean_steps: 0.0 };
    for ep in 0..episodes {
        task.reset(seed.wrapping_add(ep as u64), &mut obs)?;
        loop {
            let act = actor.forward(&obs, 1, &mut ws)?;
            let out = task.step(act, &mut next)?;
            obs.copy_from_slice(&next);
            report.mean_return += out.reward;
            report.mean_steps += 1.0;
            if out.terminated || out.truncated {
                report.successes += usize::from(out.success);
                break;
            }
        }
    }
    let n = episodes.max(1) as f64;
    report.mean_return /= n;
    report.mean_steps /= n;
    Ok(report)
}
