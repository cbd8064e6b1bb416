//! `least_violation`: the exact least-violation optimum of a product (docs/objective.md).

use ldgba_core::analysis::{self, LeastViolationOptions, DEFAULT_EPSILON, DEFAULT_MAX_STATES};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::core_call;
use crate::policy::PyPolicy;
use crate::product::PyProduct;

/// The exact least-violation optimum (the paper's Problem 2): the maximal probability of
/// relaxed acceptance, the least expected long-run violation cost per step among the
/// policies attaining it (an infimum over all policies), whether a memoryless policy
/// attains it, and the memoryless policy constructed; a dict.
#[pyfunction]
#[pyo3(signature = (
    product, *, tolerance=1e-10, epsilon=DEFAULT_EPSILON, max_states=DEFAULT_MAX_STATES,
    max_sweeps=1_000_000
))]
pub fn least_violation<'py>(
    py: Python<'py>,
    product: &PyProduct,
    tolerance: f64,
    epsilon: f64,
    max_states: usize,
    max_sweeps: usize,
) -> PyResult<Bound<'py, PyDict>> {
    for (name, v) in [("tolerance", tolerance), ("epsilon", epsilon)] {
        if !(v > 0.0 && v < 1.0) {
            return Err(PyValueError::new_err(format!(
                "{name} must be in (0, 1), got {v}"
            )));
        }
    }
    let opts = LeastViolationOptions {
        epsilon,
        tolerance,
        max_sweeps,
        max_states,
    };
    let p = product.core();
    let lv = core_call(py, "least_violation", move || {
        analysis::least_violation(p, &opts)
    })?;
    let d = PyDict::new(py);
    d.set_item("p_accept", lv.p_accept)?;
    d.set_item("p_accept_bounds", lv.p_accept_bounds)?;
    d.set_item("violation_rate", lv.violation_rate)?;
    d.set_item("violation_bounds", lv.violation_bounds)?;
    d.set_item("residual", lv.residual)?;
    d.set_item("memoryless", lv.memoryless)?;
    d.set_item("policy_p_accept", lv.policy_p_accept)?;
    d.set_item("policy_violation_rate", lv.policy_violation_rate)?;
    d.set_item("product_states", lv.product_states)?;
    d.set_item("mecs", lv.mecs)?;
    d.set_item("accepting_mecs", lv.accepting_mecs)?;
    d.set_item("sweeps", lv.sweeps)?;
    d.set_item("policy", PyPolicy::from_core(lv.policy))?;
    Ok(d)
}
