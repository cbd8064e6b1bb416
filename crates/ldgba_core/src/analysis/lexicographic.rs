//! The exact optimum of the lexicographic reward (docs/objective.md): value iteration of the
//! satisfaction value on the real moves, then of the multi-discount reward over the actions
//! whose satisfaction value is optimal.
//!
//! The second optimum is returned as an [`Optimum`] whose Q* of every action outside the
//! satisfaction-optimal set is −∞, so the comparison with a learned policy and the optimal
//! policy read it as they read any optimum.

use super::error::AnalysisError;
use super::explicit::{Moves, DEFAULT_MAX_STATES};
use super::mec::decompose;
use super::prob01::{prob01, Reverse};
use super::rows::{Rows, Weights};
use super::value_iteration::{by_product_state, Optimum};
use crate::product::{Product, Step};

/// The satisfaction half of a lexicographic optimum (values only: its Q* per pair had no
/// reader, and on a 10⁶-state model it cost a pass and 139 MB).
#[derive(Clone, Debug)]
pub struct SatOptimum {
    /// Optimal satisfaction value per product state (0 for unreachable states).
    pub values: Vec<f64>,
    /// Sweeps performed.
    pub sweeps: usize,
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
    let np = p.num_pairs();
    // The sure states and the rows read only the product: one on each of two cores.
    let (sure, rows) = rayon::join(
        || sure_states(p, starts, sat),
        // One enumeration of the product for both stages.
        || {
            Rows::reachable(p, starts, |st| {
                [sat.reward(p, st), (st.reward, st.discount)]
            })
        },
    );
    let (rows, [sw, rw], ids) = rows;
    // From here on states are numbered as the rows number them.
    let n = ids.len();
    let sure: Vec<bool> = {
        let sure = sure?;
        ids.iter().map(|&x| sure[x as usize]).collect()
    };
    let sat_res = sat.residual(p, tol);
    // One set of reverse edges of the first stage for its 0/1 states, its sweeps and the
    // distances of `progress`.
    let rev = Reverse::new(&rows, &sw, n);
    let (one, known) = if sat == SatValue::Probability {
        // Pr(φ) = 1 and Pr(φ) = 0 from the graph alone: the sweeps only run in between.
        let (one, zero) = prob01(&rows, &sw, &sure, &rev);
        let known = one.iter().zip(&zero).map(|(&a, &b)| a || b).collect();
        (one, known)
    } else {
        (sure.clone(), sure.clone())
    };
    let mut sv: Vec<f64> = one.iter().map(|&k| if k { 1.0 } else { 0.0 }).collect();
    let (s_sweeps, s_res) = rows.iterate_with(
        &sw,
        &mut sv,
        (Some(&known), None),
        (sat_res, max_sweeps),
        Some(&rev),
    );
    // Per row, in row order: the reads stay sequential.
    let sq = rows.row_q(&sw, &sv);
    let near_best: Vec<bool> = (0..rows.len())
        .map(|i| near(sq[i], sv[rows.state[i] as usize], SAT_ACTION_TOLERANCE))
        .collect();
    let keep = progress(&rows, &sw, &rev, &near_best, (&sure, &sv));
    drop((sw, rev));
    let mut values = vec![0.0; n];
    let (sweeps, res) = rows.iterate(&rw, &mut values, (None, Some(&keep)), tol, max_sweeps);
    let q = rows.q_table(
        &rows.row_q(&rw, &values),
        Some(&keep),
        (np, f64::NEG_INFINITY),
    );
    Ok((
        Optimum {
            values: by_product_state(p, &ids, &values),
            q,
            sweeps: sweeps + s_sweeps,
            // Either stage stopping early leaves the optimum unconverged.
            residual: res.max(s_res),
        },
        SatOptimum {
            values: by_product_state(p, &ids, &sv),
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
///
/// `rev` holds the reverse edges of `w` over every row; the search takes the near-best ones.
fn progress(
    rows: &Rows,
    w: &Weights,
    rev: &Reverse,
    near_best: &[bool],
    (sure, sv): (&[bool], &[f64]),
) -> Vec<bool> {
    let n = sure.len();
    let mut dist = vec![u32::MAX; n];
    let mut queue: std::collections::VecDeque<u32> =
        (0..n as u32).filter(|&x| sure[x as usize]).collect();
    for &x in &queue {
        dist[x as usize] = 0;
    }
    while let Some(y) = queue.pop_front() {
        for (_, x) in rev.rows_into(y).filter(|&(i, _)| near_best[i]) {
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
                    .any(|k| w.weight[k] > 0.0 && dist[rows.next[k] as usize] < dist[x])
            };
            near_best[i] && (sure[x] || sv[x] <= 0.0 || dist[x] == u32::MAX || closer())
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
    // The real moves: no violation, and not the end of the run.
    let moves = Moves::of(
        p,
        starts,
        |st| st.cost == 0 && st.discount > 0.0,
        DEFAULT_MAX_STATES,
    )?;
    for mec in decompose(moves.graph(), None, |_| true) {
        // Accepting: its kept choices show every set (also with no set at all).
        if mec.marks & p.all_sets() == p.all_sets() {
            for &x in &mec.states {
                sure[moves.ids[x as usize] as usize] = true;
            }
        }
    }
    Ok(sure)
}
