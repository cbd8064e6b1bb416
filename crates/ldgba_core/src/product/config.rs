//! Product and reward configuration (SPEC §6).

/// Which product the engine steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ProductMode {
    /// Relaxed product with the E-LDGBA frontier (the paper's method).
    #[default]
    Relaxed,
    /// Standard product: only moves the real label enables; no such move ends in a sink.
    Standard,
    /// Relaxed product without a frontier: any mark earns (the plain-LDGBA baseline).
    PlainLdgba,
    /// Relaxed product of a deterministic Rabin automaton, no frontier (the DRA baseline):
    /// the reward of Sadigh et al. (CDC 2014), positive on the moves in some F_i, negative
    /// on those in some E_i.
    Rabin,
}

/// How rewards and discounts are assigned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RewardMode {
    /// Earning moves get `1 - γ_B` and discount `γ_B`, others 0 and `γ`; violations cost
    /// `β (1 - γ_B) w`.
    #[default]
    MultiDiscount,
    /// The paper's eq. (8)/(10): `r_acc [earns] - β w`, discount `γ` everywhere.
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
        RewardConfig {
            mode: RewardMode::MultiDiscount,
            beta: 1.0,
            gamma: 0.999,
            gamma_b: 0.9,
            r_acc: 10.0,
        }
    }
}

impl RewardConfig {
    /// The paper's reward with its defaults and the given β.
    pub fn paper(beta: f64) -> RewardConfig {
        RewardConfig {
            mode: RewardMode::Paper,
            beta,
            gamma: 0.999,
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

    /// Check the parameters: finite, β ≥ 0, discounts in (0, 1).
    pub fn validate(&self) -> Result<(), String> {
        let in01 = |x: f64| x > 0.0 && x < 1.0;
        if !self.beta.is_finite() || self.beta < 0.0 {
            return Err(format!("beta must be finite and >= 0, got {}", self.beta));
        }
        if !in01(self.gamma) {
            return Err(format!("gamma must be in (0, 1), got {}", self.gamma));
        }
        if self.mode == RewardMode::MultiDiscount && !in01(self.gamma_b) {
            return Err(format!("gamma_b must be in (0, 1), got {}", self.gamma_b));
        }
        if !self.r_acc.is_finite() {
            return Err(format!("r_acc must be finite, got {}", self.r_acc));
        }
        Ok(())
    }
}
