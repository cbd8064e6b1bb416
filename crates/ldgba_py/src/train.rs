//! `Trainer` and `TrainerGroup`: Q-learning runs that Python advances chunk by chunk, each
//! chunk with the GIL released, checking for Ctrl-C in between.

use ldgba_core::config::{Group, Params};
use ldgba_core::learn::{check_training_memory, run_parallel, EpisodeStats, TrainConfig, Trainer};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{detached, CoreError, TrainError};
use crate::params::{params_dict, params_from};
use crate::policy::PyPolicy;
use crate::product::PyProduct;

/// One Q-learning run on a product (paper Alg. 3); `run` continues it.
#[pyclass(name = "Trainer", module = "ldgba_rl")]
pub struct PyTrainer {
    inner: Trainer,
}

/// A chunk size from Python: a non-negative episode count.
fn chunk(n: i64) -> PyResult<u64> {
    u64::try_from(n).map_err(|_| {
        PyValueError::new_err(format!(
            "the number of episodes to run must be >= 0, got {n}"
        ))
    })
}

/// The training configuration of keyword `params`; `required` keys must be given.
fn train_params(
    params: Option<&Bound<'_, PyDict>>,
    who: &str,
    required: &[&str],
) -> PyResult<TrainConfig> {
    for key in required {
        if !params.is_some_and(|d| d.contains(key).unwrap_or(false)) {
            return Err(PyTypeError::new_err(format!(
                "{who}() missing required keyword argument: '{key}'"
            )));
        }
    }
    Ok(params_from(params, Some(Group::Train))?.train_config())
}

/// A training configuration as the dict `Trainer.config` shows.
fn train_dict<'py>(py: Python<'py>, c: &TrainConfig) -> PyResult<Bound<'py, PyDict>> {
    let mut p = Params::default();
    p.set_train_config(c);
    params_dict(py, &p, Some(Group::Train))
}

/// The seed of a run: an integer in [0, 2^64).
fn seed(value: i128) -> PyResult<u64> {
    u64::try_from(value).map_err(|_| {
        let bound = if value < 0 {
            "at least 0"
        } else {
            "below 2**64"
        };
        TrainError::new_err(format!("seed must be {bound}, got {value}"))
    })
}

/// Statistics from episode `start` on, as numpy arrays.
fn stats_dict<'py>(
    py: Python<'py>,
    s: &EpisodeStats,
    start: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let from = start.min(s.ret.len());
    let counts = |v: &[u32]| -> Vec<i64> { v.iter().skip(from).map(|&c| i64::from(c)).collect() };
    let d = PyDict::new(py);
    d.set_item(
        "return",
        PyArray1::from_slice(py, s.ret.get(from..).unwrap_or(&[])),
    )?;
    d.set_item("accepting", counts(&s.accepting).into_pyarray(py))?;
    d.set_item(
        "violation",
        PyArray1::from_slice(py, s.violation.get(from..).unwrap_or(&[])),
    )?;
    d.set_item("rounds", counts(&s.rounds).into_pyarray(py))?;
    Ok(d)
}

/// Advance a trainer by up to `n` episodes with the GIL released, then honour Ctrl-C.
fn advance(py: Python<'_>, t: &mut Trainer, n: u64) -> PyResult<u64> {
    let done = detached(py, "Trainer.run", move || t.run(n))?;
    py.check_signals()?;
    Ok(done)
}

#[pymethods]
impl PyTrainer {
    /// Write the run's complete state to `path` atomically; `Trainer.load_checkpoint` resumes
    /// it so that the final Q-table is bit-identical to an uninterrupted run.
    fn save_checkpoint(&self, py: Python<'_>, path: std::path::PathBuf) -> PyResult<()> {
        let inner = &self.inner;
        crate::errors::core_call(py, "Trainer.save_checkpoint", move || {
            inner.save_checkpoint(&path)
        })
    }

    /// Resume a run from a checkpoint file; raises `CheckpointError` naming the file.
    #[staticmethod]
    fn load_checkpoint(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let inner = crate::errors::core_call(py, "Trainer.load_checkpoint", move || {
            Trainer::load_checkpoint(&path)
        })?;
        Ok(PyTrainer { inner })
    }

    /// A fresh run with Q = 0; the keywords are the training parameters of
    /// `ldgba_rl.param_specs()` (`episodes` and `horizon` required). Bad values raise
    /// `TrainError`.
    #[new]
    #[pyo3(signature = (product, **params))]
    fn new(product: &PyProduct, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let cfg = train_params(params, "Trainer", &["episodes", "horizon"])?;
        check_training_memory(product.core(), 1).map_err(CoreError::Memory)?;
        let inner = Trainer::new(product.core().clone(), cfg).map_err(CoreError::Train)?;
        Ok(PyTrainer { inner })
    }

    /// Run up to `n` more episodes (never past the configured total); returns how many ran.
    fn run(&mut self, py: Python<'_>, n: i64) -> PyResult<u64> {
        let n = chunk(n)?;
        advance(py, &mut self.inner, n)
    }

