//! Exact analysis on the known model: `feasibility`, `evaluate`, `compare_optimum`,
//! `guidance` and the Storm exports.

use std::sync::Arc;

use ldgba_core::analysis::{
    self, explicit_product, product_start, EvalOptions, Evaluation, Feasibility,
    FeasibilityOptions, Guidance, OptimumOptions, Scheduler, DEFAULT_EPSILON, DEFAULT_MAX_STATES,
};
use ldgba_core::learn::Policy;
use ldgba_core::product::Product;
use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::automaton::PyAutomaton;
use crate::errors::core_call;
use crate::mdp::PyMdp;
use crate::policy::PyPolicy;
use crate::product::PyProduct;

/// max Pr(φ) of an MDP and an automaton, with the scheduler that attains it.
#[pyclass(frozen, name = "Feasibility", module = "ldgba_rl")]
pub struct PyFeasibility {
    inner: Feasibility,
}

#[pymethods]
impl PyFeasibility {
    /// max Pr(φ): the midpoint of `lower` and `upper`.
    #[getter]
    fn max_p_phi(&self) -> f64 {
        self.inner.max_p_phi
    }

    /// Sound lower bound on max Pr(φ).
    #[getter]
    fn lower(&self) -> f64 {
        self.inner.lower
    }

    /// Sound upper bound on max Pr(φ).
    #[getter]
    fn upper(&self) -> f64 {
        self.inner.upper
    }

    /// Whether some policy satisfies φ with positive probability (decided by graph search).
    #[getter]
    fn feasible(&self) -> bool {
        self.inner.feasible
    }

    /// Whether the interval iteration reached its precision before the sweep cap.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.converged
    }

    /// Number of accepting maximal end components.
    #[getter]
    fn accepting_mecs(&self) -> usize {
        self.inner.accepting_mecs
    }

    /// Reachable states of the MDP × automaton product (no frontier).
    #[getter]
    fn product_states(&self) -> usize {
        self.inner.product_states
    }

    /// The optimal scheduler as a policy on `product` (built from the same MDP and automaton).
    fn policy(&self, py: Python<'_>, product: &PyProduct) -> PyResult<PyPolicy> {
        let (sched, p): (&Scheduler, Arc<Product>) =
            (&self.inner.scheduler, product.core().clone());
        let policy = core_call(py, "Feasibility.policy", move || sched.to_policy(p))?;
        Ok(PyPolicy::from_core(policy))
    }

    /// The figures as a dict (JSON-ready).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = &self.inner;
        let d = PyDict::new(py);
        d.set_item("max_p_phi", f.max_p_phi)?;
        d.set_item("lower", f.lower)?;
        d.set_item("upper", f.upper)?;
        d.set_item("feasible", f.feasible)?;
        d.set_item("converged", f.converged)?;
        d.set_item("accepting_mecs", f.accepting_mecs)?;
        d.set_item("product_states", f.product_states)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let f = &self.inner;
        format!(
            "<Feasibility max_p_phi={:.9} in [{:.9}, {:.9}], feasible={}, {} accepting MEC(s), \
             {} product states>",
            f.max_p_phi,
            f.lower,
            f.upper,
            if f.feasible { "True" } else { "False" },
            f.accepting_mecs,
            f.product_states
        )
    }
}

/// Exact figures of a deterministic policy on its product.
#[pyclass(frozen, name = "Evaluation", module = "ldgba_rl")]
pub struct PyEvaluation {
    inner: Evaluation,
}

#[pymethods]
impl PyEvaluation {
    /// Probability of reaching a bottom SCC that sees every acceptance set.
    #[getter]
    fn p_accept(&self) -> f64 {
        self.inner.p_accept
    }

    /// Probability of exact satisfaction (a lower bound on Pr(φ), exact for deterministic automata).
    #[getter]
    fn p_exact(&self) -> f64 {
        self.inner.p_exact
    }

    /// J_V: expected discounted violation cost (paper eq. (7)).
    #[getter]
    fn discounted_violation(&self) -> f64 {
        self.inner.discounted_violation
    }

    /// Long-run average violation cost per step.
    #[getter]
    fn violation_rate(&self) -> f64 {
        self.inner.violation_rate
    }

    /// Probability of violating the hard task (0 without one).
    #[getter]
    fn p_hard_violation(&self) -> f64 {
        self.inner.p_hard_violation
    }

    /// Discounted training return from the start distribution.
    #[getter]
    fn value(&self) -> f64 {
        self.inner.value
    }

    /// States of the induced Markov chain.
    #[getter]
    fn states(&self) -> usize {
        self.inner.states
    }

