//! Numbering, action decoding and sampled steps of the compiled product.

use super::allowed::FreeActions;
use super::build::{Product, StateParts, Step, DEAD};
use super::config::ProductMode;
use rand::Rng;

/// The result of a transition computed from state parts (the trainer's fast path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moved {
    /// Next (state, label) index.
    pub sl: u32,
    /// Next automaton state.
    pub q: u32,
    /// Next frontier.
    pub frontier: u64,
    /// Reward of the move.
    pub reward: f64,
    /// Discount of the move.
    pub discount: f64,
    /// Violation cost.
    pub cost: u32,
    /// Whether the move earned.
    pub earned: bool,
    /// Whether the move completed a round.
    pub round: bool,
    /// Whether the move ends the episode (the hard task rejected the label).
    pub terminal: bool,
}

/// What an action index of a product state stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionKind {
    /// MDP action (index among the state's enabled actions) paired with an automaton move.
    Move {
        /// Index of the action among A(s).
        action: u32,
        /// Index of the move among the automaton state's edges.
        edge: u32,
    },
    /// ε-jump to an automaton state; the MDP does not move.
    Epsilon {
        /// Target automaton state.
        target: u32,
    },
}

/// Index of the bucket of the cumulative array `cum` (last entry ∞) that `r` falls in.
///
/// Counts the entries at or below `r` instead of scanning to the first one above it: the
/// same index (the array increases), but no branch depends on the random draw, so sampling
/// causes no branch mispredictions.
#[inline]
pub(crate) fn sample(cum: &[f64], r: f64) -> usize {
    let head = &cum[..cum.len().saturating_sub(1)];
    head.iter().map(|&c| (c <= r) as usize).sum()
}

impl Product {
    /// Number of product states (all (s, l, q, T) combinations, reachable or not).
    pub fn num_states(&self) -> u32 {
        self.sl_state.len() as u32 * self.n_q * self.n_t
    }

    /// Number of state-action pairs (length of a Q-table).
    pub fn num_pairs(&self) -> usize {
        self.block_start.last().copied().unwrap_or(0) as usize
    }

    /// Number of automaton states.
    pub fn num_automaton_states(&self) -> u32 {
        self.n_q
    }

    /// Number of MDP states.
    pub fn num_mdp_states(&self) -> u32 {
        self.act_start.len() as u32 - 1
    }

    /// AP names of label `label` of MDP state `s` (read from the MDP, whose label order the
    /// product's follows: a list per label kept in the product cost 1.9·10⁶ allocations).
    pub fn label_names(&self, s: u32, label: u32) -> Vec<String> {
        let bits = self
            .mdp
            .labels(s as usize)
            .get(label as usize)
            .map_or(0, |e| e.0);
        let aps = self.mdp.aps.iter().enumerate();
        aps.filter(|&(i, _)| bits >> i & 1 == 1)
            .map(|(_, a)| a.clone())
            .collect()
    }

    /// Probability of label `label` of MDP state `s` (its weight in the label distribution).
    pub fn label_probability(&self, s: u32, label: u32) -> f64 {
        let start = self.lab_start[s as usize] as usize;
        prob_of(&self.lab_cum, start, start + label as usize)
    }

    /// Number of labels of MDP state `s`.
    pub fn num_labels(&self, s: u32) -> u32 {
        self.lab_start[s as usize + 1] - self.lab_start[s as usize]
    }

    /// The MDP's start state.
    pub fn start_state(&self) -> u32 {
        self.s0
    }

    /// The automaton's start state.
    pub fn automaton_start(&self) -> u32 {
        self.q0
    }

    /// The (state, label) index and automaton state of product state `x` as one number,
    /// `sl · |Q| + q`: the same for every frontier, so it names a state of the frontierless
    /// product.
    pub fn block_of(&self, x: u32) -> u32 {
        x / self.n_t
    }

    /// Mask of all acceptance sets.
    pub fn all_sets(&self) -> u64 {
        self.all_sets
    }

