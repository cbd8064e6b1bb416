//! Learning-rate and exploration schedules (docs/learning.md). Both are written and read as
//! tables `{"kind": ..., params}`, the form scenario files, Python and checkpoints share.

use serde_json::{Map, Value};

/// A schedule for the exploration rate ε, as a function of the episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Exploration {
    /// ε_k = 1/k for episode k ≥ 1 (the paper's).
    Inverse,
    /// A constant ε.
    Constant(f64),
    /// Linear from `start` to `end` over the first `fraction` of the episodes, then `end`.
    Linear {
        /// Value at the first episode.
        start: f64,
        /// Value after the decay.
        end: f64,
        /// Fraction of the episodes over which ε decays.
        fraction: f64,
    },
    /// `max(end, start · rate^k)`.
    Exponential {
        /// Value at the first episode.
        start: f64,
        /// Floor.
        end: f64,
        /// Per-episode factor.
        rate: f64,
    },
}

impl Exploration {
    /// ε at episode `k` (0-based) of `total`.
    pub fn at(&self, k: u64, total: u64) -> f64 {
        match *self {
            Exploration::Inverse => 1.0 / (k + 1) as f64,
            Exploration::Constant(c) => c,
            Exploration::Linear {
                start,
                end,
                fraction,
            } => {
                let horizon = (fraction * total as f64).max(1.0);
                let f = (k as f64 / horizon).min(1.0);
                start + (end - start) * f
            }
            Exploration::Exponential { start, end, rate } => (start * rate.powf(k as f64)).max(end),
        }
    }

    /// Check the parameters (the rules of [`Exploration::from_value`]).
    pub fn validate(&self) -> Result<(), String> {
        Exploration::from_value(&self.to_value()).map(|_| ())
    }

    /// The schedule as a table `{"kind": ..., params}`.
    pub fn to_value(&self) -> Value {
        match *self {
            Exploration::Inverse => table("inverse", &[]),
            Exploration::Constant(value) => table("constant", &[("value", value)]),
            Exploration::Linear {
                start,
                end,
                fraction,
            } => table(
                "linear",
                &[("start", start), ("end", end), ("fraction", fraction)],
            ),
            Exploration::Exponential { start, end, rate } => table(
                "exponential",
                &[("start", start), ("end", end), ("rate", rate)],
            ),
        }
    }

    /// Read a schedule table; messages name the key at fault.
    pub fn from_value(v: &Value) -> Result<Exploration, String> {
        let s = Spec::new(
            v,
            "exploration",
            "{'kind': 'linear', 'start': 1.0, 'end': 0.05, 'fraction': 0.5}",
        )?;
        match s.kind.as_str() {
            "inverse" => s.only(&[]).map(|_| Exploration::Inverse),
            "constant" => {
                s.only(&["value"])?;
                Ok(Exploration::Constant(s.number("value", UNIT)?))
            }
            "linear" => {
                s.only(&["start", "end", "fraction"])?;
                Ok(Exploration::Linear {
                    start: s.number("start", UNIT)?,
                    end: s.number("end", UNIT)?,
                    fraction: s.number("fraction", OPEN_UNIT)?,
                })
            }
            "exponential" => {
                s.only(&["start", "end", "rate"])?;
                Ok(Exploration::Exponential {
                    start: s.number("start", UNIT)?,
                    end: s.number("end", UNIT)?,
                    rate: s.number("rate", OPEN_UNIT)?,
                })
            }
            _ => Err(s.unknown(EXPLORATION_KINDS)),
        }
    }
}

/// A schedule for the learning rate α, as a function of the visit count N(x, u) ≥ 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LearningRate {
    /// α = 1/N (the paper's).
    Inverse,
    /// α = N^-ω, with ω in (0.5, 1] for convergence.
    Polynomial(f64),
    /// A constant α.
    Constant(f64),
}

/// Visit count from which α = n^-½ is taken as 1/√n: the trainer's α table ends there.
pub(crate) const SQRT_FROM: u32 = 1 << 16;

