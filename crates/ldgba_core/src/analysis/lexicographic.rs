//! The exact optimum of the lexicographic reward (docs/objective.md): value iteration of the
//! satisfaction value on the real moves, then of the multi-discount reward over the actions
//! whose satisfaction value is optimal.
//!
//! The second optimum is returned as an [`Optimum`] whose Q* of every action outside the
//! satisfaction-optimal set is −∞, so the comparison with a learned policy and the optimal
//! policy read it as they read any optimum.

use super::error::AnalysisError;
use super::explicit::{explicit_product, DEFAULT_MAX_STATES};
use super::mec::mec_decomposition_where;
use super::value_iteration::{reachable, Optimum};
use crate::product::{Product, ProductMode, Step};

/// The satisfaction half of a lexicographic optimum.
#[derive(Clone, Debug)]
pub struct SatOptimum {
    /// Optimal satisfaction value per product state (0 for unreachable states).
    pub values: Vec<f64>,
    /// Satisfaction Q*, indexed like a trainer's Q-table.
    pub q: Vec<f64>,
    /// Sweeps performed.
    pub sweeps: usize,
}

/// The pairs of the reachable product in compressed rows for one reward: Q(x, u) = `base`
/// + Σ `weight` · V(`next`).
struct Rows {
    state: Vec<u32>,
    q_index: Vec<usize>,
    base: Vec<f64>,
    start: Vec<usize>,
    weight: Vec<f64>,
    next: Vec<u32>,
}

impl Rows {
    /// Rows of the pairs of `pairs` with each outcome's reward and discount from `rd`.
    fn build(p: &Product, pairs: &[(u32, u32)], rd: impl Fn(&Step) -> (f64, f64)) -> Rows {
        let mut r = Rows {
            state: Vec::with_capacity(pairs.len()),
            q_index: Vec::with_capacity(pairs.len()),
            base: Vec::with_capacity(pairs.len()),
            start: vec![0],
            weight: Vec::new(),
            next: Vec::new(),
        };
        for &(x, u) in pairs {
            let mut base = 0.0;
            for (pr, st) in p.outcomes(x, u) {
                let (rew, d) = rd(&st);
                base += pr * rew;
                r.weight.push(pr * d);
                r.next.push(st.next);
            }
            r.state.push(x);
            r.q_index.push(p.row(x).0 + u as usize);
            r.base.push(base);
            r.start.push(r.next.len());
        }
        r
    }

    #[inline]
    fn q(&self, i: usize, values: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        let mut v = self.base[i];
        for (w, nx) in self.weight[a..b].iter().zip(&self.next[a..b]) {
            v += w * values[*nx as usize];
        }
        v
    }

    /// Gauss–Seidel value iteration over the rows `keep` admits, from `values` (states
    /// whose value is known are left as they are); returns values, Q (−∞ for the rows not
    /// admitted), the sweeps done and the last sweep's largest change.
    fn iterate(
        &self,
        mut values: Vec<f64>,
        known: &[bool],
        (pairs, keep): (usize, &[bool]),
        tol: f64,
        max_sweeps: usize,
    ) -> (Vec<f64>, Vec<f64>, usize, f64) {
        let mut q = vec![f64::NEG_INFINITY; pairs];
        let mut sweeps = 0;
        let mut residual = f64::INFINITY;
        while sweeps < max_sweeps && residual > tol {
            residual = 0.0;
            let mut i = 0;
            while i < self.state.len() {
                let x = self.state[i];
                let mut best = f64::NEG_INFINITY;
                let fixed = known[x as usize];
                while i < self.state.len() && self.state[i] == x {
                    if keep[i] {
                        let v = self.q(i, &values);
                        q[self.q_index[i]] = v;
                        best = best.max(v);
                    }
                    i += 1;
                }
                if best > f64::NEG_INFINITY && !fixed {
                    residual = residual.max((best - values[x as usize]).abs());
                    values[x as usize] = best;
                }
            }
            sweeps += 1;
        }
        (values, q, sweeps, residual)
    }
}

