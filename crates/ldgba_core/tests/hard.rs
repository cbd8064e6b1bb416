//! Hard constraints: the safety monitor against the reference evaluator on random formulas,
//! the refusal of non-safety tasks, and the product, trainer and analyses with a hard task.
//!
//! `LDGBA_PROP_CASES` sets the number of random formulas (default 600).

mod common;

use common::*;
use ldgba_core::analysis::{
    evaluate, feasibility_hard, feasibility_of, feasibility_with, FeasibilityOptions,
};
use ldgba_core::learn::{Policy, TrainConfig, Trainer};
use ldgba_core::mdp::{Choice, Mdp, Transition};
use ldgba_core::product::{
    monitor_from_ltl, safety_monitor, HardError, HardSpec, Product, ProductMode, RewardConfig,
    DEFAULT_MAX_PAIRS,
};
use ldgba_core::{translate, Automaton, TranslateOptions};
use rand::Rng;
use std::sync::Arc;

const SEED: u64 = 0x4A2D_5AFE;

/// One state showing every letter over a, b, c, d: the monitor then sees the whole alphabet.
fn all_letters() -> Mdp {
    Mdp::new(
        AP_NAMES.iter().map(|s| s.to_string()).collect(),
        vec!["s".into()],
        vec!["stay".into()],
        vec![vec![Choice {
            action: 0,
            transitions: vec![Transition { next: 0, prob: 1.0 }],
        }]],
        vec![(0..16u64).map(|l| (l, 1.0 / 16.0)).collect()],
        0,
    )
}

/// A random formula of the syntactic safety fragment (literals, ∧, ∨, X, G, R, W).
fn safety_text<R: Rng>(rng: &mut R, size: usize, aps: usize) -> String {
    if size <= 1 {
        let a = AP_NAMES[rng.random_range(0..aps)];
        return if rng.random_bool(0.5) {
            a.into()
        } else {
            format!("!{a}")
        };
    }
    match rng.random_range(0..6) {
        0 => format!("X ({})", safety_text(rng, size - 1, aps)),
        1 => format!("G ({})", safety_text(rng, size - 1, aps)),
        op => {
            let k = rng.random_range(1..size);
            let (l, r) = (safety_text(rng, k, aps), safety_text(rng, size - k, aps));
            let o = ["&", "|", "R", "W"][op - 2];
            format!("({l}) {o} ({r})")
        }
    }
}

fn monitor_of(text: &str) -> Result<Automaton, HardError> {
    monitor_from_ltl(text, &all_letters(), 100_000)
}

#[test]
fn safety_formulas_get_a_monitor_with_their_language() {
    let n = env_usize("LDGBA_PROP_CASES", 600);
    let failures = parallel_failures(n, |i| {
        let mut rng = rng_for(SEED, i as u64);
        let (size, aps) = (rng.random_range(1..=8), rng.random_range(1..=3));
        let text = safety_text(&mut rng, size, aps);
        let m = match monitor_of(&text) {
            Ok(m) => m,
            Err(HardError::Unsatisfiable) => return Ok(()),
            Err(e) => return Err(format!("{text}: refused ({e})")),
        };
        let (arena, f) = parse_text(&text)?;
        Checker::new(&arena, f, CheckConfig::STANDARD, &mut rng).check_language(&m, "monitor")
    });
    assert_no_failures("hard-task monitors", n, &failures);
}

#[test]
fn random_formulas_are_monitored_exactly_or_refused() {
    let n = env_usize("LDGBA_PROP_CASES", 600);
    let refused = std::sync::atomic::AtomicUsize::new(0);
    let failures = parallel_failures(n, |i| {
        let mut rng = rng_for(SEED ^ 1, i as u64);
        let (mut arena, aps) = arena_with_aps(rng.random_range(1..=3));
        let size = rng.random_range(1..=10);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        let text = ldgba_core::ltl::to_string(&arena, f);
        match monitor_from_ltl(&text, &all_letters(), 100_000) {
            Ok(m) => Checker::new(&arena, f, CheckConfig::STANDARD, &mut rng)
                .check_language(&m, "monitor"),
            Err(HardError::NotSafety | HardError::Unsatisfiable) => {
                refused.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                Ok(())
            }
            Err(e) => Err(format!("{text}: {e}")),
        }
    });
    assert_no_failures("hard-task monitors", n, &failures);
    // Both outcomes occur: the generator mixes safety and liveness.
    let r = refused.into_inner();
    assert!(r > n / 20 && r < n - n / 20, "{r} of {n} refused");
}