    #[inline]
    fn t_index(&self, frontier: u64) -> u32 {
        if self.n_t == 1 {
            0
        } else {
            frontier as u32 - 1
        }
    }

    #[inline]
    pub(crate) fn frontier_of(&self, t: u32) -> u64 {
        if self.n_t == 1 {
            self.all_sets
        } else {
            t as u64 + 1
        }
    }

    /// Product state number of `(state-label index, q, frontier)`.
    #[inline]
    pub fn encode_sl(&self, sl: u32, q: u32, frontier: u64) -> u32 {
        (sl * self.n_q + q) * self.n_t + self.t_index(frontier)
    }

    /// Product state number of explicit parts (`None` if out of range).
    pub fn encode(&self, p: StateParts) -> Option<u32> {
        let s = p.s as usize;
        if s + 1 >= self.lab_start.len() || p.q >= self.n_q || p.hard >= self.n_h {
            return None;
        }
        let sl = self.lab_start[s] + p.label;
        if sl >= self.lab_start[s + 1] {
            return None;
        }
        if self.n_t > 1 && (p.frontier == 0 || p.frontier & !self.all_sets != 0) {
            return None;
        }
        Some(self.encode_sl(self.lift(sl, p.hard), p.q, p.frontier))
    }

    /// The product's `sl` index of (state-label pair `sl`, monitor state `h`).
    #[inline]
    pub(crate) fn lift(&self, sl: u32, h: u32) -> u32 {
        sl * self.n_h + h
    }

    /// Whether the hard task rejects the label of `sl`: every action there ends the episode.
    #[inline]
    pub fn is_dead_sl(&self, sl: u32) -> bool {
        !self.hard_next.is_empty() && self.hard_next[sl as usize] == DEAD
    }

    /// Whether product state `x` is terminal (its label violates the hard task).
    pub fn is_terminal(&self, x: u32) -> bool {
        self.is_dead_sl(x / self.n_t / self.n_q)
    }

    /// Number of states of the hard task's monitor (1 without a hard task).
    pub fn num_hard_states(&self) -> u32 {
        self.n_h
    }

    /// The parts of a product state.
    pub fn decode(&self, x: u32) -> StateParts {
        let t = x % self.n_t;
        let rest = x / self.n_t;
        let q = rest % self.n_q;
        let esl = rest / self.n_q;
        let s = self.sl_state[esl as usize];
        StateParts {
            s,
            label: esl / self.n_h - self.lab_start[s as usize],
            q,
            frontier: self.frontier_of(t),
            hard: esl % self.n_h,
        }
    }

    /// Offset and length of the Q-row of a product state.
    #[inline]
    pub fn row(&self, x: u32) -> (usize, usize) {
        let t = (x % self.n_t) as u64;
        let block = (x / self.n_t) as usize;
        let start = self.block_start[block];
        let len = (self.block_start[block + 1] - start) / self.n_t as u64;
        ((start + t * len) as usize, len as usize)
    }

    #[inline]
    pub(crate) fn n_moves(&self, q: u32) -> u32 {
        self.move_start[q as usize + 1] - self.move_start[q as usize]
    }

    /// Meaning of action `u` of state `x`.
    #[inline]
    pub fn action_kind(&self, x: u32, u: u32) -> ActionKind {
        let rest = x / self.n_t;
        let q = rest % self.n_q;
        let nm = self.n_moves(q);
        let sl = rest / self.n_q;
        let s = self.sl_state[sl as usize] as usize;
        let na = self.act_start[s + 1] - self.act_start[s];
        if u < na * nm {
            ActionKind::Move {
                action: u / nm,
                edge: u % nm,
            }
        } else {
            let e = self.eps_start[q as usize] + (u - na * nm);
            ActionKind::Epsilon {
                target: self.eps_target[e as usize],
            }
        }
    }

