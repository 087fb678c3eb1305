//! The error type of dexplan-sim.

use thiserror::Error;

/// Errors of world building, control and the scenarios.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// An input value is out of range or inconsistent (what, and why).
    #[error("invalid input: {0}")]
    Invalid(String),
    /// An object's geometry cannot be turned into a collider.
    #[error("object '{name}': {message}")]
    Object {
        /// Object name.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A robot model cannot be simulated (link or joint named).
    #[error("robot '{robot}': {message}")]
    Robot {
        /// Robot name.
        robot: String,
        /// What is wrong.
        message: String,
    },
    /// A kinematics call on the hand model failed.
    #[error("hand model: {0}")]
    Geometry(String),
}

impl SimError {
    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        Self::Invalid(message.into())
    }
}

impl From<dexplan_geometry::GeometryError> for SimError {
    fn from(e: dexplan_geometry::GeometryError) -> Self {
        Self::Geometry(e.to_string())
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, SimError>;
