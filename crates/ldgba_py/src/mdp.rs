//! `MDP`: a probabilistic labeled MDP built from JSON, an ASCII grid map or a region graph.

use ldgba_core::mdp::{self, GridMap, Mdp};
use numpy::PyReadonlyArray1;
use pyo3::exceptions::{PyIndexError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};
use std::sync::Arc;

use crate::errors::{core_call, MdpError};
use crate::model_files;

/// A probabilistic labeled MDP (docs/formats.md); immutable.
#[pyclass(frozen, name = "MDP", module = "ldgba_rl")]
pub struct PyMdp {
    /// Shared, so that `Product.mdp` and the analyses need no copy.
    inner: Arc<Mdp>,
}

/// A legend or region table: per name, the (AP, probability) pairs of its label.
type Entries = Vec<(String, Vec<(String, f64)>)>;

/// `{name: {ap: prob}}` in dict order; `what` names the argument in errors.
fn entries(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Entries> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{what} must be a dict {{name: {{ap: probability}}}}, not {}",
            type_name(obj)
        ))
    })?;
    let mut out = Vec::with_capacity(dict.len());
    for (key, value) in dict.iter() {
        let name: String = key.extract().map_err(|_| {
            PyTypeError::new_err(format!("{what} keys must be str, not {}", type_name(&key)))
        })?;
        let aps = value.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(format!(
                "{what}['{name}'] must be a dict {{ap: probability}}, not {}",
                type_name(&value)
            ))
        })?;
        let mut pairs = Vec::with_capacity(aps.len());
        for (ap, p) in aps.iter() {
            let ap: String = ap.extract().map_err(|_| {
                PyTypeError::new_err(format!("{what}['{name}'] keys must be AP names (str)"))
            })?;
            let p: f64 = p.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{what}['{name}']['{ap}'] must be a probability (a number), not {}",
                    type_name(&p)
                ))
            })?;
            pairs.push((ap, p));
        }
        out.push((name, pairs));
    }
    Ok(out)
}

/// A non-negative index from a Python int; `what` names it in errors.
fn index(value: i64, what: &str) -> PyResult<usize> {
    usize::try_from(value)
        .map_err(|_| MdpError::new_err(format!("{what} must be >= 0, got {value}")))
}

/// `(row, col)` or, when `heading` is wanted, `(row, col[, heading])` with heading 0 (east).
fn start_cell(obj: &Bound<'_, PyAny>, heading: bool) -> PyResult<(usize, usize, u8)> {
    let shape = if heading {
        "(row, col) or (row, col, heading)"
    } else {
        "(row, col)"
    };
    let bad = || PyTypeError::new_err(format!("start must be a tuple {shape} of ints"));
    let items: Vec<i64> = obj.extract().map_err(|_| bad())?;
    match (items.as_slice(), heading) {
        ([r, c], _) => Ok((index(*r, "start row")?, index(*c, "start column")?, 0)),
        ([r, c, h], true) => {
            let h = u8::try_from(*h).map_err(|_| {
                MdpError::new_err(format!("start heading must be in 0..8, got {h}"))
            })?;
            Ok((index(*r, "start row")?, index(*c, "start column")?, h))
        }
        _ => Err(bad()),
    }
}

