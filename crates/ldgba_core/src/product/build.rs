//! The product of a labeled MDP and an LDGBA (relaxed with the E-LDGBA frontier, standard,
//! plain or Rabin; docs/learning.md), compiled into flat arrays so that a training step does
//! no hashing or allocation. Building goes in stages: the MDP's arrays, its letters and
//! labels, the hard task's monitor, the automaton's moves and costs, the block layout.
//!
//! A product state is `(s, l, q, T)`; it is numbered densely as
//! `((sl · |Q|) + q) · n_T + t` where `sl` enumerates the (state, label) pairs of the MDP and
//! `t` the frontier values. Its actions are the pairs (MDP action, automaton move), then the
//! automaton's ε-jumps.

use super::acceptance::ProductAcceptance;
use super::config::{ProductMode, RewardConfig};
use super::hard::HardError;
use super::stages::{single_start, Labels, Layout, MdpArrays, Moves};
use crate::automaton::Automaton;
use crate::mdp::Mdp;
use std::sync::Arc;

/// Why a product cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ProductError {
    /// The automaton mentions an AP the MDP does not label.
    #[error("atomic proposition '{name}' of the task is not an AP of the MDP (known: {})", .aps.join(", "))]
    UnknownAp {
        /// The missing AP.
        name: String,
        /// The MDP's APs.
        aps: Vec<String>,
    },
    /// The automaton is not generalized Büchi or has no start state.
    #[error("automaton unsuitable for the product: {0}")]
    Automaton(String),
    /// Reward parameters out of range.
    #[error("invalid reward parameters: {0}")]
    Reward(String),
    /// The MDP is invalid.
    #[error("invalid MDP: {0}")]
    Mdp(String),
    /// The hard task cannot be monitored.
    #[error(transparent)]
    Hard(#[from] HardError),
    /// The automaton could not be converted to an LDGBA the product can read.
    #[error(transparent)]
    Convert(#[from] crate::automaton::ConvertError),
    /// The product's tables do not fit in the memory limit.
    #[error(transparent)]
    Memory(#[from] crate::learn::MemoryError),
    /// The product would need too much memory.
    #[error("product too large: {states} states and {actions} state-action pairs exceed the limit of {limit}")]
    TooLarge {
        /// Number of product states.
        states: u64,
        /// Number of state-action pairs.
        actions: u64,
        /// The configured limit on state-action pairs.
        limit: u64,
    },
}

/// Decoded parts of a product state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StateParts {
    /// MDP state.
    pub s: u32,
    /// Index of the current label in the state's label distribution.
    pub label: u32,
    /// Automaton state.
    pub q: u32,
    /// Frontier bitmask.
    pub frontier: u64,
    /// State of the hard task's monitor (0 without a hard task).
    pub hard: u32,
}

/// Result of one product step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Next product state.
    pub next: u32,
    /// Reward of the move.
    pub reward: f64,
    /// Discount applied to the next state's value.
    pub discount: f64,
    /// Violation cost w(l, m).
    pub cost: u32,
    /// Whether the move showed a set still missing from the frontier.
    pub earned: bool,
    /// Whether the move completed a round (the frontier was reset).
    pub round: bool,
    /// Whether the move left a state whose label the hard task rejects: the episode ends.
    pub terminal: bool,
}

/// A hard task for [`Product::with_hard`]: its monitor (from
/// [`safety_monitor`](super::safety_monitor)) and the penalty for violating it.
#[derive(Clone, Debug, PartialEq)]
pub struct HardSpec {
    /// The deterministic monitor; a missing edge is the rejecting sink.
    pub monitor: Automaton,
    /// Reward of the move that ends an episode in the sink is `-penalty`; `None` picks
    /// [`Product::default_hard_penalty`].
    pub penalty: Option<f64>,
}

/// Monitor successor that stands for the rejecting sink.
pub(crate) const DEAD: u32 = u32::MAX;