/// The reachable state-action pairs, by state.
fn live_pairs(p: &Product, starts: &[u32]) -> Vec<(u32, u32)> {
    let live = reachable(p, starts);
    let standard = p.mode == ProductMode::Standard;
    let mut pairs = Vec::new();
    for x in (0..p.num_states()).filter(|&x| live[x as usize]) {
        let (_, len) = p.row(x);
        for u in 0..len as u32 {
            if !standard || p.allowed(x, u) {
                pairs.push((x, u));
            }
        }
    }
    pairs
}

/// Actions whose satisfaction Q* is within this (relative) of the best count as keeping it.
pub const SAT_ACTION_TOLERANCE: f64 = 1e-9;

/// Which satisfaction value the first stage maximizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SatValue {
    /// Pr(φ) itself, the objective: the limit γ_B,sat → 1 of the learner's value, that is
    /// the maximal probability of reaching, by real moves, an end component of real moves
    /// that earns.
    Probability,
    /// The learner's discounted value with the product's `sat_gamma`, `sat_gamma_b`.
    Learned,
}

impl SatValue {
    /// Reward and discount of an outcome.
    fn reward(self, p: &Product, st: &Step) -> (f64, f64) {
        match self {
            SatValue::Learned => p.reward.satisfaction(st.round, st.cost, st.terminal),
            SatValue::Probability if st.cost > 0 || st.terminal => (0.0, 0.0),
            SatValue::Probability => (0.0, 1.0),
        }
    }

    /// The residual the satisfaction sweeps run to: the learned value's error is at most
    /// residual / (1 − γ), kept below 1e-10 so that ties are decided by values, not noise.
    fn residual(self, p: &Product, tol: f64) -> f64 {
        let r = p.reward;
        let gap = match self {
            SatValue::Learned => (1.0 - r.sat_gamma.max(r.sat_gamma_b)).max(1e-3),
            SatValue::Probability => 1e-3,
        };
        tol.min(1e-10 * gap)
    }
}

/// Satisfaction-optimal within `sat_tol · max(1, V)` of the best.
fn near(q: f64, v: f64, sat_tol: f64) -> bool {
    q >= v - sat_tol * v.abs().max(1.0)
}

/// The lexicographic optimum: the satisfaction optimum, and the optimum of the product's
/// (multi-discount) reward restricted to the actions within `sat_tol` of it.
pub fn lexicographic_optimum(
    p: &Product,
    starts: &[u32],
    tol: f64,
    max_sweeps: usize,
    sat: SatValue,
) -> Result<(Optimum, SatOptimum), AnalysisError> {
    let (n, np) = (p.num_states() as usize, p.num_pairs());
    let pairs = live_pairs(p, starts);
    let sat_rows = Rows::build(p, &pairs, |st| sat.reward(p, st));
    let all = vec![true; pairs.len()];
    let sat_res = sat.residual(p, tol);
    let known = sure_states(p, starts, sat)?;
    let init = known.iter().map(|&k| if k { 1.0 } else { 0.0 }).collect();
    let (sv, sq, s_sweeps, s_res) = sat_rows.iterate(init, &known, (np, &all), sat_res, max_sweeps);
    let near_best: Vec<bool> = pairs
        .iter()
        .map(|&(x, u)| {
            near(
                sq[p.row(x).0 + u as usize],
                sv[x as usize],
                SAT_ACTION_TOLERANCE,
            )
        })
        .collect();
    let keep = progress(&sat_rows, n, &near_best, &known, &sv);
    drop(sat_rows);
    let rows = Rows::build(p, &pairs, |st| (st.reward, st.discount));
    let none = vec![false; n];
    let (values, q, sweeps, res) = rows.iterate(vec![0.0; n], &none, (np, &keep), tol, max_sweeps);
    let sat_q = sq
        .iter()
        .map(|&v| if v.is_finite() { v } else { 0.0 })
        .collect();
    Ok((
        Optimum {
            values,
            q,
            sweeps: sweeps + s_sweeps,
            // Either stage stopping early leaves the optimum unconverged.
            residual: res.max(s_res),
        },
        SatOptimum {
            values: sv,
            q: sat_q,
            sweeps: s_sweeps,
        },
    ))
}

