//! Q-learning on a small hand-built MDP reaches the optimum computed by value iteration.

use ldgba_core::analysis::{policy_value, start_states, value_iteration};
use ldgba_core::learn::{Policy, TrainConfig, Trainer};
use ldgba_core::mdp::{Choice, Mdp, Transition};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

/// A corridor of `n` cells: b1 at the left end, b2 at the right end, a risky cell in the middle
/// labelled obs with probability `risk`. Actions left/right/stay move with probability 0.9.
fn corridor(n: usize, risk: f64) -> Mdp {
    let mut choices = Vec::new();
    let mut labels = Vec::new();
    for s in 0..n {
        let mut cs = Vec::new();
        for (a, d) in [(0u32, -1i64), (1, 1), (2, 0)] {
            let t = (s as i64 + d).clamp(0, n as i64 - 1) as u32;
            let transitions = if t == s as u32 {
                vec![Transition { next: t, prob: 1.0 }]
            } else {
                vec![
                    Transition { next: t, prob: 0.9 },
                    Transition {
                        next: s as u32,
                        prob: 0.1,
                    },
                ]
            };
            cs.push(Choice {
                action: a,
                transitions,
            });
        }
        choices.push(cs);
        labels.push(if s == 0 {
            vec![(0b001, 1.0)]
        } else if s == n - 1 {
            vec![(0b010, 1.0)]
        } else if s == n / 2 {
            vec![(0b100, risk), (0, 1.0 - risk)]
        } else {
            vec![(0, 1.0)]
        });
    }
    Mdp::new(
        vec!["b1".into(), "b2".into(), "obs".into()],
        (0..n).map(|i| format!("c{i}")).collect(),
        vec!["left".into(), "right".into(), "stay".into()],
        choices,
        labels,
        0,
    )
}

#[test]
fn q_learning_reaches_value_iteration_optimum() {
    let mdp = corridor(5, 0.1);
    let aut = translate("GF b1 & GF b2 & G !obs", &TranslateOptions::default()).unwrap();
    assert_eq!((aut.num_states(), aut.num_sets), (1, 2));
    let reward = RewardConfig {
        gamma: 0.99,
        ..RewardConfig::default()
    };
    let p = Arc::new(
        Product::new(&mdp, &aut, ProductMode::Relaxed, reward, DEFAULT_MAX_PAIRS).unwrap(),
    );
    let starts = start_states(&p, true);
    let opt = value_iteration(&p, &starts, 1e-10, 200_000);
    let cfg = TrainConfig {
        episodes: 20_000,
        horizon: 50,
        seed: 3,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    assert_eq!(t.steps_done(), 20_000 * 50);
    let pol = Policy::greedy(p.clone(), t.q(), 1);
    let v = policy_value(&p, &pol.actions, &starts, 1e-10, 200_000);
    let x0 = p.sample_start(&mut rand_pcg::Pcg64Mcg::new(0), false);
    let (vopt, vpol) = (opt.values[x0 as usize], v[x0 as usize]);
    assert!(vopt > 0.0);
    assert!(vpol >= 0.99 * vopt, "learned {vpol} optimum {vopt}");
    // The rollout visits both bases again and again.
    let roll = pol.rollout(1000, 5);
    let rounds: u32 = roll.iter().map(|r| r.round as u32).sum();
    assert!(rounds >= 50, "only {rounds} rounds in 1000 steps");
}

#[test]
fn parallel_runs_do_not_depend_on_thread_count() {
    let mdp = corridor(5, 0.1);
    let aut = translate("GF b1 & GF b2 & G !obs", &TranslateOptions::default()).unwrap();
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
    let make = || -> Vec<Trainer> {
        (0..4u64)
            .map(|seed| {
                let cfg = TrainConfig {
                    episodes: 300,
                    horizon: 30,
                    seed,
                    ..TrainConfig::default()
                };
                Trainer::new(p.clone(), cfg).unwrap()
            })
            .collect()
    };
    let mut one = make();
    ldgba_core::learn::run_parallel(&mut one, 1000, Some(1)).unwrap();
    let mut two = make();
    ldgba_core::learn::run_parallel(&mut two, 100, Some(2)).unwrap();
    ldgba_core::learn::run_parallel(&mut two, 1000, Some(2)).unwrap();
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.q(), b.q());
        assert_eq!(a.stats(), b.stats());
    }
    assert_ne!(one[0].q(), one[1].q());
}

