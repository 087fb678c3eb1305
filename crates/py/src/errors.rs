//! The Python exception hierarchy, rooted at `dexplan.DexplanError`, and the
//! guard that keeps Rust panics from reaching Python.

use std::panic::{AssertUnwindSafe, catch_unwind};

use dexplan_geometry::GeometryError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(dexplan, DexplanError, PyException, "Root of every error dexplan raises.");
create_exception!(
    dexplan,
    InvalidInputError,
    DexplanError,
    "An argument or array is unusable (wrong shape, NaN, out of range)."
);
create_exception!(dexplan, FileError, DexplanError, "A file could not be opened, read or written.");
create_exception!(dexplan, ParseError, DexplanError, "A file does not follow its format.");
create_exception!(
    dexplan,
    UnsupportedFormatError,
    DexplanError,
    "A file format (or a variant of it) that dexplan does not read or write."
);
create_exception!(dexplan, ModelError, DexplanError, "A robot or hand description is inconsistent.");
create_exception!(dexplan, InternalError, DexplanError, "A bug in dexplan; please report it.");

/// Converts a geometry error to the matching Python exception, with the same
/// message the CLI prints.
pub(crate) fn geometry_err(err: GeometryError) -> PyErr {
    let message = err.to_string();
    match err {
        GeometryError::Io { .. } => FileError::new_err(message),
        GeometryError::Parse { .. } => ParseError::new_err(message),
        GeometryError::UnsupportedFormat { .. } => UnsupportedFormatError::new_err(message),
        GeometryError::Model { .. } => ModelError::new_err(message),
        _ => InvalidInputError::new_err(message),
    }
}

/// An `InvalidInputError` with `message`.
pub(crate) fn invalid(message: impl Into<String>) -> PyErr {
    InvalidInputError::new_err(message.into())
}

/// Runs `f`, turning a Rust panic into `dexplan.InternalError` so that Python
/// never sees a `PanicException`.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(InternalError::new_err(format!("internal error: {what}")))
        }
    }
}

/// Registers the exception classes on the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("DexplanError", py.get_type::<DexplanError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("UnsupportedFormatError", py.get_type::<UnsupportedFormatError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}
