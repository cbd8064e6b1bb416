//! Exact evaluation of a deterministic policy on its product (docs/analysis.md): the induced Markov
//! chain, its bottom SCCs, acceptance and exact-satisfaction probabilities, discounted and
//! long-run violation, and the discounted training return.

use super::chain::{expected_visits, solve_backward, stationary, Chain, Solve};
use super::error::AnalysisError;
use super::explicit::{product_start, DEFAULT_MAX_STATES};
use crate::learn::Policy;
use rustc_hash::FxHashMap;

/// Parameters of the evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalOptions {
    /// Cap on the number of chain states.
    pub max_states: usize,
    /// Iterations stop when a sweep changes no value by more than this (absolute for
    /// probabilities and returns, relative for visit counts; L1 for stationary distributions).
    pub tolerance: f64,
    /// Cap on the sweeps spent inside one component.
    pub max_sweeps: usize,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            max_states: DEFAULT_MAX_STATES,
            tolerance: 1e-14,
            max_sweeps: 2_000_000,
        }
    }
}

/// A bottom strongly connected component of the induced chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Bscc {
    /// Product states, ascending.
    pub states: Vec<u32>,
    /// Union of the automaton marks of the moves taken inside.
    pub marks: u64,
    /// Whether it sees every acceptance set (a deadlock never accepts).
    pub accepting: bool,
    /// Whether every move taken inside costs 0.
    pub zero_cost: bool,
    /// Whether it is a state where the policy has no allowed move (the run stops there).
    pub deadlock: bool,
    /// Whether it is a state whose label the hard task rejects (the episode ended there).
    pub hard_violation: bool,
    /// Probability of ending in it from the start distribution.
    pub probability: f64,
    /// Long-run average violation cost inside it.
    pub violation_rate: f64,
}

/// Exact figures of a policy (values of iterative solves, to the tolerance used).
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Probability of reaching a BSCC that sees every acceptance set (relaxed acceptance).
    pub p_accept: f64,
    /// Probability of reaching such a BSCC with zero cost inside along zero-cost moves only:
    /// a lower bound on Pr(φ), exact for deterministic automata.
    pub p_exact: f64,
    /// J_V = E[Σ_t γ^t w_t] with the plain discount γ of the reward (paper eq. (7)).
    pub discounted_violation: f64,
    /// Long-run average violation cost per step.
    pub violation_rate: f64,
    /// Probability of violating the hard task (0 without one).
    pub p_hard_violation: f64,
    /// Discounted training return from the start, with the per-move discount.
    pub value: f64,
    /// The bottom SCCs.
    pub bsccs: Vec<Bscc>,
    /// Number of states of the induced chain (reachable from the start).
    pub states: usize,
    /// Largest last-sweep change of any iterative solve (≤ the tolerance unless a sweep cap
    /// was hit).
    pub residual: f64,
}

/// A summed probability in [0, 1]; `+ 0.0` turns the −0.0 of an empty float sum into 0.0.
fn probability(x: f64) -> f64 {
    (x + 0.0).clamp(0.0, 1.0)
}

/// The induced chain with per-state move data.
pub(crate) struct Induced {
    pub ids: Vec<u32>,
    pub chain: Chain,
    pub cost: Vec<u32>,
    pub marks: Vec<u64>,
    pub earned: Vec<bool>,
    pub reward: Vec<f64>,
    pub discount: Vec<f64>,
    pub mu: Vec<f64>,
}

