//! Every training, reward and product parameter, defined once: its name, type, default,
//! allowed range and one-line doc (docs/learning.md shows the same table, checked by a test).
//!
//! The scenario reader, the Python keywords, the CLI's `--set KEY=VALUE`, sweeps and the
//! stubs all go through [`Params`]: a new parameter is one line in [`params!`] plus the code
//! that uses it.

mod range;

pub use range::Range;

use crate::learn::{Exploration, LearningRate, TrainConfig};
use crate::product::{ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
use serde_json::{Map, Value};

/// Which object a parameter configures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Group {
    /// The learner (`Trainer`, `train`).
    Train,
    /// The product and its reward (`Product`).
    Product,
}

/// A parameter's name, group, range and doc; the default is [`Params::default_of`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamSpec {
    /// The key in scenario files, Python keywords and `--set`.
    pub name: &'static str,
    /// What it configures.
    pub group: Group,
    /// The allowed values.
    pub range: Range,
    /// One line of documentation.
    pub doc: &'static str,
}

/// A parameter with a value outside its range, or an unknown key.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct ConfigError {
    /// The key at fault.
    pub key: String,
    /// What is wrong, naming the key.
    pub message: String,
}

macro_rules! params {
    ($( #[doc = $doc:literal] $group:ident $name:ident : $ty:ty = $default:expr, $range:expr; )*) => {
        /// Every parameter of a run; missing keys take their defaults.
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct Params {
            $( #[doc = $doc] pub $name: $ty, )*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { $( $name: $default, )* }
            }
        }

        /// The parameters, in the order of the docs table.
        pub const SPECS: &[ParamSpec] = &[
            $( ParamSpec { name: stringify!($name), group: Group::$group, range: $range,
                           doc: $doc.trim_ascii() }, )*
        ];

        impl Params {
            /// The value of parameter `name` as JSON, if it is one.
            pub fn get(&self, name: &str) -> Option<Value> {
                match name {
                    $( stringify!($name) => serde_json::to_value(&self.$name).ok(), )*
                    _ => None,
                }
            }

            /// Set parameter `name` from JSON, checking its range.
            pub fn set(&mut self, name: &str, v: &Value) -> Result<(), ConfigError> {
                let spec = spec(name)?;
                check(spec, v)?;
                let bad = |e: serde_json::Error| ConfigError {
                    key: name.to_owned(),
                    message: format!("{name}: {e}"),
                };
                match name {
                    $( stringify!($name) => self.$name = serde_json::from_value(v.clone()).map_err(bad)?, )*
                    _ => unreachable!("spec() knows every name"),
                }
                Ok(())
            }
        }
    };
}

params! {
    /// Number of training episodes.
    Train episodes: u64 = 10_000, Range::IntAtLeast(1);
    /// Episode length τ (steps per episode).
    Train horizon: u32 = 100, Range::IntAtLeast(1);
    /// Seed of the run's random stream.
    Train seed: u64 = 0, Range::IntAtLeast(0);
    /// Exploration schedule ε_k by episode.
    Train exploration: Exploration = Exploration::Linear { start: 1.0, end: 0.05, fraction: 0.5 },
        Range::Schedule(crate::learn::EXPLORATION_KINDS);
    /// Learning-rate schedule α(N) by visit count.
    Train learning_rate: LearningRate = LearningRate::Polynomial(0.5),
        Range::Schedule(crate::learn::LEARNING_RATE_KINDS);
    /// Start each episode in a uniformly random MDP state (the paper's choice).
    Train random_start: bool = true, Range::Bool;
    /// Probability that an exploratory action is drawn among the zero-cost actions only.
    Train zero_cost_exploration: f64 = 0.5, Range::Unit;
    /// Also update every other automaton state, frontier and edge after each real move.
    Train counterfactual: bool = true, Range::Bool;
    /// Most counterfactual updates per step: above, only the run's frontier; above that, none.
    Train counterfactual_cap: u64 = 64, Range::IntAtLeast(1);
    /// Initial value of every Q entry (above 0: optimistic, drives exploration to far states).
    Train q_init: f64 = 0.0, Range::Finite;
    /// Lexicographic reward: slack within which a learned satisfaction value counts as the best.
    Train sat_tolerance: f64 = 0.01, Range::Unit;
    /// Which product is learned on.
    Product mode: ProductMode = ProductMode::Relaxed, Range::OneOf(ProductMode::NAMES);
    /// Reward scheme.
    Product reward: RewardMode = RewardMode::Lexicographic, Range::OneOf(RewardMode::NAMES);
    /// Weight of the violation cost.
    Product beta: f64 = 1.0, Range::NonNegative;
    /// Discount of non-earning moves (of all moves with the paper's reward).
    Product gamma: f64 = 0.999, Range::OpenUnit;
    /// Discount of earning moves (multi-discount reward).
    Product gamma_b: f64 = 0.9, Range::OpenUnit;
    /// Accepting reward (paper's reward).
    Product r_acc: f64 = 10.0, Range::Finite;
    /// Discount of the real moves that complete no frontier round, in the satisfaction value.
    Product sat_gamma: f64 = 0.999, Range::UnitOpenLeft;
    /// Discount of the real moves that complete a frontier round, in the satisfaction value.
    Product sat_gamma_b: f64 = 0.99, Range::OpenUnit;
    /// Penalty of a hard-task violation; unset: large enough that no violation pays.
    Product hard_penalty: Option<f64> = None, Range::OptionalNonNegative;
    /// Cap on the product's state-action pairs (the Q-table's length).
    Product max_pairs: u64 = DEFAULT_MAX_PAIRS, Range::IntAtLeast(1);
}

/// The spec of parameter `name`, or an error listing the known ones.
pub fn spec(name: &str) -> Result<&'static ParamSpec, ConfigError> {
    SPECS.iter().find(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = SPECS.iter().map(|s| s.name).collect();
        ConfigError {
            key: name.to_owned(),
            message: format!("unknown key '{name}'; the keys are {}", known.join(", ")),
        }
    })
}

