//! Errors of the grasp planners.

use dexplan_geometry::GeometryError;

/// An error from a grasp planner.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GraspError {
    /// A geometry operation (hand model, k-d tree, clustering) failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Invalid input or settings; the message names the item and the problem.
    #[error("{0}")]
    InvalidInput(String),
    /// A grasp file could not be parsed.
    #[error("{file}: {message}")]
    Parse {
        /// File name (or `<string>`).
        file: String,
        /// What is wrong.
        message: String,
    },
}

impl GraspError {
    /// Shorthand for [`GraspError::InvalidInput`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::InvalidInput(message.into())
    }

    /// Whether the error is the caller's input (bad file, bad settings) rather than a bug.
    pub fn is_input_error(&self) -> bool {
        match self {
            Self::Geometry(g) => g.is_input_error(),
            Self::InvalidInput(_) | Self::Parse { .. } => true,
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, GraspError>;
