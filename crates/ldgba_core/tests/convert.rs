//! `Automaton::to_ldgba` on random automata of every acceptance kind, written as HOA text
//! (so the reader is exercised too): the result must be limit-deterministic generalized
//! Büchi with one start state and accept the same random ultimately periodic words as the
//! input, by the lasso evaluator `accepts_lasso` (independent of the converter).
//!
//! `LDGBA_CONVERT_CASES=N` sets the number of automata per kind and shape (default 24:
//! 14 kinds × 4 shapes × 24 = 1344 automata, about a second in release mode).
//!
//! Mutation check (`mutations_are_caught`): each fault of `Mutation` must change the
//! language of some case. Figures from `cargo test --release -p ldgba_core --test convert
//! -- --nocapture` with the default count are recorded in docs/translator.md.

use ldgba_core::automaton::convert::{convert, Mutation};
use ldgba_core::automaton::{accepts_lasso, from_hoa, is_limit_deterministic, is_product_ready};
use ldgba_core::Automaton;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// Acceptance kinds as `acc-name` would call them.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Buchi,
    GenBuchi,
    CoBuchi,
    GenCoBuchi,
    ParityMinEven,
    ParityMinOdd,
    ParityMaxEven,
    ParityMaxOdd,
    Rabin,
    GenRabin,
    Streett,
    RandomEl,
    All,
    None,
}

const KINDS: [Kind; 14] = [
    Kind::Buchi,
    Kind::GenBuchi,
    Kind::CoBuchi,
    Kind::GenCoBuchi,
    Kind::ParityMinEven,
    Kind::ParityMinOdd,
    Kind::ParityMaxEven,
    Kind::ParityMaxOdd,
    Kind::Rabin,
    Kind::GenRabin,
    Kind::Streett,
    Kind::RandomEl,
    Kind::All,
    Kind::None,
];

fn join(parts: Vec<String>, op: &str) -> String {
    parts
        .into_iter()
        .map(|p| format!("({p})"))
        .collect::<Vec<_>>()
        .join(op)
}

/// `parity min|max even|odd k` as HOA writes it: nested from the most significant priority.
fn parity(k: u32, max: bool, even: bool) -> String {
    let order: Vec<u32> = if max {
        (0..k).rev().collect()
    } else {
        (0..k).collect()
    };
    let mut acc = String::new();
    for (pos, &p) in order.iter().enumerate().rev() {
        let good = (p % 2 == 0) == even;
        let atom = if good {
            format!("Inf({p})")
        } else {
            format!("Fin({p})")
        };
        acc = if pos + 1 == order.len() {
            atom
        } else if good {
            format!("{atom} | ({acc})")
        } else {
            format!("{atom} & ({acc})")
        };
    }
    acc
}

fn random_el<R: Rng>(rng: &mut R, sets: u32, depth: u32) -> String {
    match rng.random_range(0..if depth == 0 { 5 } else { 8 }) {
        0 if rng.random_bool(0.2) => (if rng.random_bool(0.5) { "t" } else { "f" }).into(),
        0 | 1 => format!("Inf({})", rng.random_range(0..sets)),
        2 | 3 => format!("Fin({})", rng.random_range(0..sets)),
        // HOA complemented sets.
        4 => {
            let f = if rng.random_bool(0.5) { "Inf" } else { "Fin" };
            format!("{f}(!{})", rng.random_range(0..sets))
        }
        5 | 6 => format!(
            "({}) & ({})",
            random_el(rng, sets, depth - 1),
            random_el(rng, sets, depth - 1)
        ),
        _ => format!(
            "({}) | ({})",
            random_el(rng, sets, depth - 1),
            random_el(rng, sets, depth - 1)
        ),
    }
}

