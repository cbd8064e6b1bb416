//! The explicit-model readers (Storm's DRN, PRISM's `.tra`/`.lab`/`.sta`): files written by
//! Storm and by hand, every error kind with its position, and round trips of our own exports.
//!
//! "Same model" after a round trip through our DRN export means: the export flattens
//! (state, label) pairs into states, so the model read back has one state per reachable
//! pair, its APs are the exported label names (plus `init`), and what must agree is max Pr(φ)
//! for every formula (checked as `X φ` when the export added a start state), with the
//! numbers of states, choices and transitions equal to the export's.

use ldgba_core::analysis::{feasibility, mdp_to_drn, mdp_to_prism};
use ldgba_core::mdp::{
    lcrl_bench_grid, office_case, paper_case1, read_drn, read_explicit, Mdp, MdpError, ReadOptions,
    Transition,
};
use ldgba_core::{translate, TranslateOptions};
use proptest::prelude::*;

/// Written by `stormpy.io.export_to_drn` (stormpy 2.0) for a 3-state PRISM MDP.
const STORM_MDP: &str = "// Exported by storm
// Original model type: MDP
@type: MDP
@value_type: double
@parameters

@reward_models
r 
@nr_states
3
@nr_choices
5
@model
state 0 [0] init
//[s=0]
\taction go [1]
\t\t0 : 0.5
\t\t1 : 0.5
state 1 [0] mid
//[s=1]
\taction go [1]
\t\t1 : 0.5
\t\t2 : 0.5
\taction back [0]
\t\t0 : 1
state 2 [0] goal
//[s=2]
\taction back [0]
\t\t0 : 1
\taction __NOLABEL__ [0]
\t\t2 : 1
";

/// The same exporter for a 3-state DTMC.
const STORM_DTMC: &str = "@type: DTMC
@value_type: double
@parameters

@reward_models

@nr_states
3
@nr_choices
3
@model
state 0 init
//[s=0]
\taction __NOLABEL__
\t\t1 : 0.29999999999999999
\t\t2 : 0.69999999999999996
state 1 ab
\taction __NOLABEL__
\t\t1 : 1
state 2
\taction __NOLABEL__
\t\t2 : 1
";

fn max_p(mdp: &Mdp, formula: &str) -> f64 {
    let aut = translate(formula, &TranslateOptions::default()).unwrap();
    feasibility(mdp, &aut).unwrap().max_p_phi
}

fn syntax(e: MdpError) -> (&'static str, usize, usize, String) {
    match e {
        MdpError::Syntax {
            format,
            line,
            column,
            message,
        } => (format, line, column, message),
        other => panic!("not a syntax error: {other}"),
    }
}

#[test]
fn reads_storm_mdp() {
    let m = Mdp::from_drn(STORM_MDP).unwrap();
    assert_eq!(m.num_states(), 3);
    assert_eq!(m.state_names, ["s=0", "s=1", "s=2"]);
    assert_eq!(m.aps, ["init", "mid", "goal"]);
    assert_eq!(m.action_names, ["go", "back", "c1"]);
    assert_eq!(m.initial, 0);
    assert_eq!(m.labels(1), [(0b010, 1.0)]);
    assert_eq!(
        m.choice(2, "c1").unwrap().transitions,
        vec![Transition { next: 2, prob: 1.0 }]
    );
    assert!((max_p(&m, "F goal") - 1.0).abs() < 1e-9);
    assert!((max_p(&m, "G !goal") - 1.0).abs() < 1e-9);
}

#[test]
fn reads_storm_dtmc_as_one_action_per_state() {
    let m = Mdp::from_drn(STORM_DTMC).unwrap();
    assert!((0..m.num_states()).all(|s| m.choices(s).len() == 1));
    assert_eq!(m.action_names, ["c0"]);
    assert!((max_p(&m, "F ab") - 0.3).abs() < 1e-9);
    // Transitions right under the state line are the DTMC's one choice too.
    let bare = STORM_DTMC.replace("\taction __NOLABEL__\n", "");
    assert_eq!(Mdp::from_drn(&bare).unwrap(), m);
}

