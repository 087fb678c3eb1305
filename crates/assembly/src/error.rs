//! The error type of dexplan-assembly.

use thiserror::Error;

/// Errors of the learners, tasks and policy files.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AssemblyError {
    /// A setting or argument is out of range.
    #[error("{0}")]
    Invalid(String),
    /// The simulator failed (bad scenario, unreachable start pose).
    #[error("simulation: {0}")]
    Sim(String),
    /// A network operation failed.
    #[error("network: {0}")]
    Nn(String),
    /// A policy file is unreadable, corrupt or for another task.
    #[error("{file}: {message}")]
    Policy {
        /// The file.
        file: String,
        /// What is wrong with it.
        message: String,
    },
}

impl AssemblyError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::Invalid(message.into())
    }
}

impl From<dexplan_sim::SimError> for AssemblyError {
    fn from(e: dexplan_sim::SimError) -> Self {
        Self::Sim(e.to_string())
    }
}

impl From<dexplan_nn::NnError> for AssemblyError {
    fn from(e: dexplan_nn::NnError) -> Self {
        Self::Nn(e.to_string())
    }
}

/// Result alias.
pub type Result<T> = std::result::Result<T, AssemblyError>;
