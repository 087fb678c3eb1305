//! DDPG (thesis eqs. 10.2-10.5; Lillicrap et al. 2016) and TD3 (Fujimoto et
//! al. 2018) on `dexplan-nn` networks.
//!
//! - Critic: minimise (y - Q(s, a))^2 with y = r + gamma (1 - done) Q'(s', u'(s'))
//!   (10.2-10.3); TD3 takes the smaller of two target critics and smooths the
//!   target action with clipped Gaussian noise.
//! - Actor: ascend Q(s, u(s)) (10.4) through the critic's input gradient dQ/da;
//!   TD3 updates it every `policy_delay` critic updates.
//! - Targets: Polyak averaging with rate tau (10.5).
//!
//! - Guided-DDPG (Alg. 10) adds the semi-supervisor's terms: the critic also
//!   regresses Q(s_i, a_i) on the supervision values Q_i^to (10.13), the actor
//!   also imitates the supervised actions a_i (10.14), both weighted by w_to.
//!
//! Exploration is Gaussian (sigma in action units) for both; the networks are
//! `obs -> hidden... -> act` (ReLU, tanh output) and `obs + act -> hidden... -> 1`.

use dexplan_nn::{Activation, Adam, Grads, Mlp, Optimizer, Workspace};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{AssemblyError, Result};
use crate::replay::Batch;
use crate::state::{AdamState, RngState, restore_params};

/// The evolving state of an [`Agent`] (networks, targets, optimisers, generator).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    actor: Vec<f64>,
    actor_target: Vec<f64>,
    critics: Vec<Vec<f64>>,
    critic_targets: Vec<Vec<f64>>,
    actor_opt: AdamState,
    critic_opts: Vec<AdamState>,
    rng: RngState,
    updates: u64,
}

/// Which learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algo {
    /// Deep deterministic policy gradient.
    Ddpg,
    /// Twin delayed DDPG.
    Td3,
    /// DDPG guided by the trajectory-optimisation semi-supervisor (Alg. 10).
    GuidedDdpg,
}

impl Algo {
    /// The CLI/file name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ddpg => "ddpg",
            Self::Td3 => "td3",
            Self::GuidedDdpg => "guided-ddpg",
        }
    }

    /// Parses a name.
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "ddpg" => Ok(Self::Ddpg),
            "td3" => Ok(Self::Td3),
            "guided-ddpg" => Ok(Self::GuidedDdpg),
            _ => Err(AssemblyError::invalid(format!(
                "unknown algorithm '{name}' (known: ddpg, td3, guided-ddpg)"
            ))),
        }
    }
}

/// Learner settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentSettings {
    /// Algorithm.
    pub algo: Algo,
    /// Hidden layer widths of actor and critic (default 64, 64).
    pub hidden: Vec<usize>,
    /// Discount gamma (default 0.99).
    pub gamma: f64,
    /// Polyak rate tau of (10.5) (default 0.005, TD3's; the thesis used 0.001 for guided-DDPG).
    pub tau: f64,
    /// Actor step size (Adam, default 1e-3).
    pub actor_lr: f64,
    /// Critic step size (Adam, default 1e-3).
    pub critic_lr: f64,
    /// Mini-batch size N_dd (thesis 64).
    pub batch_size: usize,
    /// Exploration noise standard deviation (action units, default 0.1).
    pub explore_sigma: f64,
    /// TD3 target-policy smoothing noise (default 0.2).
    pub target_noise: f64,
    /// TD3 target noise clip (default 0.5).
    pub noise_clip: f64,
    /// TD3 actor update period (default 2; DDPG always 1).
    pub policy_delay: usize,
    /// Divide the actor's Q term by the batch's mean |Q| (TD3+BC's normalisation), so that
    /// the supervision term of (10.14) is weighed against Q independently of the reward's
    /// units (default: on for guided-DDPG only).
    #[serde(default)]
    pub normalize_q: bool,
}

impl AgentSettings {
    /// Defaults for `algo` (guided-DDPG: the thesis's soft update 0.001).
    pub fn new(algo: Algo) -> Self {
        Self {
            algo,
            hidden: vec![64, 64],
            gamma: 0.99,
            tau: if algo == Algo::GuidedDdpg { 0.001 } else { 0.005 },
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            batch_size: 64,
            explore_sigma: 0.1,
            target_noise: 0.2,
            noise_clip: 0.5,
            policy_delay: 2,
            normalize_q: algo == Algo::GuidedDdpg,
        }
    }