/// The grid of `map` and `legend`, refined by `refine`, and the start scaled with it (the start
/// is given on the map as written and lands on the top-left sub-cell of its cell).
fn grid(
    py: Python<'_>,
    map: &str,
    legend: &Bound<'_, PyAny>,
    start: &Bound<'_, PyAny>,
    refine: i64,
    heading: bool,
) -> PyResult<(GridMap, (usize, usize, u8))> {
    let legend = entries(legend, "legend")?;
    let (r, c, h) = start_cell(start, heading)?;
    let k = usize::try_from(refine)
        .ok()
        .filter(|&k| k >= 1)
        .ok_or_else(|| MdpError::new_err(format!("refine must be at least 1, got {refine}")))?;
    let map = map.to_owned();
    let g = core_call(py, "GridMap::parse", move || {
        GridMap::parse(&map, &legend).and_then(|g| if k == 1 { Ok(g) } else { g.refine(k) })
    })?;
    Ok((g, (r.saturating_mul(k), c.saturating_mul(k), h)))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

impl PyMdp {
    /// Wrap a core MDP.
    pub fn from_core(inner: Mdp) -> Self {
        PyMdp::from_shared(Arc::new(inner))
    }

    /// Wrap a shared core MDP (a product's), without copying it.
    pub fn from_shared(inner: Arc<Mdp>) -> Self {
        PyMdp { inner }
    }

    /// The core MDP, for building products.
    pub fn core(&self) -> &Mdp {
        &self.inner
    }

    /// The shared core MDP, for the analyses.
    pub fn shared(&self) -> Arc<Mdp> {
        self.inner.clone()
    }

    /// The state at a Python index, or `IndexError`.
    fn state(&self, state: i64) -> PyResult<usize> {
        usize::try_from(state)
            .ok()
            .filter(|&s| s < self.inner.num_states())
            .ok_or_else(|| {
                PyIndexError::new_err(format!(
                    "state {state} out of range: the MDP has {} states",
                    self.inner.num_states()
                ))
            })
    }
}

#[pymethods]
impl PyMdp {
    /// Read an MDP from the JSON schema of docs/formats.md; raises `MdpError` with `line`/`column`.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        let text = text.to_owned();
        let inner = core_call(py, "MDP.from_json", move || Mdp::from_json(&text))?;
        Ok(PyMdp::from_core(inner))
    }

    /// Read Storm's DRN format from a path or the text (a `str` with a line break); raises
    /// `MdpError` naming the file, line and column. `labels` keeps only those labels as
    /// APs; `declared_labels` become APs even where no state carries them.
    #[staticmethod]
    #[pyo3(signature = (source, labels=None, declared_labels=None))]
    fn from_drn(
        py: Python<'_>,
        source: &Bound<'_, PyAny>,
        labels: Option<Vec<String>>,
        declared_labels: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let src = model_files::Source::extract(source, "source")?;
        let opts = model_files::options(labels, declared_labels);
        Ok(PyMdp::from_core(model_files::drn(py, &src, opts)?))
    }

    /// Build an MDP from a model's arrays (Storm's sparse matrix with row groups, choice
    /// labels, label bit sets, state variables; see `ldgba_rl.models` and docs/models.md);
    /// the same model as `from_drn` on Storm's DRN export of it. Raises `MdpError`.
    #[staticmethod]
    #[pyo3(signature = (state_choices, choice_branches, targets, probs, choice_actions,
                        action_strings, labels, variables, keep_labels=None,
                        declared_labels=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        state_choices: PyReadonlyArray1<'_, u64>,
        choice_branches: PyReadonlyArray1<'_, u64>,
        targets: PyReadonlyArray1<'_, u64>,
        probs: PyReadonlyArray1<'_, f64>,
        choice_actions: Option<PyReadonlyArray1<'_, u32>>,
        action_strings: Vec<String>,
        labels: Vec<(String, PyReadonlyArray1<'_, u64>)>,
        variables: Vec<(String, bool, PyReadonlyArray1<'_, i64>)>,
        keep_labels: Option<Vec<String>>,
        declared_labels: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let model = mdp::SparseModel {
            state_choices: state_choices.as_array().to_vec(),
            choice_branches: choice_branches.as_array().to_vec(),
            targets: targets.as_array().to_vec(),
            probs: probs.as_array().to_vec(),
            choice_actions: choice_actions.map(|a| a.as_array().to_vec()),
            action_strings,
            labels: labels
                .into_iter()
                .map(|(name, bits)| (name, bits.as_array().to_vec()))
                .collect(),
            variables: variables
                .into_iter()
                .map(|(name, boolean, values)| mdp::Variable {
                    name,
                    boolean,
                    values: values.as_array().to_vec(),
                })
                .collect(),
        };
        let opts = model_files::options(keep_labels, declared_labels);
        let inner = core_call(py, "MDP.from_arrays", move || {
            mdp::read_arrays(&model, &opts)
        })?;
        Ok(PyMdp::from_core(inner))
    }

    /// Read PRISM's explicit `.tra`, `.lab` and optional `.sta` files (paths or texts).
    #[staticmethod]
    #[pyo3(signature = (tra, lab, sta=None, labels=None))]
    fn from_explicit(
        py: Python<'_>,
        tra: &Bound<'_, PyAny>,
        lab: &Bound<'_, PyAny>,
        sta: Option<&Bound<'_, PyAny>>,
        labels: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let tra = model_files::Source::extract(tra, "tra")?;
        let lab = model_files::Source::extract(lab, "lab")?;
        let sta = sta
            .map(|s| model_files::Source::extract(s, "sta"))
            .transpose()?;
        let opts = model_files::options(labels, None);
        Ok(PyMdp::from_core(model_files::explicit(
            py,
            &tra,
            &lab,
            sta.as_ref(),
            opts,
        )?))
    }

    /// Build a PRISM-language model with Storm (`pip install 'ldgba-rl[prism]'`); see
    /// `ldgba_rl.models.from_prism`.
    #[staticmethod]
    #[pyo3(signature = (path, constants=None))]
    fn from_prism(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        constants: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        storm_model(py, "from_prism", path, constants)
    }

    /// Build a JANI model with Storm; see `ldgba_rl.models.from_jani`.
    #[staticmethod]
    #[pyo3(signature = (path, constants=None))]
    fn from_jani(
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        constants: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        storm_model(py, "from_jani", path, constants)
    }

    /// The paper's unicycle robot on an ASCII map; `start` is (row, col[, heading]).
    #[staticmethod]
    #[pyo3(signature = (map, legend, start, refine=1))]
    fn unicycle_grid(
        py: Python<'_>,
        map: &str,
        legend: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        refine: i64,
    ) -> PyResult<Self> {
        let (g, start) = grid(py, map, legend, start, refine, true)?;
        let inner = core_call(py, "MDP.unicycle_grid", move || mdp::unicycle(&g, start))?;
        Ok(PyMdp::from_core(inner))
    }

    /// LCRL's slippery grid: with probability `p` the action is replaced by a uniform one.
    #[staticmethod]
    #[pyo3(signature = (map, legend, start, p, refine=1))]
    fn slippery_grid(
        py: Python<'_>,
        map: &str,
        legend: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        p: f64,
        refine: i64,
    ) -> PyResult<Self> {
        let (g, (r, c, _)) = grid(py, map, legend, start, refine, false)?;
        let inner = core_call(py, "MDP.slippery_grid", move || {
            mdp::slippery_lcrl(&g, (r, c), p)
        })?;
        Ok(PyMdp::from_core(inner))
    }

    /// csrl's grid: the intended move with probability `p`, else a perpendicular one.
    #[staticmethod]
    #[pyo3(signature = (map, legend, start, p, refine=1))]
    fn csrl_grid(
        py: Python<'_>,
        map: &str,
        legend: &Bound<'_, PyAny>,
        start: &Bound<'_, PyAny>,
        p: f64,
        refine: i64,
    ) -> PyResult<Self> {
        let (g, (r, c, _)) = grid(py, map, legend, start, refine, false)?;
        let inner = core_call(py, "MDP.csrl_grid", move || mdp::csrl_grid(&g, (r, c), p))?;
        Ok(PyMdp::from_core(inner))
    }

    /// A region graph: `regions` is `{name: {ap: prob}}`, `edges` undirected name pairs.
    #[staticmethod]
    #[pyo3(signature = (regions, edges, start, success=0.9))]
    fn region_graph(
        py: Python<'_>,
        regions: &Bound<'_, PyAny>,
        edges: Vec<(String, String)>,
        start: &str,
        success: f64,
    ) -> PyResult<Self> {
        let regions = entries(regions, "regions")?;
        let start = start.to_owned();
        let inner = core_call(py, "MDP.region_graph", move || {
            mdp::region_graph(&regions, &edges, &start, success)
        })?;
        Ok(PyMdp::from_core(inner))
    }

    /// The paper's office (docs/reproduction.md case 4); case 4b closes the doors of `("S5", "S10")`.
    #[staticmethod]
    #[pyo3(signature = (doors_closed=Vec::new()))]
    fn office(py: Python<'_>, doors_closed: Vec<String>) -> PyResult<Self> {
        let inner = core_call(py, "MDP.office", move || {
            let doors: Vec<&str> = doors_closed.iter().map(String::as_str).collect();
            mdp::office_case(&doors)
        })?;
        Ok(PyMdp::from_core(inner))
    }

    /// JSON text in the schema of docs/formats.md (reads back to an equal MDP).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        let inner = &self.inner;
        crate::errors::detached(py, "MDP.to_json", || inner.to_json())
    }

    /// Number of states.
    #[getter]
    fn num_states(&self) -> usize {
        self.inner.num_states()
    }

    /// Number of (state, action) pairs.
    #[getter]
    fn num_choices(&self) -> usize {
        self.inner.num_choices()
    }

    /// Number of stored transitions.
    #[getter]
    fn num_transitions(&self) -> usize {
        self.inner.num_transitions()
    }

    /// AP names; bit i of a label is AP i.
    #[getter]
    fn aps(&self) -> Vec<String> {
        self.inner.aps.clone()
    }

    /// One name per state (grid states are `r{row}c{col}` or `r{row}c{col}h{heading}`).
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.inner.state_names.clone()
    }

    /// The name of one state (without building the list of every name).
    fn state_name(&self, state: i64) -> PyResult<String> {
        let s = self.state(state)?;
        Ok(self.inner.state_display(s))
    }

    /// The action alphabet.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.inner.action_names.clone()
    }

    /// The start state.
    #[getter]
    fn initial_state(&self) -> u32 {
        self.inner.initial
    }

    /// The label distribution of a state as `(AP names, probability)` pairs.
    fn labels(&self, state: i64) -> PyResult<Vec<(Vec<String>, f64)>> {
        let s = self.state(state)?;
        let aps = &self.inner.aps;
        let dist = self.inner.labels(s);
        Ok(dist
            .iter()
            .map(|&(label, p)| {
                let names = (0..aps.len())
                    .filter(|&i| label >> i & 1 == 1)
                    .filter_map(|i| aps.get(i).cloned())
                    .collect();
                (names, p)
            })
            .collect())
    }

    /// Names of the actions enabled in a state, in their order.
    fn actions(&self, state: i64) -> PyResult<Vec<String>> {
        let s = self.state(state)?;
        Ok(self
            .inner
            .choices(s)
            .map(|c| self.inner.action_display(c.action))
            .collect())
    }

    /// Successors of `action` (a name) in a state as `(state, probability)` pairs.
    fn successors(&self, state: i64, action: &str) -> PyResult<Vec<(u32, f64)>> {
        let s = self.state(state)?;
        let choice = self.inner.choice(s, action).ok_or_else(|| {
            MdpError::new_err(format!(
                "action '{action}' is not enabled in state '{}'",
                self.inner.state_display(s)
            ))
        })?;
        Ok(choice
            .transitions
            .iter()
            .map(|t| (t.next, t.prob))
            .collect())
    }

    /// Pickle through the JSON text.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let from_json = py.get_type::<PyMdp>().getattr("from_json")?;
        let args = PyTuple::new(py, [PyString::new(py, &self.inner.to_json())])?;
        Ok((from_json, args))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let aps = pyo3::types::PyList::new(py, &self.inner.aps)?.repr()?;
        Ok(format!(
            "<MDP: {} states, {} state-action pairs, aps {aps}>",
            self.inner.num_states(),
            self.inner.num_choices(),
        ))
    }
}

/// A model built by Storm through `ldgba_rl.models.<loader>` (the Python side owns stormpy).
fn storm_model(
    py: Python<'_>,
    loader: &str,
    path: &Bound<'_, PyAny>,
    constants: Option<&Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let models = py.import("ldgba_rl.models")?;
    Ok(models.getattr(loader)?.call1((path, constants))?.unbind())
}