/// The Markov chain a policy induces on the part of its product reachable from the start.
pub(crate) fn induce(policy: &Policy, max_states: usize) -> Result<Induced, AnalysisError> {
    let p = &*policy.product;
    if policy.actions.len() != p.num_states() as usize {
        return Err(AnalysisError::Mismatch(format!(
            "policy has {} actions, product has {} states",
            policy.actions.len(),
            p.num_states()
        )));
    }
    let mut g = Induced {
        ids: Vec::new(),
        chain: Chain {
            start: vec![0],
            ..Chain::default()
        },
        cost: Vec::new(),
        marks: Vec::new(),
        earned: Vec::new(),
        reward: Vec::new(),
        discount: Vec::new(),
        mu: Vec::new(),
    };
    let mut index: FxHashMap<u32, u32> = FxHashMap::default();
    let intern = |g: &mut Induced, index: &mut FxHashMap<u32, u32>, x: u32| {
        if let Some(&i) = index.get(&x) {
            return Ok(i);
        }
        if g.ids.len() >= max_states {
            return Err(AnalysisError::TooManyStates { limit: max_states });
        }
        let i = g.ids.len() as u32;
        g.ids.push(x);
        g.mu.push(0.0);
        index.insert(x, i);
        Ok(i)
    };
    for (x, pr) in product_start(p) {
        let i = intern(&mut g, &mut index, x)?;
        g.mu[i as usize] += pr;
    }
    let mut head = 0;
    let mut outs = Vec::new();
    while head < g.ids.len() {
        let x = g.ids[head];
        head += 1;
        let u = policy.actions[x as usize];
        let (_, len) = p.row(x);
        let (mut cost, mut marks, mut earned, mut reward, mut discount) = (0, 0, false, 0.0, 1.0);
        if (u as usize) < len && p.allowed(x, u) {
            marks = p.action_marks(x, u);
            outs.clear();
            p.for_each_outcome(x, u, |pr, st| outs.push((pr, st)));
            for &(pr, st) in &outs {
                cost = st.cost;
                earned = st.earned;
                reward = st.reward;
                discount = st.discount;
                if pr > 0.0 {
                    let t = intern(&mut g, &mut index, st.next)?;
                    g.chain.target.push(t);
                    g.chain.prob.push(pr);
                }
            }
        }
        g.cost.push(cost);
        g.marks.push(marks);
        g.earned.push(earned);
        g.reward.push(reward);
        g.discount.push(discount);
        g.chain.start.push(g.chain.target.len() as u32);
    }
    Ok(g)
}

/// Evaluate a policy with default options.
pub fn evaluate(policy: &Policy) -> Result<Evaluation, AnalysisError> {
    evaluate_with(policy, &EvalOptions::default())
}

/// Fold one solver run's statistics into the evaluation's.
fn note(stats: &mut Solve, s: Solve) {
    stats.residual = stats.residual.max(s.residual);
    stats.sweeps += s.sweeps;
}

/// The bottom components of the induced chain (no move leaves them) with their acceptance,
/// cost and stationary violation rate; `bottom_of[x]` is the index of x's BSCC or `usize::MAX`.
fn bottom_components(
    p: &crate::product::Product,
    g: &Induced,
    comp: &[usize],
    members: &[Vec<u32>],
    opts: &EvalOptions,
    stats: &mut Solve,
) -> (Vec<usize>, Vec<Bscc>) {
    let mut bottom_of = vec![usize::MAX; g.ids.len()];
    let mut bsccs: Vec<Bscc> = Vec::new();
    for group in members {
        let c = comp[group[0] as usize];
        let closed = group
            .iter()
            .all(|&x| g.chain.succ(x as usize).all(|(t, _)| comp[t] == c));
        if !closed {
            continue;
        }
        let deadlock = group.len() == 1 && g.chain.succ(group[0] as usize).next().is_none();
        let hard_violation = group.iter().any(|&x| p.is_terminal(g.ids[x as usize]));
        let marks = group.iter().fold(0, |m, &x| m | g.marks[x as usize]);
        let zero_cost = group.iter().all(|&x| g.cost[x as usize] == 0);
        let (pi, s) = stationary(&g.chain, group, opts.tolerance, opts.max_sweeps);
        note(stats, s);
        let violation_rate = group
            .iter()
            .zip(&pi)
            .map(|(&x, &w)| w * g.cost[x as usize] as f64)
            .sum();
        for &x in group {
            bottom_of[x as usize] = bsccs.len();
        }
        let mut states: Vec<u32> = group.iter().map(|&x| g.ids[x as usize]).collect();
        states.sort_unstable();
        bsccs.push(Bscc {
            states,
            marks,
            // Every move inside is taken infinitely often: its marks are the Inf-sets.
            accepting: !deadlock && !hard_violation && p.automaton.acceptance.holds(marks),
            zero_cost,
            deadlock,
            hard_violation,
            probability: 0.0,
            violation_rate,
        });
    }
    (bottom_of, bsccs)
}