    fn validate(&self) -> Result<()> {
        let ok = (0.0..=1.0).contains(&self.gamma)
            && self.tau > 0.0
            && self.tau <= 1.0
            && self.actor_lr > 0.0
            && self.critic_lr > 0.0
            && self.batch_size > 0
            && self.explore_sigma >= 0.0
            && self.target_noise >= 0.0
            && self.noise_clip >= 0.0
            && self.policy_delay > 0
            && self.hidden.iter().all(|&h| h > 0);
        if ok {
            Ok(())
        } else {
            Err(AssemblyError::invalid(format!("agent settings out of range: {self:?}")))
        }
    }
}

/// Builds an actor `obs -> hidden -> act` with tanh output.
pub fn actor_network(obs_dim: usize, act_dim: usize, hidden: &[usize], seed: u64) -> Result<Mlp> {
    let sizes: Vec<usize> = std::iter::once(obs_dim).chain(hidden.iter().copied()).chain([act_dim]).collect();
    let mut acts = vec![Activation::Relu; hidden.len()];
    acts.push(Activation::Tanh);
    Ok(Mlp::new(&sizes, &acts, seed)?)
}

fn critic_network(inputs: usize, hidden: &[usize], seed: u64) -> Result<Mlp> {
    let sizes: Vec<usize> = std::iter::once(inputs).chain(hidden.iter().copied()).chain([1]).collect();
    let mut acts = vec![Activation::Relu; hidden.len()];
    acts.push(Activation::Identity);
    Ok(Mlp::new(&sizes, &acts, seed)?)
}

/// An actor-critic learner (DDPG or TD3) with its target networks, optimisers and scratch.
pub struct Agent {
    settings: AgentSettings,
    obs_dim: usize,
    act_dim: usize,
    actor: Mlp,
    actor_target: Mlp,
    critics: Vec<Mlp>,
    critic_targets: Vec<Mlp>,
    actor_opt: Adam,
    critic_opts: Vec<Adam>,
    rng: ChaCha8Rng,
    updates: u64,
    ws_actor: Workspace,
    ws_critic: Workspace,
    sa: Vec<f64>,
    target_q: Vec<f64>,
    d_out: Vec<f64>,
    d_act: Vec<f64>,
    act_buf: Vec<f64>,
    grad_buf: Vec<f64>,
}

/// A mini-batch of supervision data from R1: states, supervised actions, values Q^to.
#[derive(Debug, Clone, Default)]
pub struct SupervisionBatch {
    /// Rows.
    pub size: usize,
    /// s_i (size x obs_dim).
    pub obs: Vec<f64>,
    /// a_i (size x act_dim).
    pub act: Vec<f64>,
    /// Q_i^to.
    pub q: Vec<f64>,
}