#[test]
fn quoted_labels_rationals_and_duplicate_actions() {
    let text = "@type: MDP\n@parameters\n\n@nr_states\n1\n@model\nstate 0 init \"a b\" c\n\
                \taction go\n\t\t0 : 1/2\n\t\t0 : 1/2\n\taction go\n\t\t0 : 1\n";
    let m = Mdp::from_drn(text).unwrap();
    assert_eq!(m.aps, ["init", "a b", "c"]);
    assert_eq!(m.action_names, ["go", "go#1"]);
    assert_eq!(m.state_names, ["s0"]);
}

#[test]
fn any_buffer_size_reads_the_same_lines() {
    // Lines inside the reader's buffer are lent from it and the others copied: every buffer
    // size (lines crossing its end at every offset), CRLF ends and a last line without an
    // end give the same model, the same error position and the same UTF-8 refusal.
    let crlf = STORM_MDP.replace('\n', "\r\n");
    let unended = STORM_MDP.trim_end().to_string();
    let bad = STORM_MDP.replace("\t\t1 : 0.5\nstate 1", "\t\t1 : x5\nstate 1");
    let mut not_utf8 = STORM_MDP.as_bytes().to_vec();
    not_utf8.splice(0..0, *b"// \xff\n");
    let whole = Mdp::from_drn(STORM_MDP).unwrap();
    let opts = ReadOptions::default();
    for cap in 1..64 {
        let read = |text: &[u8]| read_drn(std::io::BufReader::with_capacity(cap, text), &opts);
        for text in [STORM_MDP, crlf.as_str(), unended.as_str()] {
            assert_eq!(read(text.as_bytes()).unwrap(), whole, "buffer {cap}");
        }
        assert_eq!(
            syntax(read(bad.as_bytes()).unwrap_err()).1,
            18,
            "buffer {cap}"
        );
        let e = syntax(read(&not_utf8).unwrap_err());
        assert_eq!(e.1, 1, "buffer {cap}");
        assert!(e.3.contains("cannot read the line"), "{}", e.3);
    }
}

#[test]
fn unlabeled_choices_are_named_by_their_index_where_first_used() {
    // State 0: unlabeled, then labeled `c0`; state 1: labeled `c1`, then unlabeled (its
    // `c1` is taken: `c1#1`), then unlabeled `c2`; state 2: unlabeled `c0` again.
    let text = "@type: MDP\n@parameters\n\n@nr_states\n3\n@model\nstate 0 init\n\
                \taction __NOLABEL__\n\t\t1 : 1\n\taction c0\n\t\t1 : 1\n\
                state 1\n\taction c1\n\t\t2 : 1\n\taction __NOLABEL__\n\t\t2 : 1\n\
                \taction __NOLABEL__\n\t\t2 : 1\nstate 2\n\taction __NOLABEL__\n\t\t2 : 1\n";
    let m = Mdp::from_drn(text).unwrap();
    assert_eq!(m.action_names, ["c0", "c0#1", "c1", "c1#1", "c2"]);
    let names: Vec<Vec<&str>> = (0..m.num_states())
        .map(|s| {
            m.choices(s)
                .map(|c| m.action_names[c.action as usize].as_str())
                .collect()
        })
        .collect();
    assert_eq!(
        names,
        [vec!["c0", "c0#1"], vec!["c1", "c1#1", "c2"], vec!["c0"]]
    );
    // A first unlabeled choice at index 1 names `c1` alone: no `c0` that no choice has.
    let text = "@type: MDP\n@parameters\n\n@nr_states\n1\n@model\nstate 0 init\n\
                \taction go\n\t\t0 : 1\n\taction __NOLABEL__\n\t\t0 : 1\n";
    assert_eq!(Mdp::from_drn(text).unwrap().action_names, ["go", "c1"]);
}

