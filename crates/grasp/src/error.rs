//! The error type of dexplan-grasp.

use dexplan_geometry::GeometryError;

/// Everything that can go wrong in dexplan-grasp.
///
/// Degenerate but well-formed input (a single contact, coplanar contacts, zero
/// friction) is *not* an error: metrics return their defined "no grasp" value
/// (quality 0, not force closure). Errors are reserved for malformed input
/// (mismatched lengths, non-finite numbers, negative friction, bad files) and
/// solver failures.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GraspError {
    /// A geometry operation (hand model, k-d tree, clustering) failed.
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// Malformed input or settings; the message names the element and the problem.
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
    /// A numerical solver (LP, convex hull) failed on valid input.
    #[error("solver failure in {solver}: {message}")]
    Solver {
        /// Which solver ("clarabel LP", "qhull").
        solver: &'static str,
        /// What it reported.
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
            Self::Solver { .. } => false,
        }
    }
}

/// Result alias of dexplan-grasp.
pub type Result<T> = std::result::Result<T, GraspError>;
