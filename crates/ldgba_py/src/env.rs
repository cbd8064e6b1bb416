//! `EnvBatch`: a batch of product episodes stepped in one call, behind the Gymnasium
//! environments of `ldgba_rl.envs`.
//!
//! Each episode owns its PCG stream, so episode `i` of a batch evolves exactly like a batch
//! of one seeded the same way: the vector environment equals N single ones by construction.

use std::sync::Arc;

use ldgba_core::product::{Product, ProductMode};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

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

/// One step's outputs, column by column, filled without the GIL.
#[derive(Default)]
struct Columns {
    next: Vec<i64>,
    reward: Vec<f64>,
    cost: Vec<f64>,
    discount: Vec<f64>,
    earned: Vec<bool>,
    round: Vec<bool>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    taken: Vec<i64>,
    mask: Vec<i8>,
}

/// Episodes of one product, each with its state, step count and random stream.
#[pyclass(name = "EnvBatch", module = "ldgba_rl")]
pub struct PyEnvBatch {
    product: Arc<Product>,
    random_start: bool,
    /// 0: never truncate.
    horizon: u32,
    wrap: bool,
    max_actions: u32,
    state: Vec<u32>,
    elapsed: Vec<u32>,
    /// Ended at the last step: the next autoresetting step restarts it.
    ended: Vec<bool>,
    /// Action masks of the current states, row-major: kept so that a step reads them.
    mask: Vec<i8>,
    rngs: Vec<Pcg64Mcg>,
}

impl PyEnvBatch {
    fn row_mask(&self, i: usize) -> &[i8] {
        let a = self.max_actions as usize;
        &self.mask[i * a..(i + 1) * a]
    }

    /// The product action that action `u` of the action space takes in episode `i` (`None`
    /// in a state without allowed moves), or why the action is refused.
    fn resolve(&self, i: usize, u: i64) -> Result<Option<u32>, String> {
        if u < 0 || u >= i64::from(self.max_actions) {
            return Err(format!(
                "action {u} is outside the action space Discrete({})",
                self.max_actions
            ));
        }
        let row = self.row_mask(i);
        let allowed = || row.iter().enumerate().filter(|(_, &m)| m == 1);
        let n_allowed = allowed().count();
        if n_allowed == 0 {
            return Ok(None);
        }
        if row[u as usize] == 1 {
            return Ok(Some(u as u32));
        }
        if !self.wrap {
            return Err(format!(
                "action {u} is not a valid move of product state {} ({n_allowed} allowed \
                 moves; see info[\"action_mask\"]), and invalid_action=\"raise\"",
                self.state[i]
            ));
        }
        // Cycling through the allowed moves keeps every action index meaningful for agents
        // that ignore the mask, and leaves the set of reachable moves unchanged.
        Ok(allowed().nth(u as usize % n_allowed).map(|(v, _)| v as u32))
    }

    /// Recompute the mask of episode `i`'s state; whether it allows any move.
    fn refresh_mask(&mut self, i: usize) -> bool {
        let a = self.max_actions as usize;
        let (p, x) = (&self.product, self.state[i]);
        let row = &mut self.mask[i * a..(i + 1) * a];
        let len = p.row(x).1;
        row.fill(0);
        if p.mode == ProductMode::Standard {
            for (u, m) in row[..len].iter_mut().enumerate() {
                *m = i8::from(p.allowed(x, u as u32));
            }
        } else {
            row[..len].fill(1);
        }
        row.contains(&1)
    }

    fn restart(&mut self, i: usize) {
        self.state[i] = self
            .product
            .sample_start(&mut self.rngs[i], self.random_start);
        self.elapsed[i] = 0;
        self.ended[i] = false;
        self.refresh_mask(i);
    }

