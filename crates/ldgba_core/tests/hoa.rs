//! HOA reading and writing: round trips, files as Spot and Owl write them, error positions,
//! and robustness of the reader on arbitrary input.

use ldgba_core::automaton::{
    accepts_lasso, from_hoa, from_hoa_guessing, from_hoa_index, hoa_count, to_hoa, EpsilonMode,
};
use ldgba_core::{AccCond, Automaton, Cube, Edge, Guard, State};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// The letters of a guard over `n` APs, as a truth table.
fn table(g: &Guard, n: usize) -> Vec<bool> {
    (0..1u64 << n).map(|l| g.matches(l)).collect()
}

/// Edges of a state as sorted `(target, marks, truth table)`, false edges dropped.
fn edge_set(s: &State, n: usize, dedup: bool) -> Vec<(u32, u64, Vec<bool>)> {
    let mut v: Vec<_> = s
        .edges
        .iter()
        .filter(|e| !e.guard.is_false())
        .map(|e| (e.target, e.marks, table(&e.guard, n)))
        .collect();
    v.sort();
    if dedup {
        v.dedup();
    }
    v
}

/// Same automaton up to the syntax of guards (and duplicate edges when `dedup`).
fn assert_same(a: &Automaton, b: &Automaton, dedup: bool) {
    assert_eq!(a.aps, b.aps);
    assert_eq!(a.states.len(), b.states.len());
    assert_eq!(a.initial, b.initial);
    assert_eq!(a.num_sets, b.num_sets);
    assert_eq!(a.acceptance, b.acceptance);
    assert_eq!(a.name, b.name);
    for (q, (x, y)) in a.states.iter().zip(&b.states).enumerate() {
        assert_eq!(x.name, y.name, "state {q}");
        let n = a.aps.len();
        assert_eq!(
            edge_set(x, n, dedup),
            edge_set(y, n, dedup),
            "edges of state {q}"
        );
        let (mut ex, mut ey) = (x.epsilon.clone(), y.epsilon.clone());
        ex.sort_unstable();
        ex.dedup();
        ey.sort_unstable();
        assert_eq!(ex, ey, "ε-jumps of state {q}");
    }
}

/// 1-based line and column of the first occurrence of `needle`.
fn pos_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).expect("needle in text");
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    (line, col)
}

fn cube(care: u64, value: u64) -> Guard {
    Guard {
        cubes: vec![Cube { care, value }],
    }
}

/// A random automaton over `aps` APs: guards are random DNFs, marks below `sets`.
fn random_automaton(seed: u64, with_eps: bool) -> Automaton {
    let mut r = Pcg64::seed_from_u64(seed);
    let n_aps = r.random_range(0..4usize);
    let sets = r.random_range(0..4u32);
    let n = r.random_range(1..6u32);
    let mut a = Automaton::new((0..n_aps).map(|i| format!("p{i}")).collect(), sets);
    let full = (1u64 << n_aps) - 1;
    a.initial = (0..r.random_range(1..3))
        .map(|_| r.random_range(0..n))
        .collect();
    a.initial.dedup();
    if r.random_bool(0.3) {
        a.name = Some(format!("rand \"{seed}\""));
    }
    for q in 0..n {
        let mut s = State::default();
        if r.random_bool(0.5) {
            s.name = Some(format!("q{q}"));
        }
        for _ in 0..r.random_range(0..4) {
            let cubes = (0..r.random_range(1..3))
                .map(|_| {
                    let care = r.random::<u64>() & full;
                    Cube {
                        care,
                        value: r.random::<u64>() & care,
                    }
                })
                .collect();
            let marks = if sets == 0 {
                0
            } else {
                r.random::<u64>() & ((1 << sets) - 1)
            };
            s.edges.push(Edge {
                target: r.random_range(0..n),
                guard: Guard { cubes },
                marks,
            });
        }
        if with_eps && r.random_bool(0.4) {
            let t = r.random_range(0..n);
            s.epsilon.push(t);
        }
        a.states.push(s);
    }
    a
}