impl LearningRate {
    /// α after `n` visits.
    #[inline]
    pub fn at(&self, n: u32) -> f64 {
        match *self {
            LearningRate::Inverse => 1.0 / n as f64,
            // The default ω past the trainer's table: `powf` took a third of a training
            // step there, a square root costs a fraction of it and is within an ulp of it
            // (docs/performance.md); below, `powf` keeps the runs recorded before it.
            LearningRate::Polynomial(w) if w == 0.5 && n >= SQRT_FROM => 1.0 / (n as f64).sqrt(),
            LearningRate::Polynomial(w) => (n as f64).powf(-w),
            LearningRate::Constant(c) => c,
        }
    }

    /// Check the parameters (the rules of [`LearningRate::from_value`]).
    pub fn validate(&self) -> Result<(), String> {
        LearningRate::from_value(&self.to_value()).map(|_| ())
    }

    /// The schedule as a table `{"kind": ..., params}`.
    pub fn to_value(&self) -> Value {
        match *self {
            LearningRate::Inverse => table("inverse", &[]),
            LearningRate::Polynomial(omega) => table("polynomial", &[("omega", omega)]),
            LearningRate::Constant(value) => table("constant", &[("value", value)]),
        }
    }

    /// Read a schedule table; messages name the key at fault.
    pub fn from_value(v: &Value) -> Result<LearningRate, String> {
        let s = Spec::new(v, "learning_rate", "{'kind': 'polynomial', 'omega': 0.5}")?;
        match s.kind.as_str() {
            "inverse" => s.only(&[]).map(|_| LearningRate::Inverse),
            "polynomial" => {
                s.only(&["omega"])?;
                Ok(LearningRate::Polynomial(s.number("omega", OPEN_UNIT)?))
            }
            "constant" => {
                s.only(&["value"])?;
                Ok(LearningRate::Constant(s.number("value", OPEN_UNIT)?))
            }
            _ => Err(s.unknown(LEARNING_RATE_KINDS)),
        }
    }
}

/// The exploration kinds and their keys, for messages and the docs.
pub const EXPLORATION_KINDS: &str = "'inverse', 'constant' (value), 'linear' (start, end, \
     fraction), 'exponential' (start, end, rate)";

/// The learning-rate kinds and their keys, for messages and the docs.
pub const LEARNING_RATE_KINDS: &str = "'inverse', 'polynomial' (omega), 'constant' (value)";

/// A schedule parameter's rule: its range in words and the test.
type Rule = (&'static str, fn(f64) -> bool);
const UNIT: Rule = ("[0, 1]", |x| (0.0..=1.0).contains(&x));
const OPEN_UNIT: Rule = ("(0, 1]", |x| x > 0.0 && x <= 1.0);

fn table(kind: &str, params: &[(&str, f64)]) -> Value {
    let mut m = Map::new();
    m.insert("kind".into(), Value::from(kind));
    for &(k, v) in params {
        m.insert(k.into(), Value::from(v));
    }
    Value::Object(m)
}

/// A schedule table split into its kind and parameters; a bare string is a kind alone.
struct Spec<'a> {
    what: &'static str,
    kind: String,
    map: Option<&'a Map<String, Value>>,
}