/// Of the satisfaction-optimal pairs, those that keep the run moving toward the sure states.
///
/// With γ_sat = 1 a move that loops back (waiting) is exactly as good as the best one, and
/// a second value that prefers waiting would wait forever with Pr(φ) = 0. The standard cure
/// for reachability strategies: number the states by their distance to the sure states over
/// the satisfaction-optimal pairs (a backward search), and where the value is positive keep
/// only the pairs with a successor strictly closer.
fn progress(rows: &Rows, n: usize, near_best: &[bool], known: &[bool], sv: &[f64]) -> Vec<bool> {
    // Reverse edges of the near-best pairs, by successor (CSR).
    let mut count = vec![0u32; n + 1];
    for i in (0..rows.state.len()).filter(|&i| near_best[i]) {
        for k in rows.start[i]..rows.start[i + 1] {
            if rows.weight[k] > 0.0 {
                count[rows.next[k] as usize + 1] += 1;
            }
        }
    }
    for y in 0..n {
        count[y + 1] += count[y];
    }
    let mut fill = count.clone();
    let mut rev = vec![0u32; count[n] as usize];
    for i in (0..rows.state.len()).filter(|&i| near_best[i]) {
        for k in rows.start[i]..rows.start[i + 1] {
            if rows.weight[k] > 0.0 {
                let y = rows.next[k] as usize;
                rev[fill[y] as usize] = i as u32;
                fill[y] += 1;
            }
        }
    }
    let mut dist = vec![u32::MAX; n];
    let mut queue: std::collections::VecDeque<u32> =
        (0..n as u32).filter(|&x| known[x as usize]).collect();
    for &x in &queue {
        dist[x as usize] = 0;
    }
    while let Some(y) = queue.pop_front() {
        for &i in &rev[count[y as usize] as usize..count[y as usize + 1] as usize] {
            let x = rows.state[i as usize] as usize;
            if dist[x] == u32::MAX && sv[x] > 0.0 {
                dist[x] = dist[y as usize] + 1;
                queue.push_back(x as u32);
            }
        }
    }
    (0..rows.state.len())
        .map(|i| {
            let x = rows.state[i] as usize;
            let closer = || {
                (rows.start[i]..rows.start[i + 1])
                    .any(|k| rows.weight[k] > 0.0 && dist[rows.next[k] as usize] < dist[x])
            };
            near_best[i] && (known[x] || sv[x] <= 0.0 || dist[x] == u32::MAX || closer())
        })
        .collect()
}

/// The states whose optimal satisfaction value is exactly 1, so value iteration need not
/// creep up to it at the rate γ_B: with γ_sat = 1, those of end components of the real moves
/// whose choices show every acceptance set (staying there accepts). None when γ_sat < 1.
/// Without them Pr(φ) would read 0 everywhere, so a product too large to enumerate is an
/// error, never a silent 0.
fn sure_states(p: &Product, starts: &[u32], sat: SatValue) -> Result<Vec<bool>, AnalysisError> {
    let mut sure = vec![false; p.num_states() as usize];
    if sat == SatValue::Learned && p.reward.sat_gamma < 1.0 {
        return Ok(sure);
    }
    let initial: Vec<(u32, f64)> = starts.iter().map(|&x| (x, 1.0)).collect();
    let m = explicit_product(p, &initial, DEFAULT_MAX_STATES)?;
    let real = |c: usize| m.cost[c] == 0 && m.discount[c] > 0.0;
    for mec in mec_decomposition_where(&m, None, real) {
        // Accepting: its kept choices show every set (also with no set at all).
        let seen = mec
            .choices
            .iter()
            .fold(0u64, |a, &c| a | m.marks[c as usize]);
        if seen & m.all_sets == m.all_sets {
            for &x in &mec.states {
                sure[m.ids[x as usize] as usize] = true;
            }
        }
    }
    Ok(sure)
}
