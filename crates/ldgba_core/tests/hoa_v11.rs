//! HOA v1.1 items, complemented acceptance sets, streams of several automata and the ε AP
//! marker (`ldgba-epsilon:`).

use ldgba_core::automaton::{
    accepts_lasso, from_hoa, from_hoa_index, hoa_count, to_hoa, EpsilonMode,
};
use ldgba_core::translate;
use ldgba_core::TranslateOptions;

/// Spot's v1.1 output: dotted header names, negated properties, several `properties:` lines.
const SPOT_V11: &str = r#"HOA: v1.1
States: 2
Start: 0
AP: 1 "a"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc !complete
properties: deterministic
spot.highlight.states: 1 3
--BODY--
State: 0 "bar"
[0] 1
State: 1 "foo" {0}
[t] 1
--END--
"#;

#[test]
fn v1_1_headers_are_read() {
    let a = from_hoa(SPOT_V11).unwrap();
    assert_eq!(a.states.len(), 2);
    assert_eq!(a.states[1].edges[0].marks, 1);
    assert!(accepts_lasso(&a, &[1], &[0]));
    assert!(!accepts_lasso(&a, &[], &[0]));
    let e = from_hoa("HOA: v1.2\nAcceptance: 0 t\n--BODY--\n--END--").unwrap_err();
    assert!(e.message.contains("unsupported HOA version 'v1.2'"), "{e}");
}

/// `Fin(!0)`: the complement of set 0 is seen finitely often, i.e. FG(set 0).
#[test]
fn complemented_sets_keep_their_meaning() {
    let text = |acc: &str| {
        format!(
            "HOA: v1.1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 {acc}\n--BODY--\n\
             State: 0\n[0] 0 {{0}}\n[!0] 0\n--END--\n"
        )
    };
    let fg = from_hoa(&text("Fin(!0)")).unwrap();
    assert_eq!(fg.num_sets, 2);
    assert!(accepts_lasso(&fg, &[0, 0], &[1]));
    assert!(!accepts_lasso(&fg, &[], &[1, 0]));
    let gf_not = from_hoa(&text("Inf(!0)")).unwrap();
    assert!(accepts_lasso(&gf_not, &[1], &[1, 0]));
    assert!(!accepts_lasso(&gf_not, &[0], &[1]));
    // One fresh set per complemented set, however often it is mentioned.
    let both = from_hoa(&text("Inf(!0) & Fin(!0) | Inf(0)")).unwrap();
    assert_eq!(both.num_sets, 2);
    // State-based marks are moved onto the edges first.
    let sb = from_hoa(
        "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Fin(!0)\n--BODY--\n\
         State: 0 {0}\n[0] 0\n[!0] 1\nState: 1\n[t] 0\n--END--\n",
    )
    .unwrap();
    assert!(accepts_lasso(&sb, &[0], &[1]));
    assert!(!accepts_lasso(&sb, &[], &[0]));
}

fn stream(n: usize) -> String {
    (0..n)
        .map(|i| {
            format!(
                "HOA: v1\nname: \"aut{i}\"\nStates: 1\nStart: 0\nAcceptance: 0 t\n--BODY--\n\
                 State: 0\n[t] 0\n--END--\n"
            )
        })
        .collect()
}

#[test]
fn several_automata_need_an_index() {
    let text = stream(3);
    assert_eq!(hoa_count(&text), 3);
    let e = from_hoa(&text).unwrap_err();
    assert!(e.message.contains("holds 3 automata"), "{e}");
    assert!(e.message.contains("index"), "{e}");
    assert_eq!((e.line, e.column), (10, 1));
    for i in 0..3 {
        let a = from_hoa_index(&text, i).unwrap();
        assert_eq!(a.name.as_deref(), Some(format!("aut{i}").as_str()));
    }
    let e = from_hoa_index(&text, 3).unwrap_err();
    assert!(e.message.contains("index 3 out of range"), "{e}");
    assert!(e.message.contains("holds 3 automata"), "{e}");
    // Errors inside a later automaton carry positions in the whole text.
    let bad = format!(
        "{}HOA: v1\nAcceptance: 1 Inf(1)\n--BODY--\n--END--\n",
        stream(1)
    );
    let e = from_hoa_index(&bad, 1).unwrap_err();
    assert_eq!((e.line, e.column), (11, 19), "{e}");
    assert_eq!(
        from_hoa_index(&stream(1), 0).unwrap().name.as_deref(),
        Some("aut0")
    );
}

