//! Explicit sparse models of the reachable part of a product (docs/analysis.md), the common input of
//! the graph analyses (end components, reachability) and of the exporters.
//!
//! Two kinds are built: the engine's own product (relaxed or standard, with the frontier),
//! enumerated from given start states, and the *LDGBA product* of MDP × automaton without
//! frontier and without relaxation, on which max Pr(φ) is defined.

use crate::automaton::Automaton;
use crate::mdp::Mdp;
use crate::product::{Product, ProductMode};
use std::ops::Range;
use std::sync::Arc;

use super::error::AnalysisError;

/// Default cap on the number of explicit states.
pub const DEFAULT_MAX_STATES: usize = 5_000_000;

/// [`ExplicitModel::index`] of a product id that was not enumerated.
pub const UNREACHED: u32 = u32::MAX;

/// Which product an explicit model enumerates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// The engine's product in the given mode; ids are product state numbers.
    Product(ProductMode),
    /// MDP × LDGBA, no frontier, only moves the real label enables; ids are `sl · |Q| + q`.
    Ldgba,
}

/// A sparse MDP: numbered states, their choices, and each choice's successors.
///
/// Cost, marks, reward and discount belong to a choice, not to a successor: in the product
/// they depend only on the state and the action (the automaton edge is chosen, not drawn).
#[derive(Clone, Debug)]
pub struct ExplicitModel {
    /// What the ids mean.
    pub kind: ModelKind,
    /// Product id of each explicit state.
    pub ids: Vec<u32>,
    /// Explicit state of each product id, [`UNREACHED`] for ids not enumerated (a dense
    /// table over the product's ids, which are numbers below its state count).
    pub index: Vec<u32>,
    /// Start distribution over explicit states.
    pub initial: Vec<(u32, f64)>,
    /// Choices of state `x` are `state_start[x]..state_start[x + 1]`.
    pub state_start: Vec<u32>,
    /// Product action index of each choice (its column in the product's Q-row).
    pub action: Vec<u32>,
    /// Violation cost w(l, m) of each choice (0 for ε-jumps).
    pub cost: Vec<u32>,
    /// Acceptance marks of the automaton edge of each choice (all of them, not only the
    /// frontier's: acceptance is about the LDGBA's sets).
    pub marks: Vec<u64>,
    /// Whether the choice earns under the frontier (false in the LDGBA product).
    pub earned: Vec<bool>,
    /// Training reward of each choice.
    pub reward: Vec<f64>,
    /// Discount of each choice.
    pub discount: Vec<f64>,
    /// Successors of choice `c` are `choice_start[c]..choice_start[c + 1]`.
    pub choice_start: Vec<u32>,
    /// Successor states.
    pub target: Vec<u32>,
    /// Successor probabilities.
    pub prob: Vec<f64>,
    /// Mask of all acceptance sets of the automaton.
    pub all_sets: u64,
    /// The acceptance condition over `marks` in DNF `(fin, inf)` (from the product's
    /// [`ProductAcceptance`](crate::product::ProductAcceptance)).
    pub accept: Vec<(u64, u64)>,
}

impl ExplicitModel {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.ids.len()
    }

    /// Number of choices (state-action pairs).
    pub fn num_choices(&self) -> usize {
        self.action.len()
    }

    /// Number of stored transitions.
    pub fn num_transitions(&self) -> usize {
        self.target.len()
    }

    /// Choice indices of state `x`.
    #[inline]
    pub fn choices(&self, x: u32) -> Range<usize> {
        self.state_start[x as usize] as usize..self.state_start[x as usize + 1] as usize
    }

    /// Successors `(target, probability)` of choice `c`.
    #[inline]
    pub fn successors(&self, c: usize) -> impl Iterator<Item = (u32, f64)> + '_ {
        let r = self.choice_start[c] as usize..self.choice_start[c + 1] as usize;
        self.target[r.clone()]
            .iter()
            .copied()
            .zip(self.prob[r].iter().copied())
    }

    /// Target states of choice `c`.
    #[inline]
    pub fn targets(&self, c: usize) -> &[u32] {
        &self.target[self.choice_start[c] as usize..self.choice_start[c + 1] as usize]
    }

    /// Explicit state of a product id, if reached.
    pub fn state_of(&self, id: u32) -> Option<u32> {
        self.index
            .get(id as usize)
            .copied()
            .filter(|&i| i != UNREACHED)
    }

    /// Owning state of every choice (a reverse of `state_start`).
    pub fn choice_states(&self) -> Vec<u32> {
        let mut out = Vec::with_capacity(self.num_choices());
        for x in 0..self.num_states() as u32 {
            out.extend(self.choices(x).map(|_| x));
        }
        out
    }
}

