//! Parameters between Python and the core's one table ([`ldgba_core::config`]): keyword
//! arguments and scenario tables become JSON, the core reads and checks them, and every
//! message names the key at fault (the exception's `key` attribute).

use ldgba_core::config::{ConfigError, Group, Params, Range, SPECS};
use ldgba_core::learn::{Exploration, LearningRate};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Value};

use crate::errors::TrainError;

/// A Python value as JSON: None, bool, int, float, str, and lists and dicts of them.
pub fn to_json(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        Ok(Value::Null)
    } else if let Ok(b) = obj.cast::<PyBool>() {
        Ok(Value::Bool(b.is_true()))
    } else if obj.cast::<PyInt>().is_ok() {
        if let Ok(u) = obj.extract::<u64>() {
            Ok(Value::from(u))
        } else if let Ok(i) = obj.extract::<i64>() {
            Ok(Value::from(i))
        } else {
            Ok(Value::from(obj.extract::<f64>().unwrap_or(f64::INFINITY)))
        }
    } else if let Ok(f) = obj.cast::<PyFloat>() {
        // NaN and infinities have no JSON form: a string keeps them out of every range.
        let x = f.value();
        Ok(serde_json::Number::from_f64(x)
            .map_or_else(|| Value::from(x.to_string()), Value::Number))
    } else if let Ok(s) = obj.cast::<PyString>() {
        Ok(Value::from(s.to_str()?))
    } else if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("parameter keys must be str, not {k}"))
            })?;
            m.insert(key, to_json(&v)?);
        }
        Ok(Value::Object(m))
    } else if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let items: PyResult<Vec<Value>> = obj.try_iter()?.map(|x| to_json(&x?)).collect();
        Ok(Value::Array(items?))
    } else {
        Ok(Value::from(format!("<{}>", obj.get_type().name()?)))
    }
}

/// JSON as the Python value it stands for.
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items: PyResult<Vec<Bound<'py, PyAny>>> = a.iter().map(|x| to_py(py, x)).collect();
            PyList::new(py, items?)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// `TrainError` with the key at fault as `key`.
pub fn config_error(e: ConfigError) -> PyErr {
    let err = TrainError::new_err(e.message);
    Python::attach(|py| {
        let _ = err.value(py).setattr("key", e.key);
    });
    err
}

fn parse_group(group: Option<&str>) -> PyResult<Option<Group>> {
    match group {
        None => Ok(None),
        Some("train") => Ok(Some(Group::Train)),
        Some("product") => Ok(Some(Group::Product)),
        Some(g) => Err(PyValueError::new_err(format!(
            "group must be 'train', 'product' or None, not '{g}'"
        ))),
    }
}

/// The parameters in `table` (missing ones at their defaults), limited to `group`.
pub fn params_from(table: Option<&Bound<'_, PyDict>>, group: Option<Group>) -> PyResult<Params> {
    let map = match table {
        Some(t) => match to_json(t.as_any())? {
            Value::Object(m) => m,
            _ => Map::new(),
        },
        None => Map::new(),
    };
    Params::from_map(&map, group).map_err(config_error)
}

/// Every parameter of `group` as a dict.
pub fn params_dict<'py>(
    py: Python<'py>,
    p: &Params,
    group: Option<Group>,
) -> PyResult<Bound<'py, PyDict>> {
    to_py(py, &Value::Object(p.to_map(group)))?
        .cast_into::<PyDict>()
        .map_err(Into::into)
}

/// The parameter table: per parameter its `name`, `group` ("train" or "product"),
/// `default`, `range` (in words), `doc`, and `choices` for named values.
#[pyfunction]
pub fn param_specs(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    SPECS
        .iter()
        .map(|s| {
            let d = PyDict::new(py);
            d.set_item("name", s.name)?;
            d.set_item(
                "group",
                if s.group == Group::Train {
                    "train"
                } else {
                    "product"
                },
            )?;
            let default = Params::default_of(s.name).unwrap_or(Value::Null);
            d.set_item("default", to_py(py, &default)?)?;
            d.set_item("range", s.range.describe())?;
            if let Range::OneOf(names) = s.range {
                d.set_item("choices", names.to_vec())?;
            }
            d.set_item("doc", s.doc)?;
            Ok(d)
        })
        .collect()
}

/// Check a table of parameters and return it complete: every parameter of `group` (all
/// with `None`), defaults filled in, schedules in canonical form. Raises `TrainError` whose
/// `key` names the parameter at fault.
#[pyfunction]
#[pyo3(signature = (table, group=None))]
pub fn check_params<'py>(
    py: Python<'py>,
    table: &Bound<'py, PyDict>,
    group: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let group = parse_group(group)?;
    let p = params_from(Some(table), group)?;
    params_dict(py, &p, group)
}

/// Check a schedule dict and return it in canonical form; `which` is "exploration" or
/// "learning_rate". Raises `TrainError` naming the bad key.
#[pyfunction]
pub fn normalize_schedule<'py>(
    py: Python<'py>,
    which: &str,
    spec: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let v = to_json(spec)?;
    let out = match which {
        "exploration" => Exploration::from_value(&v).map(|e| e.to_value()),
        "learning_rate" => LearningRate::from_value(&v).map(|a| a.to_value()),
        _ => {
            return Err(PyValueError::new_err(format!(
                "which must be 'exploration' or 'learning_rate', not '{which}'"
            )))
        }
    };
    to_py(py, &out.map_err(TrainError::new_err)?)
}