#[test]
fn errors_name_line_and_column() {
    let bad = STORM_MDP.replace("\t\t1 : 0.5\nstate 1", "\t\t1 : x5\nstate 1");
    let (format, line, column, message) = syntax(Mdp::from_drn(&bad).unwrap_err());
    assert_eq!((format, line, column), ("DRN", 18, 7));
    assert!(message.contains("probability"), "{message}");
    let bad = STORM_MDP.replace("\t\t2 : 0.5", "\t\t7 : 0.5");
    let (_, line, column, message) = syntax(Mdp::from_drn(&bad).unwrap_err());
    assert_eq!((line, column), (23, 3), "{message}");
    let bad = STORM_MDP.replace("state 1 [0] mid", "state 2 [0] mid");
    assert_eq!(syntax(Mdp::from_drn(&bad).unwrap_err()).1, 19);
    let bad = STORM_MDP.replace("@nr_states\n3", "@nr_states\n4");
    assert!(syntax(Mdp::from_drn(&bad).unwrap_err())
        .3
        .contains("@nr_states is 4"));
    let bad = STORM_MDP.replace("@nr_choices\n5", "@nr_choices\n6");
    assert!(syntax(Mdp::from_drn(&bad).unwrap_err())
        .3
        .contains("@nr_choices is 6"));
    let bad = STORM_MDP.replace("@model", "@modell");
    assert_eq!(syntax(Mdp::from_drn(&bad).unwrap_err()).1, 13);
}

#[test]
fn sums_name_state_and_action() {
    let bad = STORM_MDP.replace("\t\t1 : 0.5\n\t\t2 : 0.5", "\t\t1 : 0.5\n\t\t2 : 0.4");
    let e = Mdp::from_drn(&bad).unwrap_err();
    assert!(
        matches!(&e, MdpError::NotNormalized { state, action: Some(a), .. } if state == "s=1" && a == "go"),
        "{e}"
    );
}

#[test]
fn unsupported_models_say_what_to_do() {
    for (from, to, needle) in [
        ("@type: MDP", "@type: CTMC", "CTMC"),
        ("@parameters\n\n", "@parameters\np q\n", "instantiate"),
        (
            "@parameters\n\n",
            "@parameters\n\n@placeholders\n",
            "placeholders off",
        ),
        (
            "state 1 [0] mid",
            "state 1 [0] init mid",
            "2 initial states (0, 1)",
        ),
        (
            "state 0 [0] init",
            "state 0 [0]",
            "no state has the label 'init'",
        ),
    ] {
        let e = Mdp::from_drn(&STORM_MDP.replace(from, to)).unwrap_err();
        assert!(matches!(e, MdpError::Unsupported { .. }), "{e}");
        assert!(e.to_string().contains(needle), "{e}");
    }
}

/// A DRN chain of `n` states, each with `labels` distinct labels of its own.
fn many_labels(n: usize) -> String {
    let mut s = format!("@type: DTMC\n@parameters\n\n@nr_states\n{n}\n@model\n");
    for i in 0..n {
        let init = if i == 0 { " init" } else { "" };
        s.push_str(&format!("state {i}{init} l{i}\n\t\t{} : 1\n", (i + 1) % n));
    }
    s
}

#[test]
fn more_than_64_labels_need_a_filter() {
    let text = many_labels(70);
    let e = Mdp::from_drn(&text).unwrap_err();
    assert!(
        matches!(&e, MdpError::TooManyLabels { label, .. } if label == "l63"),
        "{e}"
    );
    let opts = ReadOptions {
        labels: Some(vec!["l5".into(), "l9".into()]),
        declared: vec!["l9".into(), "never".into()],
    };
    let m = read_drn(text.as_bytes(), &opts).unwrap();
    // Declared labels come first; a declared label outside `labels` is not kept.
    assert_eq!(m.aps, ["l9", "l5"]);
    assert_eq!(m.initial, 0);
}

/// Found by the `drn_read` fuzz target: the export adds the label `init`, so an MDP with 64
/// APs exports 65 labels, which read back only with a label filter.
#[test]
fn a_64_ap_export_reads_back_with_a_filter() {
    let mut text = String::from("@type: DTMC\n@parameters\n\n@nr_states\n1\n@model\nstate 0 init");
    for i in 0..63 {
        text.push_str(&format!(" l{i}"));
    }
    text.push_str("\n\t\t0 : 1\n");
    let m = Mdp::from_drn(&text).unwrap();
    assert_eq!(m.aps.len(), 64);
    let ex = m.export_drn().unwrap();
    let e = Mdp::from_drn(&ex.text).unwrap_err();
    assert!(matches!(e, MdpError::TooManyLabels { .. }), "{e}");
    let keep: Vec<String> = (0..63).map(|i| format!("l{i}")).collect();
    let opts = ReadOptions {
        labels: Some(keep),
        ..ReadOptions::default()
    };
    assert_eq!(read_drn(ex.text.as_bytes(), &opts).unwrap().aps.len(), 63);
}