/// The engine's start distribution: the MDP's start state with each of its labels (weighted
/// by the label's probability), the automaton's start state and the full frontier.
pub fn product_start(p: &Product) -> Vec<(u32, f64)> {
    let s0 = p.start_state();
    (0..p.num_labels(s0))
        .filter_map(|l| {
            let parts = crate::product::StateParts {
                s: s0,
                label: l,
                q: p.automaton_start(),
                frontier: p.all_sets(),
                hard: 0,
            };
            p.encode(parts).map(|x| (x, p.label_probability(s0, l)))
        })
        .collect()
}

/// Enumerate the part of `p` reachable from `initial` through the choices `keep` accepts.
fn enumerate(
    p: &Product,
    initial: &[(u32, f64)],
    keep: Keep,
    kind: ModelKind,
    max_states: usize,
) -> Result<ExplicitModel, AnalysisError> {
    let mut m = ExplicitModel {
        kind,
        ids: Vec::new(),
        index: vec![UNREACHED; p.num_states() as usize],
        initial: Vec::new(),
        state_start: vec![0],
        action: Vec::new(),
        cost: Vec::new(),
        marks: Vec::new(),
        earned: Vec::new(),
        reward: Vec::new(),
        discount: Vec::new(),
        choice_start: vec![0],
        target: Vec::new(),
        prob: Vec::new(),
        all_sets: p.all_sets(),
        accept: p.acceptance.dnf(),
    };
    // Numbering a new id appends it to `ids`, which doubles as the BFS queue.
    let intern = |m: &mut ExplicitModel, id: u32| -> Result<u32, AnalysisError> {
        let slot = m.index[id as usize];
        if slot != UNREACHED {
            return Ok(slot);
        }
        if m.ids.len() >= max_states {
            return Err(AnalysisError::TooManyStates { limit: max_states });
        }
        let i = m.ids.len() as u32;
        m.ids.push(id);
        m.index[id as usize] = i;
        Ok(i)
    };
    for &(x, pr) in initial {
        let i = intern(&mut m, x)?;
        m.initial.push((i, pr));
    }
    let mut head = 0usize;
    // One buffer for every pair's outcomes: no allocation per pair.
    let mut outs = Vec::new();
    while head < m.ids.len() {
        let x = m.ids[head];
        head += 1;
        let (_, len) = p.row(x);
        // The zero-cost actions from the product's own list: testing every row entry's cost
        // (two integer divisions each) took a tenth of max Pr on a 1.9·10⁶-state model.
        let (all, free) = match keep {
            Keep::All => (0..len as u32, None),
            Keep::Free => (0..0, Some(p.free_actions(x))),
            Keep::FreeUnlessTerminal if p.is_terminal(x) => (0..0, None),
            Keep::FreeUnlessTerminal => (0..0, Some(p.free_actions(x))),
        };
        for u in all.chain(free.into_iter().flatten()) {
            outs.clear();
            p.for_each_outcome(x, u, |pr, st| outs.push((pr, st)));
            let Some(&(_, first)) = outs.first() else {
                continue;
            };
            let marks = p.action_marks(x, u);
            m.action.push(u);
            m.cost.push(first.cost);
            m.marks.push(marks);
            m.earned.push(first.earned);
            m.reward.push(first.reward);
            m.discount.push(first.discount);
            for &(pr, st) in &outs {
                if pr <= 0.0 {
                    continue;
                }
                let t = intern(&mut m, st.next)?;
                m.target.push(t);
                m.prob.push(pr);
            }
            m.choice_start.push(m.target.len() as u32);
        }
        m.state_start.push(m.action.len() as u32);
    }
    Ok(m)
}

/// Which choices of a product state [`enumerate`] keeps.
#[derive(Clone, Copy)]
enum Keep {
    /// Every action.
    All,
    /// The zero-cost ones ([`Product::free_actions`]: every action of a terminal state).
    Free,
    /// The zero-cost ones, none at a terminal state.
    FreeUnlessTerminal,
}

/// The reachable part of the engine's product from `initial` (relaxed: every action;
/// standard: only the allowed ones, so a rejecting sink has no choice).
pub fn explicit_product(
    p: &Product,
    initial: &[(u32, f64)],
    max_states: usize,
) -> Result<ExplicitModel, AnalysisError> {
    // `allowed`: the standard product forbids the violating moves.
    let keep = if p.mode == ProductMode::Standard {
        Keep::Free
    } else {
        Keep::All
    };
    enumerate(p, initial, keep, ModelKind::Product(p.mode), max_states)
}

