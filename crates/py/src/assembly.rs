//! `dexplan.assembly` and `dexplan.envs`: the peg-in-hole environment of
//! thesis ch. 10.4 (`dexplan_sim::scenarios::insertion`) step by step from
//! Python, and DDPG/TD3/guided-DDPG training and evaluation (`dexplan-assembly`).

use std::path::PathBuf;

use dexplan_assembly::{
    AgentSettings, Algo, AssemblyError, Budget, Checkpoint, GuidedSettings, LegoTask, Policy, TrainSettings,
    evaluate, train, train_guided,
};
use dexplan_sim::env::Env;
use dexplan_sim::scenarios::insertion::{ACTION_DIM, InsertionEnv, InsertionScenario, OBSERVATION_DIM};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{FileError, InternalError, ParseError, guard, invalid};

fn assembly_err(e: AssemblyError) -> PyErr {
    let message = e.to_string();
    match e {
        AssemblyError::Policy { message: m, .. } if m.starts_with("cannot") => FileError::new_err(message),
        AssemblyError::Policy { .. } => ParseError::new_err(message),
        AssemblyError::Invalid(_) | AssemblyError::Sim(_) => invalid(message),
        _ => InternalError::new_err(message),
    }
}

fn scenario(task: &str, variant: &str, arm: &str) -> PyResult<InsertionScenario> {
    let s = InsertionScenario::task(task)
        .and_then(|s| s.with_variant(variant))
        .map_err(|e| invalid(e.to_string()))?;
    Ok(InsertionScenario { arm: arm.to_string(), ..s })
}

/// (observation, reward, terminated, truncated, info) of a step.
type StepResult<'py> = (Bound<'py, PyArray1<f64>>, f64, bool, bool, Bound<'py, PyDict>);

/// The Lego-brick insertion environment (thesis ch. 10.4): a UR5-class arm
/// driven by Cartesian velocity actions in [-1, 1]^3, observing the peg tip
/// relative to the nominal target (mm) and the wrist F/T (per 10 N, per
/// 0.5 N m). `step` returns (observation, reward, terminated, truncated, info)
/// with reward = -(1e-4 ||a|| + ||FK(s) - p_tgt|| in cm); `terminated` means
/// inserted to depth. Use `dexplan.envs` for the Gymnasium wrapper.
#[pyclass(name = "InsertionEnv", module = "dexplan.envs", unsendable)]
pub(crate) struct PyInsertionEnv {
    env: InsertionEnv,
}

#[pymethods]
impl PyInsertionEnv {
    #[new]
    #[pyo3(signature = (task="lego-2x2", variant="nominal", arm="ur5"))]
    fn new(task: &str, variant: &str, arm: &str) -> PyResult<Self> {
        guard(|| {
            let s = scenario(task, variant, arm)?;
            let env = s.build().map_err(|e| invalid(e.to_string()))?;
            Ok(Self { env })
        })
    }

    /// Observation length (9).
    #[getter]
    fn obs_dim(&self) -> usize {
        OBSERVATION_DIM
    }

    /// Action length (3).
    #[getter]
    fn act_dim(&self) -> usize {
        ACTION_DIM
    }

    /// Episode length in control steps.
    #[getter]
    fn horizon(&self) -> usize {
        self.env.scenario().horizon
    }

    /// Control period (s).
    #[getter]
    fn control_period(&self) -> f64 {
        self.env.scenario().control_period
    }

    /// Starts an episode from `seed`; returns the observation.
    #[pyo3(signature = (seed=0))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        guard(|| {
            let o = self.env.reset(seed).map_err(|e| invalid(e.to_string()))?;
            Ok(PyArray1::from_slice(py, &o.features()))
        })
    }

    /// One control period with `action` (3 floats, clipped to [-1, 1]).
    fn step<'py>(&mut self, py: Python<'py>, action: Vec<f64>) -> PyResult<StepResult<'py>> {
        guard(|| {
            if action.len() != ACTION_DIM || !action.iter().all(|v| v.is_finite()) {
                return Err(invalid(format!("action: expected {ACTION_DIM} finite values, got {action:?}")));
            }
            let s = self.env.step(&[action[0], action[1], action[2]]).map_err(|e| invalid(e.to_string()))?;
            let o = &s.observation;
            let info = PyDict::new(py);
            info.set_item("distance", o.distance)?;
            info.set_item("inserted", o.inserted)?;
            info.set_item("tip", (o.tip.x, o.tip.y, o.tip.z))?;
            info.set_item("force", (o.wrench.force.x, o.wrench.force.y, o.wrench.force.z))?;
            let terminated = o.inserted;
            let truncated = s.done && !terminated;
            Ok((PyArray1::from_slice(py, &o.features()), s.reward, terminated, truncated, info))
        })
    }
}

