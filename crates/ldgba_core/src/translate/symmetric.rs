//! The symmetric LDGBA construction of Esparza, Křetínský and Sickert (J. ACM 2020).
//!
//! Initial part: states are unfolded formulas up to propositional equivalence, stepped by the
//! after-function. From states of non-transient SCCs the automaton may jump, for each guess
//! (X, Y) of μ-subformulas true infinitely often and ν-subformulas true almost always, into a
//! deterministic accepting part that checks the master theorem's three conditions: a safety
//! monitor for `q[X]_ν ∧ ⋀_{ψ∈Y} G(ψ[X]_ν)` and one GF-monitor per `ψ ∈ X` for
//! `GF(ψ[Y]_μ)`, each monitor with its own acceptance set.

use super::bdd::{Ref, FALSE, TRUE};
use super::ctx::Ctx;
use super::raw::{Raw, RawState};
use super::TranslateError;
use crate::automaton::sccs;
use crate::ltl::{FId, Node};
use rustc_hash::FxHashMap;

/// Key of an accepting-part state: the safety monitor and the GF monitors `(current, reset)`.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
struct AccKey {
    safety: Ref,
    monitors: Vec<(Ref, Ref)>,
    /// With round-robin monitors: which multi-state monitor is active.
    turn: u32,
}

/// Largest number of guess atoms per state; 2^n guesses are tried.
const MAX_GUESS_ATOMS: usize = 16;

struct Builder<'c, 'a> {
    c: &'c mut Ctx<'a>,
    raw: Raw,
    init_index: FxHashMap<Ref, u32>,
    acc_index: FxHashMap<AccKey, u32>,
    acc_keys: Vec<Option<AccKey>>,
    max_states: usize,
    round_robin: bool,
    stateless: FxHashMap<Ref, bool>,
}

/// Build the LDGBA of an NNF formula; marks are final (`num_sets` sets, at least one).
///
/// With `round_robin`, GF-monitors that need more than one state run one at a time (each
/// still marks its own set), which keeps the accepting part linear instead of a product.
pub fn build(
    c: &mut Ctx,
    f: FId,
    max_states: usize,
    round_robin: bool,
) -> Result<Raw, TranslateError> {
    let mut b = Builder {
        c,
        raw: Raw::default(),
        init_index: FxHashMap::default(),
        acc_index: FxHashMap::default(),
        acc_keys: Vec::new(),
        max_states,
        round_robin,
        stateless: FxHashMap::default(),
    };
    let start = b.c.unfold(f);
    b.raw.initial = b.state_for(start)?;
    b.explore_initial()?;
    b.add_jumps()?;
    b.explore_accepting()?;
    b.resolve_marks();
    Ok(b.raw)
}

impl Builder<'_, '_> {
    fn new_state(&mut self, det: bool, key: Option<AccKey>) -> Result<u32, TranslateError> {
        if self.raw.states.len() >= self.max_states {
            return Err(TranslateError::StateLimit {
                limit: self.max_states,
            });
        }
        self.raw.states.push(RawState {
            det,
            ..Default::default()
        });
        self.acc_keys.push(key);
        Ok(self.raw.states.len() as u32 - 1)
    }

    /// The state for an unfolded formula: safety formulas (no μ-operator) are tracked
    /// deterministically with every set marked, others start in the initial part.
    fn state_for(&mut self, q: Ref) -> Result<u32, TranslateError> {
        if q == TRUE || !self.c.state_has_mu(q) {
            return self.acc_state(AccKey {
                safety: q,
                monitors: vec![],
                turn: 0,
            });
        }
        if let Some(&i) = self.init_index.get(&q) {
            return Ok(i);
        }
        let i = self.new_state(false, None)?;
        self.init_index.insert(q, i);
        Ok(i)
    }

