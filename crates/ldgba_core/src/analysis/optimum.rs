//! How far a learned Q-table is from the optimum of the training objective (docs/analysis.md): value
//! iteration of the same discounted objective, with the per-move discount, on the same
//! product (relaxed, standard or plain), compared with the learned greedy policy.

use super::error::AnalysisError;
use super::explicit::product_start;
use super::lexicographic::{lexicographic_optimum, SatValue};
use super::value_iteration::{policy_value, value_iteration, Optimum};
use crate::learn::Policy;
use crate::product::{Product, RewardMode};
use std::sync::Arc;

/// Parameters of the comparison.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimumOptions {
    /// Value iteration and policy evaluation stop when a sweep changes no value by more
    /// than this (the error is then at most `tolerance · γ / (1 − γ)`).
    pub tolerance: f64,
    /// Cap on sweeps.
    pub max_sweeps: usize,
    /// An action counts as optimal when its Q* is within `action_tolerance · max(1, |V*|)`
    /// of V*.
    pub action_tolerance: f64,
    /// Lexicographic reward: which satisfaction value the first stage maximizes (Pr(φ),
    /// the objective, or the learner's discounted stand-in for it).
    pub sat: SatValue,
}

impl Default for OptimumOptions {
    fn default() -> Self {
        OptimumOptions {
            tolerance: 1e-10,
            max_sweeps: 1_000_000,
            action_tolerance: 1e-6,
            sat: SatValue::Probability,
        }
    }
}

/// A learned policy against the optimum, from the product's start distribution.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// V*(start).
    pub optimal_value: f64,
    /// Value of the learned greedy policy at the start.
    pub greedy_value: f64,
    /// `optimal_value − greedy_value`.
    pub gap: f64,
    /// Over the states an optimal policy reaches, the fraction where the learned action is
    /// optimal.
    pub fraction_optimal_actions: f64,
    /// Number of states that fraction is taken over.
    pub states_compared: usize,
    /// The optimum itself (values and Q* of every reachable state; for the lexicographic
    /// reward the second value's, −∞ for the actions that lose satisfaction).
    pub optimum: Optimum,
    /// Lexicographic reward: max Pr(φ) at the start, as the optimum's first stage has it.
    pub optimal_sat_value: Option<f64>,
}

/// The optimum of the product's training objective (lexicographic for that reward).
fn optimum_of(
    p: &Product,
    starts: &[u32],
    opts: &OptimumOptions,
) -> Result<(Optimum, Option<Vec<f64>>), AnalysisError> {
    if p.reward.mode == RewardMode::Lexicographic {
        let (opt, sat) =
            lexicographic_optimum(p, starts, opts.tolerance, opts.max_sweeps, opts.sat)?;
        Ok((opt, Some(sat.values)))
    } else {
        let opt = value_iteration(p, starts, opts.tolerance, opts.max_sweeps);
        Ok((opt, None))
    }
}

/// Compare the greedy policy of a learned Q-table (ties broken as by [`Policy::greedy`]
/// with seed 0) with the optimum.
pub fn compare_q(
    product: &Arc<Product>,
    q: &[f64],
    opts: &OptimumOptions,
) -> Result<Comparison, AnalysisError> {
    if q.len() != product.num_pairs() {
        return Err(AnalysisError::Mismatch(format!(
            "Q-table has {} entries, product has {} state-action pairs",
            q.len(),
            product.num_pairs()
        )));
    }
    if product.reward.mode == RewardMode::Lexicographic {
        return Err(AnalysisError::Mismatch(
            "the lexicographic reward's greedy policy reads two Q-tables: compare the \
             policy (Trainer.greedy_policy) instead of one table"
                .into(),
        ));
    }
    compare_policy(&Policy::greedy(product.clone(), q, 0), opts)
}

/// Compare any deterministic policy with the optimum of its product's objective.
pub fn compare_policy(policy: &Policy, opts: &OptimumOptions) -> Result<Comparison, AnalysisError> {
    let p = &*policy.product;
    if policy.actions.len() != p.num_states() as usize {
        return Err(AnalysisError::Mismatch(format!(
            "policy has {} actions, product has {} states",
            policy.actions.len(),
            p.num_states()
        )));
    }
    let start = product_start(p);
    let starts: Vec<u32> = start.iter().map(|s| s.0).collect();
    let (opt, sat) = optimum_of(p, &starts, opts)?;
    let v = policy_value(p, &policy.actions, &starts, opts.tolerance, opts.max_sweeps);
    let at_start = |v: &[f64]| -> f64 { start.iter().map(|&(x, w)| w * v[x as usize]).sum() };
    let (optimal_value, greedy_value) = (at_start(&opt.values), at_start(&v));
    let (good, total) = optimal_action_agreement(p, policy, &opt, &starts, opts.action_tolerance);
    Ok(Comparison {
        optimal_value,
        greedy_value,
        gap: optimal_value - greedy_value,
        fraction_optimal_actions: if total == 0 {
            1.0
        } else {
            good as f64 / total as f64
        },
        states_compared: total,
        optimum: opt,
        optimal_sat_value: sat.as_deref().map(at_start),
    })
}

