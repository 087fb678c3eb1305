//! Mapping errors to exit codes and one-line messages.

use dexplan_geometry::GeometryError;
use dexplan_grasp::GraspError;

/// A problem with what the user gave (arguments, files): exit code 2.
#[derive(Debug)]
pub(crate) struct InputError(pub(crate) String);

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for InputError {}

/// Planning ran on good input but found no valid grasp: exit code
/// [`NOTHING_VALID_EXIT`] (the grasps file is still written, with the diagnosis).
#[derive(Debug)]
pub(crate) struct NothingValid(pub(crate) String);

impl std::fmt::Display for NothingValid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NothingValid {}

/// Exit code of "planned, nothing valid".
pub(crate) const NOTHING_VALID_EXIT: u8 = 3;

/// Shorthand for returning an [`InputError`].
pub(crate) fn input_error(message: impl Into<String>) -> anyhow::Error {
    InputError(message.into()).into()
}

/// Exit code and a single-line message for an error chain.
pub(crate) fn describe(err: &anyhow::Error) -> (u8, String) {
    let is_input = err.chain().any(|cause| {
        cause.downcast_ref::<InputError>().is_some()
            || cause.downcast_ref::<GeometryError>().is_some_and(GeometryError::is_input_error)
            || cause.downcast_ref::<GraspError>().is_some_and(GraspError::is_input_error)
    });
    let message = err.chain().map(ToString::to_string).collect::<Vec<_>>().join(": ");
    let nothing_valid = err.chain().any(|cause| cause.downcast_ref::<NothingValid>().is_some());
    let code = if nothing_valid {
        NOTHING_VALID_EXIT
    } else if is_input {
        2
    } else {
        1
    };
    (code, message.replace('\n', " "))
}