#[test]
fn keep_round_trip_preserves_jumps() {
    for seed in 0..300 {
        let a = random_automaton(seed, true);
        let text = to_hoa(&a, EpsilonMode::Keep);
        let b = from_hoa(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_same(&a, &b, false);
    }
}

#[test]
fn fold_round_trip_is_identity_without_jumps() {
    for seed in 0..300 {
        let a = random_automaton(seed, false);
        let b = from_hoa(&to_hoa(&a, EpsilonMode::Fold)).unwrap();
        assert_same(&a, &b, true);
    }
}

#[test]
fn fold_removes_jumps_and_keeps_the_language() {
    let mut r = Pcg64::seed_from_u64(7);
    for seed in 0..200 {
        let a = random_automaton(seed, true);
        let b = from_hoa(&to_hoa(&a, EpsilonMode::Fold)).unwrap();
        assert_eq!(b.num_epsilon_edges(), 0);
        // accepts_lasso counts a cycle of ε-jumps alone (no letter read) as a run, which only
        // matters when the empty set of marks is accepting: skip those conditions.
        if a.acceptance.holds(0) {
            continue;
        }
        let letters = 1u64 << a.aps.len();
        for _ in 0..20 {
            let prefix: Vec<u64> = (0..r.random_range(0..3))
                .map(|_| r.random_range(0..letters))
                .collect();
            let cycle: Vec<u64> = (0..r.random_range(1..4))
                .map(|_| r.random_range(0..letters))
                .collect();
            assert_eq!(
                accepts_lasso(&a, &prefix, &cycle),
                accepts_lasso(&b, &prefix, &cycle),
                "seed {seed}, {prefix:?} ({cycle:?})^ω"
            );
        }
    }
}

#[test]
fn spot_state_based_buchi() {
    let text = r#"HOA: v1
name: "GF(a & Xb)"
States: 3
Start: 0
AP: 2 "a" "b"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc complete
properties: stutter-invariant
--BODY--
State: 0
[0] 1
[!0] 0
State: 1
[0&1] 2
[0&!1] 1
[!0&1] 2
[!0&!1] 0
State: 2 {0}
[0] 1
[!0] 0
--END--
"#;
    let a = from_hoa(text).unwrap();
    assert_eq!(a.aps, vec!["a", "b"]);
    assert_eq!(
        (a.states.len(), a.initial.clone(), a.num_sets),
        (3, vec![0], 1)
    );
    assert_eq!(a.acceptance, AccCond::Inf(0));
    assert_eq!(a.acc_name.as_deref(), Some("Buchi"));
    assert_eq!(a.name.as_deref(), Some("GF(a & Xb)"));
    assert!(a.states[2].edges.iter().all(|e| e.marks == 1));
    assert!(a.states[..2]
        .iter()
        .all(|s| s.edges.iter().all(|e| e.marks == 0)));
    assert_eq!(a.states[1].edges[1].guard, cube(3, 1));
    // (a, then a&b)^ω is accepted, a^ω is not.
    assert!(accepts_lasso(&a, &[], &[1, 3]));
    assert!(!accepts_lasso(&a, &[], &[1]));
}

#[test]
fn spot_generalized_buchi() {
    let text = r#"HOA: v1
name: "GFa & GFb"
States: 1
Start: 0
AP: 2 "a" "b"
acc-name: generalized-Buchi 2
Acceptance: 2 Inf(0)&Inf(1)
properties: trans-labels explicit-labels trans-acc complete
properties: deterministic stutter-invariant
--BODY--
State: 0
[!0&!1] 0
[0&!1] 0 {0}
[!0&1] 0 {1}
[0&1] 0 {0 1}
--END--"#;
    let a = from_hoa(text).unwrap();
    assert_eq!(a.acceptance, AccCond::generalized_buchi(2));
    assert!(a.is_generalized_buchi());
    assert_eq!(a.acc_name.as_deref(), Some("generalized-Buchi 2"));
    let marks: Vec<u64> = a.states[0].edges.iter().map(|e| e.marks).collect();
    assert_eq!(marks, vec![0, 1, 2, 3]);
    assert!(accepts_lasso(&a, &[], &[1, 2]));
    assert!(!accepts_lasso(&a, &[], &[1]));
    // Written back, it is the same text modulo properties.
    let out = to_hoa(&a, EpsilonMode::Fold);
    assert!(out.contains("acc-name: generalized-Buchi 2\nAcceptance: 2 Inf(0)&Inf(1)\n"));
    assert!(out.contains("properties: trans-labels explicit-labels trans-acc deterministic\n"));
    assert!(out.contains("[0&1] 0 {0 1}\n"));
}

#[test]
fn owl_rabin() {
    let text = r#"HOA: v1
tool: "owl ltl2dra" "21.0"
name: "(GFa -> GFb)"
States: 2
Start: 0
AP: 2 "a" "b"
acc-name: Rabin 2
Acceptance: 4 (Fin(0) & Inf(1)) | (Fin(2) & Inf(3))
properties: trans-acc trans-label deterministic complete
--BODY--
State: 0 "s0"
[!0 & !1] 0 {1}
[0 & !1] 0 {0}
[1] 0 {3}
State: 1
[t] 1
--END--
"#;
    let a = from_hoa(text).unwrap();
    let pair = |f, i| AccCond::And(Box::new(AccCond::Fin(f)), Box::new(AccCond::Inf(i)));
    assert_eq!(
        a.acceptance,
        AccCond::Or(Box::new(pair(0, 1)), Box::new(pair(2, 3)))
    );
    assert_eq!(a.num_sets, 4);
    assert_eq!(a.acc_name.as_deref(), Some("Rabin 2"));
    assert_eq!(a.states[0].name.as_deref(), Some("s0"));
    assert!(!a.is_generalized_buchi());
    // GFa & FG!b is rejected, FG!a accepted, GFb accepted.
    assert!(!accepts_lasso(&a, &[], &[1]));
    assert!(accepts_lasso(&a, &[], &[0]));
    assert!(accepts_lasso(&a, &[], &[2]));
    let out = to_hoa(&a, EpsilonMode::Fold);
    assert!(out.contains("acc-name: Rabin 2\nAcceptance: 4 (Fin(0)&Inf(1))|(Fin(2)&Inf(3))\n"));
    assert_same(&a, &from_hoa(&out).unwrap(), false);
}

#[test]
fn spot_parity() {
    let text = r#"HOA: v1
States: 2
Start: 0
AP: 1 "a"
acc-name: parity max even 3
Acceptance: 3 Inf(2) | (Fin(1) & Inf(0))
properties: trans-labels explicit-labels trans-acc colored deterministic
--BODY--
State: 0
[0] 0 {2}
[!0] 1 {1}
State: 1
[0] 0 {0}
[!0] 1 {1}
--END--
"#;
    let a = from_hoa(text).unwrap();
    assert_eq!(a.acc_name.as_deref(), Some("parity max even 3"));
    assert!(a.acceptance.holds(0b100) && a.acceptance.holds(0b001) && !a.acceptance.holds(0b011));
    assert!(accepts_lasso(&a, &[], &[1]));
    assert!(!accepts_lasso(&a, &[], &[0]));
}

#[test]
fn implicit_labels_state_and_transition_based() {
    // The HOA specification's state-based Rabin example.
    let text = r#"HOA: v1
States: 3
Start: 0
acc-name: Rabin 1
Acceptance: 2 (Fin(0) & Inf(1))
AP: 2 "a" "b"
--BODY--
State: 0 "a U b" { 0 }
  2  /* !a  & !b */
  0  /*  a  & !b */
  1  /* !a  &  b */
  1  /*  a  &  b */
State: 1 { 1 }
  1 1 1 1       /* four transitions on one line */
State: 2 "sink state" { 0 }
  2 2 2 2
--END--
"#;
    let a = from_hoa(text).unwrap();
    let targets: Vec<u32> = a.states[0].edges.iter().map(|e| e.target).collect();
    assert_eq!(targets, vec![2, 0, 1, 1]);
    assert_eq!(a.states[0].edges[1].guard, cube(3, 1));
    assert_eq!(a.states[0].edges[2].guard, cube(3, 2));
    assert!(a.states[1].edges.iter().all(|e| e.marks == 2));
    assert_eq!(a.states[2].name.as_deref(), Some("sink state"));
    // Transition-based marks with implicit labels.
    let text = "HOA: v1 States: 1 Start: 0 Acceptance: 2 (Inf(0) & Inf(1)) AP: 2 \"a\" \"b\" \
                --BODY-- State: 0 0 0 {0} 0 {1} 0 {0 1} --END--";
    let a = from_hoa(text).unwrap();
    let marks: Vec<u64> = a.states[0].edges.iter().map(|e| e.marks).collect();
    assert_eq!(marks, vec![0, 1, 2, 3]);
}

#[test]
fn aliases_comments_and_header_order() {
    let text = r#"HOA: v1
/* aliases may come before AP: /* and comments nest */ */
Alias: @a 0
Alias: @bc 1 & 2
name: "GFa & GF(b & c)"
Acceptance: 2 (Inf(0) & Inf(1))
States: 1
Start: 0
AP: 3 "a" "b" "c"
acc-name: generalized-Buchi 2
unknown-item: 1 "x" t foo
controllable-AP: 1 2
--BODY--
State: 0
[!@a & !@bc] 0
[@a & !@bc]  0 {0}
[!@a & @bc]  0 {1}
[@a & @bc]   0 {0 1}
--END--
"#;
    let a = from_hoa(text).unwrap();
    // An unknown item with an upper-case initial may change the meaning (HOA): refused.
    let upper = text.replace("unknown-item:", "Unknown-Semantic:");
    let err = from_hoa(&upper).unwrap_err();
    assert!(
        err.message
            .contains("unknown header item 'Unknown-Semantic:'"),
        "{err}"
    );
    assert_eq!(err.line, 11);
    let e = &a.states[0].edges;
    // !(b & c) is !b | !c.
    assert_eq!(
        e[0].guard.cubes,
        vec![Cube { care: 3, value: 0 }, Cube { care: 5, value: 0 }]
    );
    assert_eq!(e[3].guard, cube(7, 7));
    for l in 0..8u64 {
        let hits: Vec<usize> = (0..4).filter(|&i| e[i].guard.matches(l)).collect();
        assert_eq!(hits.len(), 1, "letter {l}");
    }
}

#[test]
fn state_labels_and_several_start_states() {
    let text = r#"HOA: v1
name: "GFa"
States: 2
Start: 0
Start: 1
acc-name: Buchi
Acceptance: 1 Inf(0)
AP: 1 "a"
--BODY--
State: [0] 0 {0}
  0 1
State: [!0] 1
  0 1
--END--
"#;
    let a = from_hoa(text).unwrap();
    assert_eq!(a.initial, vec![0, 1]);
    assert!(a.states[0]
        .edges
        .iter()
        .all(|e| e.guard == cube(1, 1) && e.marks == 1));
    assert!(a.states[1]
        .edges
        .iter()
        .all(|e| e.guard == cube(1, 0) && e.marks == 0));
    assert!(accepts_lasso(&a, &[0, 0], &[1, 0]));
    assert!(!accepts_lasso(&a, &[1], &[0]));
    let out = to_hoa(&a, EpsilonMode::Fold);
    assert!(out.contains("Start: 0\nStart: 1\n") && !out.contains("deterministic"));
}

#[test]
fn missing_states_header_is_inferred() {
    let text = r#"HOA: v1
name: "GFa | G(b <-> Xa)"
Start: 0
acc-name: Buchi
Acceptance: 1 Inf(0)
AP: 2 "a" "b"
properties: explicit-labels trans-labels
--BODY--
State: 0
 [t] 1
 [1] 2
 [!1] 3
State: 1 "GFa"
 [0] 1 {0}
 [!0] 1
State: 2 "a & G(b <-> Xa)" {0}
 [0&1] 2
 [0&!1] 3
State: 3 "!a & G(b <-> Xa)" {0}
 [!0&1] 2
 [!0&!1] 3
--END--
HOA: v1 this second automaton of the stream is not read $$$
"#;
    let a = from_hoa(text).unwrap();
    assert_eq!(a.states.len(), 4);
    assert_eq!(a.states[2].edges[1].marks, 1);
    let text = "HOA: v1 Acceptance: 0 t --BODY-- State: 1 [t] 4 --END--";
    let a = from_hoa(text).unwrap();
    assert_eq!(a.states.len(), 5);
    assert!(a.initial.is_empty() && a.states[0].edges.is_empty());
    assert_eq!(a.acceptance, AccCond::True);
}

#[test]
fn epsilon_ap_gives_jumps() {
    // Jumps are [k] edges, letter edges carry !k (here k = 1); `[!0 | 1]` joins a jump cube to
    // letters, which a file without the header item is not taken to mean (below).
    let text = r#"HOA: v1
States: 3
Start: 0
AP: 2 "a" "epsilon"
ldgba-epsilon: "epsilon"
acc-name: Buchi
Acceptance: 1 Inf(0)
--BODY--
State: 0
[!1] 0
[1] 1
[1] 2
State: 1
[0&!1] 1 {0}
State: 2
[!0] 2 {0}
[!0 | 1] 2
--END--
"#;
    let guessed = text.replace("ldgba-epsilon: \"epsilon\"\n", "");
    assert_eq!(from_hoa(&guessed).unwrap().aps, vec!["a", "epsilon"]);
    let a = from_hoa(text).unwrap();
    assert_eq!(a.aps, vec!["a"]);
    assert_eq!(a.states[0].epsilon, vec![1, 2]);
    assert_eq!(
        a.states[0].edges,
        vec![Edge {
            target: 0,
            guard: Guard::tt(),
            marks: 0
        }]
    );
    assert_eq!(a.states[1].edges[0].guard, cube(1, 1));
    // `!0 | 1` is `!0` once epsilon is false.
    assert_eq!(a.states[2].edges[1].guard, cube(1, 0));
    assert!(accepts_lasso(&a, &[1, 0], &[1]));
    assert!(accepts_lasso(&a, &[], &[0]));
    // The 65th AP of the file is fine when one of them is epsilon.
    let mut names: Vec<String> = (0..64).map(|i| format!("\"p{i}\"")).collect();
    names.insert(3, "\"epsilon\"".into());
    let text = format!(
        "HOA: v1 AP: 65 {} Acceptance: 0 t --BODY-- State: 0 [64 & !3] 0 [3] 1 \
         State: 1 [64] 1 --END--",
        names.join(" ")
    );
    let a = from_hoa(&text).unwrap();
    assert_eq!(a.aps.len(), 64);
    assert_eq!(a.states[0].edges[0].guard, cube(1 << 63, 1 << 63));
    assert_eq!(a.states[0].epsilon, vec![1]);
    // Used as an ordinary AP, it is the 65th: too many.
    let ordinary = text.replace("[3] 1", "[3 & 64] 1");
    let err = from_hoa(&ordinary).unwrap_err().to_string();
    assert!(err.contains("more than 64 APs"), "{err}");
}

/// A one-state `GF a` automaton over the AP named `name` (Spot's shape).
fn gf(name: &str, header: &str) -> String {
    format!(
        "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"{name}\"\n{header}acc-name: Buchi\n\
         Acceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0] 0 {{0}}\n[!0] 0\n--END--\n"
    )
}

#[test]
fn an_ap_named_epsilon_is_ordinary_where_the_file_does_not_use_it_as_the_marker() {
    // `GF epsilon` as Spot writes it: `[epsilon]` is a self-loop, which no marker's jump is.
    let a = from_hoa(&gf("epsilon", "")).unwrap();
    let b = from_hoa(&gf("a", "")).unwrap();
    assert_eq!(a.aps, vec!["epsilon"]);
    assert_eq!(a.states, b.states);
    assert!(accepts_lasso(&a, &[], &[1]));
    assert!(!accepts_lasso(&a, &[1], &[0]));
    let cases = [
        // A cube that needs it with another literal.
        "State: 0\n[0 & 1] 1\n[!0] 0\nState: 1\n[t] 1 {0}\n",
        // Every edge a jump: no run would read a letter.
        "State: 0\n[0] 1\nState: 1\n[0] 0 {0}\n",
        // Implicit labels name every AP in every letter.
        "State: 0\n1\n0\n1\n0\nState: 1\n1 {0}\n1\n1\n1\n",
        // A jump cube beside letters.
        "State: 0\n[0 | 1] 1\n[!0] 0\nState: 1\n[t] 1 {0}\n",
        // The only other edge is false: no letter edge.
        "State: 0\n[0] 1\n[f] 0\nState: 1\n[0] 0 {0}\n",
        // A state label.
        "State: [0] 0\n1\nState: 1\n[t] 1 {0}\n",
    ];
    for body in cases {
        let text = format!(
            "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"epsilon\" \"b\"\nAcceptance: 1 Inf(0)\n\
             --BODY--\n{body}--END--\n"
        );
        let a = from_hoa(&text).unwrap();
        assert_eq!(a.aps, vec!["epsilon", "b"], "{body}");
        assert!(a.states.iter().all(|s| s.epsilon.is_empty()), "{body}");
    }
    // One AP, implicit labels: the letter `epsilon` is no jump.
    let one = "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"epsilon\"\nAcceptance: 1 Inf(0)\n\
               --BODY--\nState: 0\n0\n1\nState: 1 {0}\n1\n0\n--END--\n";
    let (a, guessed) = from_hoa_guessing(one, None).unwrap();
    assert!(!guessed && a.aps == vec!["epsilon"] && a.states[0].epsilon.is_empty());
    // Mungojerrie's shape is guessed, and the guess is reported.
    let mj = "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"a\" \"epsilon\"\nAcceptance: 1 Inf(0)\n\
              --BODY--\nState: 0\n[t] 0\n[1] 1\nState: 1\n[0] 1 {0}\n--END--\n";
    let (a, guessed) = from_hoa_guessing(mj, None).unwrap();
    assert!(guessed && a.aps == vec!["a"] && a.states[0].epsilon == vec![1]);
    let stream = format!("{}{mj}", gf("epsilon", ""));
    assert!(!from_hoa_guessing(&stream, Some(0)).unwrap().1);
    assert!(from_hoa_guessing(&stream, Some(1)).unwrap().1);
    // The header item decides whatever the use.
    let named = from_hoa(&gf("epsilon", "ldgba-epsilon: none\n")).unwrap();
    assert_eq!(named.states, b.states);
}

#[test]
fn errors_point_at_the_offending_token() {
    let h = "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"a\" \"b\"\nAcceptance: 2 Inf(0)&Inf(1)\n";
    let cases: Vec<(String, &str, &str)> = vec![
        (
            format!("{h}Start: 0 & 1\n--BODY--\n--END--"),
            "& 1",
            "alternating",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0] 1&0\n--END--"),
            "&0",
            "alternating",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0] 2\n--END--"),
            "2\n--END",
            "unknown state 2",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0] 1 {{0 2}}\n--END--"),
            "2}",
            "acceptance set 2",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0 & !2] 1\n--END--"),
            "2]",
            "AP index 2",
        ),
        (
            format!("{h}--BODY--\nState: 0\nState: 0\n--END--"),
            "0\n--END",
            "defined twice",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[@x] 0\n--END--"),
            "@x",
            "undefined alias",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0] 0\n"),
            "",
            "expected 'State:' or '--END--'",
        ),
        (
            format!("{h}--BODY--\nState: 0 0 0 0\n--END--"),
            "0 0 0 0\n",
            "3 implicitly",
        ),
        (
            format!("{h}--BODY--\nState: 0 0 [0] 0\n--END--"),
            "[0] 0\n--",
            "labelled edge after",
        ),
        (
            format!("{h}--BODY--\nState: 0 [0] 0 1\n--END--"),
            "1\n--END",
            "unlabelled edge",
        ),
        (
            format!("{h}--BODY--\nState: [0] 0 [0] 0\n--END--"),
            "[0] 0\n--",
            "edge label in a state",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0 | ] 0\n--END--"),
            "] 0",
            "label expression",
        ),
        (
            format!("{h}--BODY--\nState: 0\n[0 $ 1] 0\n--END--"),
            "$",
            "unexpected character",
        ),
        (
            format!("{h}name: \"x\"\nname: \"y\"\n--BODY--\n--END--"),
            "name: \"y",
            "duplicate",
        ),
        (
            format!("{h}--BODY--\nState: 0 /* open\n--END--"),
            "/* open",
            "unterminated comment",
        ),
        (format!("{h}--BODY--\n --ABORT--\n"), "--ABORT", "aborted"),
        // Complemented sets take a fresh set each (`Inf(!0)` itself is read since v1.1 support).
        (
            "HOA: v1\nAcceptance: 64 Inf(!0)\n--BODY--\n--END--".into(),
            "0)",
            "complemented",
        ),
        (
            "HOA: v1\nAcceptance: 2 Fin(2)\n--BODY--\n--END--".into(),
            "2)",
            "acceptance set 2",
        ),
        (
            "HOA: v1\nAcceptance: 1 Foo(0)\n--BODY--\n--END--".into(),
            "Foo",
            "unknown acceptance",
        ),
        (
            "HOA: v1\nAcceptance: 65 t\n--BODY--\n--END--".into(),
            "65",
            "more than 64",
        ),
        (
            "HOA: v1\nAP: 1 \"a\"\n--BODY--\n--END--".into(),
            "--BODY",
            "missing 'Acceptance:'",
        ),
        (
            "HOA: v1\nAP: 2 \"a\" \"a\"\nAcceptance: 0 t".into(),
            "\"a\"\nAcc",
            "duplicate AP",
        ),
        (
            "HOA: v1\nAP: 3 \"a\" \"b\"\nAcceptance: 0 t".into(),
            "Acceptance",
            "lists 2 names",
        ),
        (
            "HOA: v1\nAlias: @a 3\nAP: 1 \"a\"\nAcceptance: 0 t\n--BODY--".into(),
            "3\nAP",
            "AP index 3",
        ),
        (
            "HOA: v1\nStates: 1\nStart: 1\nAcceptance: 0 t\n--BODY--".into(),
            "1\nAcc",
            "unknown start",
        ),
        ("HOA: v2\n".into(), "v2", "unsupported HOA version"),
        ("States: 1\n".into(), "States", "expected 'HOA:'"),
        (
            "HOA: v1\nAcceptance: 0 t\nStates: 2147483647\n--BODY--\n--END--".into(),
            "--END",
            "only 0 defined",
        ),
    ];
    for (text, needle, msg) in cases {
        let e = from_hoa(&text).expect_err(&text);
        assert!(e.message.contains(msg), "{text}\n→ {e}");
        let want = if needle.is_empty() {
            (text.matches('\n').count() + 1, 1)
        } else {
            pos_of(&text, needle)
        };
        assert_eq!((e.line, e.column), want, "{text}\n→ {e}");
    }
}