/// An optimal policy of the product's training objective: in every state the first allowed
/// action whose Q* is within `action_tolerance` of V* (the policy `fraction_optimal_actions`
/// is measured against), with the optimum it came from.
pub fn optimal_policy(
    product: &Arc<Product>,
    opts: &OptimumOptions,
) -> Result<(Policy, Optimum), AnalysisError> {
    let p = &**product;
    let starts: Vec<u32> = product_start(p).iter().map(|s| s.0).collect();
    let opt = optimum_of(p, &starts, opts)?.0;
    let rel = opts.action_tolerance;
    let actions = (0..p.num_states())
        .map(|x| {
            let (off, len) = p.row(x);
            let v = opt.values[x as usize];
            (0..len as u32)
                .find(|&u| p.allowed(x, u) && opt.q[off + u as usize] >= v - rel * v.abs().max(1.0))
                .unwrap_or(0)
        })
        .collect();
    Ok((
        Policy {
            product: product.clone(),
            actions,
        },
        opt,
    ))
}

/// `(agreeing, total)` over the states reachable under one deterministic optimal policy
/// (the first allowed action attaining V* within tolerance): a fixed optimal policy, so that
/// states only a tie-breaking alternative would visit do not count.
fn optimal_action_agreement(
    p: &Product,
    policy: &Policy,
    opt: &Optimum,
    starts: &[u32],
    rel: f64,
) -> (usize, usize) {
    let n = p.num_states() as usize;
    let near = |x: u32, u: u32| -> bool {
        let (off, _) = p.row(x);
        let v = opt.values[x as usize];
        p.allowed(x, u) && opt.q[off + u as usize] >= v - rel * v.abs().max(1.0)
    };
    let mut seen = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    for &x in starts {
        if !seen[x as usize] {
            seen[x as usize] = true;
            stack.push(x);
        }
    }
    let (mut good, mut total) = (0, 0);
    while let Some(x) = stack.pop() {
        let (_, len) = p.row(x);
        let Some(best) = (0..len as u32).find(|&u| near(x, u)) else {
            continue;
        };
        total += 1;
        let u = policy.actions[x as usize];
        if (u as usize) < len && near(x, u) {
            good += 1;
        }
        p.for_each_outcome(x, best, |_, st| {
            if !seen[st.next as usize] {
                seen[st.next as usize] = true;
                stack.push(st.next);
            }
        });
    }
    (good, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{Choice, Mdp, Transition};
    use crate::product::{ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
    use crate::{translate, TranslateOptions};

    #[test]
    fn optimal_q_has_no_gap_and_a_bad_one_does() {
        // Two states: "a" (labelled a) and "o"; from either, "go" switches, "stay" stays.
        let ch = |to: u32| Choice {
            action: 0,
            transitions: vec![Transition {
                next: to,
                prob: 1.0,
            }],
        };
        let stay = |s: u32| Choice {
            action: 1,
            transitions: vec![Transition { next: s, prob: 1.0 }],
        };
        let mdp = Mdp::new(
            vec!["a".into()],
            vec!["o".into(), "a".into()],
            vec!["go".into(), "stay".into()],
            vec![vec![ch(1), stay(0)], vec![ch(0), stay(1)]],
            vec![vec![(0, 1.0)], vec![(1, 1.0)]],
            0,
        );
        let aut = translate("GF a", &TranslateOptions::default()).unwrap();
        let p = Arc::new(
            Product::new(
                &mdp,
                &aut,
                ProductMode::Relaxed,
                RewardConfig {
                    mode: crate::product::RewardMode::MultiDiscount,
                    ..RewardConfig::default()
                },
                DEFAULT_MAX_PAIRS,
            )
            .unwrap(),
        );
        let opts = OptimumOptions::default();
        let starts: Vec<u32> = product_start(&p).iter().map(|s| s.0).collect();
        let opt = value_iteration(&p, &starts, 1e-12, 1_000_000);
        let c = compare_q(&p, &opt.q, &opts).unwrap();
        assert!(c.gap.abs() < 1e-8, "{c:?}");
        assert_eq!(c.fraction_optimal_actions, 1.0);
        assert!(c.optimal_value > 0.0);
        // The negated optimum picks the worst action everywhere.
        let worst: Vec<f64> = opt.q.iter().map(|v| -v).collect();
        let c = compare_q(&p, &worst, &opts).unwrap();
        assert!(c.gap > 0.01, "{c:?}");
        assert!(c.fraction_optimal_actions < 1.0);
        assert!(compare_q(&p, &[0.0], &opts).is_err());
    }
}
