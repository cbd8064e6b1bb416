//! `Formula` and `parse_ltl`: an LTL formula owning its arena.

use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

use ldgba_core::ltl::{self, Arena, FId};
use pyo3::prelude::*;
use pyo3::pyclass::CompareOp;
use pyo3::types::{PyString, PyTuple, PyType};
use pyo3::IntoPyObjectExt;

use crate::errors::{core_call, detached};

/// An LTL formula; immutable, compared and hashed by its printed text.
#[pyclass(frozen, name = "Formula", module = "ldgba_rl")]
pub struct PyFormula {
    arena: Arena,
    id: FId,
    text: String,
}

impl PyFormula {
    /// Wrap a formula of `arena`, printing it once for `str`, equality and hashing.
    pub fn new(arena: Arena, id: FId) -> Self {
        let text = ltl::to_string(&arena, id);
        PyFormula { arena, id, text }
    }

    /// A copy of the arena and the formula's id in it, for core calls that need `&mut Arena`.
    pub fn to_owned_parts(&self) -> (Arena, FId) {
        (self.arena.clone(), self.id)
    }

    /// Apply an arena-rewriting core function to a copy, keeping `self` unchanged.
    fn rewrite(&self, py: Python<'_>, what: &str, f: fn(&mut Arena, FId) -> FId) -> PyResult<Self> {
        let (mut arena, id) = self.to_owned_parts();
        detached(py, what, move || {
            let g = f(&mut arena, id);
            PyFormula::new(arena, g)
        })
    }
}

/// Parse text into a fresh arena.
fn parse(py: Python<'_>, text: &str) -> PyResult<PyFormula> {
    let text = text.to_owned();
    core_call(py, "parse_ltl", move || {
        let mut arena = Arena::new();
        ltl::parse(&mut arena, &text).map(|id| PyFormula::new(arena, id))
    })
}

#[pymethods]
impl PyFormula {
    /// `Formula(text)` is the same as `parse_ltl(text)`, so that `repr` evaluates back.
    #[new]
    fn py_new(py: Python<'_>, text: &str) -> PyResult<Self> {
        parse(py, text)
    }

    fn __str__(&self) -> &str {
        &self.text
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let quoted = PyString::new(py, &self.text).repr()?;
        Ok(format!("Formula({quoted})"))
    }

    fn __richcmp__(&self, other: &Self, op: CompareOp, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match op {
            CompareOp::Eq => (self.text == other.text).into_py_any(py),
            CompareOp::Ne => (self.text != other.text).into_py_any(py),
            _ => Ok(py.NotImplemented()),
        }
    }

    fn __hash__(&self) -> u64 {
        let mut h = DefaultHasher::new();
        self.text.hash(&mut h);
        h.finish()
    }

    /// Pickle through the text, which parses back to an equal formula.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyType>, Bound<'py, PyTuple>)> {
        let args = PyTuple::new(py, [self.text.as_str()])?;
        Ok((py.get_type::<PyFormula>(), args))
    }

    /// Atomic proposition names in order of first occurrence.
    #[getter]
    fn aps(&self) -> Vec<String> {
        let names = self.arena.ap_names();
        self.arena
            .aps_of(self.id)
            .into_iter()
            .filter_map(|i| names.get(i as usize).cloned())
            .collect()
    }

    /// Number of nodes of the formula as a tree.
    #[getter]
    fn size(&self) -> usize {
        self.arena.size(self.id)
    }

    /// The negation normal form (same language).
    fn nnf(&self, py: Python<'_>) -> PyResult<Self> {
        self.rewrite(py, "nnf", ltl::nnf)
    }

    /// A simplified negation normal form (same language).
    fn simplify(&self, py: Python<'_>) -> PyResult<Self> {
        self.rewrite(py, "simplify", ltl::simplify)
    }
}

/// Parse an LTL formula (docs/translator.md syntax); raises `ParseError` with offset and excerpt.
#[pyfunction]
pub fn parse_ltl(py: Python<'_>, text: &str) -> PyResult<PyFormula> {
    parse(py, text)
}