impl<'a> Spec<'a> {
    fn new(v: &'a Value, what: &'static str, example: &str) -> Result<Spec<'a>, String> {
        let map = match v {
            Value::String(kind) => {
                return Ok(Spec {
                    what,
                    kind: kind.clone(),
                    map: None,
                })
            }
            Value::Object(m) => m,
            other => {
                return Err(format!(
                    "{what} must be a dict such as {example}, not {}",
                    type_name(other)
                ))
            }
        };
        let kind = map
            .get("kind")
            .ok_or_else(|| format!("{what}: missing key 'kind'"))?
            .as_str()
            .ok_or_else(|| format!("{what}: 'kind' must be a str"))?
            .to_owned();
        Ok(Spec {
            what,
            kind,
            map: Some(map),
        })
    }

    /// Error on keys other than `kind` and `allowed`.
    fn only(&self, allowed: &[&str]) -> Result<(), String> {
        let Some(map) = self.map else {
            return Ok(());
        };
        match map
            .keys()
            .find(|k| *k != "kind" && !allowed.contains(&k.as_str()))
        {
            Some(key) => {
                let keys: Vec<String> = std::iter::once("kind")
                    .chain(allowed.iter().copied())
                    .map(|k| format!("'{k}'"))
                    .collect();
                Err(format!(
                    "{} '{}': unknown key '{key}'; the keys are {}",
                    self.what,
                    self.kind,
                    keys.join(", ")
                ))
            }
            None => Ok(()),
        }
    }

    /// A number parameter that must satisfy `rule`.
    fn number(&self, key: &str, (range, ok): Rule) -> Result<f64, String> {
        let fail = |msg: String| format!("{} '{}': {msg}", self.what, self.kind);
        let value = self
            .map
            .and_then(|m| m.get(key))
            .ok_or_else(|| fail(format!("missing key '{key}'")))?;
        let x = value
            .as_f64()
            .filter(|_| !value.is_boolean())
            .ok_or_else(|| fail(format!("'{key}' must be a number, got {value}")))?;
        if ok(x) {
            Ok(x)
        } else {
            Err(fail(format!("'{key}' must be in {range}, got {x}")))
        }
    }

    fn unknown(&self, kinds: &str) -> String {
        format!(
            "{}: unknown kind '{}'; the kinds are {kinds}",
            self.what, self.kind
        )
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "None",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(_) => "str",
        Value::Array(_) => "list",
        Value::Object(_) => "dict",
    }
}

/// Checkpoints of version 1 wrote schedules in serde's external tagging
/// (`{"Linear": {...}}`, `{"Polynomial": 0.5}`, `"Inverse"`): read as tables.
fn legacy(v: &Value) -> Option<Value> {
    let (tag, inner) = match v {
        Value::String(s) if s.starts_with(char::is_uppercase) => (s.as_str(), None),
        Value::Object(m) if m.len() == 1 => {
            let (k, inner) = m.iter().next()?;
            if !k.starts_with(char::is_uppercase) {
                return None;
            }
            (k.as_str(), Some(inner))
        }
        _ => return None,
    };
    let kind = tag.to_lowercase();
    match inner {
        None => Some(Value::from(kind)),
        Some(Value::Object(params)) => {
            let mut m = params.clone();
            m.insert("kind".into(), Value::from(kind));
            Some(Value::Object(m))
        }
        Some(x) => {
            let key = if kind == "polynomial" {
                "omega"
            } else {
                "value"
            };
            Some(table(&kind, &[(key, x.as_f64()?)]))
        }
    }
}

macro_rules! table_serde {
    ($t:ty) => {
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                self.to_value().serialize(s)
            }
        }

        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let v = Value::deserialize(d)?;
                let v = legacy(&v).unwrap_or(v);
                <$t>::from_value(&v).map_err(serde::de::Error::custom)
            }
        }
    };
}

table_serde!(Exploration);
table_serde!(LearningRate);

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn tables_round_trip_and_legacy_forms_read() {
        let e = Exploration::Linear {
            start: 1.0,
            end: 0.05,
            fraction: 0.5,
        };
        let v = serde_json::to_value(e).unwrap();
        assert_eq!(v["kind"], "linear");
        assert_eq!(serde_json::from_value::<Exploration>(v).unwrap(), e);
        let old = json!({"Linear": {"start": 1.0, "end": 0.05, "fraction": 0.5}});
        assert_eq!(serde_json::from_value::<Exploration>(old).unwrap(), e);
        let old = json!({"Polynomial": 0.5});
        assert_eq!(
            serde_json::from_value::<LearningRate>(old).unwrap(),
            LearningRate::Polynomial(0.5)
        );
        assert_eq!(
            serde_json::from_value::<LearningRate>(json!("Inverse")).unwrap(),
            LearningRate::Inverse
        );
    }

    #[test]
    fn messages_name_the_key() {
        let e = Exploration::from_value(
            &json!({"kind": "linear", "start": 2, "end": 0, "fraction": 1}),
        );
        assert!(e.unwrap_err().contains("'start' must be in [0, 1], got 2"));
        let e = LearningRate::from_value(&json!({"kind": "adam"}));
        assert!(e.unwrap_err().contains("unknown kind 'adam'"));
        assert!(Exploration::from_value(&json!([1]))
            .unwrap_err()
            .contains("must be a dict"));
    }
}