    /// Violation cost of action `u` in state `x` (0 for ε-jumps).
    #[inline]
    pub fn action_cost(&self, x: u32, u: u32) -> u32 {
        if self.is_terminal(x) {
            return 0;
        }
        match self.action_kind(x, u) {
            ActionKind::Epsilon { .. } => 0,
            ActionKind::Move { edge, .. } => {
                let rest = x / self.n_t;
                let q = rest % self.n_q;
                let sl = rest / self.n_q;
                let letter = self.lab_letter[sl as usize];
                let i = self.cost_start[q as usize] + letter * self.n_moves(q) + edge;
                self.cost[i as usize] as u32
            }
        }
    }

    /// The LDGBA marks of action `u` in `x`: its edge's (all of them, not only the
    /// frontier's); none for ε-jumps and at terminal states, where the hard task ended the run.
    pub fn action_marks(&self, x: u32, u: u32) -> u64 {
        match self.action_kind(x, u) {
            ActionKind::Move { edge, .. } if !self.is_terminal(x) => {
                let q = (x / self.n_t) % self.n_q;
                self.automaton.states[q as usize].edges[edge as usize].marks
            }
            _ => 0,
        }
    }

    /// Whether action `u` may be taken in `x` (the standard product forbids violations).
    #[inline]
    pub fn allowed(&self, x: u32, u: u32) -> bool {
        self.mode != ProductMode::Standard || self.action_cost(x, u) == 0
    }

    /// Whether `x` has no allowed action (the standard product's rejecting sink).
    pub fn is_sink(&self, x: u32) -> bool {
        let (_, len) = self.row(x);
        !(0..len as u32).any(|u| self.allowed(x, u))
    }

    /// The global action index (into `action_names`) of an MDP action of state `s`.
    pub fn global_action(&self, s: u32, action: u32) -> u32 {
        self.choice_action[(self.act_start[s as usize] + action) as usize]
    }

    /// A start state: the MDP's start (or a uniformly random state), a sampled label, the
    /// automaton's start state and the full frontier.
    pub fn sample_start<R: Rng>(&self, rng: &mut R, random_state: bool) -> u32 {
        let s = if random_state {
            rng.random_range(0..self.num_mdp_states())
        } else {
            self.s0
        };
        let sl = self.sample_label(rng, s);
        self.encode_sl(self.lift(sl, 0), self.q0, self.all_sets)
    }

    #[inline]
    fn sample_label<R: Rng>(&self, rng: &mut R, s: u32) -> u32 {
        let a = self.lab_start[s as usize] as usize;
        let b = self.lab_start[s as usize + 1] as usize;
        if b - a == 1 {
            a as u32
        } else {
            (a + sample(&self.lab_cum[a..b], rng.random::<f64>())) as u32
        }
    }

    /// Frontier update of docs/learning.md: `(new frontier, earned, round completed)`.
    #[inline]
    pub fn advance_frontier(&self, frontier: u64, marks: u64) -> (u64, bool, bool) {
        if self.n_t == 1 {
            return (
                self.all_sets,
                marks != 0,
                marks & self.all_sets == self.all_sets,
            );
        }
        super::frontier::advance(frontier, marks, self.all_sets)
    }

    /// Product state number, Q-row offset and row length of `(sl, q, frontier)`.
    #[inline]
    pub fn locate(&self, sl: u32, q: u32, frontier: u64) -> (u32, usize, u32) {
        let block = self.block(sl, q);
        let len = self.block_len[block];
        let t = self.t_index(frontier);
        let x = block as u32 * self.n_t + t;
        let off = self.block_start[block] as usize + t as usize * len as usize;
        (x, off, len)
    }

    /// A start state as parts `(sl, q, frontier)`.
    pub fn sample_start_parts<R: Rng>(&self, rng: &mut R, random_state: bool) -> (u32, u32, u64) {
        let s = if random_state {
            rng.random_range(0..self.num_mdp_states())
        } else {
            self.s0
        };
        (
            self.lift(self.sample_label(rng, s), 0),
            self.q0,
            self.all_sets,
        )
    }