/// `(number of sets, acceptance condition)`.
fn acceptance<R: Rng>(kind: Kind, rng: &mut R) -> (u32, String) {
    let k = rng.random_range(1..=3u32);
    let pairs = |f: &dyn Fn(u32, u32) -> String, op: &str| {
        (
            2 * k,
            join((0..k).map(|i| f(2 * i, 2 * i + 1)).collect(), op),
        )
    };
    match kind {
        Kind::Buchi => (1, "Inf(0)".into()),
        Kind::GenBuchi => (k, join((0..k).map(|i| format!("Inf({i})")).collect(), "&")),
        Kind::CoBuchi => (1, "Fin(0)".into()),
        Kind::GenCoBuchi => (k, join((0..k).map(|i| format!("Fin({i})")).collect(), "|")),
        Kind::ParityMinEven => (k + 1, parity(k + 1, false, true)),
        Kind::ParityMinOdd => (k + 1, parity(k + 1, false, false)),
        Kind::ParityMaxEven => (k + 1, parity(k + 1, true, true)),
        Kind::ParityMaxOdd => (k + 1, parity(k + 1, true, false)),
        Kind::Rabin => pairs(&|f, i| format!("Fin({f}) & Inf({i})"), "|"),
        Kind::Streett => pairs(&|f, i| format!("Fin({f}) | Inf({i})"), "&"),
        Kind::GenRabin => {
            let mut next = 0u32;
            let mut parts = Vec::new();
            for _ in 0..k {
                let mut conj = vec![format!("Fin({next})")];
                next += 1;
                for _ in 0..rng.random_range(0..=2) {
                    conj.push(format!("Inf({next})"));
                    next += 1;
                }
                parts.push(conj.join(" & "));
            }
            (next, join(parts, "|"))
        }
        Kind::RandomEl => {
            let sets = k + 1;
            (sets, random_el(rng, sets, 3))
        }
        Kind::All => (0, "t".into()),
        Kind::None => (0, "f".into()),
    }
}

/// A label for the set of letters `letters` (bitmask over 2^aps letters) as minterms.
fn label(letters: u64, aps: u32) -> String {
    let minterm = |l: u64| {
        (0..aps)
            .map(|i| {
                if l >> i & 1 == 1 {
                    i.to_string()
                } else {
                    format!("!{i}")
                }
            })
            .collect::<Vec<_>>()
            .join("&")
    };
    let terms: Vec<String> = (0..1u64 << aps)
        .filter(|l| letters >> l & 1 == 1)
        .map(minterm)
        .collect();
    if aps == 0 {
        "t".into()
    } else {
        terms.join(" | ")
    }
}

fn sig(marks: u64) -> String {
    if marks == 0 {
        return String::new();
    }
    let v: Vec<String> = (0..64)
        .filter(|i| marks >> i & 1 == 1)
        .map(|i| i.to_string())
        .collect();
    format!(" {{{}}}", v.join(" "))
}

/// A random automaton as HOA text.
fn random_hoa<R: Rng>(kind: Kind, det: bool, state_acc: bool, rng: &mut R) -> String {
    let n = rng.random_range(1..=8u32);
    let aps = rng.random_range(1..=3u32);
    let (sets, acc) = acceptance(kind, rng);
    let letters = 1u64 << aps;
    let random_marks = |rng: &mut R| {
        if sets == 0 {
            0
        } else {
            rng.random_range(0..1u64 << sets) & rng.random_range(0..1u64 << sets)
        }
    };
    let version = if rng.random_bool(0.5) { "v1" } else { "v1.1" };
    let mut t = format!("HOA: {version}\nStates: {n}\nStart: 0\n");
    if !det && rng.random_bool(0.3) {
        t += &format!("Start: {}\n", rng.random_range(0..n));
    }
    t += &format!("AP: {aps}");
    for i in 0..aps {
        t += &format!(" \"p{i}\"");
    }
    t += &format!("\nAcceptance: {sets} {acc}\n--BODY--\n");
    let implicit = det && !state_acc && rng.random_bool(0.3);
    for q in 0..n {
        let smarks = if state_acc { random_marks(rng) } else { 0 };
        t += &format!("State: {q}{}\n", sig(smarks));
        if det {
            // Each letter to one random target, or nowhere (incomplete) unless implicit.
            let mut edges: Vec<(u32, u64, u64)> = Vec::new();
            for l in 0..letters {
                if !implicit && rng.random_bool(0.1) {
                    continue;
                }
                let target = rng.random_range(0..n);
                let m = if state_acc { 0 } else { random_marks(rng) };
                if implicit {
                    t += &format!("{target}{}\n", sig(m));
                } else if let Some(e) = edges.iter_mut().find(|e| e.0 == target && e.1 == m) {
                    e.2 |= 1 << l;
                } else {
                    edges.push((target, m, 1 << l));
                }
            }
            for (target, m, ls) in edges {
                t += &format!("[{}] {target}{}\n", label(ls, aps), sig(m));
            }
        } else {
            for _ in 0..rng.random_range(0..=4) {
                let ls = rng.random_range(1..1u64 << letters);
                let m = if state_acc { 0 } else { random_marks(rng) };
                t += &format!(
                    "[{}] {}{}\n",
                    label(ls, aps),
                    rng.random_range(0..n),
                    sig(m)
                );
            }
        }
    }
    t + "--END--\n"
}

