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
    pub const NAMES: &'static [&'static str] = &["lexicographic", "multi-discount", "paper"];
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
    /// Maximum probability of satisfaction first, least violation second
    /// (docs/objective.md): a satisfaction value on the real moves (a violation ends it)
    /// decides, and the multi-discount reward chooses among the actions it leaves.
    #[default]
    #[serde(rename = "lexicographic")]
    Lexicographic,
    /// Earning moves get `1 - γ_B` and discount `γ_B`, others 0 and `γ`; violations cost
    /// `β (1 - γ_B) w`.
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
    /// Discount of real moves completing no frontier round, in the satisfaction value.
    pub sat_gamma: f64,
    /// Discount of real moves completing a frontier round, in the satisfaction value.
    pub sat_gamma_b: f64,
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
            RewardMode::MultiDiscount | RewardMode::Lexicographic => {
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
            RewardMode::MultiDiscount | RewardMode::Lexicographic => 1.0 - self.gamma_b,
        }
    }

    /// Reward and discount of a move in the satisfaction value of `Lexicographic` mode:
    /// the multi-discount reward of Bozkurt et al. (ICRA 2020) on the real moves, paid per
    /// completed frontier round, whose optimum tends to max Pr(φ) as the discounts tend to 1;
    /// a violating or terminal move ends satisfaction (value 0 after it), since the real run
    /// it stands for is rejected. Paying rounds, not single sets, keeps the value of runs that
    /// can never complete a round at 0 (docs/objective.md).
    #[inline]
    pub fn satisfaction(&self, round: bool, w: u32, terminal: bool) -> (f64, f64) {
        if w > 0 || terminal {
            (0.0, 0.0)
        } else if round {
            (1.0 - self.sat_gamma_b, self.sat_gamma_b)
        } else {
            (0.0, self.sat_gamma)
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
