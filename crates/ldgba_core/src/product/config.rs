//! Product and reward configuration (docs/learning.md). Defaults and ranges live in
//! [`crate::config`]; this file gives the reward its meaning.

/// Which product the engine steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum ProductMode {
    /// Relaxed product with the E-LDGBA frontier (the paper's method).
    #[default]
    #[serde(rename = "relaxed")]
    Relaxed,
    /// Standard product: only moves the real label enables; no such move ends in a sink.
    #[serde(rename = "standard")]
    Standard,
    /// Relaxed product without a frontier: any mark earns (the plain-LDGBA baseline).
    #[serde(rename = "plain")]
    PlainLdgba,
    /// Relaxed product of a deterministic Rabin automaton, no frontier (the DRA baseline):
    /// the reward of Sadigh et al. (CDC 2014), positive on the moves in some F_i, negative
    /// on those in some E_i.
    #[serde(rename = "rabin")]
    Rabin,
}

impl ProductMode {
    /// Every mode's name, in the order of the docs.
    pub const NAMES: &'static [&'static str] = &["relaxed", "standard", "plain", "rabin"];
}

impl RewardMode {
    /// Every reward's name, in the order of the docs.
    pub const NAMES: &'static [&'static str] = &["multi-discount", "paper"];
}

/// The name a serde unit variant is written as (the one spelling of a mode's name).
pub(crate) fn variant_name<T: serde::Serialize>(v: &T) -> &'static str {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => ProductMode::NAMES
            .iter()
            .chain(RewardMode::NAMES)
            .find(|n| **n == s)
            .copied()
            .unwrap_or("?"),
        _ => "?",
    }
}

/// How rewards and discounts are assigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum RewardMode {
    /// Earning moves get `1 - γ_B` and discount `γ_B`, others 0 and `γ`; violations cost
    /// `β (1 - γ_B) w`.
    #[default]
    #[serde(rename = "multi-discount")]
    MultiDiscount,
    /// The paper's eq. (8)/(10): `r_acc [earns] - β w`, discount `γ` everywhere.
    #[serde(rename = "paper")]
    Paper,
}

/// Parameters of the product's reward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardConfig {
    /// Reward scheme.
    pub mode: RewardMode,
    /// Weight of the violation cost.
    pub beta: f64,
    /// Discount of non-earning moves (all moves in `Paper` mode).
    pub gamma: f64,
    /// Discount of earning moves in `MultiDiscount` mode.
    pub gamma_b: f64,
    /// Accepting reward in `Paper` mode.
    pub r_acc: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        crate::config::Params::default().reward_config()
    }
}

impl RewardConfig {
    /// The paper's reward with its defaults and the given β.
    pub fn paper(beta: f64) -> RewardConfig {
        RewardConfig {
            mode: RewardMode::Paper,
            beta,
            ..RewardConfig::default()
        }
    }

    /// Reward and discount of a move that earns (or not) with violation cost `w`.
    #[inline]
    pub fn reward(&self, earns: bool, w: u32) -> (f64, f64) {
        let w = w as f64;
        match self.mode {
            RewardMode::Paper => {
                let r = if earns { self.r_acc } else { 0.0 };
                (r - self.beta * w, self.gamma)
            }
            RewardMode::MultiDiscount => {
                let scale = 1.0 - self.gamma_b;
                let (r, g) = if earns {
                    (scale, self.gamma_b)
                } else {
                    (0.0, self.gamma)
                };
                (r - self.beta * scale * w, g)
            }
        }
    }

    /// The negative reward of a move in an E-set of a Rabin pair: the accepting reward,
    /// negated (so that the E and F moves of one pair balance).
    #[inline]
    pub fn rabin_penalty(&self) -> f64 {
        match self.mode {
            RewardMode::Paper => self.r_acc,
            RewardMode::MultiDiscount => 1.0 - self.gamma_b,
        }
    }

    /// Check the parameters against their ranges in [`crate::config`].
    pub fn validate(&self) -> Result<(), String> {
        let mut p = crate::config::Params::default();
        p.set_reward_config(self);
        p.validate_group(crate::config::Group::Product)
            .map_err(|e| e.to_string())
    }
}