#[test]
fn resource_limits_are_errors() {
    let names: Vec<String> = (0..65).map(|i| format!("\"p{i}\"")).collect();
    let text = format!(
        "HOA: v1\nAP: 65 {}\nAcceptance: 0 t\n--BODY--\n--END--",
        names.join(" ")
    );
    let e = from_hoa(&text).unwrap_err();
    assert!(e.message.contains("more than 64 APs"));
    assert_eq!((e.line, e.column), (2, 5));
    // Nesting beyond the limit.
    let deep = format!("{}0{}", "(".repeat(500), ")".repeat(500));
    let text = format!("HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: 0 [{deep}] 0 --END--");
    assert!(from_hoa(&text).unwrap_err().message.contains("nested"));
    let text = format!(
        "HOA: v1 Acceptance: 0 {}t{} --BODY-- --END--",
        "(".repeat(500),
        ")".repeat(500)
    );
    assert!(from_hoa(&text).unwrap_err().message.contains("nested"));
    let text = format!(
        "HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: 0 [{}0] 0 --END--",
        "!".repeat(5000)
    );
    assert!(from_hoa(&text).unwrap_err().message.contains("nested"));
    // A DNF blow-up: (0|1)&(2|3)&... over 40 APs has 2^20 cubes.
    let aps: Vec<String> = (0..40).map(|i| format!("\"p{i}\"")).collect();
    let clause: Vec<String> = (0..20)
        .map(|i| format!("({}|{})", 2 * i, 2 * i + 1))
        .collect();
    let text = format!(
        "HOA: v1 AP: 40 {} Acceptance: 0 t --BODY-- State: 0 [{}] 0 --END--",
        aps.join(" "),
        clause.join("&")
    );
    assert!(from_hoa(&text).unwrap_err().message.contains("too complex"));
    // Acceptance conditions are trees: bounded in size, long chains still work end to end.
    let chain = vec!["Inf(0)"; 4000].join("&");
    let text = format!("HOA: v1 Acceptance: 1 {chain} --BODY-- --END--");
    let a = from_hoa(&text).unwrap();
    assert!(a.acceptance.holds(1) && !a.acceptance.holds(0));
    assert!(to_hoa(&a, EpsilonMode::Fold).contains("acc-name: Buchi\nAcceptance: 1 Inf(0)&Inf(0)&"));
    let chain = vec!["Fin(0)"; 5000].join("|");
    let text = format!("HOA: v1 Acceptance: 1 {chain} --BODY-- --END--");
    assert!(from_hoa(&text).unwrap_err().message.contains("larger than"));
    // Long flat chains are fine (no recursion on & and |).
    let chain = vec!["0"; 20000].join("&");
    let text = format!("HOA: v1 AP: 1 \"a\" Acceptance: 0 t --BODY-- State: 0 [{chain}] 0 --END--");
    assert_eq!(
        from_hoa(&text).unwrap().states[0].edges[0].guard,
        cube(1, 1)
    );
}