    /// A copy of the Q-table (float64), indexed by `product.row(x)[0] + u`.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q())
    }

    /// A copy of the satisfaction Q-table of the lexicographic reward (empty otherwise).
    #[getter]
    fn q_sat<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.q_sat())
    }

    /// A copy of the visit counts N(x, u).
    #[getter]
    fn visits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_slice(py, self.inner.visits())
    }

    /// Per-episode statistics from episode `start` on: numpy arrays `return`, `accepting`
    /// (earning moves), `violation` (summed cost) and `rounds` (completed frontier rounds).
    #[pyo3(signature = (start=0))]
    fn stats<'py>(&self, py: Python<'py>, start: usize) -> PyResult<Bound<'py, PyDict>> {
        stats_dict(py, self.inner.stats(), start)
    }

    /// Steps taken so far.
    #[getter]
    fn steps_done(&self) -> u64 {
        self.inner.steps_done()
    }

    /// Q-updates so far (the steps, plus counterfactual updates when enabled).
    #[getter]
    fn updates_done(&self) -> u64 {
        self.inner.updates_done()
    }

    /// Episodes completed so far.
    #[getter]
    fn episodes_done(&self) -> u64 {
        self.inner.episodes_done()
    }

    /// Whether every configured episode has run.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// The hyper-parameters as a dict (schedules in the dict form they are given in).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        train_dict(py, self.inner.config())
    }

    /// The product being learned on.
    #[getter]
    fn product(&self) -> PyProduct {
        PyProduct::from_core(self.inner.product().clone())
    }

    /// The greedy policy of the current Q-table; ties broken at random from `seed`.
    #[pyo3(signature = (seed=0))]
    fn greedy_policy(&self, py: Python<'_>, seed: i128) -> PyResult<PyPolicy> {
        let seed = self::seed(seed)?;
        let t = &self.inner;
        let policy = detached(py, "greedy_policy", move || t.greedy_policy(seed))?;
        Ok(PyPolicy::from_core(policy))
    }

    fn __repr__(&self) -> String {
        format!(
            "<Trainer: {} of {} episodes, {} steps>",
            self.inner.episodes_done(),
            self.inner.config().episodes,
            self.inner.steps_done()
        )
    }
}

/// Independent runs of the same product and hyper-parameters, one per seed, advanced in
/// parallel; each run owns its random stream, so results do not depend on the thread count.
#[pyclass(name = "TrainerGroup", module = "ldgba_rl")]
pub struct PyTrainerGroup {
    inner: Vec<Trainer>,
}

#[pymethods]
impl PyTrainerGroup {
    /// One fresh run per seed, with the training parameters of `Trainer` (but `seed`).
    #[new]
    #[pyo3(signature = (product, *, seeds, **params))]
    fn new(
        product: &PyProduct,
        seeds: Vec<i128>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let base = train_params(params, "TrainerGroup", &["episodes", "horizon"])?;
        check_training_memory(product.core(), seeds.len()).map_err(CoreError::Memory)?;
        let inner = seeds
            .into_iter()
            .map(|s| {
                let cfg = TrainConfig {
                    seed: seed(s)?,
                    ..base.clone()
                };
                Trainer::new(product.core().clone(), cfg).map_err(|e| CoreError::Train(e).into())
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyTrainerGroup { inner })
    }

    /// Run up to `n` more episodes of every run on `threads` threads (`None`: one per core);
    /// returns the episodes the first run advanced.
    #[pyo3(signature = (n, threads=None))]
    fn run(&mut self, py: Python<'_>, n: i64, threads: Option<i64>) -> PyResult<u64> {
        let n = chunk(n)?;
        let threads = threads
            .map(|t| {
                usize::try_from(t).ok().filter(|&t| t >= 1).ok_or_else(|| {
                    TrainError::new_err(format!("threads must be at least 1, got {t}"))
                })
            })
            .transpose()?;
        let before = self.inner.first().map_or(0, Trainer::episodes_done);
        let runs = &mut self.inner;
        detached(py, "TrainerGroup.run", move || {
            run_parallel(runs, n, threads)
        })?
        .map_err(CoreError::Train)?;
        py.check_signals()?;
        Ok(self.inner.first().map_or(0, Trainer::episodes_done) - before)
    }

    /// Total steps of all runs so far.
    #[getter]
    fn steps_done(&self) -> u64 {
        self.inner.iter().map(Trainer::steps_done).sum()
    }

    /// Total Q-updates of all runs so far.
    #[getter]
    fn updates_done(&self) -> u64 {
        self.inner.iter().map(Trainer::updates_done).sum()
    }

    /// Episodes completed by every run (the least of them).
    #[getter]
    fn episodes_done(&self) -> u64 {
        self.inner
            .iter()
            .map(Trainer::episodes_done)
            .min()
            .unwrap_or(0)
    }

    /// Whether every run has finished.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.iter().all(Trainer::finished)
    }

    /// Hand the runs over as separate `Trainer` objects, in seed order; the group is empty after.
    fn take_trainers(&mut self) -> Vec<PyTrainer> {
        std::mem::take(&mut self.inner)
            .into_iter()
            .map(|inner| PyTrainer { inner })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<TrainerGroup: {} runs, {} episodes each done>",
            self.inner.len(),
            self.episodes_done()
        )
    }
}