    /// Largest last-sweep change of the iterative solves.
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual
    }

    /// The bottom SCCs, as dicts (states, accepting, zero_cost, deadlock, probability, ...).
    #[getter]
    fn bsccs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .bsccs
            .iter()
            .map(|b| {
                let d = PyDict::new(py);
                d.set_item("states", b.states.clone())?;
                d.set_item("marks", b.marks)?;
                d.set_item("accepting", b.accepting)?;
                d.set_item("zero_cost", b.zero_cost)?;
                d.set_item("deadlock", b.deadlock)?;
                d.set_item("hard_violation", b.hard_violation)?;
                d.set_item("probability", b.probability)?;
                d.set_item("violation_rate", b.violation_rate)?;
                Ok(d)
            })
            .collect()
    }

    /// The headline figures as a dict (JSON-ready; without the BSCC list).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.inner;
        let d = PyDict::new(py);
        d.set_item("p_accept", e.p_accept)?;
        d.set_item("p_exact", e.p_exact)?;
        d.set_item("discounted_violation", e.discounted_violation)?;
        d.set_item("violation_rate", e.violation_rate)?;
        d.set_item("p_hard_violation", e.p_hard_violation)?;
        d.set_item("value", e.value)?;
        d.set_item("chain_states", e.states)?;
        d.set_item("bsccs", e.bsccs.len())?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let e = &self.inner;
        format!(
            "<Evaluation p_accept={:.9} p_exact={:.9} discounted_violation={:.6} \
             violation_rate={:.6} value={:.6}>",
            e.p_accept, e.p_exact, e.discounted_violation, e.violation_rate, e.value
        )
    }
}

/// A positive, finite tolerance (NaN included in the refusal).
fn check_tolerance(tolerance: f64) -> PyResult<()> {
    if tolerance > 0.0 && tolerance.is_finite() {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "tolerance must be positive and finite, got {tolerance}"
        )))
    }
}

/// The policy's product must be `product` itself or one built from the same inputs.
fn same_product(product: &PyProduct, policy: &Policy) -> PyResult<()> {
    let (a, b) = (product.core(), &policy.product);
    // One identity for every product check (product/serial.rs).
    if a.same_as(b) {
        Ok(())
    } else {
        Err(PyValueError::new_err(
            "the policy acts on a different product (other MDP, automaton, mode or reward)",
        ))
    }
}

/// max Pr(φ) over all policies, through maximal end components and interval iteration;
/// with `hard` (as for `RelaxedProduct`), max Pr of φ and the hard task together.
#[pyfunction]
#[pyo3(signature = (
    mdp, automaton, *, hard=None, epsilon=DEFAULT_EPSILON, max_states=DEFAULT_MAX_STATES
))]
pub fn feasibility(
    py: Python<'_>,
    mdp: &PyMdp,
    automaton: &PyAutomaton,
    hard: Option<&Bound<'_, PyAny>>,
    epsilon: f64,
    max_states: usize,
) -> PyResult<PyFeasibility> {
    let opts = feasibility_options(epsilon, max_states)?;
    let (m, a) = (mdp.shared(), automaton.core());
    let monitor = match hard {
        Some(h) => Some(crate::product::hard_monitor(py, h, &m)?),
        None => None,
    };
    let inner = core_call(py, "feasibility", move || {
        analysis::feasibility_shared(m, a, monitor.as_ref(), &opts)
    })?;
    Ok(PyFeasibility { inner })
}

/// `feasibility(product.mdp, product.automaton, hard=product.hard)` without copying the
/// product's MDP (on a large model the copies took longer than the analysis).
#[pyfunction]
#[pyo3(signature = (product, *, epsilon=DEFAULT_EPSILON, max_states=DEFAULT_MAX_STATES))]
pub fn feasibility_of(
    py: Python<'_>,
    product: &PyProduct,
    epsilon: f64,
    max_states: usize,
) -> PyResult<PyFeasibility> {
    let opts = feasibility_options(epsilon, max_states)?;
    let p = &**product.core();
    let inner = core_call(py, "feasibility_of", move || {
        analysis::on_pool(|| analysis::feasibility_of(p, &opts))
    })?;
    Ok(PyFeasibility { inner })
}

/// The options of a feasibility call; `ValueError` for an epsilon outside (0, 1).
fn feasibility_options(epsilon: f64, max_states: usize) -> PyResult<FeasibilityOptions> {
    if !(epsilon > 0.0 && epsilon < 1.0) {
        return Err(PyValueError::new_err(format!(
            "epsilon must be in (0, 1), got {epsilon}"
        )));
    }
    Ok(FeasibilityOptions {
        epsilon,
        max_states,
        ..FeasibilityOptions::default()
    })
}