/// Whether the two automata agree on `words` random lassos; the first disagreement.
fn differ<R: Rng>(a: &Automaton, b: &Automaton, words: usize, rng: &mut R) -> Option<String> {
    let letters = 1u64 << a.aps.len();
    for _ in 0..words {
        let prefix: Vec<u64> = (0..rng.random_range(0..4))
            .map(|_| rng.random_range(0..letters))
            .collect();
        let cycle: Vec<u64> = (0..rng.random_range(1..5))
            .map(|_| rng.random_range(0..letters))
            .collect();
        let (x, y) = (
            accepts_lasso(a, &prefix, &cycle),
            accepts_lasso(b, &prefix, &cycle),
        );
        if x != y {
            return Some(format!(
                "{prefix:?} ({cycle:?})^ω: input {x}, converted {y}"
            ));
        }
    }
    None
}

fn cases() -> usize {
    std::env::var("LDGBA_CONVERT_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

/// Run every kind and shape; returns (checked, skipped over the state limit, failures).
fn run(mutation: Mutation, per: usize, seed: u64) -> (usize, usize, Vec<String>) {
    let mut rng = Pcg64::seed_from_u64(seed);
    let (mut checked, mut skipped, mut failures) = (0, 0, Vec::new());
    for kind in KINDS {
        for (det, state_acc) in [(true, false), (true, true), (false, false), (false, true)] {
            for _ in 0..per {
                let text = random_hoa(kind, det, state_acc, &mut rng);
                let aut = from_hoa(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
                let conv = match convert(&aut, 5000, mutation) {
                    Ok(c) => c,
                    Err(_) => {
                        skipped += 1;
                        continue;
                    }
                };
                checked += 1;
                let mut why = Vec::new();
                if mutation == Mutation::None {
                    if !is_limit_deterministic(&conv) {
                        why.push("not limit-deterministic".to_string());
                    }
                    if !is_product_ready(&conv) || !conv.is_generalized_buchi() {
                        why.push("not product-ready generalized Büchi".to_string());
                    }
                }
                if let Some(w) = differ(&aut, &conv, 60, &mut rng) {
                    why.push(w);
                }
                if !why.is_empty() {
                    failures.push(format!(
                        "{kind:?} det={det} state_acc={state_acc}: {}\n{text}",
                        why.join("; ")
                    ));
                }
            }
        }
    }
    (checked, skipped, failures)
}

#[test]
fn conversions_keep_the_language() {
    let per = cases();
    let (checked, skipped, failures) = run(Mutation::None, per, 14);
    eprintln!(
        "{checked} automata converted and checked ({per} per kind and shape), {skipped} over the state limit"
    );
    assert!(
        skipped * 20 <= checked,
        "{skipped} of {checked} over the limit"
    );
    assert!(
        failures.is_empty(),
        "{} failures, first:\n{}",
        failures.len(),
        failures[0]
    );
}

#[test]
fn mutations_are_caught() {
    let per = cases().div_ceil(2);
    for m in [
        Mutation::KeepFinEdges,
        Mutation::SkipPadding,
        Mutation::EarlyBreakpoint,
        Mutation::NoReset,
    ] {
        let (checked, _, failures) = run(m, per, 15);
        eprintln!("{m:?}: {} of {checked} cases catch it", failures.len());
        assert!(!failures.is_empty(), "{m:?} is not caught");
    }
}

/// Every lasso with a prefix of at most 2 and a loop of 1–3 letters agrees.
fn agree_exhaustively(a: &Automaton, b: &Automaton) {
    let letters = 1u64 << a.aps.len();
    let words = |len: usize| -> Vec<Vec<u64>> {
        (0..letters.pow(len as u32))
            .map(|mut w| {
                (0..len)
                    .map(|_| {
                        let l = w % letters;
                        w /= letters;
                        l
                    })
                    .collect()
            })
            .collect()
    };
    for p in (0..=2).flat_map(words) {
        for c in (1..=3).flat_map(words) {
            assert_eq!(
                accepts_lasso(a, &p, &c),
                accepts_lasso(b, &p, &c),
                "{p:?} ({c:?})^ω"
            );
        }
    }
}

/// Nondeterministic Büchi automata of the issue (not limit-deterministic), as Spot might
/// write them for GF p, FG p, F(p & X p) and GF p | GF !p.
const NBAS: [&str; 4] = [
    "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
     State: 0\n[t] 0\n[t] 1\nState: 1\n[0] 0 {0}\n[t] 1\n--END--\n",
    "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
     State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 1 {0}\n[0] 2\nState: 2\n[0] 1\n--END--\n",
    "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
     State: 0\n[t] 0\n[0] 1\nState: 1\n[0] 2\n[t] 0\nState: 2 {0}\n[t] 2\n[0] 0\n--END--\n",
    "HOA: v1\nStates: 3\nStart: 0\nAP: 1 \"p\"\nAcceptance: 1 Inf(0)\n--BODY--\n\
     State: 0\n[t] 1\n[t] 2\n[t] 0\nState: 1\n[0] 1 {0}\n[!0] 1\n[t] 2\nState: 2\n[!0] 2 {0}\n\
     [0] 2\n[t] 1\n--END--\n",
];

#[test]
fn the_issues_nondeterministic_buchi_automata() {
    for text in NBAS {
        let a = from_hoa(text).unwrap();
        assert!(!is_limit_deterministic(&a), "{text}");
        let l = a.to_ldgba(1000).unwrap();
        assert!(is_product_ready(&l), "{text}");
        agree_exhaustively(&a, &l);
    }
}

#[test]
fn product_ready_input_is_borrowed() {
    use ldgba_core::automaton::for_product;
    use std::borrow::Cow;
    let a = ldgba_core::translate("GF a & FG b", &ldgba_core::TranslateOptions::default()).unwrap();
    assert!(matches!(for_product(&a, 10).unwrap(), Cow::Borrowed(_)));
    assert_eq!(a.to_ldgba(10).unwrap(), a);
    // Two start states: one fresh start state, same language.
    let mut two = a.clone();
    two.initial = vec![0, a.states.len() as u32 - 1];
    let l = for_product(&two, 100).unwrap();
    assert!(matches!(l, Cow::Owned(_)) && is_product_ready(&l));
    agree_exhaustively(&two, &l);
    // A DRA whose Fin sets mark nothing is generalized Büchi: no copy is added.
    let dra = from_hoa(
        "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 2 Fin(0) & Inf(1)\n--BODY--\n\
         State: 0\n[0] 0 {1}\n[!0] 0\n--END--\n",
    )
    .unwrap();
    assert_eq!(dra.to_ldgba(10).unwrap().num_states(), 1);
}

#[test]
fn limits_and_trivial_conditions() {
    use ldgba_core::automaton::ConvertError;
    let nba = from_hoa(NBAS[3]).unwrap();
    assert_eq!(nba.to_ldgba(3), Err(ConvertError::StateLimit { limit: 3 }));
    let none = from_hoa(
        "HOA: v1\nStates: 1\nStart: 0\nAcceptance: 0 f\n--BODY--\nState: 0\n[t] 0\n--END--\n",
    )
    .unwrap()
    .to_ldgba(10)
    .unwrap();
    assert!(is_product_ready(&none) && none.states[0].edges.is_empty());
    let all = from_hoa("HOA: v1\nStates: 1\nStart: 0\nStart: 0\nAcceptance: 2 t\n--BODY--\nState: 0\n[t] 0\n--END--\n")
        .unwrap()
        .to_ldgba(10)
        .unwrap();
    assert!(is_product_ready(&all) && accepts_lasso(&all, &[], &[0]));
}
