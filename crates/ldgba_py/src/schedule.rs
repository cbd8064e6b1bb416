//! Schedules as Python dicts (`{"kind": "linear", "start": 1.0, ...}`) and training
//! configurations, checked here so that every message names the key at fault.

use ldgba_core::learn::{Exploration, LearningRate, TrainConfig};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::TrainError;

/// A schedule dict split into its kind and its parameters; a bare str is a kind alone.
struct Spec<'py> {
    what: &'static str,
    kind: String,
    dict: Option<Bound<'py, PyDict>>,
}

impl<'py> Spec<'py> {
    fn new(obj: &Bound<'py, PyAny>, what: &'static str, example: &str) -> PyResult<Self> {
        if let Ok(s) = obj.cast::<PyString>() {
            return Ok(Spec {
                what,
                kind: s.to_str()?.to_owned(),
                dict: None,
            });
        }
        let dict = obj.cast::<PyDict>().map_err(|_| {
            let t = obj.get_type().name().map(|n| n.to_string());
            TrainError::new_err(format!(
                "{what} must be a dict such as {example}, not {}",
                t.unwrap_or_default()
            ))
        })?;
        let kind = dict
            .get_item("kind")?
            .ok_or_else(|| TrainError::new_err(format!("{what}: missing key 'kind'")))?;
        let kind: String = kind
            .extract()
            .map_err(|_| TrainError::new_err(format!("{what}: 'kind' must be a str")))?;
        Ok(Spec {
            what,
            kind,
            dict: Some(dict.clone()),
        })
    }

    /// Error on keys other than `kind` and `allowed`.
    fn only(&self, allowed: &[&str]) -> PyResult<()> {
        let Some(dict) = &self.dict else {
            return Ok(());
        };
        for key in dict.keys() {
            let key: String = key.extract().unwrap_or_else(|_| format!("{key}"));
            if key != "kind" && !allowed.contains(&key.as_str()) {
                let keys: Vec<String> = std::iter::once("kind")
                    .chain(allowed.iter().copied())
                    .map(|k| format!("'{k}'"))
                    .collect();
                return Err(TrainError::new_err(format!(
                    "{} '{}': unknown key '{key}'; the keys are {}",
                    self.what,
                    self.kind,
                    keys.join(", ")
                )));
            }
        }
        Ok(())
    }

    /// A number parameter that must satisfy `ok`, described by `range` in messages.
    fn number(&self, key: &str, range: &str, ok: impl Fn(f64) -> bool) -> PyResult<f64> {
        let fail =
            |msg: String| TrainError::new_err(format!("{} '{}': {msg}", self.what, self.kind));
        let value = self
            .dict
            .as_ref()
            .map(|d| d.get_item(key))
            .transpose()?
            .flatten()
            .ok_or_else(|| fail(format!("missing key '{key}'")))?;
        let x: f64 = value
            .extract()
            .map_err(|_| fail(format!("'{key}' must be a number, got {value}")))?;
        if ok(x) {
            Ok(x)
        } else {
            Err(fail(format!("'{key}' must be in {range}, got {x}")))
        }
    }

    fn unknown(&self, kinds: &str) -> PyErr {
        TrainError::new_err(format!(
            "{}: unknown kind '{}'; the kinds are {kinds}",
            self.what, self.kind
        ))
    }
}

fn unit(x: f64) -> bool {
    (0.0..=1.0).contains(&x)
}

fn open_unit(x: f64) -> bool {
    x > 0.0 && x <= 1.0
}

/// An exploration schedule from its dict; `None` is the default (linear 1 → 0.05 over half).
pub fn exploration(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Exploration> {
    let Some(obj) = obj else {
        return Ok(TrainConfig::default().exploration);
    };
    let s = Spec::new(
        obj,
        "exploration",
        "{'kind': 'linear', 'start': 1.0, 'end': 0.05, 'fraction': 0.5}",
    )?;
    match s.kind.as_str() {
        "inverse" => s.only(&[]).map(|_| Exploration::Inverse),
        "constant" => {
            s.only(&["value"])?;
            Ok(Exploration::Constant(s.number("value", "[0, 1]", unit)?))
        }
        "linear" => {
            s.only(&["start", "end", "fraction"])?;
            Ok(Exploration::Linear {
                start: s.number("start", "[0, 1]", unit)?,
                end: s.number("end", "[0, 1]", unit)?,
                fraction: s.number("fraction", "(0, 1]", open_unit)?,
            })
        }
        "exponential" => {
            s.only(&["start", "end", "rate"])?;
            Ok(Exploration::Exponential {
                start: s.number("start", "[0, 1]", unit)?,
                end: s.number("end", "[0, 1]", unit)?,
                rate: s.number("rate", "(0, 1]", open_unit)?,
            })
        }
        _ => Err(s.unknown(
            "'inverse', 'constant' (value), 'linear' (start, end, fraction), \
             'exponential' (start, end, rate)",
        )),
    }
}

/// A learning-rate schedule from its dict; `None` is the default (α = N^-0.6).
pub fn learning_rate(obj: Option<&Bound<'_, PyAny>>) -> PyResult<LearningRate> {
    let Some(obj) = obj else {
        return Ok(TrainConfig::default().learning_rate);
    };
    let s = Spec::new(obj, "learning_rate", "{'kind': 'polynomial', 'omega': 0.6}")?;
    match s.kind.as_str() {
        "inverse" => s.only(&[]).map(|_| LearningRate::Inverse),
        "polynomial" => {
            s.only(&["omega"])?;
            Ok(LearningRate::Polynomial(
                s.number("omega", "(0, 1]", open_unit)?,
            ))
        }
        "constant" => {
            s.only(&["value"])?;
            Ok(LearningRate::Constant(
                s.number("value", "(0, 1]", open_unit)?,
            ))
        }
        _ => Err(s.unknown("'inverse', 'polynomial' (omega), 'constant' (value)")),
    }
}

/// The dict form of an exploration schedule (what [`exploration`] reads).
pub fn exploration_dict<'py>(py: Python<'py>, e: &Exploration) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match *e {
        Exploration::Inverse => d.set_item("kind", "inverse")?,
        Exploration::Constant(v) => {
            d.set_item("kind", "constant")?;
            d.set_item("value", v)?;
        }
        Exploration::Linear {
            start,
            end,
            fraction,
        } => {
            d.set_item("kind", "linear")?;
            d.set_item("start", start)?;
            d.set_item("end", end)?;
            d.set_item("fraction", fraction)?;
        }
        Exploration::Exponential { start, end, rate } => {
            d.set_item("kind", "exponential")?;
            d.set_item("start", start)?;
            d.set_item("end", end)?;
            d.set_item("rate", rate)?;
        }
    }
    Ok(d)
}

