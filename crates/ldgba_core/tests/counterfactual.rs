//! Counterfactual updates: the same learner, with every (automaton state, frontier, edge)
//! updated from each real MDP transition. Off, training is unchanged; on, it reaches the
//! exact optimum of case 1 in a tenth of the episodes, and the extra updates are counted.

use ldgba_core::analysis::{evaluate, policy_value, start_states, value_iteration};
use ldgba_core::learn::{Policy, TrainConfig, Trainer};
use ldgba_core::mdp::{paper_case1, PAPER_CASE1_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

fn case1(mode: ProductMode) -> Arc<Product> {
    let mdp = paper_case1().unwrap();
    let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
    // The single-table learner (the lexicographic one has its own tests).
    let reward = RewardConfig {
        mode: RewardMode::MultiDiscount,
        ..RewardConfig::default()
    };
    Arc::new(Product::new(&mdp, &aut, mode, reward, DEFAULT_MAX_PAIRS).unwrap())
}

fn trained(p: &Arc<Product>, episodes: u64, seed: u64, counterfactual: bool) -> Trainer {
    let cfg = TrainConfig {
        episodes,
        horizon: 100,
        seed,
        counterfactual,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    t
}

#[test]
fn counterfactual_updates_reach_the_optimum_in_few_episodes() {
    let p = case1(ProductMode::Relaxed);
    let starts = start_states(&p, true);
    let opt = value_iteration(&p, &starts, 1e-9, 100_000);
    let x0 = starts[0];
    // 10 000 episodes (the scenario's budget is 300 000): most seeds reach the optimum
    // with counterfactual updates, none without.
    let (mut with, mut without) = (0, 0);
    for seed in 1..=5 {
        let t = trained(&p, 10_000, seed, true);
        // One update per (automaton state, frontier, edge) of the real (s, l, action):
        // 1 state × 7 frontiers × 8 edges here.
        assert_eq!(t.updates_done(), t.steps_done() * 56);
        let pol = Policy::greedy(p.clone(), t.q(), 1);
        let v = policy_value(&p, &pol.actions, &starts, 1e-9, 100_000);
        if evaluate(&pol).unwrap().p_exact > 0.98 {
            with += 1;
            let (learned, best) = (v[x0 as usize], opt.values[x0 as usize]);
            assert!(learned >= 0.98 * best, "{learned} vs {best}");
        }
        let plain = trained(&p, 10_000, seed, false);
        assert_eq!(plain.updates_done(), plain.steps_done());
        let pol = Policy::greedy(p.clone(), plain.q(), 1);
        without += usize::from(evaluate(&pol).unwrap().p_exact > 0.98);
    }
    assert!(
        with >= 3 && without == 0,
        "with {with}/5, without {without}/5"
    );
}

#[test]
fn the_standard_product_only_learns_allowed_moves() {
    let p = case1(ProductMode::Standard);
    let t = trained(&p, 2_000, 1, true);
    assert!(t.updates_done() > t.steps_done());
    for x in 0..p.num_states() {
        let (off, len) = p.row(x);
        for u in 0..len {
            if !p.allowed(x, u as u32) {
                assert_eq!(t.visits()[off + u], 0, "state {x} action {u}");
            }
        }
    }
}

#[test]
fn the_cap_narrows_the_counterfactual_scope() {
    // Case 1: 1 automaton state × 7 frontiers × 8 edges = 56 updates per step at most.
    let p = case1(ProductMode::Relaxed);
    let per_step = |cap: u64| {
        let cfg = TrainConfig {
            episodes: 20,
            horizon: 50,
            counterfactual: true,
            counterfactual_cap: cap,
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(p.clone(), cfg).unwrap();
        t.run(u64::MAX);
        (t.updates_done(), t.steps_done())
    };
    let (u, s) = per_step(56);
    assert_eq!(u, s * 56);
    // Above the cap over all frontiers: the run's frontier only (8 edges, itself included).
    let (u, s) = per_step(55);
    assert_eq!(u, s * 8);
    // Above even that: none.
    let (u, s) = per_step(7);
    assert_eq!(u, s);
}
