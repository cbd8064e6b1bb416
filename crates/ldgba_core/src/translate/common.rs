//! What the symmetric and the asymmetric construction share: the initial part (unfolded
//! formulas up to propositional equivalence, safety formulas sent straight to Q_D), the
//! choice of jump sources, GF-monitors, and the completion of acceptance marks.

use super::bdd::{Ref, FALSE, TRUE};
use super::ctx::Ctx;
use super::raw::{Raw, RawState};
use super::TranslateError;
use crate::automaton::sccs;
use crate::ltl::{Arena, FId, Node};
use rustc_hash::FxHashMap;
use std::hash::Hash;

/// Largest number of guess atoms per state; 2^n guesses are tried.
pub const MAX_GUESS_ATOMS: usize = 16;

/// Key of an accepting-part state of one construction.
pub trait AccKey: Clone + Eq + Hash {
    /// The key tracking a safety formula alone (no monitor, every set marked).
    fn safety(q: Ref) -> Self;
    /// Number of acceptance sets `0..n` the state's own monitors mark.
    fn own_sets(&self) -> u32;
}

/// The automaton under construction, with the formula or key behind each state.
pub struct Skeleton<K> {
    /// The automaton built so far.
    pub raw: Raw,
    /// Accepting-part key of each state (`None` for the initial part).
    pub keys: Vec<Option<K>>,
    init_index: FxHashMap<Ref, u32>,
    acc_index: FxHashMap<K, u32>,
    max_states: usize,
}

impl<K: AccKey> Skeleton<K> {
    /// An empty automaton that may grow to `max_states` states.
    pub fn new(max_states: usize) -> Self {
        Skeleton {
            raw: Raw::default(),
            keys: Vec::new(),
            init_index: FxHashMap::default(),
            acc_index: FxHashMap::default(),
            max_states,
        }
    }

    /// The error for a construction that outgrows its budget.
    pub fn limit(&self) -> TranslateError {
        TranslateError::StateLimit {
            limit: self.max_states,
        }
    }

    /// The state-limit error once the work budget is spent: the number of guesses and
    /// edges tried is not bounded by the states they create, so states alone do not stop
    /// a construction that dedups almost all of its work.
    pub fn check_work(&self, c: &Ctx) -> Result<(), TranslateError> {
        if c.bdd.exhausted() {
            return Err(self.limit());
        }
        Ok(())
    }

    fn new_state(&mut self, det: bool, key: Option<K>) -> Result<u32, TranslateError> {
        if self.raw.states.len() >= self.max_states {
            return Err(self.limit());
        }
        self.raw.states.push(RawState {
            det,
            ..Default::default()
        });
        self.keys.push(key);
        Ok(self.raw.states.len() as u32 - 1)
    }

    /// The accepting-part state of a key, created on first use.
    pub fn acc_state(&mut self, key: K) -> Result<u32, TranslateError> {
        if let Some(&i) = self.acc_index.get(&key) {
            return Ok(i);
        }
        let i = self.new_state(true, Some(key.clone()))?;
        self.acc_index.insert(key, i);
        Ok(i)
    }

    /// The state for an unfolded formula: safety formulas (no μ-operator) are tracked
    /// deterministically with every set marked, others start in the initial part.
    fn state_for(&mut self, c: &mut Ctx, q: Ref) -> Result<u32, TranslateError> {
        if q == TRUE || !c.state_has_mu(q) {
            return self.acc_state(K::safety(q));
        }
        if let Some(&i) = self.init_index.get(&q) {
            return Ok(i);
        }
        let i = self.new_state(false, None)?;
        self.init_index.insert(q, i);
        Ok(i)
    }

    /// Build the initial part from the start formula `f` (jumps come later).
    pub fn explore_initial(&mut self, c: &mut Ctx, f: FId) -> Result<(), TranslateError> {
        let start = c.unfold(f);
        self.raw.initial = self.state_for(c, start)?;
        let mut formula_of: FxHashMap<u32, Ref> = FxHashMap::default();
        for (&q, &i) in &self.init_index {
            formula_of.insert(i, q);
        }
        let mut work: Vec<u32> = formula_of.keys().copied().collect();
        while let Some(i) = work.pop() {
            self.check_work(c)?;
            let q = formula_of[&i];
            for (guard, residual) in c.split(q) {
                self.check_work(c)?;
                let next = c.successor(residual);
                if next == FALSE {
                    continue;
                }
                let known = self.init_index.contains_key(&next);
                let t = self.state_for(c, next)?;
                if !known && !self.raw.states[t as usize].det {
                    formula_of.insert(t, next);
                    work.push(t);
                }
                let mut edges = std::mem::take(&mut self.raw.states[i as usize].edges);
                Raw::add_edge(&mut c.bdd, &mut edges, guard, t, 0);
                self.raw.states[i as usize].edges = edges;
            }
        }
        Ok(())
    }