/// The compiled product.
#[derive(Clone, Debug)]
pub struct Product {
    /// Which product this is.
    pub mode: ProductMode,
    /// Reward parameters.
    pub reward: RewardConfig,
    /// How the automaton's acceptance condition is read.
    pub acceptance: ProductAcceptance,
    /// The cap on state-action pairs it was built under (kept so that a rebuild fits too).
    pub max_pairs: u64,
    pub(crate) n_q: u32,
    pub(crate) n_t: u32,
    pub(crate) all_sets: u64,
    pub(crate) q0: u32,
    pub(crate) s0: u32,
    // MDP arrays.
    pub(crate) act_start: Vec<u32>,
    pub(crate) choice_action: Vec<u32>,
    pub(crate) succ_start: Vec<u32>,
    pub(crate) succ_state: Vec<u32>,
    pub(crate) succ_cum: Vec<f64>,
    pub(crate) lab_start: Vec<u32>,
    pub(crate) lab_letter: Vec<u32>,
    pub(crate) lab_cum: Vec<f64>,
    pub(crate) sl_state: Vec<u32>,
    // Automaton arrays.
    pub(crate) move_start: Vec<u32>,
    pub(crate) move_target: Vec<u32>,
    pub(crate) move_marks: Vec<u64>,
    /// Per move, whether it is in an E-set of a Rabin pair (Rabin mode only; empty otherwise).
    pub(crate) move_rejecting: Vec<bool>,
    pub(crate) eps_start: Vec<u32>,
    pub(crate) eps_target: Vec<u32>,
    /// Cost of move m of q under letter l at `cost_start[q] + l * nm(q) + m`.
    pub(crate) cost_start: Vec<u32>,
    pub(crate) cost: Vec<u8>,
    /// Offset of the Q-row of (sl, q, t = 0); rows of one block have the same length.
    pub(crate) block_start: Vec<u64>,
    /// Row length of each (sl, q) block.
    pub(crate) block_len: Vec<u32>,
    /// Zero-cost moves of automaton state q under letter l, at `free_start[q * n_letters + l]`.
    pub(crate) free_start: Vec<u32>,
    pub(crate) free_moves: Vec<u32>,
    /// Standard mode only (else empty): the allowed actions of each `(sl, q)` block, at
    /// `allowed_start[b]..allowed_start[b + 1]` of `allowed`. The standard learner reads them
    /// at every step; derived from `free_start`/`free_moves`, they took a fifth of a
    /// frozen-lake run's time (docs/performance.md, "The allowed actions as a table").
    pub(crate) allowed_start: Vec<u32>,
    pub(crate) allowed: Vec<u32>,
    pub(crate) n_letters: u32,
    /// Monitor states of the hard task (1 without one); a product's `sl` index is
    /// `(state-label pair) · n_h + monitor state`.
    pub(crate) n_h: u32,
    /// Per `sl`: the monitor state after reading its label, [`DEAD`] for the sink; empty
    /// without a hard task.
    pub(crate) hard_next: Vec<u32>,
    /// The hard task's monitor and its penalty, if any.
    pub hard: Option<(Automaton, f64)>,
    /// The MDP the product was built from, normalized (for saving and analysis); shared
    /// with the products built from this one ([`Product::plain_ldgba`]).
    pub mdp: Arc<Mdp>,
    /// The automaton.
    pub automaton: Automaton,
}

/// Mode, reward and pair cap of the analyses' plain-LDGBA products: one frontier value, so
/// state numbers are exactly the (sl, q) pairs; only the graph is read, and a one-table
/// reward is what the plain mode takes.
fn plain_ldgba_params() -> (ProductMode, RewardConfig, u64) {
    let reward = RewardConfig {
        mode: super::config::RewardMode::MultiDiscount,
        ..RewardConfig::default()
    };
    (ProductMode::PlainLdgba, reward, DEFAULT_MAX_PAIRS)
}

/// The hard task of an analysis product: the monitor alone (no penalty is ever paid there).
fn analysis_hard(monitor: Option<&Automaton>) -> Option<HardSpec> {
    monitor.map(|m| HardSpec {
        monitor: m.clone(),
        penalty: Some(0.0),
    })
}

/// Cap on the states of the LDGBA an automaton is converted to when a product is built.
pub const CONVERT_MAX_STATES: usize = 100_000;

/// Default cap on state-action pairs (about 1 GiB of f64 Q-values).
pub const DEFAULT_MAX_PAIRS: u64 = 1 << 27;

impl Product {
    /// Compile the product of a validated MDP and a generalized Büchi automaton.
    pub fn new(
        mdp: &Mdp,
        aut: &Automaton,
        mode: ProductMode,
        reward: RewardConfig,
        max_pairs: u64,
    ) -> Result<Product, ProductError> {
        Product::with_hard(mdp, aut, None, mode, reward, max_pairs)
    }

