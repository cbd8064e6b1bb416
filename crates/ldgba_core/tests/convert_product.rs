//! The conversion is what makes products of foreign automata correct: on random MDPs,
//! max Pr(φ) with the LDGBA of a HOA automaton for φ (`for_product`) equals max Pr(φ) with
//! our own translation of φ. The automata are the kinds the issue met: nondeterministic Büchi
//! automata that are not limit-deterministic, deterministic parity, Rabin and co-Büchi ones.

use ldgba_core::analysis::feasibility;
use ldgba_core::automaton::{for_product, from_hoa, is_limit_deterministic, is_product_ready};
use ldgba_core::mdp::{Choice, Mdp, Transition};
use ldgba_core::{translate, TranslateOptions};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// (formula, HOA text of an automaton for it).
const CASES: [(&str, &str); 7] = [
    (
        "GF p",
        "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
         State: 0\n[t] 0\n[t] 1\nState: 1\n[0] 0 {0}\n[t] 1\n--END--\n",
    ),
    (
        "FG p",
        "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
         State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 1 {0}\n[0] 2\nState: 2\n[0] 1\n--END--\n",
    ),
    (
        "F(p & X p)",
        "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
         State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 2\n[t] 0\nState: 2 {0}\n[t] 2\n[0] 0\n--END--\n",
    ),
    (
        "GF p | GF !p",
        "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
         State: 0\n[t] 1\n[t] 2\n[t] 0\nState: 1\n[0] 1 {0}\n[!0] 1\n[t] 2\nState: 2\n\
         [!0] 2 {0}\n[0] 2\n[t] 1\n--END--\n",
    ),
    (
        "FG p",
        "HOA: v1.1\nStates: 1\nStart: 0\nAP: 1 \"p\"\nacc-name: co-Buchi\nAcceptance: 1 Fin(0)\n\
         --BODY--\nState: 0\n[0] 0\n[!0] 0 {0}\n--END--\n",
    ),
    (
        "GF p -> GF q",
        "HOA: v1\nStates: 1\nStart: 0\nAP: 2 \"p\" \"q\"\nacc-name: parity max even 3\n\
         Acceptance: 3 Inf(2) | (Fin(1) & Inf(0))\n--BODY--\nState: 0\n[1] 0 {2}\n\
         [0&!1] 0 {1}\n[!0&!1] 0 {0}\n--END--\n",
    ),
    (
        "FG p | GF q",
        "HOA: v1\nStates: 1\nStart: 0\nAP: 2 \"p\" \"q\"\nacc-name: Rabin 2\n\
         Acceptance: 4 (Fin(0) & Inf(1)) | (Fin(2) & Inf(3))\n--BODY--\nState: 0\n\
         [0&1] 0 {1 3}\n[0&!1] 0 {1}\n[!0&1] 0 {0 3}\n[!0&!1] 0 {0}\n--END--\n",
    ),
];

/// A random MDP over APs `p`, `q` with 2–5 states, 1–2 actions, random labels.
fn random_mdp(rng: &mut Pcg64) -> Mdp {
    let n = rng.random_range(2..=5u32);
    let choices = (0..n)
        .map(|_| {
            (0..rng.random_range(1..=2u32))
                .map(|action| {
                    let a = rng.random_range(0..n);
                    let b = rng.random_range(0..n);
                    let p = [0.5, 0.3, 1.0][rng.random_range(0..3)];
                    let mut transitions = vec![Transition { next: a, prob: p }];
                    if p < 1.0 {
                        transitions.push(Transition {
                            next: b,
                            prob: 1.0 - p,
                        });
                    }
                    Choice {
                        action,
                        transitions,
                    }
                })
                .collect()
        })
        .collect();
    let labels = (0..n)
        .map(|_| {
            if rng.random_bool(0.3) {
                vec![(rng.random_range(0..4), 0.5), (rng.random_range(0..4), 0.5)]
            } else {
                vec![(rng.random_range(0..4), 1.0)]
            }
        })
        .collect();
    Mdp::new(
        vec!["p".into(), "q".into()],
        (0..n).map(|i| format!("s{i}")).collect(),
        vec!["a0".into(), "a1".into()],
        choices,
        labels,
        0,
    )
}

#[test]
fn converted_automata_give_the_translators_probabilities() {
    let mut rng = Pcg64::seed_from_u64(1414);
    for (formula, text) in CASES {
        let hoa = from_hoa(text).unwrap();
        if hoa.states.len() > 1 {
            // The case: products of these used to give wrong numbers silently.
            assert!(!is_limit_deterministic(&hoa), "{formula}");
        }
        let ready = for_product(&hoa, 10_000).unwrap();
        assert!(is_limit_deterministic(&ready));
        let ours = translate(formula, &TranslateOptions::default()).unwrap();
        for _ in 0..40 {
            let m = random_mdp(&mut rng);
            let a = feasibility(&m, &ready).unwrap();
            let b = feasibility(&m, &ours).unwrap();
            assert!(
                (a.max_p_phi - b.max_p_phi).abs() < 1e-6,
                "{formula}: {} with the HOA automaton, {} with the translation\n{m:?}",
                a.max_p_phi,
                b.max_p_phi
            );
        }
    }
}

/// The "0.5 where Storm says 1": an NBA for `GF p | GF !p` that commits at its first
/// step to one disjunct, on an MDP whose coin decides after that step which one holds.
#[test]
fn committing_nba_needs_the_conversion() {
    let nba = from_hoa(
        "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
         State: 0\n[t] 1\n[t] 2\nState: 1\n[0] 1 {0}\n[!0] 1\nState: 2\n[!0] 2 {0}\n[0] 2\n--END--\n",
    )
    .unwrap();
    // Limit-deterministic by structure, but its letter nondeterminism is a commitment.
    assert!(is_limit_deterministic(&nba) && !is_product_ready(&nba));
    let one = |next| vec![Transition { next, prob: 1.0 }];
    let m = Mdp::new(
        vec!["p".into()],
        vec!["coin".into(), "only p".into(), "only !p".into()],
        vec!["go".into()],
        vec![
            vec![Choice {
                action: 0,
                transitions: vec![
                    Transition { next: 1, prob: 0.5 },
                    Transition { next: 2, prob: 0.5 },
                ],
            }],
            vec![Choice {
                action: 0,
                transitions: one(1),
            }],
            vec![Choice {
                action: 0,
                transitions: one(2),
            }],
        ],
        vec![vec![(0, 1.0)], vec![(1, 1.0)], vec![(0, 1.0)]],
        0,
    );
    let converted = feasibility(&m, &for_product(&nba, 1000).unwrap()).unwrap();
    assert!(
        (converted.max_p_phi - 1.0).abs() < 1e-6,
        "{}",
        converted.max_p_phi
    );
    let raw = feasibility(&m, &nba).map(|f| f.max_p_phi);
    eprintln!(
        "unconverted NBA: {raw:?}, converted: {}",
        converted.max_p_phi
    );
}