#[test]
fn liveness_and_unsatisfiable_tasks_are_refused() {
    for text in ["F a", "GF a", "a U b", "FG a", "G (a -> F b)", "G a & F !a"] {
        let e = monitor_of(text).unwrap_err();
        assert!(
            matches!(e, HardError::NotSafety | HardError::Unsatisfiable),
            "{text}: {e}"
        );
    }
    assert_eq!(monitor_of("a & !a").unwrap_err(), HardError::Unsatisfiable);
    // Safety over the labels the model can show, though not over all words: the MDP never
    // shows b, so "G !a | F b" is "G !a" there.
    let mut only_a = all_letters();
    only_a.set_labels(vec![vec![(0, 0.5), (1, 0.5)]]);
    let opts = TranslateOptions::default();
    let aut = translate("G !a | F b", &opts).unwrap();
    let neg = translate("!(G !a | F b)", &opts).unwrap();
    assert!(safety_monitor(&aut, Some(&neg), &only_a, 1000).is_ok());
    assert_eq!(
        safety_monitor(&aut, Some(&neg), &all_letters(), 1000).unwrap_err(),
        HardError::NotSafety
    );
    // Without a negation an automaton must show its safety by its marks.
    assert_eq!(
        safety_monitor(&aut, None, &all_letters(), 1000).unwrap_err(),
        HardError::NotSafety
    );
}

/// A corridor 0 - 1 - 2 with `go` (right, slipping back with 0.2) and `stay`; state 1 shows
/// `obs` with probability `risk`, state 2 shows `goal`.
fn corridor(risk: f64) -> Mdp {
    let go = |s: u32| Choice {
        action: 0,
        transitions: vec![
            Transition {
                next: (s + 1).min(2),
                prob: 0.8,
            },
            Transition { next: s, prob: 0.2 },
        ],
    };
    let stay = |s: u32| Choice {
        action: 1,
        transitions: vec![Transition { next: s, prob: 1.0 }],
    };
    let mut one = vec![(0u64, 1.0 - risk)];
    if risk > 0.0 {
        one.push((1, risk));
    }
    Mdp::new(
        vec!["obs".into(), "goal".into()],
        vec!["s0".into(), "s1".into(), "s2".into()],
        vec!["go".into(), "stay".into()],
        (0..3).map(|s| vec![go(s), stay(s)]).collect(),
        vec![vec![(0, 1.0)], one, vec![(2, 1.0)]],
        0,
    )
}

