//! The LDBA and DRA baselines against the reference evaluator on random formulas, and their
//! structure: one Büchi set and limit-determinism for the LDBA, determinism and Rabin
//! acceptance for the DRA.
//!
//! `LDGBA_PROP_CASES` sets the number of random formulas (default 600).

mod common;

use common::*;
use ldgba_core::automaton::{from_hoa, is_limit_deterministic, to_hoa, EpsilonMode};
use ldgba_core::baselines::{dra, ldba, BaselineError, DEFAULT_MAX_DRA_STATES};
use ldgba_core::{translate, translate_formula, Automaton, TranslateOptions};
use rand::Rng;

const SEED: u64 = 0xD8A_5EED;

/// Whether every state has at most one successor per letter and no ε-jump.
fn deterministic(aut: &Automaton) -> bool {
    aut.initial.len() <= 1
        && aut.states.iter().all(|s| {
            s.epsilon.is_empty()
                && s.edges.iter().enumerate().all(|(i, a)| {
                    s.edges[i + 1..].iter().all(|b| {
                        a.guard
                            .cubes
                            .iter()
                            .all(|x| b.guard.cubes.iter().all(|y| x.and(y).is_none()))
                    })
                })
        })
}

fn check_baselines(i: usize, seed: u64) -> Result<(), String> {
    let mut rng = rng_for(seed, i as u64);
    let (mut arena, aps) = arena_with_aps(rng.random_range(2..=3));
    let size = rng.random_range(1..=12);
    let f = random_formula(&mut arena, &mut rng, size, &aps);
    let text = formula_text(&arena, f);
    let aut = translate_formula(&mut arena, f, &TranslateOptions::default())
        .map_err(|e| format!("translate: {e}\n  formula: {text}"))?;
    let checker = Checker::new(&arena, f, CheckConfig::STANDARD, &mut rng);
    let l = ldba(&aut).map_err(|e| format!("ldba: {e}\n  formula: {text}"))?;
    if l.num_sets != 1 || !is_limit_deterministic(&l) {
        return Err(format!(
            "LDBA is not a limit-deterministic Büchi automaton\n  formula: {text}\n{}",
            summary(&l)
        ));
    }
    checker.check(&l, "ldba")?;
    let d = match dra(&aut, 20_000) {
        Ok(d) => d,
        // Letters are enumerated and the state space may explode: a clear error is fine.
        Err(BaselineError::StateLimit { .. }) => return Ok(()),
        Err(e) => return Err(format!("dra: {e}\n  formula: {text}")),
    };
    if !deterministic(&d) {
        return Err(format!(
            "DRA is not deterministic\n  formula: {text}\n{}",
            summary(&d)
        ));
    }
    checker.check_language(&d, "dra")?;
    // The HOA round trip keeps the Rabin condition.
    let back = from_hoa(&to_hoa(&d, EpsilonMode::Fold)).map_err(|e| format!("HOA: {e}"))?;
    checker.check_language(&back, "dra via HOA")
}

#[test]
fn random_formulas_ldba_and_dra_match_the_evaluator() {
    let n = env_usize("LDGBA_PROP_CASES", 600);
    let failures = parallel_failures(n, |i| check_baselines(i, SEED));
    assert_no_failures(&format!("baselines (seed {SEED:#x})"), n, &failures);
}

#[test]
fn paper_formula_dra_is_rabin_and_small() {
    let aut = translate(
        "GF b1 & GF b2 & GF b3 & G !obs",
        &TranslateOptions::default(),
    )
    .unwrap();
    let l = ldba(&aut).unwrap();
    assert_eq!(l.num_sets, 1);
    assert_eq!(l.num_states(), 3, "one state per counter value");
    let d = dra(&aut, DEFAULT_MAX_DRA_STATES).unwrap();
    let hoa = to_hoa(&d, EpsilonMode::Fold);
    assert!(hoa.contains("acc-name: Rabin"), "{hoa}");
    assert!(deterministic(&d));
    assert!(d.num_states() <= 4, "{} states", d.num_states());
}

#[test]
fn non_limit_deterministic_input_is_refused() {
    let hoa = "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
               State: 0\n[t] 0\n[t] 1\nState: 1\n[0] 1 {0}\n[0] 0 {0}\n--END--\n";
    let aut = from_hoa(hoa).unwrap();
    assert_eq!(ldba(&aut), Err(BaselineError::NotLimitDeterministic));
}

#[test]
fn dra_product_learns_case1_like_the_ldgba() {
    use ldgba_core::analysis::{evaluate, feasibility};
    use ldgba_core::learn::{Policy, TrainConfig, Trainer};
    use ldgba_core::mdp::{paper_case1, PAPER_CASE1_TASK};
    use ldgba_core::product::{Product, ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
    use std::sync::Arc;

    let mdp = paper_case1().unwrap();
    let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
    let d = dra(&aut, DEFAULT_MAX_DRA_STATES).unwrap();
    // The frontier product reads a Rabin automaton through its conversion to an LDGBA
    // (issue 14: never refused, never used unconverted); the Rabin mode takes it as is.
    let relaxed = Product::new(
        &mdp,
        &d,
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    )
    .unwrap();
    assert!(relaxed.automaton.is_generalized_buchi());
    assert!(ldgba_core::automaton::is_product_ready(&relaxed.automaton));
    let p = Arc::new(
        Product::new(
            &mdp,
            &d,
            ProductMode::Rabin,
            RewardConfig {
                mode: RewardMode::MultiDiscount,
                ..RewardConfig::default()
            },
            DEFAULT_MAX_PAIRS,
        )
        .unwrap(),
    );
    let cfg = TrainConfig {
        episodes: 20_000,
        horizon: 100,
        seed: 1,
        ..TrainConfig::default()
    };
    let mut t = Trainer::new(p.clone(), cfg).unwrap();
    t.run(u64::MAX);
    let ev = evaluate(&Policy::greedy(p, t.q(), 0)).unwrap();
    assert_eq!(feasibility(&mdp, &aut).unwrap().max_p_phi, 1.0);
    // The DRA's BSCC acceptance is the Rabin condition; learning reaches the task surely.
    assert!(ev.p_exact > 0.99, "{ev:?}");
}
