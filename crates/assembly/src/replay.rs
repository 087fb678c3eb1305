//! The replay buffer of off-policy actor-critic learning (thesis ch. 10.2,
//! R2 of Alg. 10): a ring of transitions (s, a, r, s', done) in flat storage,
//! sampled uniformly with a seeded generator.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::agent::SupervisionBatch;

/// A ring buffer of transitions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<f64>,
    act: Vec<f64>,
    reward: Vec<f64>,
    next_obs: Vec<f64>,
    done: Vec<f64>,
}

/// A sampled mini-batch (rows are transitions; buffers reused across samples).
#[derive(Debug, Clone, Default)]
pub struct Batch {
    /// Rows.
    pub size: usize,
    /// s (size x obs_dim).
    pub obs: Vec<f64>,
    /// a (size x act_dim).
    pub act: Vec<f64>,
    /// r.
    pub reward: Vec<f64>,
    /// s' (size x obs_dim).
    pub next_obs: Vec<f64>,
    /// 1 if s' is terminal, else 0.
    pub done: Vec<f64>,
}

impl ReplayBuffer {
    /// An empty buffer for `capacity` transitions.
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            obs_dim,
            act_dim,
            capacity,
            len: 0,
            next: 0,
            obs: Vec::new(),
            act: Vec::new(),
            reward: Vec::new(),
            next_obs: Vec::new(),
            done: Vec::new(),
        }
    }

    /// Stored transitions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends a transition, overwriting the oldest when full.
    pub fn push(&mut self, obs: &[f64], act: &[f64], reward: f64, next_obs: &[f64], done: bool) {
        let (o, a, i) = (self.obs_dim, self.act_dim, self.next);
        let d = if done { 1.0 } else { 0.0 };
        if self.len < self.capacity {
            // Storage grows with use, so a 1e6 capacity costs nothing up front.
            self.obs.extend_from_slice(obs);
            self.act.extend_from_slice(act);
            self.reward.push(reward);
            self.next_obs.extend_from_slice(next_obs);
            self.done.push(d);
        } else {
            self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
            self.act[i * a..(i + 1) * a].copy_from_slice(act);
            self.reward[i] = reward;
            self.next_obs[i * o..(i + 1) * o].copy_from_slice(next_obs);
            self.done[i] = d;
        }
        self.next = (i + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Fills `batch` with `size` transitions drawn uniformly with replacement.
    pub fn sample(&self, size: usize, rng: &mut impl RngExt, batch: &mut Batch) {
        let (o, a) = (self.obs_dim, self.act_dim);
        batch.size = size;
        batch.obs.resize(size * o, 0.0);
        batch.act.resize(size * a, 0.0);
        batch.reward.resize(size, 0.0);
        batch.next_obs.resize(size * o, 0.0);
        batch.done.resize(size, 0.0);
        if self.len == 0 {
            return;
        }
        for r in 0..size {
            let i = rng.random_range(0..self.len);
            batch.obs[r * o..(r + 1) * o].copy_from_slice(&self.obs[i * o..(i + 1) * o]);
            batch.act[r * a..(r + 1) * a].copy_from_slice(&self.act[i * a..(i + 1) * a]);
            batch.reward[r] = self.reward[i];
            batch.next_obs[r * o..(r + 1) * o].copy_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            batch.done[r] = self.done[i];
        }
    }
}

/// The supervision buffer R1 of guided-DDPG (Alg. 10): a ring of
/// (s_i, a_i, Q_i^to) from the semi-supervisor's trajectories.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupervisionBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    len: usize,
    next: usize,
    obs: Vec<f64>,
    act: Vec<f64>,
    q: Vec<f64>,
}

impl SupervisionBuffer {
    /// An empty buffer for `capacity` entries (thesis 2000).
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self { obs_dim, act_dim, capacity, len: 0, next: 0, obs: Vec::new(), act: Vec::new(), q: Vec::new() }
    }

    /// Stored entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Appends an entry, overwriting the oldest when full.
    pub fn push(&mut self, obs: &[f64], act: &[f64], q: f64) {
        let (o, a, i) = (self.obs_dim, self.act_dim, self.next);
        if self.len < self.capacity {
            self.obs.extend_from_slice(obs);
            self.act.extend_from_slice(act);
            self.q.push(q);
        } else {
            self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
            self.act[i * a..(i + 1) * a].copy_from_slice(act);
            self.q[i] = q;
        }
        self.next = (i + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Fills `batch` with `size` entries drawn uniformly with replacement (none if empty).
    pub fn sample(&self, size: usize, rng: &mut impl RngExt, batch: &mut SupervisionBatch) {
        let (o, a) = (self.obs_dim, self.act_dim);
        let size = if self.len == 0 { 0 } else { size };
        batch.size = size;
        batch.obs.resize(size * o, 0.0);
        batch.act.resize(size * a, 0.0);
        batch.q.resize(size, 0.0);
        for r in 0..size {
            let i = rng.random_range(0..self.len);
            batch.obs[r * o..(r + 1) * o].copy_from_slice(&self.obs[i * o..(i + 1) * o]);
            batch.act[r * a..(r + 1) * a].copy_from_slice(&self.act[i * a..(i + 1) * a]);
            batch.q[r] = self.q[i];
        }
    }
}
