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

/// Pairs of a product in compressed rows: Q(x, u) = `base` + `stay` · V(x) + Σ `weight` ·
/// V(`next`), where `base` = Σ p·r, `weight` = p·γ_move over the other successors and `stay`
/// the same for x itself, so a sweep reads 12 bytes per outcome. The self-loop apart lets a
/// sweep solve it exactly (see [`Sparse::settle`]): an accepting sink that loops with
/// discount γ would otherwise take log(tol)/log(γ) sweeps alone.
#[derive(Default)]
struct Sparse {
    state: Vec<u32>,
    q_index: Vec<usize>,
    base: Vec<f64>,
    stay: Vec<f64>,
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
        let mut stay = 0.0;
        for (pr, st) in outs {
            if st.next == x {
                stay += pr * st.discount;
            } else {
                self.weight.push(pr * st.discount);
                self.next.push(st.next);
            }
        }
        self.stay.push(stay);
        self.start.push(self.next.len());
    }

    fn len(&self) -> usize {
        self.state.len()
    }

    /// Q of row `i` without its self-loop term.
    fn q(&self, i: usize, values: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        let mut v = self.base[i];
        for (w, nx) in self.weight[a..b].iter().zip(&self.next[a..b]) {
            v += w * values[*nx as usize];
        }
        v
    }

    /// The value of a state whose rows, without their self-loops, are worth `c_i`, with the
    /// other states' values fixed: the fixed point of V = max_i (c_i + stay_i · V), which is
    /// max_i c_i / (1 − stay_i) when every stay_i < 1 (each line crosses the diagonal once,
    /// and the maximum of increasing lines with slopes below 1 crosses it at the largest
    /// crossing). A row that stays with weight 1 (no discount, no exit) keeps the plain
    /// Gauss–Seidel update from the current value `old`.
    fn settle(&self, rows: std::ops::Range<usize>, c: &[f64], old: f64) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for (i, &ci) in rows.zip(c) {
            let stay = self.stay[i];
            let v = if stay == 0.0 {
                ci
            } else if stay < 1.0 - 1e-12 {
                ci / (1.0 - stay)
            } else {
                ci + stay * old
            };
            best = best.max(v);
        }
        best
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
    let mut c: Vec<f64> = Vec::new();
    while sweeps < max_sweeps && residual > tol {
        residual = 0.0;
        let mut i = 0;
        while i < model.len() {
            let x = model.state[i];
            let first = i;
            c.clear();
            while i < model.len() && model.state[i] == x {
                c.push(model.q(i, &values));
                i += 1;
            }
            let old = values[x as usize];
            let best = model.settle(first..i, &c, old);
            for (k, &ck) in c.iter().enumerate() {
                q[model.q_index[first + k]] = ck + model.stay[first + k] * best;
            }
            residual = residual.max((best - old).abs());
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
            let nv = model.settle(i..i + 1, &[model.q(i, &v)], v[x]);
            res = res.max((nv - v[x]).abs());
            v[x] = nv;
        }
        if res <= tol {
            break;
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::Sparse;

    /// Solving a state's self-loops at once gives the fixed point the plain Gauss–Seidel
    /// update V ← max_i (c_i + stay_i · V) converges to.
    #[test]
    fn settle_is_the_fixed_point_of_the_plain_update() {
        let cases: [(&[f64], &[f64]); 4] = [
            (&[0.3, 0.1], &[0.9, 0.99]),
            (&[0.0, 0.5], &[0.0, 0.5]),
            (&[1.0, 0.2, 0.7], &[0.5, 0.95, 0.0]),
            (&[-0.5, -0.1], &[0.8, 0.3]),
        ];
        for (c, stay) in cases {
            let model = Sparse {
                stay: stay.to_vec(),
                ..Sparse::default()
            };
            let solved = model.settle(0..c.len(), c, 0.0);
            let mut v = 0.0f64;
            for _ in 0..100_000 {
                v = c
                    .iter()
                    .zip(stay)
                    .map(|(ci, s)| ci + s * v)
                    .fold(f64::NEG_INFINITY, f64::max);
            }
            assert!((solved - v).abs() < 1e-9, "{c:?} {stay:?}: {solved} vs {v}");
        }
        // A row with weight 1 on itself keeps the plain update.
        let model = Sparse {
            stay: vec![1.0],
            ..Sparse::default()
        };
        assert_eq!(model.settle(0..1, &[0.0], 0.25), 0.25);
    }
}
