//! Sparse Markov chains and the linear systems the policy evaluation solves on them.
//!
//! Every system is solved one strongly connected component at a time, in dependency order:
//! a component without a cycle (the common case in a transient part) is solved exactly in
//! one step, and Gauss–Seidel only iterates inside cyclic components, whose outside
//! dependencies are then already final.

use crate::automaton::sccs;

/// A finite Markov chain as CSR successor lists; a state without successor is a deadlock.
#[derive(Clone, Debug, Default)]
pub(crate) struct Chain {
    pub start: Vec<u32>,
    pub target: Vec<u32>,
    pub prob: Vec<f64>,
}

/// How an iterative solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Solve {
    /// Largest change in the last sweep of any cyclic component.
    pub residual: f64,
    /// Total sweeps over cyclic components.
    pub sweeps: usize,
}

impl Solve {
    fn merge(&mut self, residual: f64, sweeps: usize) {
        self.residual = self.residual.max(residual);
        self.sweeps += sweeps;
    }
}

impl Chain {
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    pub fn succ(&self, x: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.start[x] as usize..self.start[x + 1] as usize;
        self.target[r.clone()]
            .iter()
            .map(|&t| t as usize)
            .zip(self.prob[r].iter().copied())
    }

    /// SCC number of every state (successors have smaller or equal numbers) and the members
    /// of each component.
    pub fn components(&self) -> (Vec<usize>, Vec<Vec<u32>>) {
        let comp = sccs(self.len(), |x| self.succ(x).map(|(t, _)| t));
        let k = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut members = vec![Vec::new(); k];
        for (x, &c) in comp.iter().enumerate() {
            members[c].push(x as u32);
        }
        (comp, members)
    }

    /// Predecessor lists `(source, probability)` as CSR arrays.
    pub fn reversed(&self) -> Chain {
        let n = self.len();
        let mut start = vec![0u32; n + 1];
        for &t in &self.target {
            start[t as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut target = vec![0u32; self.target.len()];
        let mut prob = vec![0.0; self.target.len()];
        for x in 0..n {
            for (t, p) in self.succ(x) {
                let i = fill[t] as usize;
                target[i] = x as u32;
                prob[i] = p;
                fill[t] += 1;
            }
        }
        Chain {
            start,
            target,
            prob,
        }
    }
}

/// Solve `v_x = b_x + d_x · Σ_y P(x, y) v_y` for the states where `fixed` is `None`, with
/// the other values given; `members` lists the components in successors-first order.
pub(crate) fn solve_backward(
    chain: &Chain,
    members: &[Vec<u32>],
    fixed: &[Option<f64>],
    b: &[f64],
    d: &[f64],
    tol: f64,
    max_sweeps: usize,
) -> (Vec<f64>, Solve) {
    let mut v: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
    let mut stats = Solve::default();
    for group in members {
        let free: Vec<usize> = group
            .iter()
            .map(|&x| x as usize)
            .filter(|&x| fixed[x].is_none())
            .collect();
        if free.is_empty() {
            continue;
        }
        if let [x] = free[..] {
            // One unknown: its self-loop is the only in-component term.
            let (mut acc, mut stay) = (0.0, 0.0);
            for (t, p) in chain.succ(x) {
                if t == x {
                    stay += p;
                } else {
                    acc += p * v[t];
                }
            }
            let denom = 1.0 - d[x] * stay;
            v[x] = if denom > 0.0 {
                (b[x] + d[x] * acc) / denom
            } else {
                0.0
            };
            continue;
        }
        let mut sweeps = 0;
        let mut change = f64::INFINITY;
        while change > tol && sweeps < max_sweeps {
            change = 0.0;
            for &x in &free {
                let s: f64 = chain.succ(x).map(|(t, p)| p * v[t]).sum();
                let nv = b[x] + d[x] * s;
                change = change.max((nv - v[x]).abs());
                v[x] = nv;
            }
            sweeps += 1;
        }
        stats.merge(change, sweeps);
    }
    (v, stats)
}

/// Expected number of visits to each state of `transient` from the start distribution `mu`
/// (`n_y = μ_y + Σ_x n_x P(x, y)` over transient x); `members` in successors-first order.
pub(crate) fn expected_visits(
    reversed: &Chain,
    members: &[Vec<u32>],
    transient: &[bool],
    mu: &[f64],
    tol: f64,
    max_sweeps: usize,
) -> (Vec<f64>, Solve) {
    let mut n = vec![0.0f64; mu.len()];
    let mut stats = Solve::default();
    // Predecessors first: walk the components in reverse.
    for group in members.iter().rev() {
        let free: Vec<usize> = group
            .iter()
            .map(|&x| x as usize)
            .filter(|&x| transient[x])
            .collect();
        if free.is_empty() {
            continue;
        }
        if let [y] = free[..] {
            let (mut acc, mut stay) = (mu[y], 0.0);
            for (x, p) in reversed.succ(y) {
                if x == y {
                    stay += p;
                } else if transient[x] {
                    acc += p * n[x];
                }
            }
            n[y] = if stay < 1.0 { acc / (1.0 - stay) } else { 0.0 };
            continue;
        }
        let mut sweeps = 0;
        let mut change = f64::INFINITY;
        while change > tol && sweeps < max_sweeps {
            change = 0.0;
            for &y in &free {
                let s: f64 = reversed
                    .succ(y)
                    .filter(|&(x, _)| transient[x])
                    .map(|(x, p)| p * n[x])
                    .sum();
                let nv = mu[y] + s;
                change = change.max((nv - n[y]).abs() / nv.max(1.0));
                n[y] = nv;
            }
            sweeps += 1;
        }
        stats.merge(change, sweeps);
    }
    (n, stats)
}

/// Stationary distribution of a closed, irreducible set of states (indices into `chain`),
/// by power iteration on the lazy chain (I + P)/2, which has the same stationary
/// distribution and is aperiodic, until the L1 change is at most `tol`.
pub(crate) fn stationary(
    chain: &Chain,
    states: &[u32],
    tol: f64,
    max_sweeps: usize,
) -> (Vec<f64>, Solve) {
    let k = states.len();
    if k == 1 {
        return (vec![1.0], Solve::default());
    }
    let mut local = rustc_hash::FxHashMap::default();
    for (i, &x) in states.iter().enumerate() {
        local.insert(x as usize, i);
    }
    let edges: Vec<Vec<(usize, f64)>> = states
        .iter()
        .map(|&x| {
            chain
                .succ(x as usize)
                .filter_map(|(t, p)| local.get(&t).map(|&j| (j, p)))
                .collect()
        })
        .collect();
    let mut pi = vec![1.0 / k as f64; k];
    let mut next = vec![0.0f64; k];
    let mut sweeps = 0;
    let mut change = f64::INFINITY;
    while change > tol && sweeps < max_sweeps {
        for (i, e) in edges.iter().enumerate() {
            next[i] += 0.5 * pi[i];
            for &(j, p) in e {
                next[j] += 0.5 * pi[i] * p;
            }
        }
        let total: f64 = next.iter().sum();
        change = 0.0;
        for i in 0..k {
            let v = next[i] / total;
            change += (v - pi[i]).abs();
            pi[i] = v;
            next[i] = 0.0;
        }
        sweeps += 1;
    }
    (
        pi,
        Solve {
            residual: change,
            sweeps,
        },
    )
}