impl Agent {
    /// A learner for `obs_dim` observations and `act_dim` actions in [-1, 1], seeded.
    pub fn new(obs_dim: usize, act_dim: usize, settings: AgentSettings, seed: u64) -> Result<Self> {
        settings.validate()?;
        if obs_dim == 0 || act_dim == 0 {
            return Err(AssemblyError::invalid("observation and action sizes must be positive"));
        }
        let actor = actor_network(obs_dim, act_dim, &settings.hidden, seed)?;
        let n_critics = if settings.algo == Algo::Td3 { 2 } else { 1 };
        let critics: Vec<Mlp> = (0..n_critics)
            .map(|k| critic_network(obs_dim + act_dim, &settings.hidden, seed.wrapping_add(1 + k as u64)))
            .collect::<Result<_>>()?;
        let b = settings.batch_size;
        Ok(Self {
            ws_actor: actor.workspace(b),
            ws_critic: critics[0].workspace(b),
            actor_target: actor.clone(),
            critic_targets: critics.clone(),
            actor_opt: Adam::new(settings.actor_lr)?,
            critic_opts: (0..n_critics)
                .map(|_| Adam::new(settings.critic_lr))
                .collect::<std::result::Result<_, _>>()?,
            actor,
            critics,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_a55e),
            updates: 0,
            sa: Vec::new(),
            target_q: Vec::new(),
            d_out: Vec::new(),
            d_act: Vec::new(),
            act_buf: Vec::new(),
            grad_buf: Vec::new(),
            obs_dim,
            act_dim,
            settings,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &AgentSettings {
        &self.settings
    }

    /// The actor u(s).
    pub fn actor(&self) -> &Mlp {
        &self.actor
    }

    /// Critic updates so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Everything that evolves during learning (for checkpoints).
    pub fn state(&self) -> AgentState {
        AgentState {
            actor: self.actor.params().to_vec(),
            actor_target: self.actor_target.params().to_vec(),
            critics: self.critics.iter().map(|c| c.params().to_vec()).collect(),
            critic_targets: self.critic_targets.iter().map(|c| c.params().to_vec()).collect(),
            actor_opt: AdamState::of(&self.actor_opt),
            critic_opts: self.critic_opts.iter().map(AdamState::of).collect(),
            rng: RngState::of(&self.rng),
            updates: self.updates,
        }
    }

    /// Restores a state saved by [`Agent::state`] from an agent of the same settings.
    pub fn restore(&mut self, s: &AgentState) -> Result<()> {
        let nc = self.critics.len();
        if s.critics.len() != nc || s.critic_targets.len() != nc || s.critic_opts.len() != nc {
            return Err(AssemblyError::invalid("checkpoint: the number of critics differs"));
        }
        restore_params(&mut self.actor, &s.actor, "the actor")?;
        restore_params(&mut self.actor_target, &s.actor_target, "the target actor")?;
        for k in 0..nc {
            restore_params(&mut self.critics[k], &s.critics[k], "a critic")?;
            restore_params(&mut self.critic_targets[k], &s.critic_targets[k], "a target critic")?;
            s.critic_opts[k].restore(&mut self.critic_opts[k])?;
        }
        s.actor_opt.restore(&mut self.actor_opt)?;
        self.rng = s.rng.restore()?;
        self.updates = s.updates;
        Ok(())
    }

    /// The deterministic action u(s) into `out`.
    pub fn act(&mut self, obs: &[f64], out: &mut [f64]) -> Result<()> {
        let y = self.actor.forward(obs, 1, &mut self.ws_actor)?;
        out.copy_from_slice(y);
        Ok(())
    }

    /// u(s) plus exploration noise N(0, sigma^2), clipped to [-1, 1].
    pub fn explore(&mut self, obs: &[f64], out: &mut [f64]) -> Result<()> {
        self.act(obs, out)?;
        let sigma = self.settings.explore_sigma;
        for a in out.iter_mut() {
            *a = (*a + sigma * gaussian(&mut self.rng)).clamp(-1.0, 1.0);
        }
        Ok(())
    }

    /// One learning step on a mini-batch: critic(s), then (every
    /// `policy_delay` for TD3) actor and target networks. Returns the critic loss.
    pub fn update(&mut self, batch: &Batch) -> Result<f64> {
        self.update_supervised(batch, None)
    }

    /// [`Agent::update`] with the semi-supervisor's terms of (10.13) and
    /// (10.14) on `supervision` weighted by w_to (guided-DDPG).
    pub fn update_supervised(
        &mut self,
        batch: &Batch,
        supervision: Option<(&SupervisionBatch, f64)>,
    ) -> Result<f64> {
        let (n, o, a) = (batch.size, self.obs_dim, self.act_dim);
        let s = &self.settings;
        // Target actions u'(s') (+ clipped smoothing noise for TD3).
        let next_act = self.actor_target.forward(&batch.next_obs, n, &mut self.ws_actor)?;
        self.act_buf.clear();
        self.act_buf.extend_from_slice(next_act);
        if s.algo == Algo::Td3 {
            for v in &mut self.act_buf {
                let eps = (s.target_noise * gaussian(&mut self.rng)).clamp(-s.noise_clip, s.noise_clip);
                *v = (*v + eps).clamp(-1.0, 1.0);
            }
        }
        concat(&batch.next_obs, &self.act_buf, n, o, a, &mut self.sa);
        self.target_q.clear();
        self.target_q.resize(n, f64::INFINITY);
        for t in &self.critic_targets {
            let q = t.forward(&self.sa, n, &mut self.ws_critic)?;
            for (m, v) in self.target_q.iter_mut().zip(q) {
                *m = m.min(*v);
            }
        }
        for i in 0..n {
            self.target_q[i] = batch.reward[i] + s.gamma * (1.0 - batch.done[i]) * self.target_q[i];
        }
        // Critic regression on (s, a).
        concat(&batch.obs, &batch.act, n, o, a, &mut self.sa);
        let mut loss = 0.0;
        for (c, opt) in self.critics.iter_mut().zip(&mut self.critic_opts) {
            self.d_out.resize(n, 0.0);
            let q = c.forward(&self.sa, n, &mut self.ws_critic)?;
            for ((d, qi), y) in self.d_out.iter_mut().zip(q).zip(&self.target_q) {
                let e = qi - y;
                loss += e * e / n as f64;
                *d = 2.0 * e / n as f64;
            }
            c.backward(&self.sa, &self.d_out, &mut self.ws_critic, Grads::Params)?;
            if let Some((sup, w)) = supervision.filter(|(s, w)| s.size > 0 && *w > 0.0) {
                // + w_to / N_to sum_i (Q(s_i, a_i) - Q_i^to)^2   (10.13)
                self.grad_buf.clear();
                self.grad_buf.extend_from_slice(self.ws_critic.grad());
                let mut sa = std::mem::take(&mut self.act_buf);
                concat(&sup.obs, &sup.act, sup.size, o, a, &mut sa);
                let q = c.forward(&sa, sup.size, &mut self.ws_critic)?;
                self.d_out.clear();
                self.d_out.extend(q.iter().zip(&sup.q).map(|(qi, y)| 2.0 * w * (qi - y) / sup.size as f64));
                c.backward(&sa, &self.d_out, &mut self.ws_critic, Grads::Params)?;
                for (g, extra) in self.grad_buf.iter_mut().zip(self.ws_critic.grad()) {
                    *g += extra;
                }
                self.act_buf = sa;
                opt.step(c.params_mut(), &self.grad_buf);
            } else {
                opt.step(c.params_mut(), self.ws_critic.grad());
            }
        }
        self.updates += 1;
        let delay = if s.algo == Algo::Td3 { s.policy_delay as u64 } else { 1 };
        if self.updates.is_multiple_of(delay) {
            self.update_actor(batch, supervision)?;
            let tau = self.settings.tau;
            self.actor_target.soft_update_from(&self.actor, tau)?;
            for (t, c) in self.critic_targets.iter_mut().zip(&self.critics) {
                t.soft_update_from(c, tau)?;
            }
        }
        Ok(loss / self.critics.len() as f64)
    }

    /// Actor step: maximise Q1(s, u(s)) by dL/da = -dQ/da / n through the critic.
    fn update_actor(&mut self, batch: &Batch, supervision: Option<(&SupervisionBatch, f64)>) -> Result<()> {
        let (n, o, a) = (batch.size, self.obs_dim, self.act_dim);
        let act = self.actor.forward(&batch.obs, n, &mut self.ws_actor)?;
        self.act_buf.clear();
        self.act_buf.extend_from_slice(act);
        concat(&batch.obs, &self.act_buf, n, o, a, &mut self.sa);
        let critic = &self.critics[0];
        let q = critic.forward(&self.sa, n, &mut self.ws_critic)?;
        let scale = if self.settings.normalize_q {
            1.0 / (q.iter().map(|v| v.abs()).sum::<f64>() / n as f64).max(1e-6)
        } else {
            1.0
        };
        self.d_out.clear();
        self.d_out.resize(n, -scale / n as f64);
        critic.backward(&self.sa, &self.d_out, &mut self.ws_critic, Grads::Input)?;
        let g = self.ws_critic.input_grad();
        self.d_act.resize(n * a, 0.0);
        for i in 0..n {
            self.d_act[i * a..(i + 1) * a].copy_from_slice(&g[i * (o + a) + o..(i + 1) * (o + a)]);
        }
        // The actor's workspace still holds its forward pass on batch.obs.
        self.actor.backward(&batch.obs, &self.d_act, &mut self.ws_actor, Grads::Params)?;
        if let Some((sup, w)) = supervision.filter(|(s, w)| s.size > 0 && *w > 0.0) {
            // + w_to / N_to sum_i ||u(s_i) - a_i||^2   (10.14, minimised)
            self.grad_buf.clear();
            self.grad_buf.extend_from_slice(self.ws_actor.grad());
            let u = self.actor.forward(&sup.obs, sup.size, &mut self.ws_actor)?;
            self.d_act.clear();
            self.d_act.extend(u.iter().zip(&sup.act).map(|(ui, ai)| 2.0 * w * (ui - ai) / sup.size as f64));
            self.actor.backward(&sup.obs, &self.d_act, &mut self.ws_actor, Grads::Params)?;
            for (g, extra) in self.grad_buf.iter_mut().zip(self.ws_actor.grad()) {
                *g += extra;
            }
            self.actor_opt.step(self.actor.params_mut(), &self.grad_buf);
        } else {
            self.actor_opt.step(self.actor.params_mut(), self.ws_actor.grad());
        }
        Ok(())
    }
}

/// Rows `[x_i, y_i]` of `n` rows of widths `a` and `b`.
fn concat(x: &[f64], y: &[f64], n: usize, a: usize, b: usize, out: &mut Vec<f64>) {
    out.clear();
    for i in 0..n {
        out.extend_from_slice(&x[i * a..(i + 1) * a]);
        out.extend_from_slice(&y[i * b..(i + 1) * b]);
    }
}

/// A standard normal sample (Box-Muller).
pub(crate) fn gaussian(rng: &mut impl RngExt) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
