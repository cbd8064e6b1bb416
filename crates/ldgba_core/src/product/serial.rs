//! The one serialization of a product: the MDP, the automaton, the hard task and the product
//! parameters. Policy files, checkpoints, resume checks, the Gym envs and pickling use it, and
//! two products are the same exactly when these descriptions are equal.

use super::{HardSpec, Product, ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
use crate::automaton::{automaton_from_json, automaton_to_json};
use crate::mdp::Mdp;
use serde_json::{json, Value};

/// Name of a product mode in files (its serde name).
pub fn mode_name(m: ProductMode) -> &'static str {
    super::config::variant_name(&m)
}

/// Product mode from its name.
pub fn parse_mode(s: &str) -> Option<ProductMode> {
    serde_json::from_value(Value::from(s)).ok()
}

/// Name of a reward mode in files and on the command line (its serde name).
pub fn reward_name(m: RewardMode) -> &'static str {
    super::config::variant_name(&m)
}

/// Reward mode from its name.
pub fn parse_reward(s: &str) -> Option<RewardMode> {
    serde_json::from_value(Value::from(s)).ok()
}

impl Product {
    /// The product's description as JSON (the `product` object of policy files).
    pub fn to_json_value(&self) -> Value {
        let r = &self.reward;
        let mut v = json!({
            "mode": mode_name(self.mode),
            "reward": {"mode": reward_name(r.mode), "beta": r.beta, "gamma": r.gamma,
                       "gamma_b": r.gamma_b, "r_acc": r.r_acc,
                       "sat_gamma": r.sat_gamma, "sat_gamma_b": r.sat_gamma_b},
            "mdp": serde_json::from_str::<Value>(&self.mdp.to_json()).unwrap_or(Value::Null),
            "automaton": automaton_to_json(&self.automaton),
        });
        if self.max_pairs != DEFAULT_MAX_PAIRS {
            v["max_pairs"] = Value::from(self.max_pairs);
        }
        if let Some((monitor, penalty)) = &self.hard {
            v["hard"] = json!({"monitor": automaton_to_json(monitor), "penalty": penalty});
        }
        v
    }

    /// The description as compact JSON text (what pickling stores).
    pub fn to_json(&self) -> String {
        self.to_json_value().to_string()
    }

    /// Rebuild a product from [`Product::to_json_value`] output.
    pub fn from_json_value(v: &Value) -> Result<Product, String> {
        let mode = v["mode"]
            .as_str()
            .and_then(parse_mode)
            .ok_or("missing or unknown product mode")?;
        let r = &v["reward"];
        let num = |k: &str| r[k].as_f64().ok_or(format!("missing reward parameter {k}"));
        let d = RewardConfig::default();
        let reward = RewardConfig {
            mode: r["mode"]
                .as_str()
                .and_then(parse_reward)
                .ok_or("missing or unknown reward mode")?,
            beta: num("beta")?,
            gamma: num("gamma")?,
            gamma_b: num("gamma_b")?,
            r_acc: num("r_acc")?,
            // Files from before the lexicographic reward have no satisfaction discounts.
            sat_gamma: r["sat_gamma"].as_f64().unwrap_or(d.sat_gamma),
            sat_gamma_b: r["sat_gamma_b"].as_f64().unwrap_or(d.sat_gamma_b),
        };
        let mdp = Mdp::from_json(&v["mdp"].to_string()).map_err(|e| format!("MDP: {e}"))?;
        let aut = automaton_from_json(&v["automaton"]).map_err(|e| format!("automaton: {e}"))?;
        let hard = match v.get("hard") {
            None | Some(Value::Null) => None,
            Some(h) => Some(HardSpec {
                monitor: automaton_from_json(&h["monitor"])
                    .map_err(|e| format!("hard task: {e}"))?,
                penalty: Some(h["penalty"].as_f64().ok_or("missing hard-task penalty")?),
            }),
        };
        let max_pairs = match v.get("max_pairs") {
            None | Some(Value::Null) => DEFAULT_MAX_PAIRS,
            Some(m) => m.as_u64().ok_or("max_pairs must be a positive integer")?,
        };
        Product::with_hard(&mdp, &aut, hard.as_ref(), mode, reward, max_pairs)
            .map_err(|e| e.to_string())
    }

    /// Rebuild a product from [`Product::to_json`] text.
    pub fn from_json(text: &str) -> Result<Product, String> {
        let v: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
        Product::from_json_value(&v)
    }

    /// Whether `other` has the same MDP, automaton, mode and hard task, whatever its reward
    /// parameters (a policy of one then acts on the other).
    pub fn same_task(&self, other: &Product) -> bool {
        let strip = |p: &Product| {
            let mut v = p.to_json_value();
            if let Some(m) = v.as_object_mut() {
                m.remove("reward");
                m.remove("max_pairs");
            }
            if let Some(h) = v.get_mut("hard").and_then(|h| h.as_object_mut()) {
                h.remove("penalty");
            }
            v
        };
        std::ptr::eq(self, other) || strip(self) == strip(other)
    }

    /// Whether `other` was built from the same MDP, automaton, hard task and parameters
    /// (the test behind checkpoint resumes, policy-product checks and `==` in Python).
    pub fn same_as(&self, other: &Product) -> bool {
        std::ptr::eq(self, other) || self.to_json_value() == other.to_json_value()
    }
}