/// The choices of the part of a product reachable from some start states that a predicate
/// on their outcome keeps, in compressed rows over explicit states numbered in breadth-first
/// order: the end-component graph of [`mec::decompose`](super::mec), without the rewards,
/// costs and probabilities an [`ExplicitModel`] also stores.
pub(crate) struct Moves {
    /// Product id of each explicit state.
    pub ids: Vec<u32>,
    /// Kept choices of state `x` are `state_start[x]..state_start[x + 1]`.
    pub state_start: Vec<u32>,
    /// Successors of kept choice `c` are `target[choice_start[c]..choice_start[c + 1]]`.
    pub choice_start: Vec<u32>,
    /// Successor states (explicit numbers).
    pub target: Vec<u32>,
    /// Acceptance marks of each kept choice.
    pub marks: Vec<u64>,
}

impl Moves {
    /// The part of `p` reachable from `starts` through its allowed pairs, with the pairs
    /// whose outcome `keep` accepts (a pair's cost and discount are those of every outcome).
    pub fn of(
        p: &Product,
        starts: &[u32],
        keep: impl Fn(&crate::product::Step) -> bool,
        max_states: usize,
    ) -> Result<Moves, AnalysisError> {
        let mut index = vec![UNREACHED; p.num_states() as usize];
        let mut m = Moves {
            ids: Vec::new(),
            state_start: vec![0],
            choice_start: vec![0],
            target: Vec::new(),
            marks: Vec::new(),
        };
        for &x in starts {
            if index[x as usize] == UNREACHED {
                index[x as usize] = m.ids.len() as u32;
                m.ids.push(x);
            }
        }
        let mut head = 0usize;
        while head < m.ids.len() {
            let x = m.ids[head];
            head += 1;
            let (_, len) = p.row(x);
            for u in (0..len as u32).filter(|&u| p.allowed(x, u)) {
                // None: no outcome yet; then whether the pair is kept.
                let mut kept = None;
                let (ids, target) = (&mut m.ids, &mut m.target);
                p.for_each_outcome(x, u, |pr, st| {
                    let k = *kept.get_or_insert_with(|| keep(&st));
                    if pr <= 0.0 {
                        return;
                    }
                    let slot = &mut index[st.next as usize];
                    if *slot == UNREACHED {
                        *slot = ids.len() as u32;
                        ids.push(st.next);
                    }
                    if k {
                        target.push(*slot);
                    }
                });
                if kept == Some(true) {
                    m.marks.push(p.action_marks(x, u));
                    m.choice_start.push(m.target.len() as u32);
                }
            }
            if m.ids.len() > max_states {
                return Err(AnalysisError::TooManyStates { limit: max_states });
            }
            m.state_start.push(m.marks.len() as u32);
        }
        Ok(m)
    }

    /// The end-component graph of the kept choices.
    pub fn graph(&self) -> super::mec::Graph<'_> {
        super::mec::Graph {
            state_start: &self.state_start,
            choice_start: &self.choice_start,
            target: &self.target,
            marks: &self.marks,
        }
    }
}

/// The standard product MDP × LDGBA without frontier, on which max Pr(φ) is computed.
///
/// States are (s, l, q); a choice pairs an MDP action with an automaton edge the real label
/// l enables (cost 0), or is an ε-jump that keeps (s, l). A state where no edge is enabled
/// has no choice: the run is rejected there.
#[derive(Clone, Debug)]
pub struct LdgbaProduct {
    /// The compiled plain-LDGBA product whose states the model numbers (one frontier value,
    /// so a state id is `sl · |Q| + q`).
    pub base: Product,
    /// The reachable part from the MDP's start state (each label, automaton start).
    pub model: ExplicitModel,
}

impl LdgbaProduct {
    /// Build and enumerate the product of a labeled MDP and a generalized Büchi automaton.
    pub fn new(mdp: &Mdp, aut: &Automaton, max_states: usize) -> Result<Self, AnalysisError> {
        LdgbaProduct::with_hard(mdp, aut, None, max_states)
    }

    /// The same with a hard task's monitor read alongside: a label it rejects ends the run
    /// unaccepted, so max Pr is that of φ and the hard task together.
    pub fn with_hard(
        mdp: &Mdp,
        aut: &Automaton,
        monitor: Option<&Automaton>,
        max_states: usize,
    ) -> Result<Self, AnalysisError> {
        LdgbaProduct::with_hard_shared(Arc::new(mdp.clone()), aut, monitor, max_states)
    }