    /// Number of zero-cost actions of `(sl, q)` (the allowed actions of the standard product).
    #[inline]
    pub fn free_count(&self, sl: u32, q: u32) -> u32 {
        if let Some(&[start, end, ..]) = self.allowed_start.get(self.block(sl, q)..) {
            return end - start;
        }
        self.free_count_by_shape(sl, q)
    }

    /// [`Product::free_count`] from the automaton's zero-cost moves.
    pub(super) fn free_count_by_shape(&self, sl: u32, q: u32) -> u32 {
        if self.is_dead_sl(sl) {
            return self.block_len[self.block(sl, q)];
        }
        let (na, nf, ne) = self.free_shape(sl, q);
        na * nf + ne
    }

    #[inline]
    fn free_shape(&self, sl: u32, q: u32) -> (u32, u32, u32) {
        let s = self.sl_state[sl as usize] as usize;
        let na = self.act_start[s + 1] - self.act_start[s];
        let fi = (q * self.n_letters + self.lab_letter[sl as usize]) as usize;
        let nf = self.free_start[fi + 1] - self.free_start[fi];
        let ne = self.eps_start[q as usize + 1] - self.eps_start[q as usize];
        (na, nf, ne)
    }

    /// The allowed actions of state `x` of the standard product (its zero-cost ones), in
    /// increasing order: what a greedy scan visits instead of testing every row entry.
    #[inline]
    pub fn free_actions(&self, x: u32) -> FreeActions<'_> {
        if !self.allowed_start.is_empty() {
            let b = (x / self.n_t) as usize;
            let (start, end) = (self.allowed_start[b], self.allowed_start[b + 1]);
            return FreeActions::Table(self.allowed[start as usize..end as usize].iter());
        }
        let (sl, q, _) = self.decode_raw(x);
        FreeActions::Shape {
            p: self,
            sl,
            q,
            r: 0..self.free_count_by_shape(sl, q),
        }
    }

    /// The block of `(sl, q)`: its index into `block_len`.
    #[inline]
    fn block(&self, sl: u32, q: u32) -> usize {
        (sl * self.n_q + q) as usize
    }

    /// The `r`-th zero-cost action of `(sl, q)`, `r < free_count(sl, q)`.
    #[inline]
    pub fn free_action(&self, sl: u32, q: u32, r: u32) -> u32 {
        if let Some(&start) = self.allowed_start.get(self.block(sl, q)) {
            return self.allowed[(start + r) as usize];
        }
        self.free_action_by_shape(sl, q, r)
    }

    /// [`Product::free_action`] from the automaton's zero-cost moves.
    pub(super) fn free_action_by_shape(&self, sl: u32, q: u32, r: u32) -> u32 {
        if self.is_dead_sl(sl) {
            return r;
        }
        let (na, nf, _) = self.free_shape(sl, q);
        let nm = self.n_moves(q);
        if r < na * nf {
            let fi = (q * self.n_letters + self.lab_letter[sl as usize]) as usize;
            let m = self.free_moves[self.free_start[fi] as usize + (r % nf) as usize];
            (r / nf) * nm + m
        } else {
            na * nm + (r - na * nf)
        }
    }

    /// Sample a transition of action `u` from `(sl, q, frontier)`.
    #[inline]
    pub fn transition<R: Rng>(&self, sl: u32, q: u32, frontier: u64, u: u32, rng: &mut R) -> Moved {
        if self.is_dead_sl(sl) {
            return self.terminal_effect(sl, q, frontier);
        }
        let s = self.sl_state[sl as usize] as usize;
        let first = self.act_start[s];
        let na = self.act_start[s + 1] - first;
        let nm = self.n_moves(q);
        if u >= na * nm {
            return self.jump_effect(sl, q, frontier, u - na * nm);
        }
        let c = (first + u / nm) as usize;
        let a = self.succ_start[c] as usize;
        let b = self.succ_start[c + 1] as usize;
        let s2 = if b - a == 1 {
            self.succ_state[a]
        } else {
            self.succ_state[a + sample(&self.succ_cum[a..b], rng.random::<f64>())]
        };
        let mut mv = self.edge_effect(sl, q, frontier, u % nm);
        mv.sl = self.next_sl(sl, self.sample_label(rng, s2));
        mv
    }

    /// The product's `sl` index after leaving `sl` for state-label pair `sl2`: the monitor
    /// reads the label of the state left (as the automaton does).
    #[inline]
    fn next_sl(&self, sl: u32, sl2: u32) -> u32 {
        if self.hard_next.is_empty() {
            sl2
        } else {
            self.lift(sl2, self.hard_next[sl as usize])
        }
    }

    /// Every action of a terminal state: the penalty, no future, nothing else.
    #[inline]
    fn terminal_effect(&self, sl: u32, q: u32, frontier: u64) -> Moved {
        let penalty = self.hard.as_ref().map_or(0.0, |h| h.1);
        Moved {
            sl,
            q,
            frontier,
            reward: -penalty,
            discount: 0.0,
            cost: 0,
            earned: false,
            round: false,
            terminal: true,
        }
    }

    /// Sample one step from state `x` with action `u`.
    #[inline]
    pub fn step<R: Rng>(&self, x: u32, u: u32, rng: &mut R) -> Step {
        let p = self.decode_raw(x);
        let mv = self.transition(p.0, p.1, p.2, u, rng);
        Step {
            next: self.encode_sl(mv.sl, mv.q, mv.frontier),
            reward: mv.reward,
            discount: mv.discount,
            cost: mv.cost,
            earned: mv.earned,
            round: mv.round,
            terminal: mv.terminal,
        }
    }

    /// `(sl, q, frontier)` of a product state.
    #[inline]
    fn decode_raw(&self, x: u32) -> (u32, u32, u64) {
        let rest = x / self.n_t;
        (
            rest / self.n_q,
            rest % self.n_q,
            self.frontier_of(x % self.n_t),
        )
    }

    /// Number of MDP actions of the state of `sl`.
    #[inline]
    pub(crate) fn num_actions_sl(&self, sl: u32) -> u32 {
        let s = self.sl_state[sl as usize] as usize;
        self.act_start[s + 1] - self.act_start[s]
    }

    /// Effect of automaton edge `edge` of `q` read under the label of `sl`: the target, the
    /// new frontier and the reward (the MDP successor is sampled or enumerated by the caller).
    #[inline]
    pub(crate) fn edge_effect(&self, sl: u32, q: u32, frontier: u64, edge: u32) -> Moved {
        let m = (self.move_start[q as usize] + edge) as usize;
        let letter = self.lab_letter[sl as usize];
        let nm = self.n_moves(q);
        let w = self.cost[(self.cost_start[q as usize] + letter * nm + edge) as usize] as u32;
        let (t2, earned, round) = self.advance_frontier(frontier, self.move_marks[m]);
        let (mut reward, discount) = self.reward.reward(earned, w);
        if self.mode == ProductMode::Rabin && self.move_rejecting[m] {
            reward -= self.reward.rabin_penalty();
        }
        Moved {
            sl,
            q: self.move_target[m],
            frontier: t2,
            reward,
            discount,
            cost: w,
            earned,
            round,
            terminal: false,
        }
    }

    /// Effect of an ε-jump: the automaton moves, nothing else changes, nothing is earned.
    #[inline]
    fn jump_effect(&self, sl: u32, q: u32, frontier: u64, k: u32) -> Moved {
        let e = self.eps_start[q as usize] + k;
        let (reward, discount) = self.reward.reward(false, 0);
        Moved {
            sl,
            q: self.eps_target[e as usize],
            frontier,
            reward,
            discount,
            cost: 0,
            earned: false,
            round: false,
            terminal: false,
        }
    }

    /// All outcomes of action `u` in `x` with their probabilities (for exact analysis).
    pub fn outcomes(&self, x: u32, u: u32) -> Vec<(f64, Step)> {
        let mut out = Vec::new();
        self.for_each_outcome(x, u, |pr, st| out.push((pr, st)));
        out
    }

    /// Call `f(probability, step)` for every outcome of action `u` in `x`, in the order of
    /// [`Product::outcomes`], without allocating: the exact analysis enumerates millions of
    /// pairs.
    #[inline]
    pub fn for_each_outcome(&self, x: u32, u: u32, mut f: impl FnMut(f64, Step)) {
        let (sl, q, frontier) = self.decode_raw(x);
        let to_step = |mv: Moved| Step {
            next: self.encode_sl(mv.sl, mv.q, mv.frontier),
            reward: mv.reward,
            discount: mv.discount,
            cost: mv.cost,
            earned: mv.earned,
            round: mv.round,
            terminal: mv.terminal,
        };
        if self.is_dead_sl(sl) {
            return f(1.0, to_step(self.terminal_effect(sl, q, frontier)));
        }
        let s = self.sl_state[sl as usize] as usize;
        let na = self.act_start[s + 1] - self.act_start[s];
        let nm = self.n_moves(q);
        if u >= na * nm {
            return f(1.0, to_step(self.jump_effect(sl, q, frontier, u - na * nm)));
        }
        let c = (self.act_start[s] + u / nm) as usize;
        let effect = self.edge_effect(sl, q, frontier, u % nm);
        let (a, b) = (self.succ_start[c] as usize, self.succ_start[c + 1] as usize);
        for i in a..b {
            let p_s = prob_of(&self.succ_cum, a, i);
            let s2 = self.succ_state[i] as usize;
            let (la, lb) = (self.lab_start[s2] as usize, self.lab_start[s2 + 1] as usize);
            for j in la..lb {
                let p_l = prob_of(&self.lab_cum, la, j);
                let mv = Moved {
                    sl: self.next_sl(sl, j as u32),
                    ..effect
                };
                f(p_s * p_l, to_step(mv));
            }
        }
    }
}

