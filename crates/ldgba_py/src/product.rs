//! `RelaxedProduct`: the product of an MDP and an LDGBA (relaxed, standard or plain mode).

use std::sync::Arc;

use ldgba_core::automaton::Automaton;
use ldgba_core::config::{Group, Params};
use ldgba_core::mdp::Mdp;
use ldgba_core::product::{
    mode_name, monitor_from_automaton, monitor_from_ltl, reward_name, ActionKind, HardSpec,
    Product, StateParts, HARD_MAX_STATES,
};
use pyo3::exceptions::{PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::automaton::PyAutomaton;
use crate::errors::{core_call, CoreError};
use crate::formula::PyFormula;
use crate::mdp::PyMdp;
use crate::params::{params_dict, params_from};

/// The monitor of a hard task given as LTL text, a `Formula` or an `Automaton` (the core's
/// [`monitor_from_ltl`] and [`monitor_from_automaton`]).
pub(crate) fn hard_monitor(
    py: Python<'_>,
    hard: &Bound<'_, PyAny>,
    mdp: &Mdp,
) -> PyResult<Automaton> {
    let m = mdp.clone();
    if let Ok(a) = hard.cast::<PyAutomaton>() {
        let aut = a.get().core().clone();
        return core_call(py, "hard task", move || {
            monitor_from_automaton(&aut, &m, HARD_MAX_STATES)
        });
    }
    let text = if let Ok(f) = hard.cast::<PyFormula>() {
        f.str()?.to_str()?.to_owned()
    } else if let Ok(s) = hard.cast::<PyString>() {
        s.to_str()?.to_owned()
    } else {
        return Err(PyTypeError::new_err(format!(
            "hard must be a str, a Formula or an Automaton, not {}",
            hard.get_type().name()?
        )));
    };
    core_call(py, "hard task", move || {
        monitor_from_ltl(&text, &m, HARD_MAX_STATES)
    })
}

/// The product MDP (docs/learning.md), compiled for learning; immutable.
#[pyclass(frozen, name = "RelaxedProduct", module = "ldgba_rl")]
pub struct PyProduct {
    inner: Arc<Product>,
}

impl PyProduct {
    /// Wrap a shared core product.
    pub fn from_core(inner: Arc<Product>) -> Self {
        PyProduct { inner }
    }

    /// The shared core product, for trainers and policies.
    pub fn core(&self) -> &Arc<Product> {
        &self.inner
    }

    /// A product state index from Python, or `IndexError`.
    fn state(&self, x: i64) -> PyResult<u32> {
        u32::try_from(x)
            .ok()
            .filter(|&x| x < self.inner.num_states())
            .ok_or_else(|| {
                PyIndexError::new_err(format!(
                    "product state {x} out of range: the product has {} states",
                    self.inner.num_states()
                ))
            })
    }
}

#[pymethods]
impl PyProduct {
    /// Build the product; the keywords are the product parameters of
    /// `ldgba_rl.param_specs()` (`mode` "relaxed", "standard", "plain" or "rabin", `reward`
    /// "multi-discount" or "paper", `beta`, ...). `soft` names the automaton too; `hard` (LTL
    /// text, a `Formula` or an `Automaton`) is a safety task read with the real label and
    /// never relaxed: a label it rejects ends the episode with reward `-hard_penalty`. An AP
    /// unknown to the MDP raises `UnknownApError`; bad parameters raise `TrainError`.
    #[new]
    #[pyo3(signature = (mdp, automaton=None, *, soft=None, hard=None, **params))]
    fn new(
        py: Python<'_>,
        mdp: &PyMdp,
        automaton: Option<&PyAutomaton>,
        soft: Option<&PyAutomaton>,
        hard: Option<&Bound<'_, PyAny>>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let automaton = match (automaton, soft) {
            (Some(a), None) | (None, Some(a)) => a,
            (Some(_), Some(_)) => {
                return Err(PyTypeError::new_err(
                    "give the soft task once: as `automaton` or as `soft`",
                ))
            }
            (None, None) => {
                return Err(PyTypeError::new_err(
                    "RelaxedProduct needs the soft task's automaton (`automaton` or `soft`)",
                ))
            }
        };
        let p = params_from(params, Some(Group::Product))?;
        let (m, a) = (mdp.core(), automaton.core());
        let hard = match hard {
            Some(h) => Some(HardSpec {
                monitor: hard_monitor(py, h, m)?,
                penalty: p.hard_penalty,
            }),
            None if p.hard_penalty.is_some() => {
                return Err(PyTypeError::new_err("hard_penalty needs a hard task"))
            }
            None => None,
        };
        let inner = core_call(py, "RelaxedProduct", move || {
            Product::with_hard(m, a, hard.as_ref(), p.mode, p.reward_config(), p.max_pairs)
        })?;
        Ok(PyProduct {
            inner: Arc::new(inner),
        })
    }

    /// Every product parameter (the keywords that rebuild this product).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut p = Params {
            mode: self.inner.mode,
            max_pairs: self.inner.max_pairs,
            hard_penalty: self.inner.hard.as_ref().map(|h| h.1),
            ..Params::default()
        };
        p.set_reward_config(&self.inner.reward);
        params_dict(py, &p, Some(Group::Product))
    }

    /// The product's description as JSON text (MDP, automaton, hard task, parameters):
    /// what policy files and checkpoints store, and what `from_json` rebuilds.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Rebuild a product from `to_json` text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: String) -> PyResult<Self> {
        let inner = core_call(py, "RelaxedProduct.from_json", move || {
            Product::from_json(&text).map_err(CoreError::Train)
        })?;
        Ok(PyProduct {
            inner: Arc::new(inner),
        })
    }

    /// Pickling stores the description and rebuilds the product from it.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = slf.get_type().getattr("from_json")?;
        Ok((rebuild, (slf.get().inner.to_json(),)))
    }

    /// Products are equal when built from the same MDP, automaton, hard task and parameters.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyProduct>()
            .is_ok_and(|o| self.inner.same_as(&o.get().inner))
    }

    /// Number of product states (all (s, l, q, T) combinations).
    #[getter]
    fn num_states(&self) -> u32 {
        self.inner.num_states()
    }

    /// Number of state-action pairs (the length of a Q-table).
    #[getter]
    fn num_pairs(&self) -> usize {
        self.inner.num_pairs()
    }

    /// Number of MDP states.
    #[getter]
    fn num_mdp_states(&self) -> u32 {
        self.inner.num_mdp_states()
    }

    /// Number of automaton states.
    #[getter]
    fn num_automaton_states(&self) -> u32 {
        self.inner.num_automaton_states()
    }

    /// Number of acceptance sets (the frontier is a bitmask over them).
    #[getter]
    fn num_acceptance_sets(&self) -> u32 {
        self.inner.automaton.num_sets
    }

    /// "relaxed", "standard" or "plain".
    #[getter]
    fn mode(&self) -> &'static str {
        mode_name(self.inner.mode)
    }

    /// "multi-discount" or "paper".
    #[getter]
    fn reward(&self) -> &'static str {
        reward_name(self.inner.reward.mode)
    }

    /// Weight of the violation cost.
    #[getter]
    fn beta(&self) -> f64 {
        self.inner.reward.beta
    }

    /// Discount of non-earning moves (all moves in "paper" mode).
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.reward.gamma
    }

    /// Discount of earning moves ("multi-discount" mode).
    #[getter]
    fn gamma_b(&self) -> f64 {
        self.inner.reward.gamma_b
    }

    /// Accepting reward ("paper" mode).
    #[getter]
    fn r_acc(&self) -> f64 {
        self.inner.reward.r_acc
    }

    /// The (normalized) MDP the product was built from.
    #[getter]
    fn mdp(&self) -> PyMdp {
        PyMdp::from_shared(self.inner.mdp.clone())
    }

    /// The automaton the product was built from.
    #[getter]
    fn automaton(&self) -> PyAutomaton {
        PyAutomaton::from_core(self.inner.automaton.clone())
    }

    /// `(s, label_index, q, frontier)` of product state `x`.
    fn decode(&self, x: i64) -> PyResult<(u32, u32, u32, u64)> {
        let p = self.inner.decode(self.state(x)?);
        Ok((p.s, p.label, p.q, p.frontier))
    }

    /// The product state of `(s, label_index, q, frontier)` and monitor state `hard`;
    /// `IndexError` if out of range.
    #[pyo3(signature = (s, label, q, frontier, hard=0))]
    fn encode(&self, s: u32, label: u32, q: u32, frontier: u64, hard: u32) -> PyResult<u32> {
        let parts = StateParts {
            s,
            label,
            q,
            frontier,
            hard,
        };
        self.inner.encode(parts).ok_or_else(|| {
            PyIndexError::new_err(format!(
                "no product state ({s}, {label}, {q}, {frontier:#b}, hard {hard}): an index is \
                 out of range or the frontier is not a non-empty subset of the acceptance sets"
            ))
        })
    }

    /// The hard task's monitor state of product state `x` (0 without a hard task).
    fn hard_state(&self, x: i64) -> PyResult<u32> {
        Ok(self.inner.decode(self.state(x)?).hard)
    }

    /// Whether product state `x` shows a label the hard task rejects (every action there
    /// ends the episode with the penalty).
    fn is_terminal(&self, x: i64) -> PyResult<bool> {
        Ok(self.inner.is_terminal(self.state(x)?))
    }

    /// The hard task's monitor (a deterministic automaton whose missing edges are the
    /// rejecting sink), or None.
    #[getter]
    fn hard(&self) -> Option<PyAutomaton> {
        self.inner
            .hard
            .as_ref()
            .map(|h| PyAutomaton::from_core(h.0.clone()))
    }

    /// Reward of the move that ends an episode in the hard task's sink, negated; None
    /// without a hard task.
    #[getter]
    fn hard_penalty(&self) -> Option<f64> {
        self.inner.hard.as_ref().map(|h| h.1)
    }

    /// Number of states of the hard task's monitor (1 without a hard task).
    #[getter]
    fn num_hard_states(&self) -> u32 {
        self.inner.num_hard_states()
    }

    /// AP names of label `label` (an index into the state's label distribution) of MDP state `s`.
    fn label_names(&self, s: u32, label: u32) -> PyResult<Vec<String>> {
        let x = self.encode(s, label, 0, self.inner.all_sets(), 0)?;
        let p = self.inner.decode(x);
        Ok(self.inner.label_names(p.s, p.label))
    }

    /// Offset and length of the Q-row of product state `x`.
    fn row(&self, x: i64) -> PyResult<(usize, usize)> {
        Ok(self.inner.row(self.state(x)?))
    }

    /// `(kind, MDP action name or None, edge index or ε target, violation cost)` of action
    /// `u` of product state `x`; `kind` is "move" or "epsilon".
    fn action_info(&self, x: i64, u: i64) -> PyResult<(&'static str, Option<String>, u32, u32)> {
        let x = self.state(x)?;
        let (_, len) = self.inner.row(x);
        let u = u32::try_from(u)
            .ok()
            .filter(|&u| (u as usize) < len)
            .ok_or_else(|| {
                PyIndexError::new_err(format!(
                    "action {u} out of range: product state {x} has {len} actions"
                ))
            })?;
        let cost = self.inner.action_cost(x, u);
        Ok(match self.inner.action_kind(x, u) {
            ActionKind::Move { action, edge } => {
                let s = self.inner.decode(x).s;
                let global = self.inner.global_action(s, action);
                let name = self.inner.mdp.action_display(global);
                ("move", Some(name), edge, cost)
            }
            ActionKind::Epsilon { target } => ("epsilon", None, target, cost),
        })
    }

    /// The product is immutable, so a copy may share it (`gymnasium.make` deep-copies kwargs).
    fn __copy__(slf: Bound<'_, Self>) -> Bound<'_, Self> {
        slf
    }

    /// Shares the product, as `__copy__` does.
    fn __deepcopy__<'py>(slf: Bound<'py, Self>, _memo: &Bound<'py, PyAny>) -> Bound<'py, Self> {
        slf
    }

    fn __repr__(&self) -> String {
        format!(
            "<RelaxedProduct ({}, {}): {} states, {} state-action pairs>",
            mode_name(self.inner.mode),
            reward_name(self.inner.reward.mode),
            self.inner.num_states(),
            self.inner.num_pairs()
        )
    }
}