    /// Initial-part states that may jump, with their formulas, in state order: those on a
    /// cycle of the initial part (a run staying in Q_N ends in such a cycle) that mention a
    /// ν-operator (others are co-safety and reach the `tt` state on their own).
    pub fn jump_sources(&self, c: &mut Ctx) -> Vec<(Ref, u32)> {
        let n = self.raw.states.len();
        let det: Vec<bool> = self.raw.states.iter().map(|s| s.det).collect();
        let comp = sccs(n, |v| {
            self.raw.states[v]
                .edges
                .iter()
                .map(|e| e.target as usize)
                .filter(|&t| !det[t])
                .collect::<Vec<_>>()
        });
        let mut nontransient = vec![false; n];
        for (v, st) in self.raw.states.iter().enumerate() {
            for e in &st.edges {
                if comp[v] == comp[e.target as usize] {
                    nontransient[v] = true;
                }
            }
        }
        let mut inits: Vec<(Ref, u32)> = self.init_index.iter().map(|(&q, &i)| (q, i)).collect();
        inits.sort_unstable_by_key(|&(_, i)| i);
        inits.retain(|&(q, i)| nontransient[i as usize] && c.state_has_nu(q));
        inits
    }

    /// Set the ε-jumps of an initial-part state.
    pub fn set_jumps(&mut self, state: u32, mut targets: Vec<u32>) {
        targets.sort_unstable();
        targets.dedup();
        self.raw.states[state as usize].eps = targets;
    }

    /// Sets beyond a state's own monitors are satisfied trivially: mark them on every edge.
    pub fn resolve_marks(&mut self) -> Result<(), TranslateError> {
        let k = self
            .keys
            .iter()
            .flatten()
            .map(|key| key.own_sets())
            .max()
            .unwrap_or(0)
            .max(1);
        if k > 64 {
            return Err(TranslateError::TooManySets { count: k as usize });
        }
        self.raw.num_sets = k;
        let all = self.raw.all_sets();
        for (st, key) in self.raw.states.iter_mut().zip(&self.keys) {
            if let Some(key) = key {
                let own = low_bits(key.own_sets());
                for e in &mut st.edges {
                    e.marks |= all & !own;
                }
            }
        }
        Ok(())
    }
}

/// The mask of bits `0..n`.
pub fn low_bits(n: u32) -> u64 {
    if n >= 64 {
        u64::MAX
    } else {
        (1u64 << n) - 1
    }
}

/// GF-monitors: a monitor `(current, reset)` for `GF c` tracks `F c` from its last reset
/// (`reset` is the unfolding of `F c`), marks its set when `current` is met, and resets.
pub struct GfMonitors {
    round_robin: bool,
    stateless: FxHashMap<Ref, bool>,
}

/// Monitors after one letter, their marks, and the next round-robin turn.
pub type GfStep = (Vec<(Ref, Ref)>, u64, u32);

impl GfMonitors {
    /// With `round_robin`, monitors that need more than one state run one at a time (each
    /// still marks its own set), which keeps the accepting part linear instead of a product.
    pub fn new(round_robin: bool) -> Self {
        GfMonitors {
            round_robin,
            stateless: FxHashMap::default(),
        }
    }

    /// Step monitors on a letter, given each monitor's residual for it; monitor `j` marks
    /// bit `first + j`. `None` when a monitor's requirement failed.
    pub fn step(
        &mut self,
        c: &mut Ctx,
        monitors: &[(Ref, Ref)],
        residuals: &[Ref],
        turn: u32,
        first: u32,
    ) -> Option<GfStep> {
        // Rank of each monitor among the multi-state ones (None: single-state, always on).
        let mut ranks = Vec::with_capacity(monitors.len());
        let mut n_multi = 0u32;
        for &(_, reset) in monitors {
            if self.round_robin && !self.is_stateless(c, reset) {
                ranks.push(Some(n_multi));
                n_multi += 1;
            } else {
                ranks.push(None);
            }
        }
        let mut marks = 0u64;
        let mut next_turn = turn;
        let mut out = Vec::with_capacity(monitors.len());
        for (j, &(_, reset)) in monitors.iter().enumerate() {
            if ranks[j].is_some_and(|r| r != turn) {
                out.push((reset, reset));
            } else if residuals[j] == TRUE {
                marks |= 1 << (first + j as u32);
                out.push((reset, reset));
                if ranks[j].is_some() {
                    next_turn = (turn + 1) % n_multi;
                }
            } else if residuals[j] == FALSE {
                return None;
            } else {
                out.push((c.successor(residuals[j]), reset));
            }
        }
        Some((out, marks, next_turn))
    }

    /// Whether a GF-monitor never leaves its reset state (e.g. the one of `GF a`).
    fn is_stateless(&mut self, c: &mut Ctx, reset: Ref) -> bool {
        if let Some(&b) = self.stateless.get(&reset) {
            return b;
        }
        let mut b = true;
        for (_, res) in c.split(reset) {
            if res != TRUE && c.successor(res) != reset {
                b = false;
                break;
            }
        }
        self.stateless.insert(reset, b);
        b
    }
}

/// A simpler `c'` with `GF c' ≡ GF c`: drop leading `F` and `X`, `GF(a U b) = GF b`,
/// `GF(a M b) = GF(a & b)`.
pub fn gf_body(arena: &mut Arena, mut c: FId) -> FId {
    loop {
        c = match *arena.node(c) {
            Node::Finally(g) | Node::Next(g) => g,
            Node::Until(_, h) => h,
            Node::StrongRelease(g, h) => arena.and2(g, h),
            _ => return c,
        };
    }
}

/// The items whose bit is set in `mask`.
pub fn pick(items: &[FId], mask: u32) -> Vec<FId> {
    items
        .iter()
        .enumerate()
        .filter(|(i, _)| mask >> i & 1 == 1)
        .map(|(_, &f)| f)
        .collect()
}
