//! The error type of dexplan-grasp.

use thiserror::Error;

/// Everything that can go wrong in dexplan-grasp.
///
/// Degenerate but well-formed input (a single contact, coplanar contacts, zero
/// friction) is *not* an error: metrics return their defined "no grasp" value
/// (quality 0, not force closure). Errors are reserved for malformed input
/// (mismatched lengths, non-finite numbers, negative friction) and solver failures.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GraspError {
    /// Malformed input; the message names the element and the problem.
    #[error("invalid input: {0}")]
    InvalidInput(String),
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
        GraspError::InvalidInput(message.into())
    }
}

/// Result alias of dexplan-grasp.
pub type Result<T> = std::result::Result<T, GraspError>;
