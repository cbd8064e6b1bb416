//! Optimal values of the training objective on the known product (docs/analysis.md): value iteration
//! with the per-move discount, over the states reachable from the start states.

use super::rows::{Rows, Weights};
use crate::product::{Product, Step};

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

/// Gauss–Seidel value iteration until the largest change is below `tol` (or `max_sweeps`).
pub fn value_iteration(p: &Product, starts: &[u32], tol: f64, max_sweeps: usize) -> Optimum {
    let (rows, [w], ids) = Rows::reachable(p, starts, |st| [(st.reward, st.discount)]);
    let mut values = vec![0.0f64; ids.len()];
    let (sweeps, residual) = rows.iterate(&w, &mut values, (None, None), tol, max_sweeps);
    let q = rows.q_table(&rows.row_q(&w, &values), None, (p.num_pairs(), 0.0));
    Optimum {
        values: by_product_state(p, &ids, &values),
        q,
        sweeps,
        residual,
    }
}

/// Per product state (0 for the states `ids` does not number) the value of the state
/// numbered like it in `ids` (see [`Rows::reachable`]).
pub(crate) fn by_product_state(p: &Product, ids: &[u32], values: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.num_states() as usize];
    for (&x, &v) in ids.iter().zip(values) {
        out[x as usize] = v;
    }
    out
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
    let mut rows = Rows::default();
    let mut w = [Weights::default()];
    let rd = |st: &Step| [(st.reward, st.discount)];
    while let Some(x) = stack.pop() {
        let (_, len) = p.row(x);
        let u = actions[x as usize];
        if len == 0 || !p.allowed(x, u) {
            continue;
        }
        p.for_each_outcome(x, u, |_, st| {
            if !live[st.next as usize] {
                live[st.next as usize] = true;
                stack.push(st.next);
            }
        });
        rows.push(p, (x, u), (0, x), &mut w, &rd);
    }
    let mut v = vec![0.0f64; n];
    rows.iterate(&w[0], &mut v, (None, None), tol, max_sweeps);
    v
}
