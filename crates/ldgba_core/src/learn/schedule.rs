//! Learning-rate and exploration schedules (SPEC §7).

/// A schedule for the exploration rate ε, as a function of the episode.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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

    /// Check that every value lies in [0, 1].
    pub fn validate(&self) -> Result<(), String> {
        let ok = |x: f64| (0.0..=1.0).contains(&x);
        let good = match *self {
            Exploration::Inverse => true,
            Exploration::Constant(c) => ok(c),
            Exploration::Linear {
                start,
                end,
                fraction,
            } => ok(start) && ok(end) && fraction > 0.0 && fraction.is_finite(),
            Exploration::Exponential { start, end, rate } => {
                ok(start) && ok(end) && rate > 0.0 && rate <= 1.0
            }
        };
        if good {
            Ok(())
        } else {
            Err(format!("invalid exploration schedule {self:?}"))
        }
    }
}

/// A schedule for the learning rate α, as a function of the visit count N(x, u) ≥ 1.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum LearningRate {
    /// α = 1/N (the paper's).
    Inverse,
    /// α = N^-ω, with ω in (0.5, 1] for convergence.
    Polynomial(f64),
    /// A constant α.
    Constant(f64),
}

impl LearningRate {
    /// α after `n` visits.
    #[inline]
    pub fn at(&self, n: u32) -> f64 {
        match *self {
            LearningRate::Inverse => 1.0 / n as f64,
            LearningRate::Polynomial(w) => (n as f64).powf(-w),
            LearningRate::Constant(c) => c,
        }
    }

    /// Check the parameters.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            LearningRate::Inverse => Ok(()),
            LearningRate::Polynomial(w) if w > 0.0 && w <= 1.0 => Ok(()),
            LearningRate::Constant(c) if c > 0.0 && c <= 1.0 => Ok(()),
            _ => Err(format!("invalid learning-rate schedule {self:?}")),
        }
    }
}
