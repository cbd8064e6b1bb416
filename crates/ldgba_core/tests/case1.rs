//! The paper's case 1 with the default schedules: a reduced budget (2·10^7 steps, a fixed
//! seed) already learns a policy within 1% of the exact optimum that tours the bases and never
//! enters an obstacle. (The full budget of the scenario is 3·10^7 steps.)

use ldgba_core::analysis::{compare_policy, OptimumOptions};
use ldgba_core::learn::{TrainConfig, Trainer};
use ldgba_core::mdp::{paper_case1, PAPER_CASE1_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

#[test]
fn case1_defaults_reach_the_optimum() {
    let mdp = paper_case1().unwrap();
    let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
    let p = Arc::new(
        Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        )
        .unwrap(),
    );
    let cfg = TrainConfig {
        episodes: 200_000,
        horizon: 100,
        seed: 1,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    // The default (lexicographic) objective: max Pr(φ) first, then the second value.
    let pol = t.greedy_policy(1);
    let c = compare_policy(&pol, &OptimumOptions::default()).unwrap();
    assert_eq!(c.optimal_sat_value, Some(1.0));
    let (learned, best) = (c.greedy_value, c.optimal_value);
    assert!(
        learned >= 0.99 * best,
        "learned {learned} vs optimum {best}"
    );
    let roll = pol.rollout(10_000, 7);
    let seen = |ap: &str| {
        roll.iter()
            .filter(|r| p.label_names(r.s, r.label).iter().any(|a| a == ap))
            .count()
    };
    assert_eq!(seen("obs"), 0);
    // A tour of the three bases: each at least once per 25 steps of the rollout.
    for b in ["b1", "b2", "b3"] {
        assert!(seen(b) >= 400, "{b} visited only {} times", seen(b));
    }
    assert_eq!(
        roll.iter().map(|r| r.cost).sum::<u32>(),
        0,
        "the policy fakes labels"
    );
}