/// The issue's example: an AP named `epsilon` in our own standard output.
#[test]
fn an_ap_named_epsilon_round_trips() {
    let opts = TranslateOptions::default();
    for f in [
        "GF epsilon",
        "FG epsilon",
        "G(epsilon -> F a)",
        "F epsilon & FG !a",
    ] {
        let aut = translate(f, &opts).unwrap();
        for mode in [EpsilonMode::Fold, EpsilonMode::Keep] {
            let text = to_hoa(&aut, mode);
            let back = from_hoa(&text).unwrap_or_else(|e| panic!("{f} {mode:?}: {e}\n{text}"));
            assert_eq!(back.aps, aut.aps, "{f} {mode:?}");
            if mode == EpsilonMode::Keep {
                assert_eq!(back.num_epsilon_edges(), aut.num_epsilon_edges());
            }
            let n = aut.aps.len() as u32;
            for w in 0..1u64 << (3 * n) {
                let mask = (1u64 << n) - 1;
                let (p, c) = ([w & mask], [w >> n & mask, w >> (2 * n) & mask]);
                assert_eq!(
                    accepts_lasso(&aut, &p, &c),
                    accepts_lasso(&back, &p, &c),
                    "{f} {mode:?} {p:?} {c:?}"
                );
            }
        }
    }
}

#[test]
fn the_epsilon_header_decides() {
    let body = "--BODY--\nState: 0\n[0] 0 {0}\n[!0] 0\n--END--\n";
    let head = "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"epsilon\"\nAcceptance: 1 Inf(0)\n";
    // The item names the marker (taking the marked ε-loop before each letter sees set 0
    // infinitely often) ...
    let a = from_hoa(&format!("{head}ldgba-epsilon: \"epsilon\"\n{body}")).unwrap();
    assert!(a.aps.is_empty() && a.states[0].epsilon.is_empty());
    assert!(accepts_lasso(&a, &[], &[0]));
    // ... `none` makes it an ordinary AP, and so does a file without the item that uses it
    // as no marker does (a self-loop `[epsilon]`: Spot's `GF epsilon`) ...
    for item in ["ldgba-epsilon: none\n", ""] {
        let a = from_hoa(&format!("{head}{item}{body}")).unwrap();
        assert_eq!(a.aps, vec!["epsilon"]);
        assert!(accepts_lasso(&a, &[], &[1]));
        assert!(!accepts_lasso(&a, &[], &[0]));
    }
    // ... and a name picks any AP as the marker.
    let text = "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"a\" \"jump\"\nldgba-epsilon: \"jump\"\n\
                Acceptance: 1 Inf(0)\n--BODY--\nState: 0\n[!1] 0\n[1] 1\nState: 1\n[0&!1] 1 {0}\n--END--\n";
    let a = from_hoa(text).unwrap();
    assert_eq!(a.aps, vec!["a"]);
    assert_eq!(a.states[0].epsilon, vec![1]);
    let e = from_hoa(&text.replace("\"jump\"\nAcc", "\"nope\"\nAcc")).unwrap_err();
    assert!(e.message.contains("not an AP"), "{e}");
}

#[test]
fn written_header_names_tool_and_semi_determinism() {
    let aut = translate("FG a", &TranslateOptions::default()).unwrap();
    let text = to_hoa(&aut, EpsilonMode::Fold);
    assert!(text.contains(&format!(
        "tool: \"ldgba-rl\" \"{}\"\n",
        env!("CARGO_PKG_VERSION")
    )));
    if aut.num_epsilon_edges() > 0 {
        assert!(text.contains(" semi-deterministic\n"), "{text}");
    }
    let gf = translate("GF a", &TranslateOptions::default()).unwrap();
    let text = to_hoa(&gf, EpsilonMode::Fold);
    assert!(
        text.contains(" deterministic\n") && !text.contains("semi-"),
        "{text}"
    );
}