    /// Step every episode; `taken` are resolved product actions (ignored for restarts).
    fn step_all(&mut self, taken: &[Option<u32>], autoreset: bool) -> Columns {
        let mut c = Columns::default();
        for (i, &u) in taken.iter().enumerate() {
            let restart = autoreset && self.ended[i];
            let Some(u) = u.filter(|_| !restart) else {
                // A restart, or a start state that is already the standard product's sink:
                // like the trainer, the episode ends there without a move.
                if restart {
                    self.restart(i);
                } else {
                    self.ended[i] = true;
                }
                c.next.push(i64::from(self.state[i]));
                c.reward.push(0.0);
                c.cost.push(0.0);
                c.discount.push(1.0);
                c.earned.push(false);
                c.round.push(false);
                c.terminated.push(!restart);
                c.truncated.push(false);
                c.taken.push(-1);
                continue;
            };
            let st = self.product.step(self.state[i], u, &mut self.rngs[i]);
            self.state[i] = st.next;
            self.elapsed[i] = self.elapsed[i].saturating_add(1);
            // The standard product has states without allowed moves; a hard task has terminal
            // states.
            let terminated = !self.refresh_mask(i) || st.terminal;
            let truncated = !terminated && self.horizon > 0 && self.elapsed[i] >= self.horizon;
            self.ended[i] = terminated || truncated;
            c.next.push(i64::from(st.next));
            c.reward.push(st.reward);
            c.cost.push(f64::from(st.cost));
            c.discount.push(st.discount);
            c.earned.push(st.earned);
            c.round.push(st.round);
            c.terminated.push(terminated);
            c.truncated.push(truncated);
            c.taken.push(i64::from(u));
        }
        c.mask = self.mask.clone();
        c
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
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        if horizon == Some(0) {
            return Err(PyValueError::new_err(
                "horizon must be at least 1 (or None)",
            ));
        }
        let p = product.core().clone();
        let max_actions = (0..p.num_states()).map(|x| p.row(x).1).max().unwrap_or(0) as u32;
        let mut batch = PyEnvBatch {
            random_start,
            horizon: horizon.unwrap_or(0),
            wrap,
            max_actions: max_actions.max(1),
            state: vec![0; num_envs],
            elapsed: vec![0; num_envs],
            ended: vec![false; num_envs],
            mask: vec![0; num_envs * max_actions.max(1) as usize],
            rngs: (0..num_envs as u64).map(Pcg64Mcg::seed_from_u64).collect(),
            product: p,
        };
        for i in 0..num_envs {
            batch.restart(i);
        }
        Ok(batch)
    }

    /// Number of episodes.
    #[getter]
    fn num_envs(&self) -> usize {
        self.state.len()
    }

    /// Size of the action space: the longest row of the product.
    #[getter]
    fn max_actions(&self) -> u32 {
        self.max_actions
    }

    /// Most labels any MDP state has (the size of the `l` observation).
    #[getter]
    fn max_labels(&self) -> u32 {
        let p = &self.product;
        (0..p.num_mdp_states())
            .map(|s| p.num_labels(s))
            .max()
            .unwrap_or(1)
    }

    /// Current product state of every episode.
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self.state.iter().map(|&x| i64::from(x)).collect();
        v.into_pyarray(py)
    }

    /// Action masks (int8, one row per episode) of the current states.
    fn masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i8>> {
        let cols = self.max_actions as usize;
        numpy::ndarray::Array2::from_shape_vec((self.state.len(), cols), self.mask.clone())
            .expect("one row per episode")
            .into_pyarray(py)
    }

    /// Restart episode `i` (re-seeding its stream first when `seed` is given); its new state.
    #[pyo3(signature = (i, seed=None))]
    fn reset(&mut self, i: usize, seed: Option<u64>) -> PyResult<u32> {
        if i >= self.state.len() {
            return Err(PyIndexError::new_err(format!(
                "episode {i} out of range: the batch has {} episodes",
                self.state.len()
            )));
        }
        if let Some(seed) = seed {
            self.rngs[i] = Pcg64Mcg::seed_from_u64(seed);
        }
        self.restart(i);
        Ok(self.state[i])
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
        let n = self.state.len();
        if actions.len() != n {
            return Err(PyValueError::new_err(format!(
                "expected {n} actions, one per episode, got {}",
                actions.len()
            )));
        }
        let mut taken = Vec::with_capacity(n);
        for (i, &u) in actions.iter().enumerate() {
            if autoreset && self.ended[i] {
                taken.push(None);
                continue;
            }
            let u = self.resolve(i, u).map_err(|e| {
                PyValueError::new_err(if n == 1 {
                    e
                } else {
                    format!("episode {i}: {e}")
                })
            })?;
            taken.push(u);
        }
        let c = if n >= DETACH_AT {
            py.detach(|| self.step_all(&taken, autoreset))
        } else {
            self.step_all(&taken, autoreset)
        };
        let mask = numpy::ndarray::Array2::from_shape_vec((n, self.max_actions as usize), c.mask)
            .expect("one row per episode");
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
            mask.into_pyarray(py),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "<EnvBatch: {} episodes, {} actions>",
            self.state.len(),
            self.max_actions
        )
    }
}