/// The dict form of a learning-rate schedule (what [`learning_rate`] reads).
pub fn learning_rate_dict<'py>(py: Python<'py>, a: &LearningRate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match *a {
        LearningRate::Inverse => d.set_item("kind", "inverse")?,
        LearningRate::Polynomial(w) => {
            d.set_item("kind", "polynomial")?;
            d.set_item("omega", w)?;
        }
        LearningRate::Constant(v) => {
            d.set_item("kind", "constant")?;
            d.set_item("value", v)?;
        }
    }
    Ok(d)
}

/// An integer in `lo..=hi` named `what`, or `TrainError`.
fn bounded(value: i128, what: &str, lo: i128, hi: i128) -> PyResult<i128> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else if value < lo {
        Err(TrainError::new_err(format!(
            "{what} must be at least {lo}, got {value}"
        )))
    } else {
        Err(TrainError::new_err(format!(
            "{what} must be at most {hi}, got {value}"
        )))
    }
}

/// The seed of a run: an integer in [0, 2^64).
pub fn seed(value: i128) -> PyResult<u64> {
    Ok(bounded(value, "seed", 0, u64::MAX as i128)? as u64)
}

/// Everything a trainer needs besides the product and the seed.
pub struct Hyper<'a, 'py> {
    /// Number of episodes.
    pub episodes: i128,
    /// Episode length τ.
    pub horizon: i128,
    /// Exploration schedule dict, `None` for the default.
    pub exploration: Option<&'a Bound<'py, PyAny>>,
    /// Learning-rate schedule dict, `None` for the default.
    pub learning_rate: Option<&'a Bound<'py, PyAny>>,
    /// Random start state per episode.
    pub random_start: bool,
    /// Probability that exploration draws among zero-cost moves.
    pub zero_cost_exploration: f64,
    /// Counterfactual updates after every real move.
    pub counterfactual: bool,
}

impl Hyper<'_, '_> {
    /// The core configuration for `seed`, checked.
    pub fn config(&self, seed: u64) -> PyResult<TrainConfig> {
        let cfg = TrainConfig {
            episodes: bounded(self.episodes, "episodes", 1, u64::MAX as i128)? as u64,
            horizon: bounded(self.horizon, "horizon", 1, u32::MAX as i128)? as u32,
            exploration: exploration(self.exploration)?,
            learning_rate: learning_rate(self.learning_rate)?,
            random_start: self.random_start,
            zero_cost_exploration: self.zero_cost_exploration,
            seed,
            counterfactual: self.counterfactual,
        };
        cfg.validate().map_err(TrainError::new_err)?;
        Ok(cfg)
    }
}

/// The dict form of a configuration.
pub fn config_dict<'py>(py: Python<'py>, c: &TrainConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("episodes", c.episodes)?;
    d.set_item("horizon", c.horizon)?;
    d.set_item("seed", c.seed)?;
    d.set_item("exploration", exploration_dict(py, &c.exploration)?)?;
    d.set_item("learning_rate", learning_rate_dict(py, &c.learning_rate)?)?;
    d.set_item("random_start", c.random_start)?;
    d.set_item("zero_cost_exploration", c.zero_cost_exploration)?;
    d.set_item("counterfactual", c.counterfactual)?;
    Ok(d)
}

/// Check a schedule dict and return it in canonical form; `which` is "exploration" or
/// "learning_rate". Raises `TrainError` naming the bad key.
#[pyfunction]
pub fn normalize_schedule<'py>(
    py: Python<'py>,
    which: &str,
    spec: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    match which {
        "exploration" => exploration_dict(py, &exploration(Some(spec))?),
        "learning_rate" => learning_rate_dict(py, &learning_rate(Some(spec))?),
        _ => Err(pyo3::exceptions::PyValueError::new_err(format!(
            "which must be 'exploration' or 'learning_rate', not '{which}'"
        ))),
    }
}