/// Trains DDPG, TD3 or guided-DDPG on an insertion task; writes the policy
/// to `out` (when given) and returns a summary dict with the learning curve.
/// guided-DDPG writes its state to `checkpoint` after every epoch, continues
/// from `resume`, and weighs its supervision by w_to = decay / (decay + N_roll).
#[pyfunction]
#[pyo3(signature = (task="lego-2x2", algo="td3", seed=1, episodes=300, out=None, stop_after=20, force=false, checkpoint=None, resume=None, decay=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn assembly_train<'py>(
    py: Python<'py>,
    task: &str,
    algo: &str,
    seed: u64,
    episodes: usize,
    out: Option<PathBuf>,
    stop_after: usize,
    force: bool,
    checkpoint: Option<PathBuf>,
    resume: Option<PathBuf>,
    decay: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let algo = Algo::from_name(algo).map_err(assembly_err)?;
    if episodes == 0 {
        return Err(invalid("episodes must be at least 1"));
    }
    if algo != Algo::GuidedDdpg && (checkpoint.is_some() || resume.is_some() || decay.is_some()) {
        return Err(invalid("checkpoint, resume and decay are for algo='guided-ddpg'"));
    }
    let mut guided = GuidedSettings::default();
    if let Some(c) = decay {
        if !(c.is_finite() && c > 0.0) {
            return Err(invalid(format!("decay must be positive, got {c}")));
        }
        guided.decay = c;
    }
    for p in [&out, &checkpoint].into_iter().flatten() {
        if p.exists() && !force && resume.as_ref() != Some(p) {
            return Err(FileError::new_err(format!(
                "{}: file exists; pass force=True to overwrite it",
                p.display()
            )));
        }
    }
    let resume = resume.as_deref().map(Checkpoint::load).transpose().map_err(assembly_err)?;
    let s = scenario(task, "nominal", "ur5")?;
    let task_name = task.to_string();
    let (policy, report) = py
        .detach(|| -> Result<_, AssemblyError> {
            let mut t = LegoTask::new(s)?;
            let (agent, report) = if algo == Algo::GuidedDdpg {
                let budget = Budget { max_rollouts: episodes, stop_after_successes: stop_after };
                train_guided(&mut t, &guided, seed, budget, resume, checkpoint.as_deref(), |_, _| {})?
            } else {
                let mut settings = TrainSettings::new(AgentSettings::new(algo));
                settings.episodes = episodes;
                settings.stop_after_successes = stop_after;
                train(&mut t, &settings, seed, |_, _| {})?
            };
            let policy = Policy { task: task_name, algo, seed, actor: agent.actor().clone() };
            if let Some(p) = &out {
                policy.save(p, Some(&report))?;
            }
            Ok((policy, report))
        })
        .map_err(assembly_err)?;
    let d = PyDict::new(py);
    d.set_item("task", &policy.task)?;
    d.set_item("algo", policy.algo.name())?;
    d.set_item("seed", seed)?;
    d.set_item("rollouts", report.episodes.len())?;
    d.set_item("env_steps", report.env_steps)?;
    d.set_item("seconds", report.seconds)?;
    d.set_item("returns", report.episodes.iter().map(|e| e.ret).collect::<Vec<_>>())?;
    d.set_item("successes", report.episodes.iter().map(|e| e.success).collect::<Vec<_>>())?;
    d.set_item("supervised", report.episodes.iter().map(|e| e.supervised).collect::<Vec<_>>())?;
    d.set_item("rollouts_to_half_success", report.rollouts_to_success_rate(10, 0.5))?;
    d.set_item("rollouts_to_consistent_success", report.rollouts_to_success_rate(20, 1.0))?;
    d.set_item("policy_json", policy.to_json(Some(&report)).map_err(assembly_err)?)?;
    Ok(d)
}

/// Evaluates a policy file deterministically on its task or a variant.
#[pyfunction]
#[pyo3(signature = (policy, variant="nominal", episodes=20, seed=1000))]
pub(crate) fn assembly_evaluate<'py>(
    py: Python<'py>,
    policy: PathBuf,
    variant: &str,
    episodes: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let p = Policy::load(&policy).map_err(assembly_err)?;
    let s = scenario(&p.task, variant, "ur5")?;
    let r = py
        .detach(|| -> Result<_, AssemblyError> {
            let mut t = LegoTask::new(s)?;
            evaluate(&mut t, &p.actor, episodes, seed)
        })
        .map_err(assembly_err)?;
    let d = PyDict::new(py);
    d.set_item("task", &p.task)?;
    d.set_item("variant", variant)?;
    d.set_item("episodes", r.episodes)?;
    d.set_item("successes", r.successes)?;
    d.set_item("success_rate", r.success_rate())?;
    d.set_item("mean_return", r.mean_return)?;
    d.set_item("mean_steps", r.mean_steps)?;
    Ok(d)
}
