//! `Automaton`: an LDGBA (or any automaton read from HOA) with queries and exports.

use ldgba_core::automaton::{self as aut, EpsilonMode};
use ldgba_core::{translate, translate_formula, Automaton, Construction, TranslateOptions};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};

use crate::errors::{core_call, detached, LdgbaError};
use crate::formula::PyFormula;
use crate::word::{guard_text, Alphabet};

/// An ω-automaton over 2^AP with transition-based acceptance and explicit ε-jumps.
#[pyclass(frozen, name = "Automaton", module = "ldgba_rl")]
pub struct PyAutomaton {
    inner: Automaton,
}

fn construction(name: &str) -> PyResult<Construction> {
    match name {
        "auto" => Ok(Construction::Auto),
        "symmetric" => Ok(Construction::Symmetric),
        "asymmetric" => Ok(Construction::Asymmetric),
        _ => Err(PyValueError::new_err(format!(
            "construction must be one of 'auto', 'symmetric', 'asymmetric', not '{name}'"
        ))),
    }
}

fn epsilon_mode(name: &str) -> PyResult<EpsilonMode> {
    match name {
        "fold" => Ok(EpsilonMode::Fold),
        "keep" => Ok(EpsilonMode::Keep),
        _ => Err(PyValueError::new_err(format!(
            "epsilon must be one of 'fold', 'keep', not '{name}'"
        ))),
    }
}

/// Marks bitmask as the list of set indices.
fn mark_list(marks: u64) -> Vec<u32> {
    (0..64).filter(|i| marks >> i & 1 == 1).collect()
}

impl PyAutomaton {
    /// Wrap a core automaton (for products and policies that hand theirs back to Python).
    pub fn from_core(inner: Automaton) -> Self {
        PyAutomaton { inner }
    }

    /// The core automaton, for building products.
    pub fn core(&self) -> &Automaton {
        &self.inner
    }

    /// The state at a Python index, or `IndexError`.
    fn state(&self, state: i64) -> PyResult<&ldgba_core::State> {
        usize::try_from(state)
            .ok()
            .and_then(|q| self.inner.states.get(q))
            .ok_or_else(|| {
                PyIndexError::new_err(format!(
                    "state {state} out of range: the automaton has {} states",
                    self.inner.states.len()
                ))
            })
    }
}

#[pymethods]
impl PyAutomaton {
    /// Translate an LTL formula (text or `Formula`) into an LDGBA.
    #[staticmethod]
    #[pyo3(signature = (formula, construction="auto", max_states=100_000, simplify=true))]
    fn from_ltl(
        py: Python<'_>,
        formula: &Bound<'_, PyAny>,
        construction: &str,
        max_states: i64,
        simplify: bool,
    ) -> PyResult<Self> {
        let construction = self::construction(construction)?;
        let max_states = usize::try_from(max_states)
            .ok()
            .filter(|&m| m >= 1)
            .ok_or_else(|| {
                PyValueError::new_err(format!("max_states must be at least 1, not {max_states}"))
            })?;
        let opts = TranslateOptions {
            construction,
            max_states,
            simplify,
        };
        let inner = if let Ok(f) = formula.cast::<PyFormula>() {
            let (mut arena, id) = f.get().to_owned_parts();
            core_call(py, "translate", move || {
                translate_formula(&mut arena, id, &opts)
            })?
        } else if let Ok(s) = formula.cast::<PyString>() {
            let text = s.to_str()?.to_owned();
            core_call(py, "translate", move || translate(&text, &opts))?
        } else {
            return Err(PyTypeError::new_err(format!(
                "formula must be a str or a Formula, not {}",
                formula.get_type().name()?
            )));
        };
        Ok(PyAutomaton { inner })
    }

    /// Read an automaton in HOA v1/v1.1 format; `index` (0-based) picks one of several.
    #[staticmethod]
    #[pyo3(signature = (text, index=None))]
    fn from_hoa(py: Python<'_>, text: &str, index: Option<i64>) -> PyResult<Self> {
        let text = text.to_owned();
        let inner = match index {
            None => core_call(py, "from_hoa", move || aut::from_hoa(&text))?,
            Some(i) => {
                let i = usize::try_from(i).map_err(|_| {
                    PyValueError::new_err(format!("index must be at least 0, not {i}"))
                })?;
                core_call(py, "from_hoa", move || aut::from_hoa_index(&text, i))?
            }
        };
        Ok(PyAutomaton { inner })
    }

