//! The relaxed product of a labeled MDP and an LDGBA with the E-LDGBA frontier (SPEC §6),
//! compiled into flat arrays so that a training step does no hashing or allocation.
//!
//! A product state is `(s, l, q, T)`; it is numbered densely as
//! `((sl · |Q|) + q) · n_T + t` where `sl` enumerates the (state, label) pairs of the MDP and
//! `t` the frontier values. Its actions are the pairs (MDP action, automaton move), then the
//! automaton's ε-jumps.

use super::config::{ProductMode, RewardConfig};
use super::hard::{ap_bits, check_monitor, letters_of, mdp_labels, to_letter, HardError};
use crate::automaton::Automaton;
use crate::mdp::Mdp;

/// Why a product cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ProductError {
    /// The automaton mentions an AP the MDP does not label.
    #[error("atomic proposition '{name}' of the task is not an AP of the MDP (known: {known})")]
    UnknownAp {
        /// The missing AP.
        name: String,
        /// The MDP's APs, comma separated.
        known: String,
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
    pub(crate) n_letters: u32,
    /// Monitor states of the hard task (1 without one); a product's `sl` index is
    /// `(state-label pair) · n_h + monitor state`.
    pub(crate) n_h: u32,
    /// Per `sl`: the monitor state after reading its label, [`DEAD`] for the sink; empty
    /// without a hard task.
    pub(crate) hard_next: Vec<u32>,
    /// The hard task's monitor and its penalty, if any.
    pub hard: Option<(Automaton, f64)>,
    /// The MDP and automaton the product was built from (for saving and analysis).
    pub mdp: Mdp,
    /// The automaton.
    pub automaton: Automaton,
    /// Names kept for tables and plots.
    pub action_names: Vec<String>,
    /// MDP state names.
    pub state_names: Vec<String>,
    /// MDP label sets as AP-name lists, per (state, label index).
    pub label_aps: Vec<Vec<String>>,
}

/// Default cap on state-action pairs (about 1 GiB of f64 Q-values).
pub const DEFAULT_MAX_PAIRS: u64 = 1 << 27;

fn cumulative(probs: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut acc = 0.0;
    let mut out: Vec<f64> = probs
        .map(|p| {
            acc += p;
            acc
        })
        .collect();
    // Guard against rounding: the last bucket always catches the draw.
    if let Some(last) = out.last_mut() {
        *last = f64::INFINITY;
    }
    out
}

