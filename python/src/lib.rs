//! The Python module `flexarm`: the closed-form model of the two-link flexible arm from
//! Python, numpy in and numpy out.
use pyo3::prelude::*;

#[pymodule]
fn flexarm(module: &Bound<'_, PyModule>) -> PyResult<()> {
    module.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
