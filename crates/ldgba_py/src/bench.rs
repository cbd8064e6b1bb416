//! Benchmark fixtures for `ldgba-rl bench` and `benches/`.

use ldgba_core::mdp;
use pyo3::prelude::*;

use crate::errors::core_call;
use crate::mdp::PyMdp;

/// The `size`×`size` LCRL-compatible slippery grid (bases in three corners, an unsafe block
/// in the middle, start bottom-right); its task is `LCRL_BENCH_TASK`.
#[pyfunction]
#[pyo3(signature = (size, slip=0.1))]
pub fn lcrl_bench_grid(py: Python<'_>, size: usize, slip: f64) -> PyResult<PyMdp> {
    let inner = core_call(py, "lcrl_bench_grid", move || {
        mdp::lcrl_bench_grid(size, slip)
    })?;
    Ok(PyMdp::from_core(inner))
}