const TRA: &str = "# Transitions (MDP)\n4 5 7\n0 0 1 1 a\n1 0 2 0.5 c\n1 0 3 0.5 c\n1 1 0 0.7 b\n1 1 1 0.3 b\n2 0 2 1 a\n3 0 3 1 a\n";
const LAB: &str =
    "# Labels\n0=\"init\" 1=\"deadlock\" 2=\"heads\" 3=\"tails\" 4=\"end\"\n0: 0\n2: 2 4\n3: 3 4\n";
const STA: &str = "# States\n(s)\n0:(0)\n1:(1)\n2:(2)\n3:(3)\n";

#[test]
fn reads_prism_explicit_files() {
    let m = Mdp::from_explicit(TRA, LAB, Some(STA)).unwrap();
    assert_eq!(m.aps, ["init", "deadlock", "heads", "tails", "end"]);
    assert_eq!(m.action_names, ["a", "c", "b"]);
    assert_eq!(m.state_names, ["s=0", "s=1", "s=2", "s=3"]);
    assert_eq!(m.choices(1).len(), 2);
    assert!((max_p(&m, "F heads") - 0.5).abs() < 1e-9);
    assert!((max_p(&m, "F end") - 1.0).abs() < 1e-9);
    let unlabeled: String = TRA
        .lines()
        .map(|l| l.trim_end_matches([' ', 'a', 'b', 'c']))
        .collect::<Vec<_>>()
        .join("\n");
    let m2 = Mdp::from_explicit(&unlabeled, LAB, None).unwrap();
    assert_eq!(m2.action_names, ["c0", "c1"]);
    assert_eq!(m2.state_names[0], "s0");
    // A DTMC .tra: `states transitions`, then `s s' p`.
    let dtmc = Mdp::from_explicit(
        "3 4\n0 1 0.25\n0 2 0.75\n1 1 1\n2 2 1\n",
        "0=\"init\" 1=\"x\"\n0: 0\n1: 1\n",
        None,
    )
    .unwrap();
    assert!((max_p(&dtmc, "F x") - 0.25).abs() < 1e-9);
    // A line may add to an earlier choice of the state being read: the same model.
    let interleaved = TRA.replace("1 0 3 0.5 c\n1 1 0 0.7 b\n", "1 1 0 0.7 b\n1 0 3 0.5 c\n");
    assert_ne!(interleaved, TRA);
    assert_eq!(Mdp::from_explicit(&interleaved, LAB, Some(STA)).unwrap(), m);
}

#[test]
fn explicit_errors_name_the_file_kind() {
    let e = Mdp::from_explicit(&TRA.replace("1 1 1 0.3 b", "1 3 1 0.3 b"), LAB, None).unwrap_err();
    let (format, line, column, _) = syntax(e);
    assert_eq!((format, line, column), ("PRISM .tra", 7, 3));
    let e = Mdp::from_explicit(TRA, &LAB.replace("3: 3 4", "3: 3 9"), None).unwrap_err();
    let (format, line, column, _) = syntax(e);
    assert_eq!((format, line, column), ("PRISM .lab", 5, 6));
    let e = Mdp::from_explicit(TRA, LAB, Some(&STA.replace("2:(2)", "2:(2,1)"))).unwrap_err();
    assert_eq!(syntax(e).0, "PRISM .sta");
    let e = Mdp::from_explicit(&TRA.replace("4 5 7", "4 5 8"), LAB, None).unwrap_err();
    assert!(syntax(e).3.contains("8 transitions"));
    // A huge announced state count without lines is refused without allocating it.
    let e = Mdp::from_explicit("10000000 0 0\n", LAB, None).unwrap_err();
    assert!(
        matches!(&e, MdpError::NoActions { state } if state == "s0"),
        "{e}"
    );
    let e = Mdp::from_explicit("10000000 1 1\n9999999 0 0 1\n", LAB, None).unwrap_err();
    assert!(syntax(e).3.contains("state 0 has no transition line"));
    // A source state after a later one is refused (it cannot be added to any more).
    let back = TRA.replace(
        "2 0 2 1 a\n3 0 3 1 a\n",
        "2 0 2 1 a\n3 0 3 1 a\n1 1 1 0.0 b\n",
    );
    let e = Mdp::from_explicit(&back.replace("4 5 7", "4 5 8"), LAB, None).unwrap_err();
    let (_, line, _, message) = syntax(e);
    assert_eq!(line, 10, "{message}");
    assert!(message.contains("state 1 comes after state 3"), "{message}");
    let e = Mdp::from_explicit(&TRA.replace("(MDP)", "(CTMC)"), LAB, None).unwrap_err();
    assert!(matches!(e, MdpError::Unsupported { .. }), "{e}");
}