/// Mungojerrie's `knuthYao-ldba.hoa`: a `colored` parity automaton whose ε-edge carries a mark.
const MARKED_JUMP: &str = r#"HOA: v1
name: "FG d6"
States: 3
Start: 0
acc-name: parity max odd 2
Acceptance: 2 Inf(1) | Fin(0)
AP: 2 "d6" "epsilon"
properties: complete colored trans-acc
--BODY--
State: 0 "start"
 [t] 0 {0}
 [1] 1 {0}
State: 1 "G d6"
 [0] 1 {1}
 [!0] 2 {0}
State: 2 "trap"
 [t] 2 {0}
--END--
"#;

#[test]
fn marks_on_an_epsilon_edge_between_sccs_are_dropped() {
    // Taken once by any run: its marks cannot matter, and it stays a jump.
    let a = from_hoa(MARKED_JUMP).unwrap();
    assert_eq!(a.aps, vec!["d6".to_string()]);
    assert_eq!(a.states[0].epsilon, vec![1]);
    assert!(accepts_lasso(&a, &[0, 0], &[1]));
    assert!(!accepts_lasso(&a, &[1], &[0, 1]));
    assert!(!accepts_lasso(&a, &[], &[0]));
}

#[test]
fn a_marked_epsilon_edge_inside_an_scc_is_folded() {
    // 0 -ε{0}-> 1 -[t]-> 0: every word has the run that takes the ε-edge before each
    // letter, which sees set 0 infinitely often; without the ε-edge's mark none is accepted.
    let text = "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"a\" \"epsilon\"\nAcceptance: 1 Inf(0)\n\
                --BODY--\nState: 0\n[!1] 0\n[1] 1 {0}\nState: 1\n[!1] 0\n--END--\n";
    let a = from_hoa(text).unwrap();
    assert!(a.states.iter().all(|s| s.epsilon.is_empty()));
    for (prefix, cycle) in [(&[][..], &[0u64][..]), (&[1], &[0, 1]), (&[0], &[1])] {
        assert!(accepts_lasso(&a, prefix, cycle), "{prefix:?} {cycle:?}");
    }
    // A mark on the ε-path before the letter counts together with the letter edge's.
    let text = "HOA: v1\nStates: 3\nStart: 0\nAP: 2 \"a\" \"epsilon\"\n\
                Acceptance: 2 Inf(0) & Inf(1)\n--BODY--\nState: 0\n[1] 1 {0}\n\
                State: 1\n[1] 2\nState: 2\n[0&!1] 0 {1}\n--END--\n";
    let a = from_hoa(text).unwrap();
    assert!(accepts_lasso(&a, &[], &[1]));
    assert!(!accepts_lasso(&a, &[1], &[0, 1]));
    // An ε-cycle reads no letter: not a run, whatever its marks.
    let text = "HOA: v1\nAP: 1 \"epsilon\"\nldgba-epsilon: \"epsilon\"\nAcceptance: 1 Inf(0)\n\
                --BODY--\nState: 0 {0}\n[0] 0\n--END--\n";
    let a = from_hoa(text).unwrap();
    assert!(a
        .states
        .iter()
        .all(|s| s.edges.is_empty() && s.epsilon.is_empty()));
}

#[test]
fn alias_names_may_hold_dots() {
    let dotted = "HOA: v1.1\nStates: 1\nStart: 0\nAcceptance: 1 Inf(0)\nAP: 2 \"a\" \"b\"\n\
                  Alias: @a.b 0 & !1\nAlias: @c.d.e @a.b | 1\n--BODY--\nState: 0\n\
                  [@c.d.e] 0 {0}\n[!@c.d.e] 0\n--END--\n";
    let plain = dotted.replace("@a.b", "@ab").replace("@c.d.e", "@cde");
    assert_eq!(from_hoa(dotted).unwrap(), from_hoa(&plain).unwrap());
}