    /// [`LdgbaProduct::with_hard`] of a shared MDP: a normalized one is not copied.
    pub fn with_hard_shared(
        mdp: Arc<Mdp>,
        aut: &Automaton,
        monitor: Option<&Automaton>,
        max_states: usize,
    ) -> Result<Self, AnalysisError> {
        let base = Product::plain_ldgba_of(mdp, aut, monitor)?;
        LdgbaProduct::enumerate(base, max_states)
    }

    /// The LDGBA product of an engine product's MDP, automaton and hard task: the same as
    /// [`LdgbaProduct::with_hard`] of them, but it shares the product's normalized MDP.
    pub fn of_product(p: &Product, max_states: usize) -> Result<Self, AnalysisError> {
        LdgbaProduct::enumerate(p.plain_ldgba()?, max_states)
    }

    /// The reachable part of a compiled plain-LDGBA product.
    fn enumerate(base: Product, max_states: usize) -> Result<Self, AnalysisError> {
        let initial = product_start(&base);
        let model = enumerate(
            &base,
            &initial,
            // A state whose label the hard task rejects has no choice: the run is rejected.
            Keep::FreeUnlessTerminal,
            ModelKind::Ldgba,
            max_states,
        )?;
        Ok(LdgbaProduct { base, model })
    }

    /// `(MDP state, label index, automaton state)` of explicit state `i`.
    pub fn decode(&self, i: u32) -> (u32, u32, u32) {
        let parts = self.base.decode(self.model.ids[i as usize]);
        (parts.s, parts.label, parts.q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::product::{RewardConfig, DEFAULT_MAX_PAIRS};
    use crate::{translate, TranslateOptions};

    fn two_state_mdp() -> Mdp {
        use crate::mdp::{Choice, Transition};
        // State 0 (label a) with "go" to 1 with 0.5, else stay; state 1 has labels {} / {a}.
        Mdp::new(
            vec!["a".into()],
            vec!["s0".into(), "s1".into()],
            vec!["go".into()],
            vec![
                vec![Choice {
                    action: 0,
                    transitions: vec![
                        Transition { next: 0, prob: 0.5 },
                        Transition { next: 1, prob: 0.5 },
                    ],
                }],
                vec![Choice {
                    action: 0,
                    transitions: vec![Transition { next: 1, prob: 1.0 }],
                }],
            ],
            vec![vec![(1, 1.0)], vec![(0, 0.25), (1, 0.75)]],
            0,
        )
    }

    #[test]
    fn ldgba_product_keeps_only_enabled_edges_and_marks() {
        let aut = translate("G a", &TranslateOptions::default()).unwrap();
        let lp = LdgbaProduct::new(&two_state_mdp(), &aut, 100).unwrap();
        let m = &lp.model;
        // (s0,a), (s1,{}), (s1,a): the state with the empty label has no enabled edge.
        assert_eq!(m.num_states(), 3);
        for x in 0..3u32 {
            let (s, l, _) = lp.decode(x);
            let n = m.choices(x).len();
            if s == 1 && lp.base.label_names(s, l).is_empty() {
                assert_eq!(n, 0);
            } else {
                assert!(n >= 1);
            }
            for c in m.choices(x) {
                assert_eq!(m.cost[c], 0);
                let total: f64 = m.successors(c).map(|(_, p)| p).sum();
                assert!((total - 1.0).abs() < 1e-12);
            }
        }
        assert_eq!(m.initial.len(), 1);
    }

    #[test]
    fn state_cap_is_a_clear_error() {
        let aut = translate("G a", &TranslateOptions::default()).unwrap();
        let err = LdgbaProduct::new(&two_state_mdp(), &aut, 2).unwrap_err();
        assert_eq!(err, AnalysisError::TooManyStates { limit: 2 });
        assert!(err.to_string().contains("more than 2 states"));
    }

    #[test]
    fn relaxed_product_has_every_move_and_the_frontier() {
        let aut = translate("GF a", &TranslateOptions::default()).unwrap();
        let p = Product::new(
            &two_state_mdp(),
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        )
        .unwrap();
        let m = explicit_product(&p, &product_start(&p), 1000).unwrap();
        for x in 0..m.num_states() as u32 {
            assert_eq!(m.choices(x).len(), p.row(m.ids[x as usize]).1);
        }
        assert!(m.cost.iter().any(|&w| w > 0) || aut.states[0].edges.len() == 1);
    }
}
