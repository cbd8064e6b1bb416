//! Versioned policy files: the MDP, the automaton, the product parameters and one action per
//! product state, as JSON written atomically.

use super::policy::Policy;
use crate::automaton::{automaton_from_json, automaton_to_json};
use crate::io::atomic_write;
use crate::mdp::Mdp;
use crate::product::{HardSpec, Product, ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;

/// Name written in every policy file.
pub const POLICY_FORMAT: &str = "ldgba-rl-policy";
/// Current policy file version (2 added the hard task; version 1 files are still read).
pub const POLICY_VERSION: u64 = 2;

/// Why a policy file cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum PolicyFileError {
    /// The file system refused.
    #[error("cannot access policy file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The content is not a policy file of a version we read.
    #[error("{path} is not a valid policy file: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// Name of a product mode in files.
pub fn mode_name(m: ProductMode) -> &'static str {
    match m {
        ProductMode::Relaxed => "relaxed",
        ProductMode::Standard => "standard",
        ProductMode::PlainLdgba => "plain",
        ProductMode::Rabin => "rabin",
    }
}

/// Product mode from its file name.
pub fn parse_mode(s: &str) -> Option<ProductMode> {
    match s {
        "relaxed" => Some(ProductMode::Relaxed),
        "standard" => Some(ProductMode::Standard),
        "plain" => Some(ProductMode::PlainLdgba),
        "rabin" => Some(ProductMode::Rabin),
        _ => None,
    }
}

/// Name of a reward mode in files and on the command line.
pub fn reward_name(m: RewardMode) -> &'static str {
    match m {
        RewardMode::MultiDiscount => "multi-discount",
        RewardMode::Paper => "paper",
    }
}

/// Reward mode from its name.
pub fn parse_reward(s: &str) -> Option<RewardMode> {
    match s {
        "multi-discount" => Some(RewardMode::MultiDiscount),
        "paper" => Some(RewardMode::Paper),
        _ => None,
    }
}

/// The product description shared by policy files and checkpoints.
pub fn product_json(p: &Product) -> Value {
    let r = &p.reward;
    let mut v = json!({
        "mode": mode_name(p.mode),
        "reward": {"mode": reward_name(r.mode), "beta": r.beta, "gamma": r.gamma,
                   "gamma_b": r.gamma_b, "r_acc": r.r_acc},
        "mdp": serde_json::from_str::<Value>(&p.mdp.to_json()).unwrap_or(Value::Null),
        "automaton": automaton_to_json(&p.automaton),
    });
    if let Some((monitor, penalty)) = &p.hard {
        v["hard"] = json!({"monitor": automaton_to_json(monitor), "penalty": penalty});
    }
    v
}

/// Rebuild a product from [`product_json`] output.
pub fn product_from_json(v: &Value) -> Result<Product, String> {
    let mode = v["mode"]
        .as_str()
        .and_then(parse_mode)
        .ok_or("missing or unknown product mode")?;
    let r = &v["reward"];
    let num = |k: &str| r[k].as_f64().ok_or(format!("missing reward parameter {k}"));
    let reward = RewardConfig {
        mode: r["mode"]
            .as_str()
            .and_then(parse_reward)
            .ok_or("missing or unknown reward mode")?,
        beta: num("beta")?,
        gamma: num("gamma")?,
        gamma_b: num("gamma_b")?,
        r_acc: num("r_acc")?,
    };
    let mdp = Mdp::from_json(&v["mdp"].to_string()).map_err(|e| format!("MDP: {e}"))?;
    let aut = automaton_from_json(&v["automaton"]).map_err(|e| format!("automaton: {e}"))?;
    let hard = match v.get("hard") {
        None | Some(Value::Null) => None,
        Some(h) => Some(HardSpec {
            monitor: automaton_from_json(&h["monitor"]).map_err(|e| format!("hard task: {e}"))?,
            penalty: Some(h["penalty"].as_f64().ok_or("missing hard-task penalty")?),
        }),
    };
    Product::with_hard(&mdp, &aut, hard.as_ref(), mode, reward, DEFAULT_MAX_PAIRS)
        .map_err(|e| e.to_string())
}

/// Check the `format`/`version` header of a project file (versions 1 to `version`).
pub fn check_header(v: &Value, format: &str, version: u64) -> Result<(), String> {
    if v["format"].as_str() != Some(format) {
        return Err(format!("expected format '{format}', found {}", v["format"]));
    }
    match v["version"].as_u64() {
        Some(found) if (1..=version).contains(&found) => Ok(()),
        Some(found) => Err(format!(
            "file version {found} is not supported (this build reads versions 1 to {version})"
        )),
        None => Err("missing version".into()),
    }
}

impl Policy {
    /// The policy file's content: the product description and one action per product state.
    pub fn to_json(&self) -> String {
        json!({
            "format": POLICY_FORMAT,
            "version": POLICY_VERSION,
            "product": product_json(&self.product),
            "actions": self.actions,
        })
        .to_string()
    }

    /// Read a policy from [`Policy::to_json`] text; `origin` names the source in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<Policy, PolicyFileError> {
        let fail = |message: String| PolicyFileError::Format {
            path: origin.to_string(),
            message,
        };
        let v: Value = serde_json::from_str(text).map_err(|e| fail(e.to_string()))?;
        check_header(&v, POLICY_FORMAT, POLICY_VERSION).map_err(fail)?;
        let product = product_from_json(&v["product"]).map_err(fail)?;
        let actions: Vec<u32> = v["actions"]
            .as_array()
            .ok_or_else(|| fail("missing actions".into()))?
            .iter()
            .map(|a| a.as_u64().and_then(|a| u32::try_from(a).ok()))
            .collect::<Option<_>>()
            .ok_or_else(|| fail("actions must be non-negative integers".into()))?;
        if actions.len() != product.num_states() as usize {
            return Err(fail(format!(
                "{} actions for a product of {} states",
                actions.len(),
                product.num_states()
            )));
        }
        for (x, &u) in actions.iter().enumerate() {
            let (_, len) = product.row(x as u32);
            if len > 0 && u as usize >= len {
                return Err(fail(format!("action {u} of state {x} is out of range")));
            }
        }
        Ok(Policy {
            product: Arc::new(product),
            actions,
        })
    }

    /// Write the policy atomically to `path`.
    pub fn save(&self, path: &Path) -> Result<(), PolicyFileError> {
        atomic_write(path, self.to_json().as_bytes()).map_err(|source| PolicyFileError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Read a policy written by [`Policy::save`].
    pub fn load(path: &Path) -> Result<Policy, PolicyFileError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| PolicyFileError::Io {
            path: shown.clone(),
            source,
        })?;
        Policy::from_json(&text, &shown)
    }
}
