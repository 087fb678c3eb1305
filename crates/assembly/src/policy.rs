//! Policy files: a trained actor with the task it was trained on, schema
//! `dexplan.assembly-policy/1`. Loading checks the schema, the network and
//! the task, and names the file in every error.

use std::path::Path;

use dexplan_nn::Mlp;
use serde_json::{Value, json};

use crate::agent::Algo;
use crate::error::{AssemblyError, Result};
use crate::train::TrainReport;

/// Schema tag of policy files.
pub const POLICY_SCHEMA: &str = "dexplan.assembly-policy/1";

/// A trained deterministic policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Policy {
    /// Task name it was trained on.
    pub task: String,
    /// Algorithm that trained it.
    pub algo: Algo,
    /// Training seed.
    pub seed: u64,
    /// The actor u(s).
    pub actor: Mlp,
}

impl Policy {
    /// The JSON document (with an optional training summary).
    pub fn to_json(&self, report: Option<&TrainReport>) -> Result<String> {
        let actor: Value = serde_json::from_str(&self.actor.to_json())
            .map_err(|e| AssemblyError::Nn(format!("actor JSON: {e}")))?;
        let mut doc = json!({
            "schema": POLICY_SCHEMA,
            "task": self.task,
            "algo": self.algo.name(),
            "seed": self.seed,
            "actor": actor,
        });
        if let Some(r) = report {
            doc["training"] = json!({
                "episodes": r.episodes.len(),
                "env_steps": r.env_steps,
                "updates": r.updates,
                "seconds": r.seconds,
                "successes": r.episodes.iter().filter(|e| e.success).count(),
            });
        }
        serde_json::to_string_pretty(&doc).map_err(|e| AssemblyError::Nn(e.to_string()))
    }

    /// Writes the policy file.
    pub fn save(&self, path: &Path, report: Option<&TrainReport>) -> Result<()> {
        let text = self.to_json(report)?;
        std::fs::write(path, text).map_err(|e| AssemblyError::Policy {
            file: path.display().to_string(),
            message: format!("cannot write: {e}"),
        })
    }

    /// Parses a policy document; `source` names it in errors.
    pub fn from_json(text: &str, source: &str) -> Result<Self> {
        let bad = |message: String| AssemblyError::Policy { file: source.to_string(), message };
        let doc: Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not a JSON policy file ({e})")))?;
        match doc.get("schema").and_then(Value::as_str) {
            Some(POLICY_SCHEMA) => {}
            Some(other) => return Err(bad(format!("schema '{other}' is not {POLICY_SCHEMA}"))),
            None => return Err(bad(format!("no \"schema\": not a {POLICY_SCHEMA} file"))),
        }
        let task = doc.get("task").and_then(Value::as_str).ok_or_else(|| bad("no \"task\" name".into()))?;
        let algo = doc.get("algo").and_then(Value::as_str).ok_or_else(|| bad("no \"algo\"".into()))?;
        let algo = Algo::from_name(algo).map_err(|e| bad(e.to_string()))?;
        let seed = doc.get("seed").and_then(Value::as_u64).unwrap_or(0);
        let actor = doc.get("actor").ok_or_else(|| bad("no \"actor\" network".into()))?;
        let actor =
            Mlp::from_json(&actor.to_string(), source).map_err(|e| bad(format!("actor network: {e}")))?;
        Ok(Self { task: task.to_string(), algo, seed, actor })
    }

    /// Reads a policy file.
    pub fn load(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| AssemblyError::Policy {
            file: name.clone(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_json(&text, &name)
    }

    /// Reads a policy file and checks that it was trained on `task`.
    pub fn load_for(path: &Path, task: &str) -> Result<Self> {
        let p = Self::load(path)?;
        if p.task != task {
            return Err(AssemblyError::Policy {
                file: path.display().to_string(),
                message: format!("the policy was trained on task '{}', not '{task}'", p.task),
            });
        }
        Ok(p)
    }
}