/// Probability of bucket `i` of a cumulative array starting at `start` (last bucket is ∞).
fn prob_of(cum: &[f64], start: usize, i: usize) -> f64 {
    let prev = if i == start { 0.0 } else { cum[i - 1] };
    let cur = cum[i];
    if cur.is_infinite() {
        1.0 - prev
    } else {
        cur - prev
    }
}

#[cfg(test)]
mod tests {
    use super::sample;
    use proptest::prelude::*;

    /// The scan this sampler replaced, as the reference.
    fn scan(cum: &[f64], r: f64) -> usize {
        let mut i = 0;
        while i + 1 < cum.len() && cum[i] <= r {
            i += 1;
        }
        i
    }

    fn cumulative(w: &[f64]) -> Vec<f64> {
        let total: f64 = w.iter().sum();
        let mut acc = 0.0;
        let mut out: Vec<f64> = w
            .iter()
            .map(|x| {
                acc += x / total;
                acc
            })
            .collect();
        *out.last_mut().unwrap() = f64::INFINITY;
        out
    }

    #[test]
    fn buckets_of_the_slippery_move() {
        let cum = cumulative(&[0.02, 0.92, 0.02, 0.02, 0.02]);
        assert_eq!(sample(&cum, 0.0), 0);
        assert_eq!(sample(&cum, 0.0199), 0);
        assert_eq!(sample(&cum, 0.5), 1);
        assert_eq!(sample(&cum, 0.95), 2);
        assert_eq!(sample(&cum, 0.999_999), 4);
        assert_eq!(sample(&[f64::INFINITY], 0.7), 0);
    }

    proptest! {
        #[test]
        fn same_index_as_the_scan(
            w in prop::collection::vec(0.0f64..10.0, 1..12),
            r in 0.0f64..1.0,
        ) {
            prop_assume!(w.iter().sum::<f64>() > 1e-6);
            let cum = cumulative(&w);
            let i = sample(&cum, r);
            prop_assert_eq!(i, scan(&cum, r));
            prop_assert!(i < w.len());
            // A bucket of probability 0 is never drawn (except the catch-all last one).
            prop_assert!(w[i] > 0.0 || i + 1 == w.len());
        }
    }
}