    fn acc_state(&mut self, key: AccKey) -> Result<u32, TranslateError> {
        if let Some(&i) = self.acc_index.get(&key) {
            return Ok(i);
        }
        let i = self.new_state(true, Some(key.clone()))?;
        self.acc_index.insert(key, i);
        Ok(i)
    }

    fn explore_initial(&mut self) -> Result<(), TranslateError> {
        let mut formula_of: FxHashMap<u32, Ref> = FxHashMap::default();
        for (&q, &i) in &self.init_index {
            formula_of.insert(i, q);
        }
        let mut work: Vec<u32> = formula_of.keys().copied().collect();
        while let Some(i) = work.pop() {
            let q = formula_of[&i];
            for (guard, residual) in self.c.split(q) {
                let next = self.c.successor(residual);
                if next == FALSE {
                    continue;
                }
                let known = self.init_index.contains_key(&next);
                let t = self.state_for(next)?;
                if !known && !self.raw.states[t as usize].det {
                    formula_of.insert(t, next);
                    work.push(t);
                }
                let mut edges = std::mem::take(&mut self.raw.states[i as usize].edges);
                Raw::add_edge(&mut self.c.bdd, &mut edges, guard, t, 0);
                self.raw.states[i as usize].edges = edges;
            }
        }
        Ok(())
    }

    fn add_jumps(&mut self) -> Result<(), TranslateError> {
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
        for (q, i) in inits {
            if !nontransient[i as usize] || !self.c.state_has_nu(q) {
                continue;
            }
            let targets = self.jumps(q)?;
            let st = &mut self.raw.states[i as usize];
            st.eps = targets;
            st.eps.sort_unstable();
            st.eps.dedup();
        }
        Ok(())
    }