/// Valid inputs the mutation test starts from.
fn seeds() -> Vec<String> {
    let mut v: Vec<String> = (0..20)
        .map(|s| to_hoa(&random_automaton(s, true), EpsilonMode::Keep))
        .collect();
    v.push(
        "HOA: v1 Alias: @a 0 Acceptance: 4 (Fin(0)&Inf(1))|(Fin(2)&Inf(3)) AP: 2 \"a\" \"b\" \
         --BODY-- State: [!@a] 0 \"x\" {1} 0 1 State: 1 0 1 {2} 1 0 --END--"
            .into(),
    );
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = from_hoa(&text);
        let _ = from_hoa(&format!("HOA: v1 {text}"));
    }

    #[test]
    fn mutated_hoa_never_panics(
        which in 0usize..21,
        edits in prop::collection::vec((any::<u16>(), 0u8..4, prop::sample::select(
            vec!["0", "1", "&", "|", "!", "(", ")", "[", "]", "{", "}", "\"", "@a", "t", "f",
                 "--BODY--", "--END--", "State:", "States: 9", "AP: 70", "2147483647",
                 "epsilon", "Inf(", "Fin(!", "/*", "*/", " ", "\n", "é"]
        )), 1..6),
    ) {
        let all = seeds();
        let mut text = all[which % all.len()].clone();
        for (at, op, piece) in edits {
            let mut i = at as usize % (text.len() + 1);
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            match op {
                0 => text.insert_str(i, piece),
                1 => {
                    let mut j = (i + piece.len()).min(text.len());
                    while !text.is_char_boundary(j) {
                        j += 1;
                    }
                    text.replace_range(i..j, "");
                }
                2 => {
                    let mut j = (i + 1).min(text.len());
                    while !text.is_char_boundary(j) {
                        j += 1;
                    }
                    text.replace_range(i..j, piece);
                }
                _ => text.truncate(i),
            }
        }
        let _ = from_hoa(&text);
    }

    #[test]
    fn keep_round_trip_on_random_automata(seed in any::<u64>()) {
        let a = random_automaton(seed, true);
        let b = from_hoa(&to_hoa(&a, EpsilonMode::Keep)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        assert_same(&a, &b, false);
    }
}