fn hard_product(mdp: &Mdp, soft: &str, hard: &str, penalty: Option<f64>) -> Product {
    let opts = TranslateOptions::default();
    let aut = translate(soft, &opts).unwrap();
    let h = translate(hard, &opts).unwrap();
    let neg = translate(&format!("!({hard})"), &opts).unwrap();
    let monitor = safety_monitor(&h, Some(&neg), mdp, 1000).unwrap();
    let spec = HardSpec { monitor, penalty };
    Product::with_hard(
        mdp,
        &aut,
        Some(&spec),
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap()
}

#[test]
fn the_risky_corridor_costs_exactly_its_risk() {
    // Reaching the goal means crossing s1, which shows obs with probability 0.3 per visit.
    let risk = 0.3;
    let mdp = corridor(risk);
    let p = Arc::new(hard_product(&mdp, "GF goal", "G !obs", None));
    assert!(p.hard.as_ref().unwrap().1 > 0.0);
    let terminal: Vec<u32> = (0..p.num_states()).filter(|&x| p.is_terminal(x)).collect();
    assert!(!terminal.is_empty());
    for &x in &terminal {
        let parts = p.decode(x);
        assert_eq!(parts.s, 1);
        assert_eq!(p.label_names(parts.s, parts.label), ["obs".to_string()]);
        for u in 0..p.row(x).1 as u32 {
            let out = p.outcomes(x, u);
            assert_eq!(out.len(), 1);
            assert!(out[0].1.terminal && out[0].1.next == x && out[0].1.discount == 0.0);
        }
    }
    // "Always go": s1 is crossed once, with a geometric number of tries (slips stay in s1
    // and draw the label again): Pr(no obs) = Σ_k 0.2^k 0.8 (1 - r)^(k+1).
    let go_action = |x: u32| {
        (0..p.row(x).1 as u32)
            .filter(|&u| p.action_cost(x, u) == 0)
            .find(|&u| match p.action_kind(x, u) {
                ldgba_core::product::ActionKind::Move { action, .. } => {
                    p.global_action(p.decode(x).s, action) == 0
                }
                _ => false,
            })
            .unwrap_or(0)
    };
    let policy = Policy {
        product: p.clone(),
        actions: (0..p.num_states()).map(go_action).collect(),
    };
    let ev = evaluate(&policy).unwrap();
    let safe = 0.8 * (1.0 - risk) / (1.0 - 0.2 * (1.0 - risk));
    assert!((ev.p_hard_violation - (1.0 - safe)).abs() < 1e-9, "{ev:?}");
    assert!((ev.p_accept - safe).abs() < 1e-9);
    // The sink's classes see no acceptance set, whatever edge the policy names there.
    let sinks: Vec<_> = ev.bsccs.iter().filter(|b| b.hard_violation).collect();
    assert!(!sinks.is_empty());
    assert!(sinks.iter().all(|b| b.marks == 0 && !b.accepting));
    // max Pr(GF goal ∧ G !obs) is the same crossing; without the hard task it is 1.
    let opts = FeasibilityOptions::default();
    let aut = translate("GF goal", &TranslateOptions::default()).unwrap();
    let monitor = &p.hard.as_ref().unwrap().0;
    let f = feasibility_hard(&mdp, &aut, Some(monitor), &opts).unwrap();
    assert!((f.max_p_phi - safe).abs() < 1e-6, "{}", f.max_p_phi);
    // From the product itself (its automaton and monitor): the same figures.
    let g = feasibility_of(&p, &opts).unwrap();
    assert_eq!(
        (g.lower, g.upper, g.product_states),
        (f.lower, f.upper, f.product_states)
    );
    assert!((feasibility_with(&mdp, &aut, &opts).unwrap().max_p_phi - 1.0).abs() < 1e-6);
}

#[test]
fn training_ends_episodes_in_the_sink_and_learns_to_stay_safe() {
    // Here the goal is not worth the risk: staying in s0 forever gives up GF goal (relaxed:
    // a violation per faked visit) but never meets the sink.
    let mdp = corridor(0.9);
    let p = Arc::new(hard_product(&mdp, "GF goal", "G !obs", None));
    let cfg = TrainConfig {
        episodes: 20_000,
        horizon: 50,
        random_start: false,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    // Some episodes ended early (in the sink) while ε was high.
    assert!(t.steps_done() < 20_000 * 50, "{}", t.steps_done());
    let policy = Policy::greedy(p.clone(), t.q(), 0);
    let ev = evaluate(&policy).unwrap();
    assert!(ev.p_hard_violation < 1e-9, "{ev:?}");
    // The terminal states learned their penalty exactly (reward −P, discount 0).
    let penalty = p.hard.as_ref().unwrap().1;
    let x = (0..p.num_states())
        .find(|&x| {
            p.is_terminal(x)
                && t.visits()[p.row(x).0..][..p.row(x).1]
                    .iter()
                    .any(|&n| n > 0)
        })
        .expect("a visited terminal state");
    let (off, len) = p.row(x);
    for u in 0..len {
        if t.visits()[off + u] > 0 {
            assert!((t.q()[off + u] + penalty).abs() < 1e-9);
        }
    }
}

#[test]
fn policy_files_keep_the_hard_task() {
    let p = Arc::new(hard_product(&corridor(0.3), "GF goal", "G !obs", Some(7.5)));
    let policy = Policy {
        product: p.clone(),
        actions: vec![0; p.num_states() as usize],
    };
    let back = Policy::from_json(&policy.to_json(), "test").unwrap();
    assert_eq!(back.product.hard, p.hard);
    // A monitor must start in state 0: the product starts every monitor there.
    let mut moved = p.hard.as_ref().unwrap().0.clone();
    moved.initial = vec![1];
    let spec = HardSpec {
        monitor: moved,
        penalty: None,
    };
    let aut = translate("GF goal", &TranslateOptions::default()).unwrap();
    let err = Product::with_hard(
        &corridor(0.3),
        &aut,
        Some(&spec),
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap_err();
    assert!(err.to_string().contains("start state"), "{err}");
    assert_eq!(back.product.num_states(), p.num_states());
    assert_eq!(
        evaluate(&back).unwrap().p_hard_violation,
        evaluate(&policy).unwrap().p_hard_violation
    );
}

#[test]
fn the_default_penalty_makes_the_sink_worse_than_any_violation() {
    // Staying in s0 violates the soft task at full cost on every step forever; one move
    // reaches s1, which shows obs. The optimum must stay: the hard task comes first.
    let stay = |s: u32| Choice {
        action: 0,
        transitions: vec![Transition { next: s, prob: 1.0 }],
    };
    let mdp = Mdp::new(
        vec!["obs".into(), "goal".into()],
        vec!["s0".into(), "s1".into()],
        vec!["stay".into(), "jump".into()],
        vec![
            vec![
                stay(0),
                Choice {
                    action: 1,
                    transitions: vec![Transition { next: 1, prob: 1.0 }],
                },
            ],
            vec![stay(1)],
        ],
        vec![vec![(0, 1.0)], vec![(1, 1.0)]],
        0,
    );
    for reward in [RewardConfig::default(), RewardConfig::paper(8.0)] {
        let opts = TranslateOptions::default();
        let aut = translate("G goal", &opts).unwrap();
        let h = translate("G !obs", &opts).unwrap();
        let neg = translate("!(G !obs)", &opts).unwrap();
        let spec = HardSpec {
            monitor: safety_monitor(&h, Some(&neg), &mdp, 100).unwrap(),
            penalty: None,
        };
        let p = Product::with_hard(
            &mdp,
            &aut,
            Some(&spec),
            ProductMode::Relaxed,
            reward,
            DEFAULT_MAX_PAIRS,
        )
        .unwrap();
        let p = Arc::new(p);
        let (opt, _) = ldgba_core::analysis::optimal_policy(&p, &Default::default()).unwrap();
        let ev = evaluate(&opt).unwrap();
        assert!(ev.p_hard_violation < 1e-12, "{reward:?}: {ev:?}");
        assert!(ev.violation_rate > 0.99, "{ev:?}");
    }
}
