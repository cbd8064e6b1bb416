//! `Policy`: a deterministic policy on a product, its files and rollouts.

use std::path::PathBuf;

use ldgba_core::io::policy_from_actions;
use ldgba_core::learn::Policy;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::errors::{core_call, detached};
use crate::product::PyProduct;

/// A memoryless deterministic policy on a product: one action per product state.
#[pyclass(frozen, name = "Policy", module = "ldgba_rl")]
pub struct PyPolicy {
    inner: Policy,
}

impl PyPolicy {
    /// Wrap a core policy.
    pub fn from_core(inner: Policy) -> Self {
        PyPolicy { inner }
    }

    /// The core policy, for the analyses.
    pub fn core(&self) -> &Policy {
        &self.inner
    }
}

#[pymethods]
impl PyPolicy {
    /// Write the policy file (versioned JSON with the product) atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let inner = &self.inner;
        core_call(py, "Policy.save", move || inner.save(&path))
    }

    /// Read a policy file of either kind (docs/formats.md): one written by `save`, or a run
    /// folder's policy that references its model file; raises `PolicyFileError` naming the
    /// file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Py<PyAny>> {
        // The by-reference kind rebuilds its product through the scenario (Python glue).
        let reader = py.import("ldgba_rl.policy_file")?.getattr("load")?;
        Ok(reader.call1((path,))?.unbind())
    }

    /// Read a policy file written by `save` (the product embedded); `load` reads both kinds.
    #[staticmethod]
    fn _load_embedded(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = core_call(py, "Policy.load", move || Policy::load(&path))?;
        Ok(PyPolicy { inner })
    }

    /// The policy taking `actions[x]` in state `x` of `product` (a product built again for
    /// a policy file that references its model); raises `PolicyFileError` naming `origin`
    /// when the array does not fit the product.
    #[staticmethod]
    #[pyo3(signature = (product, actions, origin="<actions>"))]
    fn from_actions(
        py: Python<'_>,
        product: &PyProduct,
        actions: PyReadonlyArray1<'_, u32>,
        origin: &str,
    ) -> PyResult<Self> {
        let (product, actions) = (product.core().clone(), actions.as_slice()?.to_vec());
        let origin = origin.to_owned();
        let inner = core_call(py, "Policy.from_actions", move || {
            policy_from_actions(product, actions, &origin)
        })?;
        Ok(PyPolicy { inner })
    }

    /// The policy file's content as text.
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let inner = &self.inner;
        detached(py, "Policy.to_json", || inner.to_json())
    }

    /// Read a policy from `to_json` text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        let text = text.to_owned();
        let inner = core_call(py, "Policy.from_json", move || {
            Policy::from_json(&text, "<policy text>")
        })?;
        Ok(PyPolicy { inner })
    }

    /// Pickle through the JSON text.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let from_json = py.get_type::<PyPolicy>().getattr("from_json")?;
        let text = self.to_json(py)?;
        let args = PyTuple::new(py, [PyString::new(py, &text)])?;
        Ok((from_json, args))
    }

    /// Follow the policy for `steps` steps from the start state (Alg. 1). Returns numpy
    /// arrays per step: the state before the move (`s`, `label` index, automaton `q`,
    /// `frontier` bitmask), the choice (`action`: MDP action index or -1 for an ε-jump;
    /// `move`: automaton edge index or the ε target; `epsilon`) and what it brought
    /// (`reward`, `cost`, `earned`, `round`: whether it completed a frontier round).
    #[pyo3(signature = (steps, seed=0))]
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        steps: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let inner = &self.inner;
        let rows = detached(py, "Policy.rollout", move || inner.rollout(steps, seed))?;
        let ints = |f: &dyn Fn(&ldgba_core::learn::RolloutStep) -> i64| -> Vec<i64> {
            rows.iter().map(f).collect()
        };
        let flags = |f: &dyn Fn(&ldgba_core::learn::RolloutStep) -> bool| -> Vec<bool> {
            rows.iter().map(f).collect()
        };
        let d = PyDict::new(py);
        d.set_item("s", ints(&|r| i64::from(r.s)).into_pyarray(py))?;
        d.set_item("label", ints(&|r| i64::from(r.label)).into_pyarray(py))?;
        d.set_item("q", ints(&|r| i64::from(r.q)).into_pyarray(py))?;
        // At most 16 acceptance sets, so the bitmask fits.
        d.set_item("frontier", ints(&|r| r.frontier as i64).into_pyarray(py))?;
        let action = |r: &ldgba_core::learn::RolloutStep| {
            if r.epsilon {
                -1
            } else {
                i64::from(r.action)
            }
        };
        d.set_item("action", ints(&action).into_pyarray(py))?;
        d.set_item("move", ints(&|r| i64::from(r.edge)).into_pyarray(py))?;
        d.set_item("epsilon", flags(&|r| r.epsilon).into_pyarray(py))?;
        let rewards: Vec<f64> = rows.iter().map(|r| r.reward).collect();
        d.set_item("reward", rewards.into_pyarray(py))?;
        d.set_item("cost", ints(&|r| i64::from(r.cost)).into_pyarray(py))?;
        d.set_item("earned", flags(&|r| r.earned).into_pyarray(py))?;
        d.set_item("round", flags(&|r| r.round).into_pyarray(py))?;
        d.set_item("terminal", flags(&|r| r.terminal).into_pyarray(py))?;
        Ok(d)
    }

    /// The action index of every product state.
    #[getter]
    fn actions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, &self.inner.actions)
    }

    /// The product the policy acts on.
    #[getter]
    fn product(&self) -> PyProduct {
        PyProduct::from_core(self.inner.product.clone())
    }

    /// Names of the MDP's states (index with a rollout's `s`).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.inner.product.mdp.state_names.clone()
    }

    /// Names of the MDP's actions (index with a rollout's `action`, except -1 for ε).
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.inner.product.mdp.action_names.clone()
    }

    /// AP names of the real label of a rollout step: MDP state `s`, label index `label`.
    fn label_names(&self, s: i64, label: i64) -> PyResult<Vec<String>> {
        let p = &self.inner.product;
        let found = u32::try_from(s)
            .ok()
            .zip(u32::try_from(label).ok())
            .and_then(|(s, l)| {
                let parts = ldgba_core::product::StateParts {
                    s,
                    label: l,
                    q: 0,
                    frontier: p.all_sets(),
                    hard: 0,
                };
                p.encode(parts).map(|_| p.label_names(s, l))
            });
        found.ok_or_else(|| {
            PyIndexError::new_err(format!(
                "no label {label} of MDP state {s} (the MDP has {} states)",
                p.num_mdp_states()
            ))
        })
    }

    /// AP names of the real label at every step of a rollout (a dict from `rollout`).
    fn step_labels(&self, rollout: &Bound<'_, PyDict>) -> PyResult<Vec<Vec<String>>> {
        let get = |key: &str| -> PyResult<Vec<i64>> {
            let column = rollout.get_item(key)?.ok_or_else(|| {
                PyIndexError::new_err(format!("the rollout has no '{key}' column"))
            })?;
            // A numpy array is not a `Sequence` to PyO3, so read it as an array first.
            match column.extract::<PyReadonlyArray1<'_, i64>>() {
                Ok(a) => Ok(a.as_array().to_vec()),
                Err(_) => column.extract(),
            }
        };
        let (s, label) = (get("s")?, get("label")?);
        s.iter()
            .zip(&label)
            .map(|(&s, &l)| self.label_names(s, l))
            .collect()
    }

    fn __repr__(&self) -> String {
        format!(
            "<Policy on {} product states>",
            self.inner.product.num_states()
        )
    }
}