/// Exact evaluation of a policy on `product`: induced chain, BSCCs, probabilities, costs.
#[pyfunction]
#[pyo3(signature = (
    product, policy, *, tolerance=1e-14, max_states=DEFAULT_MAX_STATES, max_sweeps=2_000_000
))]
pub fn evaluate(
    py: Python<'_>,
    product: &PyProduct,
    policy: &PyPolicy,
    tolerance: f64,
    max_states: usize,
    max_sweeps: usize,
) -> PyResult<PyEvaluation> {
    let policy = policy.core();
    same_product(product, policy)?;
    check_tolerance(tolerance)?;
    // Large chains with rare exits converge slowly at 1e-14: `max_sweeps` bounds the work
    // per component (`residual` then says how far the solve got).
    let opts = EvalOptions {
        max_states,
        tolerance,
        max_sweeps,
    };
    let inner = core_call(py, "evaluate", move || {
        analysis::on_pool(|| analysis::evaluate_with(policy, &opts))
    })?;
    Ok(PyEvaluation { inner })
}

/// The policy (or the greedy policy of a Q-table) against the optimum of the training
/// objective: a dict with optimal_value, greedy_value, gap, fraction_optimal_actions,
/// states_compared.
#[pyfunction]
#[pyo3(signature = (product, policy=None, q=None, *, tolerance=1e-10))]
pub fn compare_optimum<'py>(
    py: Python<'py>,
    product: &PyProduct,
    policy: Option<&PyPolicy>,
    q: Option<PyReadonlyArray1<'py, f64>>,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    check_tolerance(tolerance)?;
    let opts = OptimumOptions {
        tolerance,
        ..OptimumOptions::default()
    };
    let p = product.core().clone();
    let c = match (policy, q) {
        (Some(policy), None) => {
            let policy = policy.core();
            same_product(product, policy)?;
            core_call(py, "compare_optimum", move || {
                analysis::on_pool(|| analysis::compare_policy(policy, &opts))
            })?
        }
        (None, Some(q)) => {
            let q = q.as_slice()?.to_vec();
            core_call(py, "compare_optimum", move || {
                analysis::on_pool(|| analysis::compare_q(&p, &q, &opts))
            })?
        }
        _ => return Err(PyValueError::new_err("give exactly one of policy= and q=")),
    };
    let d = PyDict::new(py);
    d.set_item("optimal_value", c.optimal_value)?;
    d.set_item("greedy_value", c.greedy_value)?;
    d.set_item("gap", c.gap)?;
    d.set_item("fraction_optimal_actions", c.fraction_optimal_actions)?;
    d.set_item("states_compared", c.states_compared)?;
    d.set_item("sweeps", c.optimum.sweeps)?;
    d.set_item("optimal_sat_value", c.optimal_sat_value)?;
    Ok(d)
}

/// An optimal policy of the product's training objective (value iteration, then the first
/// action within tolerance of the optimum in every state).
///
/// With the lexicographic reward the first stage maximizes Pr(φ) (the objective); with
/// `learned=True` it maximizes the learner's discounted satisfaction value instead
/// (docs/objective.md), to see how faithful the learner's target itself is.
#[pyfunction]
#[pyo3(signature = (product, *, tolerance=1e-10, learned=false))]
pub fn optimal_policy(
    py: Python<'_>,
    product: &PyProduct,
    tolerance: f64,
    learned: bool,
) -> PyResult<PyPolicy> {
    check_tolerance(tolerance)?;
    let opts = OptimumOptions {
        tolerance,
        sat: if learned {
            analysis::SatValue::Learned
        } else {
            analysis::SatValue::Probability
        },
        ..OptimumOptions::default()
    };
    let p = product.core();
    let (policy, _) = core_call(py, "optimal_policy", move || {
        analysis::optimal_policy(p, &opts)
    })?;
    Ok(PyPolicy::from_core(policy))
}

/// Theorem 1 parameter guidance for a product.
#[pyclass(frozen, name = "Guidance", module = "ldgba_rl")]
pub struct PyGuidance {
    inner: Guidance,
}

fn bounds_dict<'py>(
    py: Python<'py>,
    b: &analysis::Bounds,
    g: &Guidance,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("ratio_hit_log10", b.ratio_hit_log10)?;
    d.set_item("ratio_mass_log10", b.ratio_mass_log10)?;
    d.set_item("ratio_needed_log10", b.ratio_log10())?;
    d.set_item("gamma_gap_log10", b.gamma_gap_log10)?;
    d.set_item(
        "binding",
        match b.binding {
            analysis::Binding::RecurrentHit => "recurrent-hit",
            analysis::Binding::RecurrentMass => "recurrent-mass",
            analysis::Binding::None => "none",
        },
    )?;
    d.set_item("satisfied", b.satisfied(g.ratio(), g.gamma))?;
    Ok(d)
}

