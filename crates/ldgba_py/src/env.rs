//! `EnvBatch`: the core's batch of product episodes (`ldgba_core::learn::EnvBatch`) behind
//! the Gymnasium environments of `ldgba_rl.envs`; this file converts arrays only.

use ldgba_core::learn::EnvBatch;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

use crate::product::PyProduct;

/// Below this many episodes a step is cheaper than releasing and retaking the GIL.
const DETACH_AT: usize = 256;

/// The arrays one batched step returns (see `EnvBatch.step`).
type StepArrays<'py> = (
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray2<i8>>,
);

/// Episodes of one product, each with its state, step count and random stream.
#[pyclass(name = "EnvBatch", module = "ldgba_rl")]
pub struct PyEnvBatch {
    inner: EnvBatch,
}

impl PyEnvBatch {
    /// Masks as a 2-D array, one row per episode.
    fn mask_array<'py>(&self, py: Python<'py>, mask: Vec<i8>) -> Bound<'py, PyArray2<i8>> {
        let shape = (self.inner.num_envs(), self.inner.max_actions() as usize);
        numpy::ndarray::Array2::from_shape_vec(shape, mask)
            .expect("one row per episode")
            .into_pyarray(py)
    }
}

#[pymethods]
impl PyEnvBatch {
    /// `num_envs` episodes of `product`; `horizon=None` never truncates; `invalid_action` is
    /// "wrap" (take allowed move `u mod k`) or "raise" (`ValueError`).
    #[new]
    #[pyo3(signature = (product, num_envs, *, random_start=false, horizon=None, invalid_action="wrap"))]
    fn new(
        product: &PyProduct,
        num_envs: usize,
        random_start: bool,
        horizon: Option<u32>,
        invalid_action: &str,
    ) -> PyResult<Self> {
        let wrap = match invalid_action {
            "wrap" => true,
            "raise" => false,
            other => {
                return Err(PyValueError::new_err(format!(
                    "invalid_action must be 'wrap' or 'raise', not '{other}'"
                )))
            }
        };
        let inner = EnvBatch::new(
            product.core().clone(),
            num_envs,
            random_start,
            horizon,
            wrap,
        )
        .map_err(PyValueError::new_err)?;
        Ok(PyEnvBatch { inner })
    }

    /// Number of episodes.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.num_envs()
    }

    /// Size of the action space: the longest row of the product.
    #[getter]
    fn max_actions(&self) -> u32 {
        self.inner.max_actions()
    }

    /// Most labels any MDP state has (the size of the `l` observation).
    #[getter]
    fn max_labels(&self) -> u32 {
        self.inner.max_labels()
    }

    /// Current product state of every episode.
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.inner.states().iter().map(|&x| i64::from(x)).collect();
        v.into_pyarray(py)
    }

    /// Action masks (int8, one row per episode) of the current states.
    fn masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i8>> {
        self.mask_array(py, self.inner.masks().to_vec())
    }

    /// Restart episode `i` (re-seeding its stream first when `seed` is given); its new state.
    #[pyo3(signature = (i, seed=None))]
    fn reset(&mut self, i: usize, seed: Option<u64>) -> PyResult<u32> {
        self.inner.reset(i, seed).map_err(PyIndexError::new_err)
    }

    /// Step every episode with `actions`: `(next, reward, cost, discount, earned, round,
    /// terminated, truncated, taken, masks)`. With `autoreset`, an episode that ended at the
    /// previous step restarts instead (reward 0, `taken` -1), as Gymnasium's next-step
    /// autoreset does; an episode in a state without allowed moves terminates in place. An
    /// invalid action raises before any episode moves.
    #[pyo3(signature = (actions, autoreset=true))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
        autoreset: bool,
    ) -> PyResult<StepArrays<'py>> {
        let actions = actions.as_slice()?;
        let inner = &mut self.inner;
        let c = if actions.len() >= DETACH_AT {
            py.detach(|| inner.step(actions, autoreset))
        } else {
            inner.step(actions, autoreset)
        }
        .map_err(PyValueError::new_err)?;
        let mask = self.mask_array(py, c.mask);
        Ok((
            c.next.into_pyarray(py),
            c.reward.into_pyarray(py),
            c.cost.into_pyarray(py),
            c.discount.into_pyarray(py),
            c.earned.into_pyarray(py),
            c.round.into_pyarray(py),
            c.terminated.into_pyarray(py),
            c.truncated.into_pyarray(py),
            c.taken.into_pyarray(py),
            mask,
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "<EnvBatch: {} episodes, {} actions>",
            self.inner.num_envs(),
            self.inner.max_actions()
        )
    }
}