/// `(E, F)`: the union of the Fin-sets and of the Inf-sets of a Rabin condition
/// (a disjunction of `Fin(e) & Inf(f)` pairs).
fn rabin_masks(aut: &Automaton) -> Result<(u64, u64), ProductError> {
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
    Ok(pairs
        .iter()
        .fold((0, 0), |(e, f), &(fin, inf)| (e | fin, f | inf)))
}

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
        reward.validate().map_err(ProductError::Reward)?;
        // Canonical successor and label order, so that a product rebuilt from a saved MDP
        // samples exactly like the original.
        let mdp = &mdp
            .clone()
            .normalized()
            .map_err(|e| ProductError::Mdp(e.to_string()))?;
        let rabin = if mode == ProductMode::Rabin {
            Some(rabin_masks(aut)?)
        } else {
            if aut.acceptance.as_generalized_buchi().is_none() {
                return Err(ProductError::Automaton(
                    "acceptance must be generalized Büchi (Inf(0)&...&Inf(k-1)); use mode \"rabin\" \
                     for a Rabin automaton"
                        .into(),
                ));
            }
            None
        };
        let Some(&q0) = aut.initial.first() else {
            return Err(ProductError::Automaton("no start state".into()));
        };
        if aut.initial.len() > 1 {
            return Err(ProductError::Automaton(
                "several start states; use one start state".into(),
            ));
        }
        if aut.num_sets > 16 && rabin.is_none() {
            return Err(ProductError::Automaton(format!(
                "{} acceptance sets; the frontier supports at most 16",
                aut.num_sets
            )));
        }
        // Letter bit of each automaton AP in terms of MDP APs.
        let ap_map = ap_bits(aut, mdp).map_err(|name| ProductError::UnknownAp {
            name,
            known: mdp.aps.join(", "),
        })?;
        let to_letter = |label: u64| to_letter(&ap_map, label);
        let mut act_start = vec![0u32];
        let mut choice_action = Vec::new();
        let mut succ_start = vec![0u32];
        let mut succ_state = Vec::new();
        let mut succ_cum = Vec::new();
        for choices in &mdp.choices {
            for c in choices {
                choice_action.push(c.action);
                succ_state.extend(c.transitions.iter().map(|t| t.next));
                succ_cum.extend(cumulative(c.transitions.iter().map(|t| t.prob)));
                succ_start.push(succ_state.len() as u32);
            }
            act_start.push(choice_action.len() as u32);
        }
        let mut letters: Vec<u64> = Vec::new();
        let mut letter_id = std::collections::HashMap::new();
        let mut lab_start = vec![0u32];
        let mut lab_letter = Vec::new();
        let mut lab_cum = Vec::new();
        let mut sl_state = Vec::new();
        let mut label_aps = Vec::new();
        for (s, dist) in mdp.labels.iter().enumerate() {
            let dist: Vec<(u64, f64)> = if dist.is_empty() {
                vec![(0, 1.0)]
            } else {
                dist.clone()
            };
            for &(label, _) in &dist {
                let l = to_letter(label);
                let id = *letter_id.entry(l).or_insert_with(|| {
                    letters.push(l);
                    letters.len() as u32 - 1
                });
                lab_letter.push(id);
                sl_state.push(s as u32);
                label_aps.push(
                    (0..mdp.aps.len())
                        .filter(|&i| label >> i & 1 == 1)
                        .map(|i| mdp.aps[i].clone())
                        .collect(),
                );
            }
            lab_cum.extend(cumulative(dist.iter().map(|d| d.1)));
            lab_start.push(lab_letter.len() as u32);
        }
        let (n_h, hard_next) = match hard {
            None => (1u32, Vec::new()),
            Some(spec) => {
                let table = monitor_table(mdp, &spec.monitor, &lab_start)?;
                let n_h = spec.monitor.states.len() as u32;
                // Every (state, label) pair is copied once per monitor state.
                sl_state = sl_state
                    .iter()
                    .flat_map(|&s| std::iter::repeat_n(s, n_h as usize))
                    .collect();
                lab_letter = lab_letter
                    .iter()
                    .flat_map(|&l| std::iter::repeat_n(l, n_h as usize))
                    .collect();
                (n_h, table)
            }
        };
        let n_q = aut.states.len() as u32;
        let mut move_start = vec![0u32];
        let mut move_target = Vec::new();
        let mut move_marks = Vec::new();
        let mut move_rejecting = Vec::new();
        let mut eps_start = vec![0u32];
        let mut eps_target = Vec::new();
        let mut cost_start = Vec::new();
        let mut cost = Vec::new();
        let mut free_start = vec![0u32];
        let mut free_moves = Vec::new();
        for st in &aut.states {
            for e in &st.edges {
                move_target.push(e.target);
                match rabin {
                    // One pseudo set, seen by the moves of some F_i; the E_i moves are
                    // remembered apart for their penalty.
                    Some((fin, inf)) => {
                        move_marks.push(u64::from(e.marks & inf != 0));
                        move_rejecting.push(e.marks & fin != 0);
                    }
                    None => move_marks.push(e.marks),
                }
            }
            move_start.push(move_target.len() as u32);
            eps_target.extend(st.epsilon.iter().copied());
            eps_start.push(eps_target.len() as u32);
            cost_start.push(cost.len() as u32);
            for &l in &letters {
                for (m, e) in st.edges.iter().enumerate() {
                    let w = e.guard.distance(l).unwrap_or(u32::MAX);
                    cost.push(w.min(255) as u8);
                    if w == 0 {
                        free_moves.push(m as u32);
                    }
                }
                free_start.push(free_moves.len() as u32);
            }
        }
        let all_sets = if rabin.is_some() { 1 } else { aut.all_sets() };
        let n_t: u32 =
            if matches!(mode, ProductMode::PlainLdgba | ProductMode::Rabin) || aut.num_sets == 0 {
                1
            } else {
                (1u32 << aut.num_sets) - 1
            };
        let n_sl = sl_state.len() as u64;
        // The block tables are the one product allocation that grows with states × automaton
        // states before the pair cap below can refuse it.
        let blocks = n_sl.saturating_mul(u64::from(n_q));
        crate::learn::check_bytes(
            || format!("the product's {blocks} (state, label, automaton state) blocks"),
            blocks.saturating_mul(8 + 4),
        )?;
        let mut block_start = Vec::with_capacity((n_sl * n_q as u64) as usize);
        let mut block_len = Vec::with_capacity((n_sl * n_q as u64) as usize);
        let mut off = 0u64;
        for &s in &sl_state {
            let na = (act_start[s as usize + 1] - act_start[s as usize]) as u64;
            for q in 0..n_q as usize {
                block_start.push(off);
                let nm = (move_start[q + 1] - move_start[q]) as u64;
                let ne = (eps_start[q + 1] - eps_start[q]) as u64;
                block_len.push((na * nm + ne).min(u32::MAX as u64) as u32);
                off += (na * nm + ne) * n_t as u64;
                if off > max_pairs {
                    return Err(ProductError::TooLarge {
                        states: n_sl * n_q as u64 * n_t as u64,
                        actions: off,
                        limit: max_pairs,
                    });
                }
            }
        }
        block_start.push(off);
        let states = n_sl * n_q as u64 * n_t as u64;
        if states >= u32::MAX as u64 {
            return Err(ProductError::TooLarge {
                states,
                actions: off,
                limit: max_pairs,
            });
        }
        let mut product = Product {
            mode,
            reward,
            n_q,
            n_t,
            all_sets,
            q0,
            s0: mdp.initial,
            act_start,
            choice_action,
            succ_start,
            succ_state,
            succ_cum,
            lab_start,
            lab_letter,
            lab_cum,
            sl_state,
            move_start,
            move_target,
            move_marks,
            move_rejecting,
            eps_start,
            eps_target,
            cost_start,
            cost,
            block_start,
            block_len,
            free_start,
            free_moves,
            n_letters: letters.len() as u32,
            n_h,
            hard_next,
            hard: None,
            mdp: mdp.clone(),
            automaton: aut.clone(),
            action_names: mdp.action_names.clone(),
            state_names: mdp.state_names.clone(),
            label_aps,
        };
        if let Some(spec) = hard {
            let penalty = spec
                .penalty
                .unwrap_or_else(|| product.default_hard_penalty());
            if !penalty.is_finite() || penalty < 0.0 {
                return Err(ProductError::Reward(format!(
                    "hard_penalty must be finite and >= 0, got {penalty}"
                )));
            }
            product.hard = Some((spec.monitor.clone(), penalty));
        }
        Ok(product)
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
        if self.mode == ProductMode::Rabin {
            most += r.rabin_penalty();
        }
        let (hi, lo) = if r.mode == super::RewardMode::MultiDiscount {
            (r.gamma.max(r.gamma_b), r.gamma.min(r.gamma_b))
        } else {
            (r.gamma, r.gamma)
        };
        most * (2.0 + 1.0 / (1.0 - hi)) / lo
    }
}

/// Per (state-label pair, monitor state): the monitor's next state under that label, or
/// [`DEAD`].
fn monitor_table(mdp: &Mdp, monitor: &Automaton, lab_start: &[u32]) -> Result<Vec<u32>, HardError> {
    let labels = mdp_labels(mdp);
    let letters = letters_of(monitor, mdp, &labels)?;
    check_monitor(monitor, &letters)?;
    let letter_of = |label: u64| letters[labels.binary_search(&label).unwrap_or(0)];
    let mut out = Vec::new();
    for (s, dist) in mdp.labels.iter().enumerate() {
        let shown: Vec<u64> = if dist.is_empty() {
            vec![0]
        } else {
            dist.iter().map(|d| d.0).collect()
        };
        debug_assert_eq!(shown.len() as u32, lab_start[s + 1] - lab_start[s]);
        for label in shown {
            let l = letter_of(label);
            for st in &monitor.states {
                let t = st.edges.iter().find(|e| e.guard.matches(l));
                out.push(t.map_or(DEAD, |e| e.target));
            }
        }
    }
    Ok(out)
}