/// Our DRN export read back: same counts, same max Pr(φ) (see the module doc).
fn drn_round_trip(mdp: &Mdp, formulas: &[&str]) {
    let ex = mdp_to_drn(mdp).unwrap();
    let back = Mdp::from_drn(&ex.text).unwrap();
    assert_eq!(back.num_states(), ex.origin.len());
    let choices = ex
        .text
        .lines()
        .filter(|l| l.starts_with("\taction "))
        .count();
    let transitions = ex.text.lines().filter(|l| l.starts_with("\t\t")).count();
    assert_eq!(
        (back.num_choices(), back.num_transitions()),
        (choices, transitions)
    );
    for f in formulas {
        let mut renamed = f.to_string();
        for (ap, name) in &ex.labels {
            if ap != name {
                renamed = renamed.replace(ap.as_str(), name);
            }
        }
        // Labels no state carries are absent from a DRN file: they are false.
        for a in &ex.absent {
            renamed = renamed.replace(a.as_str(), "false");
        }
        if ex.pseudo_start {
            renamed = format!("X ({renamed})");
        }
        let (p, q) = (max_p(mdp, f), max_p(&back, &renamed));
        assert!((p - q).abs() < 1e-6, "{f}: {p} on the MDP, {q} read back");
    }
    // Reading is deterministic and the read model exports and reads again to the same sizes.
    let again = Mdp::from_drn(&mdp_to_drn(&back).unwrap().text).unwrap();
    assert_eq!(
        (again.num_states(), again.num_transitions()),
        (back.num_states(), back.num_transitions())
    );
}

#[test]
fn our_drn_export_reads_back_to_the_same_model() {
    drn_round_trip(
        &paper_case1().unwrap(),
        &["GF b1 & GF b2 & GF b3 & G !obs", "F b1", "G !obs"],
    );
    drn_round_trip(
        &lcrl_bench_grid(4, 0.1).unwrap(),
        &["GF base1 & GF base2 & G !unsafe", "F base3"],
    );
    let office = office_case(&[]).unwrap();
    let ap = office.aps[0].clone();
    drn_round_trip(&office, &[&format!("GF {ap}"), &format!("F {ap}")]);
}

#[test]
fn prism_export_keeps_its_shape() {
    // The PRISM text is read back through Storm in the Python tests; here its size is checked.
    let ex = mdp_to_prism(&paper_case1().unwrap()).unwrap();
    assert!(ex.text.starts_with("// ldgba-rl export"));
    assert!(ex.text.contains("\nmdp\n"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Random byte edits of valid files never panic the readers.
    #[test]
    fn mutated_files_never_panic(edits in proptest::collection::vec((0usize..2000, 0u8..128), 1..6), which in 0usize..4) {
        let base = match which {
            0 => STORM_MDP.to_string(),
            1 => STORM_DTMC.to_string(),
            2 => TRA.to_string(),
            _ => LAB.to_string(),
        };
        let mut bytes = base.into_bytes();
        for (at, b) in edits {
            let at = at % (bytes.len() + 1);
            if b % 3 == 0 && at < bytes.len() {
                bytes.remove(at);
            } else {
                bytes.insert(at, b);
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        match which {
            0 | 1 => drop(Mdp::from_drn(&text)),
            2 => drop(Mdp::from_explicit(&text, LAB, Some(STA))),
            _ => drop(read_explicit(TRA.as_bytes(), text.as_bytes(), None::<&[u8]>, &ReadOptions::default())),
        }
    }
}
