//! Maximal reachability probabilities by interval value iteration, and a maximizing
//! memoryless scheduler (docs/analysis.md).
//!
//! Plain value iteration from below converges but never says how far it is from the limit,
//! and from above it can stall inside end components. So: the states with probability 0
//! (cannot reach the target) and 1 (the prob-1 attractor) are fixed by graph analysis, the
//! maximal end components of the remaining states are collapsed into single nodes (their
//! internal choices dropped), and on that quotient, which has no end component left, lower
//! and upper bounds both converge to the value; iteration stops when they are 2ε apart.

use super::explicit::ExplicitModel;
use super::mec::mec_decomposition;
use std::collections::VecDeque;

/// Default precision ε: the reported value is within ε of the truth (up to rounding).
pub const DEFAULT_EPSILON: f64 = 1e-9;

/// Result of a maximal reachability computation.
#[derive(Clone, Debug)]
pub struct Reachability {
    /// Lower bound of the maximal probability per state.
    pub lower: Vec<f64>,
    /// Upper bound per state.
    pub upper: Vec<f64>,
    /// States whose maximal probability is 1 (the prob-1 attractor of the target).
    pub prob1: Vec<bool>,
    /// States that cannot reach the target at all.
    pub prob0: Vec<bool>,
    /// Gauss–Seidel sweeps over the quotient.
    pub sweeps: usize,
    /// Whether upper − lower ≤ 2ε everywhere when the iteration stopped.
    pub converged: bool,
    /// A maximizing choice per state (index into the model's choices; `u32::MAX` for a
    /// state without choice). Target states get their first choice: what to do *inside* the
    /// target is the caller's business.
    pub strategy: Vec<u32>,
}

impl Reachability {
    /// Midpoint of the bounds of state `x`: within ε of the value once converged.
    pub fn value(&self, x: u32) -> f64 {
        0.5 * (self.lower[x as usize] + self.upper[x as usize])
    }
}

/// Predecessor lists `(state, choice)` per state, as CSR arrays.
struct Preds {
    start: Vec<u32>,
    entries: Vec<(u32, u32)>,
}

