//! How a product reads its automaton's acceptance condition: the one place that knows which
//! marks feed the E-LDGBA frontier, which moves a Rabin pair penalizes, and which end
//! components accept. A new acceptance kind is a new case here (docs/architecture.md).

use super::config::ProductMode;
use super::ProductError;
use crate::automaton::Automaton;

/// Largest number of generalized Büchi sets the frontier tracks (its states are `2^k - 1`).
pub const MAX_FRONTIER_SETS: u32 = 16;

/// The acceptance condition as the product uses it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProductAcceptance {
    /// `Inf(0) & … & Inf(k-1)`: the frontier tracks the `k` sets (k = 0 accepts every run).
    GeneralizedBuchi {
        /// Number of sets.
        sets: u32,
    },
    /// `∨ᵢ Fin(eᵢ) & Inf(fᵢ)` read without a frontier (the DRA baseline, Sadigh et al.):
    /// moves in some `F` earn, moves in some `E` are penalized.
    Rabin {
        /// The pairs `(E mask, F mask)`.
        pairs: Vec<(u64, u64)>,
    },
}

impl ProductAcceptance {
    /// The acceptance of `aut` for a product of `mode`, or why it does not fit.
    pub fn of(aut: &Automaton, mode: ProductMode) -> Result<ProductAcceptance, ProductError> {
        if mode == ProductMode::Rabin {
            let pairs = aut.acceptance.to_dnf();
            let single = |m: u64| m.count_ones() <= 1;
            if pairs
                .iter()
                .any(|&(fin, inf)| !single(fin) || inf.count_ones() != 1)
            {
                return Err(ProductError::Automaton(
                    "mode \"rabin\" needs Rabin acceptance: (Fin(e1)&Inf(f1)) | (Fin(e2)&Inf(f2)) | ..."
                        .into(),
                ));
            }
            return Ok(ProductAcceptance::Rabin { pairs });
        }
        if aut.acceptance.as_generalized_buchi().is_none() {
            return Err(ProductError::Automaton(
                "acceptance must be generalized Büchi (Inf(0)&...&Inf(k-1)); use mode \"rabin\" \
                 for a Rabin automaton"
                    .into(),
            ));
        }
        if aut.num_sets > MAX_FRONTIER_SETS {
            return Err(ProductError::Automaton(format!(
                "{} acceptance sets; the frontier supports at most {MAX_FRONTIER_SETS}",
                aut.num_sets
            )));
        }
        Ok(ProductAcceptance::GeneralizedBuchi { sets: aut.num_sets })
    }

    /// Mask of the sets the frontier tracks (one pseudo set for Rabin: "some F").
    pub fn all_sets(&self) -> u64 {
        match *self {
            ProductAcceptance::GeneralizedBuchi { sets } => (1u64 << sets) - 1,
            ProductAcceptance::Rabin { .. } => 1,
        }
    }

    /// The marks an automaton edge shows the frontier.
    pub fn frontier_marks(&self, marks: u64) -> u64 {
        match self {
            ProductAcceptance::GeneralizedBuchi { .. } => marks,
            ProductAcceptance::Rabin { .. } => u64::from(marks & self.inf_union() != 0),
        }
    }

    /// Whether an edge with these marks is penalized (in some Rabin `E`).
    pub fn rejecting(&self, marks: u64) -> bool {
        match self {
            ProductAcceptance::GeneralizedBuchi { .. } => false,
            ProductAcceptance::Rabin { pairs } => pairs.iter().any(|&(e, _)| marks & e != 0),
        }
    }

    /// Number of frontier values a product state carries.
    pub fn frontier_states(&self, mode: ProductMode) -> u32 {
        match *self {
            ProductAcceptance::GeneralizedBuchi { sets }
                if sets > 0 && mode != ProductMode::PlainLdgba =>
            {
                (1u32 << sets) - 1
            }
            _ => 1,
        }
    }

    /// The condition over the automaton's own marks in disjunctive normal form `(fin, inf)`:
    /// an end component accepts iff, for some pair, it can avoid `fin` and see all of `inf`.
    pub fn dnf(&self) -> Vec<(u64, u64)> {
        match self {
            ProductAcceptance::GeneralizedBuchi { .. } => vec![(0, self.all_sets())],
            ProductAcceptance::Rabin { pairs } => pairs.clone(),
        }
    }

    fn inf_union(&self) -> u64 {
        match self {
            ProductAcceptance::GeneralizedBuchi { .. } => self.all_sets(),
            ProductAcceptance::Rabin { pairs } => pairs.iter().fold(0, |f, &(_, inf)| f | inf),
        }
    }
}