    /// One accepting-part state per useful guess (X, Y) at state `q`.
    fn jumps(&mut self, q: Ref) -> Result<Vec<u32>, TranslateError> {
        let (xc, yc) = self.c.candidates(q);
        if xc.len() + yc.len() > MAX_GUESS_ATOMS {
            return Err(TranslateError::StateLimit {
                limit: self.max_states,
            });
        }
        let ycg: Vec<FId> = yc
            .iter()
            .copied()
            .filter(|&g| matches!(self.c.arena.node(g), Node::Globally(_)))
            .collect();
        let mut out = Vec::new();
        for xmask in 0u32..(1 << xc.len()) {
            let xs: Vec<FId> = pick(&xc, xmask);
            'guess: for ymask in 0u32..(1 << yc.len()) {
                let ys: Vec<FId> = pick(&yc, ymask);
                let gfalse: Vec<FId> = ycg
                    .iter()
                    .copied()
                    .filter(|g| ys.binary_search(g).is_err())
                    .collect();
                let mut nu_memo = FxHashMap::default();
                let mut safety = self
                    .c
                    .map_atoms(q, |c, a| c.rewrite_nu(a, &xs, &gfalse, &mut nu_memo));
                if safety == FALSE {
                    continue 'guess;
                }
                for &psi in &ys {
                    let body = self.c.rewrite_nu(psi, &xs, &gfalse, &mut nu_memo);
                    let g = self.c.arena.globally(body);
                    let u = self.c.unfold(g);
                    safety = self.c.bdd.and(safety, u);
                    if safety == FALSE {
                        continue 'guess;
                    }
                }
                let mut mu_memo = FxHashMap::default();
                let mut monitors = Vec::new();
                for &psi in &xs {
                    let c = self.c.rewrite_mu(psi, &ys, &mut mu_memo);
                    let c = self.gf_body(c);
                    if c == self.c.arena.ff() {
                        continue 'guess;
                    }
                    if c == self.c.arena.tt() {
                        continue;
                    }
                    let fc = self.c.arena.finally(c);
                    let reset = self.c.unfold(fc);
                    monitors.push((reset, reset));
                }
                monitors.sort_unstable();
                monitors.dedup();
                let t = self.acc_state(AccKey {
                    safety,
                    monitors,
                    turn: 0,
                })?;
                out.push(t);
            }
        }
        Ok(out)
    }

    /// A simpler `c'` with `GF c' ≡ GF c`: drop leading `F` and `X`, `GF(a U b) = GF b`,
    /// `GF(a M b) = GF(a & b)`.
    fn gf_body(&mut self, mut c: FId) -> FId {
        loop {
            c = match *self.c.arena.node(c) {
                Node::Finally(g) | Node::Next(g) => g,
                Node::Until(_, h) => h,
                Node::StrongRelease(g, h) => self.c.arena.and2(g, h),
                _ => return c,
            };
        }
    }

    fn explore_accepting(&mut self) -> Result<(), TranslateError> {
        let mut i = 0usize;
        while i < self.raw.states.len() {
            let Some(key) = self.acc_keys[i].clone() else {
                i += 1;
                continue;
            };
            let mut fs = vec![key.safety];
            fs.extend(key.monitors.iter().map(|m| m.0));
            // Rank of each monitor among the multi-state ones (None: single-state).
            let mut ranks = Vec::with_capacity(key.monitors.len());
            let mut n_multi = 0u32;
            for &(_, reset) in &key.monitors {
                if self.round_robin && !self.is_stateless(reset) {
                    ranks.push(Some(n_multi));
                    n_multi += 1;
                } else {
                    ranks.push(None);
                }
            }
            let mut edges = Vec::new();
            for (guard, res) in self.c.split_many(&fs) {
                let safety = self.c.successor(res[0]);
                if safety == FALSE {
                    continue;
                }
                let mut marks = 0u64;
                let mut turn = key.turn;
                let mut monitors = Vec::with_capacity(key.monitors.len());
                for (j, &(_, reset)) in key.monitors.iter().enumerate() {
                    if ranks[j].is_some_and(|r| r != key.turn) {
                        monitors.push((reset, reset));
                    } else if res[j + 1] == TRUE {
                        marks |= 1 << j;
                        monitors.push((reset, reset));
                        if ranks[j].is_some() {
                            turn = (key.turn + 1) % n_multi;
                        }
                    } else {
                        monitors.push((self.c.successor(res[j + 1]), reset));
                    }
                }
                let t = self.acc_state(AccKey {
                    safety,
                    monitors,
                    turn,
                })?;
                Raw::add_edge(&mut self.c.bdd, &mut edges, guard, t, marks);
            }
            self.raw.states[i].edges = edges;
            i += 1;
        }
        Ok(())
    }

    /// Whether a GF-monitor never leaves its reset state (e.g. the one of `GF a`).
    fn is_stateless(&mut self, reset: Ref) -> bool {
        if let Some(&b) = self.stateless.get(&reset) {
            return b;
        }
        let mut b = true;
        for (_, res) in self.c.split(reset) {
            if res != TRUE && self.c.successor(res) != reset {
                b = false;
                break;
            }
        }
        self.stateless.insert(reset, b);
        b
    }

    /// Sets beyond a state's own monitors are satisfied trivially: mark them on every edge.
    fn resolve_marks(&mut self) {
        let k = self
            .acc_keys
            .iter()
            .flatten()
            .map(|key| key.monitors.len())
            .max()
            .unwrap_or(0)
            .max(1);
        self.raw.num_sets = k as u32;
        let all = self.raw.all_sets();
        for (st, key) in self.raw.states.iter_mut().zip(&self.acc_keys) {
            if let Some(key) = key {
                let own = (1u64 << key.monitors.len()) - 1;
                for e in &mut st.edges {
                    e.marks |= all & !own;
                }
            }
        }
    }
}

fn pick(items: &[FId], mask: u32) -> Vec<FId> {
    items
        .iter()
        .enumerate()
        .filter(|(i, _)| mask >> i & 1 == 1)
        .map(|(_, &f)| f)
        .collect()
}
