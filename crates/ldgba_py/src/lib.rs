//! Python bindings: thin wrappers that convert, call `ldgba_core`, and convert back.

use pyo3::prelude::*;

/// The `ldgba_rl._ldgba` extension module.
#[pymodule]
fn _ldgba(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