    /// Compile the product with an optional hard task, read with the real label and never
    /// relaxed: a state whose label its monitor rejects is terminal.
    pub fn with_hard(
        mdp: &Mdp,
        aut: &Automaton,
        hard: Option<&HardSpec>,
        mode: ProductMode,
        reward: RewardConfig,
        max_pairs: u64,
    ) -> Result<Product, ProductError> {
        Product::compile(mdp.clone(), aut, hard, (mode, reward, max_pairs))
    }

    /// The plain-LDGBA product of a shared MDP with the hard task's `monitor` (a label it
    /// rejects ends the run), for the analyses. A normalized MDP ([`Mdp::is_normalized`]:
    /// every model a reader or builder returns) is shared, not copied; any other is copied and
    /// normalized. Learners' products copy it, because on durable the learner ran 20 % slower
    /// on a product built this way, for the heap layout (docs/performance.md, fourth pass).
    pub(crate) fn plain_ldgba_of(
        mdp: Arc<Mdp>,
        aut: &Automaton,
        monitor: Option<&Automaton>,
    ) -> Result<Product, ProductError> {
        let hard = analysis_hard(monitor);
        let build = |mdp: &Arc<Mdp>| {
            let keep = || mdp.clone();
            Product::assemble(mdp, keep, aut, hard.as_ref(), plain_ldgba_params())
        };
        if mdp.is_normalized_but_state_names() {
            // The product reads no state name: their check runs on the other core.
            let (distinct, product) = rayon::join(|| mdp.state_names_distinct(), || build(&mdp));
            if distinct {
                return product;
            }
        }
        // Not normalized (or two states share a name, which `normalized` reports).
        let copy = Mdp::clone(&mdp).normalized();
        build(&Arc::new(
            copy.map_err(|e| ProductError::Mdp(e.to_string()))?,
        ))
    }

    /// Compile the product of `mdp`, keeping a copy of its normalized form.
    fn compile(
        mdp: Mdp,
        aut: &Automaton,
        hard: Option<&HardSpec>,
        params: (ProductMode, RewardConfig, u64),
    ) -> Result<Product, ProductError> {
        let (mode, reward, _) = params;
        reward.validate().map_err(ProductError::Reward)?;
        check_reward_mode(mode, &reward, None)?;
        // Canonical successor and label order, so that a product rebuilt from a saved MDP
        // samples exactly like the original.
        let normalized = mdp
            .normalized()
            .map_err(|e| ProductError::Mdp(e.to_string()))?;
        Product::assemble(
            &normalized,
            || Arc::new(normalized.clone()),
            aut,
            hard,
            params,
        )
    }

    /// [`Product::plain_ldgba_of`] this product's MDP, automaton and hard task's monitor,
    /// sharing the normalized MDP instead of copying and normalizing it again (on
    /// durable-1m, 2 s of the exact phase: docs/performance.md).
    pub(crate) fn plain_ldgba(&self) -> Result<Product, ProductError> {
        let hard = analysis_hard(self.hard.as_ref().map(|h| &h.0));
        let keep = || self.mdp.clone();
        Product::assemble(
            &self.mdp,
            keep,
            &self.automaton,
            hard.as_ref(),
            plain_ldgba_params(),
        )
    }