/// Check `v` against the range of `spec`; schedules are read to check their keys.
fn check(spec: &ParamSpec, v: &Value) -> Result<(), ConfigError> {
    let fail = |message: String| ConfigError {
        key: spec.name.to_owned(),
        message,
    };
    let read = match spec.name {
        "exploration" => Exploration::from_value(v).map(|_| ()),
        "learning_rate" => LearningRate::from_value(v).map(|_| ()),
        _ if spec.range.admits(v) => Ok(()),
        _ => Err(format!(
            "{} must be {}, got {}",
            spec.name,
            spec.range.describe(),
            range::shown(v)
        )),
    };
    read.map_err(fail)
}

impl Params {
    /// Read a table of parameters (missing keys take their defaults); `group` limits the
    /// keys to one object's.
    pub fn from_map(map: &Map<String, Value>, group: Option<Group>) -> Result<Params, ConfigError> {
        let mut p = Params::default();
        for (k, v) in map {
            let s = spec(k)?;
            if let Some(g) = group.filter(|&g| g != s.group) {
                return Err(ConfigError {
                    key: k.clone(),
                    message: format!(
                        "'{k}' is a {} parameter, not a {} one",
                        group_name(s.group),
                        group_name(g)
                    ),
                });
            }
            p.set(k, v)?;
        }
        Ok(p)
    }

    /// Every parameter of `group` (all with `None`) as a JSON table.
    pub fn to_map(&self, group: Option<Group>) -> Map<String, Value> {
        SPECS
            .iter()
            .filter(|s| group.is_none_or(|g| g == s.group))
            .filter_map(|s| Some((s.name.to_owned(), self.get(s.name)?)))
            .collect()
    }

    /// The default of parameter `name` as JSON.
    pub fn default_of(name: &str) -> Option<Value> {
        Params::default().get(name)
    }