    /// `from_hoa`, and whether it took an AP named "epsilon" as the ε-jump marker by its name.
    #[staticmethod]
    #[pyo3(signature = (text, index=None))]
    fn from_hoa_guessing(py: Python<'_>, text: &str, index: Option<i64>) -> PyResult<(Self, bool)> {
        let text = text.to_owned();
        let index = index
            .map(|i| {
                usize::try_from(i).map_err(|_| {
                    PyValueError::new_err(format!("index must be at least 0, not {i}"))
                })
            })
            .transpose()?;
        let (inner, guessed) =
            core_call(py, "from_hoa", move || aut::from_hoa_guessing(&text, index))?;
        Ok((PyAutomaton { inner }, guessed))
    }

    /// Read the exact JSON form written by `to_json` (the `automaton` of policy files);
    /// raises `ValueError` naming the problem.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("invalid automaton JSON: {e}")))?;
        let inner = aut::automaton_from_json(&value)
            .map_err(|e| PyValueError::new_err(format!("invalid automaton JSON: {e}")))?;
        Ok(PyAutomaton { inner })
    }

    /// The exact JSON form (APs, start states, acceptance, every edge and ε-jump in order),
    /// which `from_json` reads back into an equal automaton.
    fn to_json(&self) -> String {
        aut::automaton_to_json(&self.inner).to_string()
    }

    /// Equal exact JSON forms: the same APs, start states, edges (in order), ε-jumps and
    /// acceptance condition (state names and the acceptance's HOA name are not compared).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyAutomaton>().is_ok_and(|o| {
            aut::automaton_to_json(&o.get().inner) == aut::automaton_to_json(&self.inner)
        })
    }

    /// Pickles through `to_json`.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, pyo3::types::PyTuple>)> {
        let from_json = py.get_type::<PyAutomaton>().getattr("from_json")?;
        let text = PyString::new(py, &aut::automaton_to_json(&self.inner).to_string());
        Ok((from_json, pyo3::types::PyTuple::new(py, [text])?))
    }

    /// Number of automata in a HOA text (a stream of `HOA: ... --END--` blocks).
    #[staticmethod]
    fn hoa_count(text: &str) -> usize {
        aut::hoa_count(text)
    }

    /// An equivalent limit-deterministic generalized Büchi automaton with one start state
    /// (itself when it already is one), from any acceptance condition.
    #[pyo3(signature = (max_states=100_000))]
    fn to_ldgba(&self, py: Python<'_>, max_states: i64) -> PyResult<Self> {
        let max_states = usize::try_from(max_states)
            .ok()
            .filter(|&m| m >= 1)
            .ok_or_else(|| {
                PyValueError::new_err(format!("max_states must be at least 1, not {max_states}"))
            })?;
        let a = &self.inner;
        let inner = core_call(py, "to_ldgba", move || a.to_ldgba(max_states))?;
        Ok(PyAutomaton { inner })
    }

    /// Whether products take the automaton as is (limit-deterministic generalized Büchi over
    /// sets `0..k`, one start state, ε-jumps its only choices); otherwise they need
    /// `to_ldgba()`.
    fn is_product_ready(&self, py: Python<'_>) -> PyResult<bool> {
        let inner = &self.inner;
        detached(py, "is_product_ready", || aut::is_product_ready(inner))
    }

    /// The LDBA baseline: this LDGBA degeneralized to one Büchi set (counter construction).
    fn to_ldba(&self, py: Python<'_>) -> PyResult<Self> {
        let a = &self.inner;
        let inner = core_call(py, "to_ldba", move || ldgba_core::baselines::ldba(a))?;
        Ok(PyAutomaton { inner })
    }

    /// The DRA baseline: a deterministic Rabin automaton for the same language.
    #[pyo3(signature = (max_states=ldgba_core::baselines::DEFAULT_MAX_DRA_STATES))]
    fn to_dra(&self, py: Python<'_>, max_states: usize) -> PyResult<Self> {
        let a = &self.inner;
        let inner = core_call(py, "to_dra", move || {
            ldgba_core::baselines::dra(a, max_states)
        })?;
        Ok(PyAutomaton { inner })
    }

    /// AP names; AP i is bit i of a letter.
    #[getter]
    fn aps(&self) -> Vec<String> {
        self.inner.aps.clone()
    }

    /// Number of states.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }

    /// Number of acceptance sets.
    #[getter]
    fn num_acceptance_sets(&self) -> u32 {
        self.inner.num_sets
    }

    /// Number of ε-jumps.
    #[getter]
    fn num_epsilon_edges(&self) -> usize {
        self.inner.num_epsilon_edges()
    }

    /// Start states.
    #[getter]
    fn initial_states(&self) -> Vec<u32> {
        self.inner.initial.clone()
    }

    /// Whether the automaton is structurally limit-deterministic (docs/translator.md).
    fn is_limit_deterministic(&self, py: Python<'_>) -> PyResult<bool> {
        let inner = &self.inner;
        detached(py, "is_limit_deterministic", || {
            aut::is_limit_deterministic(inner)
        })
    }

    /// Number of states of the deterministic part Q_D, 0 when there is none.
    fn deterministic_states(&self, py: Python<'_>) -> PyResult<usize> {
        let inner = &self.inner;
        detached(py, "deterministic_states", || {
            aut::deterministic_part(inner).map_or(0, |d| d.iter().filter(|&&b| b).count())
        })
    }

    /// HOA v1 text; `epsilon="keep"` writes ε-jumps as edges on a reserved AP (`epsilon`, named
    /// by the header item `ldgba-epsilon:`), and both modes read back into the same language.
    #[pyo3(signature = (epsilon="fold"))]
    fn to_hoa(&self, py: Python<'_>, epsilon: &str) -> PyResult<String> {
        let mode = epsilon_mode(epsilon)?;
        let inner = &self.inner;
        detached(py, "to_hoa", || aut::to_hoa(inner, mode))
    }

    /// Graphviz DOT text.
    fn to_dot(&self, py: Python<'_>) -> PyResult<String> {
        let inner = &self.inner;
        detached(py, "to_dot", || aut::to_dot(inner))
    }

    /// Whether the automaton accepts the word `prefix · loop^ω`; a letter is an iterable of
    /// the names of the APs that are true.
    #[pyo3(name = "accepts")]
    fn py_accepts(
        &self,
        py: Python<'_>,
        prefix: &Bound<'_, PyAny>,
        r#loop: &Bound<'_, PyAny>,
    ) -> PyResult<bool> {
        let alphabet = Alphabet::new(&self.inner.aps);
        let prefix = alphabet.word(prefix, "prefix")?;
        let cycle = alphabet.word(r#loop, "loop")?;
        if cycle.is_empty() {
            return Err(LdgbaError::new_err(
                "the loop of a lasso word must not be empty",
            ));
        }
        let inner = &self.inner;
        detached(py, "accepts", || aut::accepts_lasso(inner, &prefix, &cycle))
    }

    /// Letter edges of a state as `(target, guard text, acceptance sets)` tuples.
    fn edges(&self, state: i64) -> PyResult<Vec<(u32, String, Vec<u32>)>> {
        let aps = &self.inner.aps;
        Ok(self
            .state(state)?
            .edges
            .iter()
            .map(|e| (e.target, guard_text(aps, &e.guard), mark_list(e.marks)))
            .collect())
    }

    /// Targets of the ε-jumps of a state.
    fn epsilon_targets(&self, state: i64) -> PyResult<Vec<u32>> {
        Ok(self.state(state)?.epsilon.clone())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let aps = PyList::new(py, &self.inner.aps)?.repr()?;
        Ok(format!(
            "<Automaton: {} states, {} acceptance sets, aps {aps}>",
            self.inner.num_states(),
            self.inner.num_sets,
        ))
    }
}