fn predecessors(m: &ExplicitModel) -> Preds {
    let n = m.num_states();
    let mut count = vec![0u32; n + 1];
    for &t in &m.target {
        count[t as usize + 1] += 1;
    }
    for i in 0..n {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut entries = vec![(0u32, 0u32); m.target.len()];
    for x in 0..n as u32 {
        for c in m.choices(x) {
            for &t in m.targets(c) {
                entries[fill[t as usize] as usize] = (x, c as u32);
                fill[t as usize] += 1;
            }
        }
    }
    Preds {
        start: count,
        entries,
    }
}

impl Preds {
    fn of(&self, t: u32) -> &[(u32, u32)] {
        &self.entries[self.start[t as usize] as usize..self.start[t as usize + 1] as usize]
    }
}

/// States from which some scheduler reaches `target` with positive probability.
pub fn can_reach(m: &ExplicitModel, target: &[bool]) -> Vec<bool> {
    can_reach_with(m, target, &predecessors(m))
}

fn can_reach_with(m: &ExplicitModel, target: &[bool], preds: &Preds) -> Vec<bool> {
    let mut seen = target.to_vec();
    let mut queue: Vec<u32> = (0..m.num_states() as u32)
        .filter(|&x| target[x as usize])
        .collect();
    while let Some(t) = queue.pop() {
        for &(x, _) in preds.of(t) {
            if !seen[x as usize] {
                seen[x as usize] = true;
                queue.push(x);
            }
        }
    }
    seen
}

/// States from which some scheduler reaches `target` with probability 1 (the standard
/// nested fixpoint: shrink a candidate set to the states that can reach the target through
/// choices that never leave the candidate set).
pub fn prob1_states(m: &ExplicitModel, target: &[bool]) -> Vec<bool> {
    let preds = predecessors(m);
    let can = can_reach_with(m, target, &preds);
    prob1_with(m, target, &preds, can).0
}

/// [`prob1_states`] from the states that can reach `target` (the first candidate set), and
/// for each of them but the targets the choice by which the last round reached it
/// (`u32::MAX` elsewhere).
///
/// Those choices are an almost-sure strategy: each stays in the set, and each reaches, with
/// positive probability, a state the round had reached before (the attractor strategy).
fn prob1_with(
    m: &ExplicitModel,
    target: &[bool],
    preds: &Preds,
    can: Vec<bool>,
) -> (Vec<bool>, Vec<u32>) {
    let n = m.num_states();
    let mut u = can;
    let mut via = vec![u32::MAX; n];
    loop {
        let mut r = target.to_vec();
        via.fill(u32::MAX);
        let mut queue: Vec<u32> = (0..n as u32).filter(|&x| target[x as usize]).collect();
        while let Some(t) = queue.pop() {
            for &(x, c) in preds.of(t) {
                if r[x as usize] || !u[x as usize] {
                    continue;
                }
                if m.targets(c as usize).iter().all(|&y| u[y as usize]) {
                    r[x as usize] = true;
                    via[x as usize] = c;
                    queue.push(x);
                }
            }
        }
        if r == u {
            return (u, via);
        }
        u = r;
    }
}

/// No quotient node: the state is decided (probability 0 or 1).
const NONE: u32 = u32::MAX;

/// The undecided states with every MEC collapsed to one node, nodes numbered in sweep order
/// (by distance to the target), and each node's choices that leave its MEC.
struct Quotient {
    node: Vec<u32>,
    node_start: Vec<u32>,
    node_choices: Vec<u32>,
}

impl Quotient {
    fn of(m: &ExplicitModel, target: &[bool], preds: &Preds, maybe: &[bool]) -> Quotient {
        let n = m.num_states();
        if !maybe.contains(&true) {
            // Everything decided by the graph: no end components to find, no order to sweep.
            return Quotient {
                node: vec![NONE; n],
                node_start: vec![0],
                node_choices: Vec::new(),
            };
        }
        let mut node = vec![NONE; n];
        let mut internal = vec![false; m.num_choices()];
        let mut n_nodes = 0u32;
        for mec in mec_decomposition(m, Some(maybe)) {
            for &x in &mec.states {
                node[x as usize] = n_nodes;
            }
            for &c in &mec.choices {
                internal[c as usize] = true;
            }
            n_nodes += 1;
        }
        for x in 0..n {
            if maybe[x] && node[x] == NONE {
                node[x] = n_nodes;
                n_nodes += 1;
            }
        }
        // Ordered by distance to the target so that Gauss–Seidel sweeps carry values
        // outwards in one pass where the graph allows.
        let order = bfs_order(m, target, preds, maybe);
        let mut per_node: Vec<Vec<u32>> = vec![Vec::new(); n_nodes as usize];
        for x in 0..n as u32 {
            if maybe[x as usize] {
                let k = node[x as usize] as usize;
                per_node[k].extend(m.choices(x).filter(|&c| !internal[c]).map(|c| c as u32));
            }
        }
        let mut node_order: Vec<u32> = Vec::with_capacity(n_nodes as usize);
        let mut placed = vec![false; n_nodes as usize];
        for &x in &order {
            let k = node[x as usize];
            if !placed[k as usize] {
                placed[k as usize] = true;
                node_order.push(k);
            }
        }
        // Renumber nodes in sweep order.
        let mut renum = vec![0u32; n_nodes as usize];
        for (i, &k) in node_order.iter().enumerate() {
            renum[k as usize] = i as u32;
        }
        for x in node.iter_mut().filter(|x| **x != NONE) {
            *x = renum[*x as usize];
        }
        let mut node_start = vec![0u32; n_nodes as usize + 1];
        let mut node_choices: Vec<u32> = Vec::new();
        for (i, &k) in node_order.iter().enumerate() {
            node_choices.extend_from_slice(&per_node[k as usize]);
            node_start[i + 1] = node_choices.len() as u32;
        }
        Quotient {
            node,
            node_start,
            node_choices,
        }
    }

    fn len(&self) -> usize {
        self.node_start.len() - 1
    }

    /// Interval iteration on the nodes: `(lower, upper, sweeps, converged)`.
    fn iterate(
        &self,
        m: &ExplicitModel,
        prob1: &[bool],
        eps: f64,
        max_sweeps: usize,
    ) -> (Vec<f64>, Vec<f64>, usize, bool) {
        let n_nodes = self.len();
        let mut lo = vec![0.0f64; n_nodes];
        let mut hi = vec![1.0f64; n_nodes];
        let eval = |v: &[f64], c: usize| -> f64 {
            m.successors(c)
                .map(|(t, p)| p * self.value(v, prob1, t as usize))
                .sum()
        };
        let mut sweeps = 0usize;
        let mut converged = n_nodes == 0;
        while !converged && sweeps < max_sweeps {
            sweeps += 1;
            let mut gap = 0.0f64;
            for k in 0..n_nodes {
                let cs = self.node_start[k] as usize..self.node_start[k + 1] as usize;
                let (mut bl, mut bh) = (0.0f64, 0.0f64);
                for &c in &self.node_choices[cs] {
                    bl = bl.max(eval(&lo, c as usize));
                    bh = bh.max(eval(&hi, c as usize));
                }
                // Bounds only ever tighten: keeps them sound under rounding.
                lo[k] = lo[k].max(bl);
                hi[k] = hi[k].min(bh).max(lo[k]);
                gap = gap.max(hi[k] - lo[k]);
            }
            converged = gap <= 2.0 * eps;
        }
        (lo, hi, sweeps, converged)
    }

    /// The value of state `x`: its node's, or 1/0 when decided.
    #[inline]
    fn value(&self, v: &[f64], prob1: &[bool], x: usize) -> f64 {
        match self.node[x] {
            NONE => f64::from(u8::from(prob1[x])),
            k => v[k as usize],
        }
    }
}

/// Maximal probability of reaching `target` from every state, within `2 eps` (lower and
/// upper bounds), and a maximizing scheduler; at most `max_sweeps` sweeps.
pub fn max_reachability(
    m: &ExplicitModel,
    target: &[bool],
    eps: f64,
    max_sweeps: usize,
) -> Reachability {
    let n = m.num_states();
    let preds = predecessors(m);
    let can = can_reach_with(m, target, &preds);
    let (prob1, via) = prob1_with(m, target, &preds, can.clone());
    let maybe: Vec<bool> = (0..n).map(|x| can[x] && !prob1[x]).collect();
    let q = Quotient::of(m, target, &preds, &maybe);
    let (lo, hi, sweeps, converged) = q.iterate(m, &prob1, eps, max_sweeps);
    let lower: Vec<f64> = (0..n).map(|x| q.value(&lo, &prob1, x)).collect();
    let upper: Vec<f64> = (0..n).map(|x| q.value(&hi, &prob1, x)).collect();
    let strategy = scheduler(m, &preds, (&lower, &upper), &maybe, (&prob1, &via));
    let prob0 = can.iter().map(|&c| !c).collect();
    Reachability {
        lower,
        upper,
        prob1,
        prob0,
        sweeps,
        converged,
        strategy,
    }
}

/// Undecided states by BFS distance to the target (closest first).
fn bfs_order(m: &ExplicitModel, target: &[bool], preds: &Preds, keep: &[bool]) -> Vec<u32> {
    let mut seen = target.to_vec();
    let mut queue: VecDeque<u32> = (0..m.num_states() as u32)
        .filter(|&x| target[x as usize])
        .collect();
    let mut out = Vec::new();
    while let Some(t) = queue.pop_front() {
        for &(x, _) in preds.of(t) {
            if !seen[x as usize] {
                seen[x as usize] = true;
                queue.push_back(x);
                if keep[x as usize] {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// A maximizing memoryless choice per state: on the probability-1 states the attractor
/// choices `via` of [`prob1_with`]; on the undecided states `maybe`, among the choices that
/// may be optimal (their upper bound reaches the state's lower bound), one that gets closer
/// to those states; elsewhere the first choice.
///
/// Any optimal-valued choice is not enough: inside an end component every internal choice
/// attains the maximum and a scheduler picking only those would stay there forever. Ranking
/// states by the length of a path of optimal choices to the probability-1 states (from which
/// the attractor reaches the target almost surely), and taking at each state a choice towards
/// a smaller rank, makes progress with positive probability at every step.
fn scheduler(
    m: &ExplicitModel,
    preds: &Preds,
    (lower, upper): (&[f64], &[f64]),
    maybe: &[bool],
    (prob1, via): (&[bool], &[u32]),
) -> Vec<u32> {
    let n = m.num_states();
    let q = |v: &[f64], c: usize| -> f64 { m.successors(c).map(|(t, p)| p * v[t as usize]).sum() };
    let mut strategy: Vec<u32> = (0..n as u32)
        .map(|x| match via[x as usize] {
            u32::MAX => m.choices(x).next().map_or(u32::MAX, |c| c as u32),
            c => c,
        })
        .collect();
    if !maybe.contains(&true) {
        return strategy;
    }
    let mut ranked = prob1.to_vec();
    let mut queue: VecDeque<u32> = (0..n as u32).filter(|&x| prob1[x as usize]).collect();
    // Slack for rounding: a choice whose upper bound is below the state's lower bound by
    // more than this cannot be optimal.
    let slack = 1e-12;
    while let Some(t) = queue.pop_front() {
        for &(x, c) in preds.of(t) {
            if ranked[x as usize] || !maybe[x as usize] {
                continue;
            }
            if q(upper, c as usize) + slack >= lower[x as usize] {
                ranked[x as usize] = true;
                strategy[x as usize] = c;
                queue.push_back(x);
            }
        }
    }
    // Rounding could leave a state unranked; the best lower-bound choice is then the fallback.
    for x in 0..n as u32 {
        if maybe[x as usize] && !ranked[x as usize] {
            let best = m
                .choices(x)
                .max_by(|&a, &b| q(lower, a).total_cmp(&q(lower, b)));
            if let Some(c) = best {
                strategy[x as usize] = c as u32;
            }
        }
    }
    strategy
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::mec::tests::model;

    #[test]
    fn chain_of_two_risky_steps() {
        // 0 -> 1 w.p. 0.9 (else fail 3), 1 -> 2 w.p. 0.9 (else fail 3); 2 target.
        let m = model(
            &[
                vec![(0, vec![(1, 0.9), (3, 0.1)])],
                vec![(0, vec![(2, 0.9), (3, 0.1)])],
                vec![(0, vec![(2, 1.0)])],
                vec![(0, vec![(3, 1.0)])],
            ],
            0,
        );
        let target = [false, false, true, false];
        let r = max_reachability(&m, &target, 1e-9, 1000);
        assert!(r.converged);
        assert!((r.value(0) - 0.81).abs() < 1e-9);
        assert!(r.lower[0] <= r.upper[0]);
        assert!(r.prob0[3] && r.prob1[2] && !r.prob1[0]);
    }

    #[test]
    fn end_component_with_an_exit_converges_from_above() {
        // 0 <-> 1 loop (an end component); 1 can try an exit: target 2 w.p. 0.5, else fail 3.
        // Plain value iteration from above would stay at 1 on the loop.
        let m = model(
            &[
                vec![(0, vec![(1, 1.0)])],
                vec![(0, vec![(0, 1.0)]), (0, vec![(2, 0.5), (3, 0.5)])],
                vec![(0, vec![(2, 1.0)])],
                vec![(0, vec![(3, 1.0)])],
            ],
            0,
        );
        let r = max_reachability(&m, &[false, false, true, false], 1e-9, 1000);
        assert!(r.converged);
        assert!((r.value(0) - 0.5).abs() < 1e-9 && (r.value(1) - 0.5).abs() < 1e-9);
        // The scheduler must take the exit in state 1, not the loop.
        assert_eq!(r.strategy[1], 2);
    }

    #[test]
    fn prob1_attractor_prefers_the_safe_retry() {
        // State 0: a retry (stay w.p. 0.5, target w.p. 0.5) or a gamble (target 0.9, fail 0.1).
        let m = model(
            &[
                vec![(0, vec![(0, 0.5), (1, 0.5)]), (0, vec![(1, 0.9), (2, 0.1)])],
                vec![(0, vec![(1, 1.0)])],
                vec![(0, vec![(2, 1.0)])],
            ],
            0,
        );
        let r = max_reachability(&m, &[false, true, false], 1e-9, 1000);
        assert!(r.prob1[0]);
        assert_eq!(r.value(0), 1.0);
        assert_eq!(r.strategy[0], 0);
    }
}