#[pymethods]
impl PyGuidance {
    /// The current r_acc/β as the theorem reads it.
    #[getter]
    fn ratio(&self) -> f64 {
        self.inner.ratio()
    }

    /// The discount γ.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma
    }

    /// Worst-case bounds over all policies, as a dict.
    #[getter]
    fn worst_case<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        bounds_dict(py, &self.inner.worst_case, &self.inner)
    }

    /// Bounds of the witness policy (None without one), as a dict.
    #[getter]
    fn witness<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(w) = &self.inner.witness else {
            return Ok(None);
        };
        let d = bounds_dict(py, &w.bounds, &self.inner)?;
        d.set_item("p_accept", w.p_accept)?;
        d.set_item("recurrent_states", w.recurrent_states)?;
        d.set_item("largest_class", w.largest_class)?;
        d.set_item("hit_probability", w.hit_probability)?;
        d.set_item("recurrent_cost", w.recurrent_cost)?;
        d.set_item("transient_cost", w.transient_cost)?;
        d.set_item("transient_time", w.transient_time)?;
        d.set_item("steps_between_rewards", w.steps_between_rewards)?;
        Ok(Some(d))
    }

    /// A human-readable account of the bounds and which one binds.
    fn explain(&self) -> String {
        self.inner.explain()
    }

    fn __repr__(&self) -> String {
        format!(
            "<Guidance r_acc/β={} γ={}: need log10(r_acc/β) > {:.3} (worst case)>",
            self.inner.ratio(),
            self.inner.gamma,
            self.inner.worst_case.ratio_log10()
        )
    }
}

/// Theorem 1 bounds on r_acc/β and γ for `product`; `witness` (a policy) gives sharper ones.
#[pyfunction]
#[pyo3(signature = (product, witness=None))]
pub fn guidance(
    py: Python<'_>,
    product: &PyProduct,
    witness: Option<&PyPolicy>,
) -> PyResult<PyGuidance> {
    let w = witness.map(|w| w.core());
    if let Some(w) = w {
        same_product(product, w)?;
    }
    let p = product.core();
    let inner = core_call(py, "guidance", move || analysis::guidance(p, w))?;
    Ok(PyGuidance { inner })
}

fn export_dict<'py>(py: Python<'py>, e: analysis::Export) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("text", e.text)?;
    d.set_item("pseudo_start", e.pseudo_start)?;
    let labels = PyDict::new(py);
    for (ap, name) in e.labels {
        labels.set_item(ap, name)?;
    }
    d.set_item("labels", labels)?;
    d.set_item("absent", e.absent)?;
    Ok(d)
}

fn check_format(format: &str) -> PyResult<bool> {
    match format {
        "drn" => Ok(true),
        "prism" => Ok(false),
        other => Err(PyValueError::new_err(format!(
            "format must be 'drn' or 'prism', not '{other}'"
        ))),
    }
}

/// The MDP with labels folded into the state, for Storm: a dict with `text`, `pseudo_start`
/// (check `X φ` from the extra start state), `labels` (AP → exported name) and `absent`.
#[pyfunction]
#[pyo3(signature = (mdp, format="drn"))]
pub fn export_mdp<'py>(py: Python<'py>, mdp: &PyMdp, format: &str) -> PyResult<Bound<'py, PyDict>> {
    let drn = check_format(format)?;
    let m = mdp.core();
    let e = core_call(py, "export_mdp", move || {
        if drn {
            analysis::mdp_to_drn(m)
        } else {
            analysis::mdp_to_prism(m)
        }
    })?;
    export_dict(py, e)
}

/// The reachable product with `reward` and `cost` reward models, for Storm (as `export_mdp`).
#[pyfunction]
#[pyo3(signature = (product, format="drn", *, max_states=DEFAULT_MAX_STATES))]
pub fn export_product<'py>(
    py: Python<'py>,
    product: &PyProduct,
    format: &str,
    max_states: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let drn = check_format(format)?;
    let p = product.core();
    let e = core_call(py, "export_product", move || {
        explicit_product(p, &product_start(p), max_states).map(|m| {
            if drn {
                analysis::product_to_drn(p, &m)
            } else {
                analysis::product_to_prism(p, &m)
            }
        })
    })?;
    export_dict(py, e)
}