    /// Check every parameter of `group` against its range.
    pub fn validate_group(&self, group: Group) -> Result<(), ConfigError> {
        for s in SPECS.iter().filter(|s| s.group == group) {
            let v = self.get(s.name).unwrap_or(Value::Null);
            check(s, &v)?;
        }
        Ok(())
    }

    /// The learner's configuration.
    pub fn train_config(&self) -> TrainConfig {
        TrainConfig {
            episodes: self.episodes,
            horizon: self.horizon,
            exploration: self.exploration,
            learning_rate: self.learning_rate,
            random_start: self.random_start,
            zero_cost_exploration: self.zero_cost_exploration,
            seed: self.seed,
            counterfactual: self.counterfactual,
            counterfactual_cap: self.counterfactual_cap,
            q_init: self.q_init,
            sat_tolerance: self.sat_tolerance,
        }
    }

    /// Take the learner's parameters from `c`.
    pub fn set_train_config(&mut self, c: &TrainConfig) {
        self.episodes = c.episodes;
        self.horizon = c.horizon;
        self.exploration = c.exploration;
        self.learning_rate = c.learning_rate;
        self.random_start = c.random_start;
        self.zero_cost_exploration = c.zero_cost_exploration;
        self.seed = c.seed;
        self.counterfactual = c.counterfactual;
        self.counterfactual_cap = c.counterfactual_cap;
        self.q_init = c.q_init;
        self.sat_tolerance = c.sat_tolerance;
    }

    /// The product's reward configuration.
    pub fn reward_config(&self) -> RewardConfig {
        RewardConfig {
            mode: self.reward,
            beta: self.beta,
            gamma: self.gamma,
            gamma_b: self.gamma_b,
            r_acc: self.r_acc,
            sat_gamma: self.sat_gamma,
            sat_gamma_b: self.sat_gamma_b,
        }
    }

    /// Take the reward parameters from `r`.
    pub fn set_reward_config(&mut self, r: &RewardConfig) {
        self.reward = r.mode;
        self.beta = r.beta;
        self.gamma = r.gamma;
        self.gamma_b = r.gamma_b;
        self.r_acc = r.r_acc;
        self.sat_gamma = r.sat_gamma;
        self.sat_gamma_b = r.sat_gamma_b;
    }
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Train => "training",
        Group::Product => "product",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn defaults_satisfy_their_ranges_and_round_trip() {
        let p = Params::default();
        p.validate_group(Group::Train).unwrap();
        p.validate_group(Group::Product).unwrap();
        let back = Params::from_map(&p.to_map(None), None).unwrap();
        assert_eq!(back, p);
        assert_eq!(p.train_config(), TrainConfig::default());
        assert_eq!(p.reward_config(), RewardConfig::default());
    }

    #[test]
    fn errors_name_the_key() {
        let bad = |k: &str, v: Value| {
            let m: Map<String, Value> = [(k.to_owned(), v)].into_iter().collect();
            Params::from_map(&m, None).unwrap_err()
        };
        let e = bad("beta", json!(-1.0));
        assert_eq!(e.key, "beta");
        assert_eq!(e.message, "beta must be a finite number >= 0, got -1.0");
        assert!(bad("episods", json!(3))
            .message
            .contains("unknown key 'episods'"));
        assert!(bad("mode", json!("fancy"))
            .message
            .contains("'relaxed', 'standard'"));
        let e = bad("exploration", json!({"kind": "lin"}));
        assert_eq!(e.key, "exploration");
        assert!(e.message.contains("unknown kind 'lin'"));
        let e = bad("learning_rate", json!({"kind": "polynomial", "omega": 0}));
        assert!(e.message.contains("'omega' must be in (0, 1]"));
        let m: Map<String, Value> = [("beta".to_owned(), json!(2.0))].into_iter().collect();
        let e = Params::from_map(&m, Some(Group::Train)).unwrap_err();
        assert!(e.message.contains("product parameter"));
    }
}