/// Found by the `hoa_read` fuzz target: without an `AP:` header, AP indices in the body
/// were never checked, so the reader returned guards over APs the automaton did not have
/// (and its own HOA output did not read back).
#[test]
fn labels_without_an_ap_header_are_out_of_range() {
    let text = "HOA: v1\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[0] 0 {0}\n--END--\n";
    let e = from_hoa(text).unwrap_err();
    assert!(
        e.message
            .contains("AP index 0 out of range (0 APs declared)"),
        "{e}"
    );
    assert_eq!((e.line, e.column), (5, 2));
    let ok = "HOA: v1\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[t] 0 {0}\n--END--\n";
    let a = from_hoa(ok).unwrap();
    assert!(from_hoa(&to_hoa(&a, EpsilonMode::Keep)).is_ok());
}

#[test]
fn an_aborted_automaton_is_skipped_and_the_stream_goes_on() {
    let one = "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
               State: 0\n[0] 0 {0}\n[!0] 0\n--END--\n";
    let two = one.replace("[0] 0 {0}\n[!0] 0", "[0] 0\n[!0] 0 {0}");
    let aborted = "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"b\"\nAcceptance: 0 t\n--BODY--\nState: 0\n[0] --ABORT--\n";
    let text = format!("{aborted}{one}");
    assert_eq!(hoa_count(&text), 1);
    assert_eq!(from_hoa(&text).unwrap(), from_hoa(one).unwrap());
    assert_eq!(from_hoa_index(&text, 0).unwrap(), from_hoa(one).unwrap());
    // Between two automata it does not hide the second.
    let text = format!("{one}{aborted}{two}");
    assert_eq!(hoa_count(&text), 2);
    assert!(from_hoa(&text)
        .unwrap_err()
        .to_string()
        .contains("holds 2 automata"));
    assert_eq!(from_hoa_index(&text, 1).unwrap(), from_hoa(&two).unwrap());
    // Alone, it is the error it was.
    let err = from_hoa(aborted).unwrap_err().to_string();
    assert!(err.contains("aborted by its producer"), "{err}");
}