/// Absorption: expected visits of transient states, then the mass each BSCC receives.
fn absorb(
    g: &Induced,
    members: &[Vec<u32>],
    bottom_of: &[usize],
    bsccs: &mut [Bscc],
    opts: &EvalOptions,
    stats: &mut Solve,
) {
    let transient: Vec<bool> = bottom_of.iter().map(|&b| b == usize::MAX).collect();
    let reversed = g.chain.reversed();
    let (tol, cap) = (opts.tolerance, opts.max_sweeps);
    let (visits, s) = expected_visits(&reversed, members, &transient, &g.mu, tol, cap);
    note(stats, s);
    for x in 0..g.ids.len() {
        let b = bottom_of[x];
        if b != usize::MAX {
            bsccs[b].probability += g.mu[x];
        } else {
            for (t, pr) in g.chain.succ(x) {
                if bottom_of[t] != usize::MAX {
                    bsccs[bottom_of[t]].probability += visits[x] * pr;
                }
            }
        }
    }
}

/// Evaluate a policy from the product's start distribution (MDP start state, each label with
/// its probability, automaton start, full frontier).
pub fn evaluate_with(policy: &Policy, opts: &EvalOptions) -> Result<Evaluation, AnalysisError> {
    let p = &*policy.product;
    let g = induce(policy, opts.max_states)?;
    let n = g.ids.len();
    let (comp, members) = g.chain.components();
    let (tol, cap) = (opts.tolerance, opts.max_sweeps);
    let mut stats = Solve::default();
    let (bottom_of, mut bsccs) = bottom_components(p, &g, &comp, &members, opts, &mut stats);
    absorb(&g, &members, &bottom_of, &mut bsccs, opts, &mut stats);
    let p_accept = probability(
        bsccs
            .iter()
            .filter(|b| b.accepting)
            .map(|b| b.probability)
            .sum::<f64>(),
    );
    let violation_rate = bsccs.iter().map(|b| b.probability * b.violation_rate).sum();
    let p_hard_violation = probability(
        bsccs
            .iter()
            .filter(|b| b.hard_violation)
            .map(|b| b.probability)
            .sum::<f64>(),
    );
    // Exact satisfaction: reach a zero-cost accepting BSCC, every move on the way free.
    let fixed: Vec<Option<f64>> = (0..n)
        .map(|x| match bottom_of[x] {
            b if b != usize::MAX => Some(if bsccs[b].accepting && bsccs[b].zero_cost {
                1.0
            } else {
                0.0
            }),
            _ if g.cost[x] > 0 => Some(0.0),
            _ => None,
        })
        .collect();
    let zeros = vec![0.0; n];
    let ones = vec![1.0; n];
    let (exact, s) = solve_backward(&g.chain, &members, &fixed, &zeros, &ones, tol, cap);
    note(&mut stats, s);
    let free = vec![None; n];
    let w: Vec<f64> = g.cost.iter().map(|&c| c as f64).collect();
    let gamma = vec![p.reward.gamma; n];
    let (jv, s) = solve_backward(&g.chain, &members, &free, &w, &gamma, tol, cap);
    note(&mut stats, s);
    let (val, s) = solve_backward(&g.chain, &members, &free, &g.reward, &g.discount, tol, cap);
    note(&mut stats, s);
    let at_start = |v: &[f64]| -> f64 { (0..n).map(|x| g.mu[x] * v[x]).sum() };
    Ok(Evaluation {
        p_accept,
        p_exact: probability(at_start(&exact)),
        discounted_violation: at_start(&jv),
        violation_rate,
        p_hard_violation,
        value: at_start(&val),
        bsccs,
        states: n,
        residual: stats.residual,
    })
}
