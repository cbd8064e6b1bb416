//! Benchmark fixtures and exact policy figures for `ldgba-rl bench` and `benches/`.

use ldgba_core::analysis::{evaluate_with, EvalOptions};
use ldgba_core::mdp;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{core_call, detached, LdgbaError};
use crate::mdp::PyMdp;
use crate::policy::PyPolicy;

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

/// Exact figures of a policy from its product's start distribution: `p_exact`, `p_accept`,
/// `violation_rate`, `discounted_violation`, `value` and `states` (of the induced chain).
/// Iterative solves stop at `tolerance` or after `max_sweeps` sweeps per component (large
/// chains with rare exits converge slowly at the core's default 1e-14).
#[pyfunction]
#[pyo3(signature = (policy, tolerance=1e-14, max_sweeps=2_000_000))]
pub fn evaluate_policy<'py>(
    py: Python<'py>,
    policy: &PyPolicy,
    tolerance: f64,
    max_sweeps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let inner = policy.core();
    let opts = EvalOptions {
        tolerance,
        max_sweeps,
        ..EvalOptions::default()
    };
    let ev = detached(py, "evaluate_policy", move || evaluate_with(inner, &opts))?
        .map_err(|e| LdgbaError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("p_exact", ev.p_exact)?;
    d.set_item("p_accept", ev.p_accept)?;
    d.set_item("violation_rate", ev.violation_rate)?;
    d.set_item("discounted_violation", ev.discounted_violation)?;
    d.set_item("value", ev.value)?;
    d.set_item("states", ev.states)?;
    d.set_item("residual", ev.residual)?;
    Ok(d)
}
