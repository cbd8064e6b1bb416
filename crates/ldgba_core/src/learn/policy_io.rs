//! Versioned policy files: the MDP, the automaton, the product parameters and one action per
//! product state, as JSON written atomically.

use super::policy::Policy;
use crate::io::atomic_write;
use crate::product::Product;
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
            "product": self.product.to_json_value(),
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
        let product = Product::from_json_value(&v["product"]).map_err(fail)?;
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