    /// Compile the product of a normalized MDP; `keep` gives the MDP the product keeps (called
    /// once its arrays are built, so that a copy comes after them on the heap).
    fn assemble(
        mdp: &Mdp,
        keep: impl FnOnce() -> Arc<Mdp>,
        aut: &Automaton,
        hard: Option<&HardSpec>,
        (mode, reward, max_pairs): (ProductMode, RewardConfig, u64),
    ) -> Result<Product, ProductError> {
        // Never silently wrong: every mode but the Rabin baseline reads an LDGBA the product
        // can follow without guessing a letter choice; anything else is converted first
        // (automaton/convert, docs/translator.md). An automaton that already is one is kept.
        let converted;
        let aut = if mode == ProductMode::Rabin {
            aut
        } else {
            converted = crate::automaton::for_product(aut, CONVERT_MAX_STATES)?;
            &*converted
        };
        let acceptance = ProductAcceptance::of(aut, mode)?;
        check_reward_mode(mode, &reward, Some(aut.num_sets))?;
        let q0 = single_start(aut)?;
        let arrays = MdpArrays::of(mdp);
        let mut labels = Labels::of(mdp, aut)?;
        let (n_h, hard_next) = match hard {
            None => (1u32, Vec::new()),
            Some(spec) => labels.with_monitor(mdp, &spec.monitor)?,
        };
        let moves = Moves::of(aut, &acceptance, &labels.letters);
        let n_q = aut.states.len() as u32;
        let n_t = acceptance.frontier_states(mode);
        let layout = Layout::of(&arrays, &labels, &moves, n_q, n_t, max_pairs)?;
        let mut product = Product {
            mode,
            reward,
            all_sets: acceptance.all_sets(),
            acceptance,
            max_pairs,
            n_q,
            n_t,
            q0,
            s0: mdp.initial,
            act_start: arrays.act_start,
            choice_action: arrays.choice_action,
            succ_start: arrays.succ_start,
            succ_state: arrays.succ_state,
            succ_cum: arrays.succ_cum,
            lab_start: labels.lab_start,
            lab_letter: labels.lab_letter,
            lab_cum: labels.lab_cum,
            sl_state: labels.sl_state,
            move_start: moves.move_start,
            move_target: moves.move_target,
            move_marks: moves.move_marks,
            move_rejecting: moves.move_rejecting,
            eps_start: moves.eps_start,
            eps_target: moves.eps_target,
            cost_start: moves.cost_start,
            cost: moves.cost,
            block_start: layout.block_start,
            block_len: layout.block_len,
            free_start: moves.free_start,
            free_moves: moves.free_moves,
            allowed_start: Vec::new(),
            allowed: Vec::new(),
            n_letters: labels.letters.len() as u32,
            n_h,
            hard_next,
            hard: None,
            automaton: aut.clone(),
            mdp: keep(),
        };
        if mode == ProductMode::Standard {
            product.tabulate_allowed();
        }
        if let Some(spec) = hard {
            product.set_hard(spec)?;
        }
        Ok(product)
    }

    /// Attach the hard task's monitor and its penalty (the default one where unset).
    fn set_hard(&mut self, spec: &HardSpec) -> Result<(), ProductError> {
        let penalty = spec.penalty.unwrap_or_else(|| self.default_hard_penalty());
        if !penalty.is_finite() || penalty < 0.0 {
            return Err(ProductError::Reward(format!(
                "hard_penalty must be finite and >= 0, got {penalty}"
            )));
        }
        self.hard = Some((spec.monitor.clone(), penalty));
        Ok(())
    }

    /// The default penalty of a hard violation: large enough that a move into the sink is
    /// worse than any way of staying out. A run staying out loses at most `R / (1 - γ_max)`
    /// (R the largest reward magnitude of a move); a move into the sink gains at most `R`
    /// and then sees `-P` discounted by at least `γ_min`; so `P = R (2 + 1 / (1 - γ_max)) / γ_min`.
    pub fn default_hard_penalty(&self) -> f64 {
        let w = self.cost.iter().copied().max().unwrap_or(0) as u32;
        let r = &self.reward;
        let mut most: f64 = [(true, 0), (false, w), (true, w)]
            .iter()
            .map(|&(earns, w)| r.reward(earns, w).0.abs())
            .fold(0.0, f64::max);
        if matches!(self.acceptance, ProductAcceptance::Rabin { .. }) {
            most += r.rabin_penalty();
        }
        let (hi, lo) = if r.mode != super::RewardMode::Paper {
            (r.gamma.max(r.gamma_b), r.gamma.min(r.gamma_b))
        } else {
            (r.gamma, r.gamma)
        };
        most * (2.0 + 1.0 / (1.0 - hi)) / lo
    }
}

/// The rewards a mode cannot take: the lexicographic reward reads generalized Büchi marks
/// per frontier round, so not a Rabin product, nor a plain one with several sets (`sets`,
/// once the automaton is known), where a round needs one edge with every mark and the
/// value would read 0 (docs/objective.md).
fn check_reward_mode(
    mode: ProductMode,
    reward: &RewardConfig,
    sets: Option<u32>,
) -> Result<(), ProductError> {
    if reward.mode != super::RewardMode::Lexicographic {
        return Ok(());
    }
    if mode == ProductMode::Rabin {
        return Err(ProductError::Reward(
            "reward 'lexicographic' needs an LDGBA product; with mode 'rabin' (the DRA \
             baseline) set reward = 'multi-discount' or 'paper'"
                .into(),
        ));
    }
    if mode == ProductMode::PlainLdgba && sets.is_some_and(|n| n >= 2) {
        return Err(ProductError::Reward(
            "reward 'lexicographic' counts frontier rounds; with mode 'plain' and several \
             acceptance sets set reward = 'multi-discount' or 'paper', or use mode 'relaxed'"
                .into(),
        ));
    }
    Ok(())
}
