//! Optimal values of the training objective on the known product (docs/analysis.md): value iteration
//! with the per-move discount, over the states reachable from the start states.

use crate::product::{Product, ProductMode};

/// Optimal state values and Q-values of the discounted objective.
#[derive(Clone, Debug)]
pub struct Optimum {
    /// V*(x) per product state (0 for unreachable states).
    pub values: Vec<f64>,
    /// Q*(x, u), indexed like a trainer's Q-table.
    pub q: Vec<f64>,
    /// Sweeps performed.
    pub sweeps: usize,
    /// Largest change in the last sweep.
    pub residual: f64,
}

/// Product states reachable from the given start states.
pub fn reachable(p: &Product, starts: &[u32]) -> Vec<bool> {
    let mut seen = vec![false; p.num_states() as usize];
    let mut stack: Vec<u32> = Vec::new();
    for &x in starts {
        if !seen[x as usize] {
            seen[x as usize] = true;
            stack.push(x);
        }
    }
    while let Some(x) = stack.pop() {
        let (_, len) = p.row(x);
        for u in 0..len as u32 {
            if !p.allowed(x, u) {
                continue;
            }
            for (_, st) in p.outcomes(x, u) {
                if !seen[st.next as usize] {
                    seen[st.next as usize] = true;
                    stack.push(st.next);
                }
            }
        }
    }
    seen
}

/// Every start state of an episode: each MDP state (or only the MDP's start state) with
/// each of its labels, the automaton's start state and the full frontier.
pub fn start_states(p: &Product, random_start: bool) -> Vec<u32> {
    let mut out = Vec::new();
    for s in 0..p.num_mdp_states() {
        if !random_start && s != p.s0 {
            continue;
        }
        let n = p.lab_start[s as usize + 1] - p.lab_start[s as usize];
        for l in 0..n {
            let sl = p.lab_start[s as usize] + l;
            out.push(p.encode_sl(p.lift(sl, 0), p.q0, p.all_sets));
        }
    }
    out
}

/// Pairs of a product in compressed rows: Q(x, u) = `base` + Σ `weight` · V(`next`), where
/// `base` = Σ p·r and `weight` = p·γ_move, so a sweep reads 12 bytes per outcome.
#[derive(Default)]
struct Sparse {
    state: Vec<u32>,
    q_index: Vec<usize>,
    base: Vec<f64>,
    start: Vec<usize>,
    weight: Vec<f64>,
    next: Vec<u32>,
}

impl Sparse {
    fn push(&mut self, x: u32, qi: usize, outs: &[(f64, crate::product::Step)]) {
        if self.start.is_empty() {
            self.start.push(0);
        }
        self.state.push(x);
        self.q_index.push(qi);
        self.base
            .push(outs.iter().map(|(pr, st)| pr * st.reward).sum());
        for (pr, st) in outs {
            self.weight.push(pr * st.discount);
            self.next.push(st.next);
        }
        self.start.push(self.next.len());
    }

    fn len(&self) -> usize {
        self.state.len()
    }

    fn q(&self, i: usize, values: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        let mut v = self.base[i];
        for (w, nx) in self.weight[a..b].iter().zip(&self.next[a..b]) {
            v += w * values[*nx as usize];
        }
        v
    }
}

/// Gauss–Seidel value iteration until the largest change is below `tol` (or `max_sweeps`).
pub fn value_iteration(p: &Product, starts: &[u32], tol: f64, max_sweeps: usize) -> Optimum {
    let n = p.num_states() as usize;
    let live = reachable(p, starts);
    let standard = p.mode == ProductMode::Standard;
    let mut model = Sparse::default();
    for x in 0..n as u32 {
        if !live[x as usize] {
            continue;
        }
        let (off, len) = p.row(x);
        for u in 0..len as u32 {
            if standard && !p.allowed(x, u) {
                continue;
            }
            model.push(x, off + u as usize, &p.outcomes(x, u));
        }
    }
    let mut values = vec![0.0f64; n];
    let mut q = vec![0.0f64; p.num_pairs()];
    let mut sweeps = 0;
    let mut residual = f64::INFINITY;
    while sweeps < max_sweeps && residual > tol {
        residual = 0.0;
        let mut i = 0;
        while i < model.len() {
            let x = model.state[i];
            let mut best = f64::NEG_INFINITY;
            while i < model.len() && model.state[i] == x {
                let v = model.q(i, &values);
                q[model.q_index[i]] = v;
                best = best.max(v);
                i += 1;
            }
            let d = (best - values[x as usize]).abs();
            residual = residual.max(d);
            values[x as usize] = best;
        }
        sweeps += 1;
    }
    Optimum {
        values,
        q,
        sweeps,
        residual,
    }
}

/// Discounted value of a deterministic policy (iterative evaluation to tolerance `tol`).
pub fn policy_value(
    p: &Product,
    actions: &[u32],
    starts: &[u32],
    tol: f64,
    max_sweeps: usize,
) -> Vec<f64> {
    let n = p.num_states() as usize;
    let mut live = vec![false; n];
    let mut stack: Vec<u32> = starts.to_vec();
    for &x in starts {
        live[x as usize] = true;
    }
    // States without an allowed move keep value 0: they get no row.
    let mut model = Sparse::default();
    while let Some(x) = stack.pop() {
        let (_, len) = p.row(x);
        let u = actions[x as usize];
        if len == 0 || !p.allowed(x, u) {
            continue;
        }
        let outs = p.outcomes(x, u);
        for (_, st) in &outs {
            if !live[st.next as usize] {
                live[st.next as usize] = true;
                stack.push(st.next);
            }
        }
        model.push(x, 0, &outs);
    }
    let mut v = vec![0.0f64; n];
    for _ in 0..max_sweeps {
        let mut res = 0.0f64;
        for i in 0..model.len() {
            let x = model.state[i] as usize;
            let nv = model.q(i, &v);
            res = res.max((nv - v[x]).abs());
            v[x] = nv;
        }
        if res <= tol {
            break;
        }
    }
    v
}