#[test]
fn standard_product_is_relaxed_restricted_to_zero_cost() {
    let mdp = corridor(5, 0.1);
    let aut = translate("GF b1 & GF b2 & G !obs", &TranslateOptions::default()).unwrap();
    let r = Product::new(
        &mdp,
        &aut,
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap();
    let s = Product::new(
        &mdp,
        &aut,
        ProductMode::Standard,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap();
    assert_eq!(r.num_states(), s.num_states());
    let mut zero_cost_pairs = 0;
    for x in 0..r.num_states() {
        let (_, len) = r.row(x);
        for u in 0..len as u32 {
            assert_eq!(s.allowed(x, u), r.action_cost(x, u) == 0);
            if s.allowed(x, u) {
                zero_cost_pairs += 1;
                assert_eq!(r.outcomes(x, u), s.outcomes(x, u));
            }
            let total: f64 = r.outcomes(x, u).iter().map(|o| o.0).sum();
            assert!((total - 1.0).abs() < 1e-12, "probabilities sum to {total}");
        }
    }
    assert!(zero_cost_pairs > 0);
}

#[test]
fn policy_files_round_trip_and_reject_other_versions() {
    let mdp = corridor(5, 0.1);
    let aut = translate("GF b1 & GF b2 & G !obs", &TranslateOptions::default()).unwrap();
    let p = Arc::new(
        Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::paper(5.0),
            DEFAULT_MAX_PAIRS,
        )
        .unwrap(),
    );
    let cfg = TrainConfig {
        episodes: 200,
        horizon: 30,
        seed: 9,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    let pol = Policy::greedy(p.clone(), t.q(), 0);
    let dir = std::env::temp_dir().join(format!("ldgba-policy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.json");
    pol.save(&path).unwrap();
    let back = Policy::load(&path).unwrap();
    assert_eq!(back.actions, pol.actions);
    assert_eq!(back.product.reward, p.reward);
    assert_eq!(back.rollout(200, 3), pol.rollout(200, 3));
    let current = format!("\"version\":{}", ldgba_core::learn::POLICY_VERSION);
    let saved = std::fs::read_to_string(&path).unwrap();
    // Version 1 files (before hard tasks) are still read.
    std::fs::write(&path, saved.replace(&current, "\"version\":1")).unwrap();
    assert_eq!(Policy::load(&path).unwrap().actions, pol.actions);
    std::fs::write(&path, saved.replace(&current, "\"version\":99")).unwrap();
    let err = Policy::load(&path).unwrap_err().to_string();
    assert!(err.contains("version 99"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn violation_cost_is_the_hamming_distance_to_the_guard() {
    // A one-state MDP whose label cycles through all 8 letters over (b1, b2, obs).
    let labels: Vec<(u64, f64)> = (0..8u64).map(|l| (l, 1.0 / 8.0)).collect();
    let mdp = Mdp::new(
        vec!["b1".into(), "b2".into(), "obs".into()],
        vec!["s".into()],
        vec!["stay".into()],
        vec![vec![Choice {
            action: 0,
            transitions: vec![Transition { next: 0, prob: 1.0 }],
        }]],
        vec![labels],
        0,
    );
    for f in [
        "G((b1 & !obs) | (b2 & obs)) & GF b1",
        "GF (b1 & b2 & !obs) & G(b1 -> X !b2)",
        "b1 U (b2 & !obs)",
    ] {
        let Ok(aut) = translate(f, &TranslateOptions::default()) else {
            continue;
        };
        let Ok(p) = Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        ) else {
            continue;
        };
        let bits: Vec<u32> = aut
            .aps
            .iter()
            .map(|a| mdp.ap_index(a).unwrap() as u32)
            .collect();
        let to_letter = |l: u64| {
            bits.iter()
                .enumerate()
                .fold(0u64, |acc, (i, &b)| acc | ((l >> b) & 1) << i)
        };
        let mut checked = 0;
        for x in 0..p.num_states() {
            let parts = p.decode(x);
            let label = to_letter(mdp.labels(0)[parts.label as usize].0);
            let (_, len) = p.row(x);
            for u in 0..len as u32 {
                if let ldgba_core::product::ActionKind::Move { edge, .. } = p.action_kind(x, u) {
                    let guard = &aut.states[parts.q as usize].edges[edge as usize].guard;
                    let brute = (0..1u64 << aut.aps.len())
                        .filter(|&s| guard.matches(s))
                        .map(|s| (s ^ label).count_ones())
                        .min()
                        .unwrap();
                    assert_eq!(p.action_cost(x, u), brute, "{f}: letter {label:b}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 0);
    }
}

/// Start state 0 with a move into a trap (label obs) and a move to the goal; both end states
/// loop.
fn trap_or_goal() -> Mdp {
    let go = |action: u32, next: u32| Choice {
        action,
        transitions: vec![Transition { next, prob: 1.0 }],
    };
    Mdp::new(
        vec!["obs".into(), "goal".into()],
        vec!["start".into(), "trap".into(), "goal".into()],
        vec!["risky".into(), "safe".into(), "stay".into()],
        vec![vec![go(0, 1), go(1, 2)], vec![go(2, 1)], vec![go(2, 2)]],
        vec![vec![(0, 1.0)], vec![(0b01, 1.0)], vec![(0b10, 1.0)]],
        0,
    )
}

#[test]
fn an_action_into_the_standard_sink_loses_its_tie() {
    // Greedy only, Q = 0: with the sink worth exactly 0, a run whose first tie-break at the
    // start picks "risky" repeats it in every episode and never reaches the goal.
    let aut = translate("!obs U goal", &TranslateOptions::default()).unwrap();
    let reward = RewardConfig {
        mode: ldgba_core::product::RewardMode::MultiDiscount,
        ..RewardConfig::default()
    };
    let p = Arc::new(
        Product::new(
            &trap_or_goal(),
            &aut,
            ProductMode::Standard,
            reward,
            DEFAULT_MAX_PAIRS,
        )
        .unwrap(),
    );
    let mut first_in_sink = 0;
    for seed in 0..32 {
        let cfg = TrainConfig {
            episodes: 3,
            horizon: 5,
            seed,
            exploration: ldgba_core::learn::Exploration::Constant(0.0),
            learning_rate: ldgba_core::learn::LearningRate::Constant(0.1),
            random_start: false,
            counterfactual: false,
            q_init: 0.0,
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(p.clone(), cfg).unwrap();
        t.run(u64::MAX);
        let accepting = &t.stats().accepting;
        first_in_sink += usize::from(accepting[0] == 0);
        assert!(
            accepting[1..].iter().all(|&a| a > 0),
            "seed {seed}: {accepting:?}"
        );
    }
    // Some runs did start with the bad tie-break (else the test could not fail).
    assert!(first_in_sink > 0);
}
