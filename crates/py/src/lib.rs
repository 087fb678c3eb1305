//! Python bindings of dexplan (`import dexplan`): a thin layer of conversions
//! between numpy arrays and the Rust crates, with docstrings. Long calls
//! release the GIL; every error is a `dexplan.DexplanError` subclass.

mod arrays;
mod cloud;
mod errors;
mod pose;

use pyo3::prelude::*;

/// Native core of the `dexplan` package; use `import dexplan` instead.
#[pymodule]
fn _dexplan(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<cloud::PyPointCloud>()?;
    m.add_class::<cloud::PyMesh>()?;
    Ok(())
}
