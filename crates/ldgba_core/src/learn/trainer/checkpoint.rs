//! Checkpoints: the whole state of a training run, so that a resumed run continues exactly
//! where the saved one stopped (bit-identical Q-table, same random stream).
//!
//! File layout: one line of JSON (format, version, product, configuration, counters, random
//! state, array lengths), then the arrays in little-endian binary (Q, visits, cached maxima,
//! per-episode statistics), then an FNV-1a hash of those bytes. Written atomically.

use super::{EpisodeStats, TrainConfig, Trainer, ALPHA_TABLE};
use crate::io::atomic_write;
use crate::learn::policy_io::check_header;
use crate::product::Product;
use rand_pcg::Pcg64Mcg;
use serde_json::{json, Value};
use std::path::Path;
use std::sync::Arc;

/// Format name of checkpoint files.
pub const CHECKPOINT_FORMAT: &str = "ldgba-rl-checkpoint";
/// Current checkpoint version.
pub const CHECKPOINT_VERSION: u64 = 2;

/// Why a checkpoint cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file system refused.
    #[error("cannot access checkpoint {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The content is not a checkpoint of a version we read, or it is damaged.
    #[error("{path} is not a valid checkpoint: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Little-endian reader over the binary part.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.bytes.len() < n {
            return Err("file is truncated".into());
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }

    fn f64s(&mut self, n: usize) -> Result<Vec<f64>, String> {
        let raw = self.take(n.checked_mul(8).ok_or("absurd array length")?)?;
        Ok(raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect())
    }

    fn u32s(&mut self, n: usize) -> Result<Vec<u32>, String> {
        let raw = self.take(n.checked_mul(4).ok_or("absurd array length")?)?;
        Ok(raw
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
            .collect())
    }
}

impl Trainer {
    /// The run's complete state as checkpoint bytes.
    pub fn to_checkpoint(&self) -> Vec<u8> {
        let header = json!({
            "format": CHECKPOINT_FORMAT,
            "version": CHECKPOINT_VERSION,
            "product": self.product.to_json_value(),
            "config": serde_json::to_value(&self.cfg).unwrap_or(Value::Null),
            // As text: its 128-bit state does not fit a JSON value's numbers.
            "rng": serde_json::to_string(&self.rng).unwrap_or_default(),
            "episode": self.episode,
            "steps": self.steps,
            "updates": self.updates,
            "pairs": self.q.len(),
            "states": self.vmax.len(),
            "episodes_recorded": self.stats.ret.len(),
        });
        let mut body = Vec::with_capacity(self.q.len() * 12 + self.vmax.len() * 12);
        body.extend(self.q.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(self.visits.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(self.vmax.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(self.amax.iter().flat_map(|v| v.to_le_bytes()));
        let s = &self.stats;
        body.extend(s.ret.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(s.accepting.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(s.violation.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(s.rounds.iter().flat_map(|v| v.to_le_bytes()));
        // The lexicographic reward's tables last; the product's reward says they are there.
        body.extend(self.q_sat.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(self.vsat.iter().flat_map(|v| v.to_le_bytes()));
        body.extend(self.asat.iter().flat_map(|v| v.to_le_bytes()));
        let mut out = header.to_string().into_bytes();
        out.push(b'\n');
        let hash = fnv1a(&body);
        out.extend(body);
        out.extend(hash.to_le_bytes());
        out
    }

    /// Rebuild a run from [`Trainer::to_checkpoint`] bytes; `origin` names them in errors.
    pub fn from_checkpoint(bytes: &[u8], origin: &str) -> Result<Trainer, CheckpointError> {
        let fail = |message: String| CheckpointError::Format {
            path: origin.to_string(),
            message,
        };
        let nl = bytes
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| fail("no header line".into()))?;
        let (head, rest) = bytes.split_at(nl);
        let v: Value = serde_json::from_slice(head).map_err(|e| fail(format!("header: {e}")))?;
        check_header(&v, CHECKPOINT_FORMAT, CHECKPOINT_VERSION).map_err(fail)?;
        let rest = &rest[1..];
        if rest.len() < 8 {
            return Err(fail("file is truncated".into()));
        }
        let (body, hash) = rest.split_at(rest.len() - 8);
        if fnv1a(body).to_le_bytes() != hash {
            return Err(fail(
                "checksum mismatch: the file is damaged or truncated".into(),
            ));
        }
        let product = Arc::new(Product::from_json_value(&v["product"]).map_err(fail)?);
        let cfg: TrainConfig = serde_json::from_value(v["config"].clone())
            .map_err(|e| fail(format!("configuration: {e}")))?;
        cfg.validate().map_err(fail)?;
        let rng: Pcg64Mcg = serde_json::from_str(v["rng"].as_str().unwrap_or(""))
            .map_err(|e| fail(format!("random state: {e}")))?;
        let count = |k: &str| -> Result<usize, CheckpointError> {
            v[k].as_u64()
                .and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| fail(format!("missing {k}")))
        };
        let (pairs, states, recorded) = (
            count("pairs")?,
            count("states")?,
            count("episodes_recorded")?,
        );
        if pairs != product.num_pairs() || states != product.num_states() as usize {
            return Err(fail("array sizes do not match the product".into()));
        }
        let mut r = Reader { bytes: body };
        let q = r.f64s(pairs).map_err(fail)?;
        let visits = r.u32s(pairs).map_err(fail)?;
        let vmax = r.f64s(states).map_err(fail)?;
        let amax = r.u32s(states).map_err(fail)?;
        let stats = EpisodeStats {
            ret: r.f64s(recorded).map_err(fail)?,
            accepting: r.u32s(recorded).map_err(fail)?,
            violation: r.f64s(recorded).map_err(fail)?,
            rounds: r.u32s(recorded).map_err(fail)?,
        };
        let lex = product.reward.mode == crate::product::RewardMode::Lexicographic;
        let (q_sat, vsat, asat) = if lex {
            (
                r.f64s(pairs).map_err(fail)?,
                r.f64s(states).map_err(fail)?,
                r.u32s(states).map_err(fail)?,
            )
        } else {
            (Vec::new(), Vec::new(), Vec::new())
        };
        if !r.bytes.is_empty() {
            return Err(fail("trailing bytes after the arrays".into()));
        }
        let alpha = (0..ALPHA_TABLE)
            .map(|i| cfg.learning_rate.at((i as u32).max(1)))
            .collect();
        let steps = v["steps"]
            .as_u64()
            .ok_or_else(|| fail("missing steps".into()))?;
        let scope = super::Scope::for_product(&product, cfg.counterfactual, cfg.counterfactual_cap);
        Ok(Trainer {
            scope,
            product,
            cfg,
            q,
            visits,
            vmax,
            amax,
            q_sat,
            vsat,
            asat,
            alpha,
            rng,
            episode: v["episode"]
                .as_u64()
                .ok_or_else(|| fail("missing episode".into()))?,
            steps,
            // Files written before counterfactual updates existed had one update per step.
            updates: v["updates"].as_u64().unwrap_or(steps),
            stats,
        })
    }

    /// Write a checkpoint file atomically (the previous file stays intact until the rename).
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), CheckpointError> {
        atomic_write(path, &self.to_checkpoint()).map_err(|source| CheckpointError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Read a checkpoint file written by [`Trainer::save_checkpoint`].
    pub fn load_checkpoint(path: &Path) -> Result<Trainer, CheckpointError> {
        let shown = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            path: shown.clone(),
            source,
        })?;
        Trainer::from_checkpoint(&bytes, &shown)
    }
}
