//! ε-edges with acceptance marks (Mungojerrie's convention: the AP `epsilon`): the reader's
//! rewrite (`automaton/hoa_eps.rs`) keeps the language.
//!
//! Random automata are written twice: as they are, and with some letter edges `q -σ,M-> r`
//! split into an ε-path `q -ε,M1-> f (-ε,M1'-> f') -σ,M2-> r` through fresh states, the marks
//! spread over the path (`M1 ∪ M1' ∪ M2 = M`). The two texts have the same language; both
//! are read and compared on random lassos by `accepts_lasso`. When `r` reaches `q` the
//! ε-edge lies inside an SCC and is folded, otherwise its marks are dropped; both happen.
//! Control: with the ε-edges' marks left out of the split text the languages differ in many
//! cases, so the comparison sees the marks.

use ldgba_core::automaton::{accepts_lasso, from_hoa};
use ldgba_core::Automaton;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// (sets, acceptance) pairs over marks 0 and 1.
const ACCEPTANCE: [(u32, &str); 6] = [
    (1, "Inf(0)"),
    (2, "Inf(0) & Inf(1)"),
    (2, "Fin(0) | Inf(1)"),
    (2, "Fin(0) & Inf(1)"),
    (1, "Fin(0)"),
    (2, "Inf(1) | Fin(0)"),
];

/// A letter edge of the generated automaton: source, letters (bitmask), target, marks.
type Edge = (u32, u64, u32, u64);

fn label(letters: u64, aps: u32) -> String {
    let minterm = |l: u64| {
        (0..aps)
            .map(|i| {
                if l >> i & 1 == 1 {
                    format!("{i}")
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
    terms.join(" | ")
}

fn sig(marks: u64) -> String {
    let v: Vec<String> = (0..2)
        .filter(|i| marks >> i & 1 == 1)
        .map(|i| i.to_string())
        .collect();
    if v.is_empty() {
        String::new()
    } else {
        format!(" {{{}}}", v.join(" "))
    }
}

/// HOA text of `states` states (each a list of `(label, target, marks)` lines).
fn text(aps: u32, sets: u32, acc: &str, states: &[Vec<(String, u32, u64)>]) -> String {
    let mut t = format!(
        "HOA: v1\nStates: {}\nStart: 0\nAP: {}",
        states.len(),
        aps + 1
    );
    for i in 0..aps {
        t += &format!(" \"p{i}\"");
    }
    t += &format!(" \"epsilon\"\nAcceptance: {sets} {acc}\n--BODY--\n");
    for (q, lines) in states.iter().enumerate() {
        t += &format!("State: {q}\n");
        for (l, target, m) in lines {
            t += &format!("[{l}] {target}{}\n", sig(*m));
        }
    }
    t + "--END--\n"
}

/// The original text, the split text, the split text without ε marks, and its ε-edge count.
fn case<R: Rng>(rng: &mut R) -> (String, String, String, usize) {
    let n = rng.random_range(1..=6u32);
    let aps = rng.random_range(1..=2u32);
    let (sets, acc) = ACCEPTANCE[rng.random_range(0..ACCEPTANCE.len())];
    let mut edges: Vec<Edge> = Vec::new();
    for q in 0..n {
        for _ in 0..rng.random_range(1..=3) {
            let ls = rng.random_range(1..1u64 << (1u64 << aps));
            let m = rng.random_range(0..1u64 << sets);
            edges.push((q, ls, rng.random_range(0..n), m));
        }
    }
    let orig: Vec<Vec<(String, u32, u64)>> = (0..n)
        .map(|q| {
            edges
                .iter()
                .filter(|e| e.0 == q)
                .map(|e| (label(e.1, aps), e.2, e.3))
                .collect()
        })
        .collect();
    let eps = format!("{aps}");
    let (mut split, mut unmarked) = (orig.clone(), orig.clone());
    for v in [&mut split, &mut unmarked] {
        v.iter_mut().for_each(|l| l.clear());
    }
    let mut count = 0;
    for &(q, ls, r, m) in &edges {
        if rng.random_bool(0.4) {
            split[q as usize].push((label(ls, aps), r, m));
            unmarked[q as usize].push((label(ls, aps), r, m));
            continue;
        }
        // The ε-path q -> f1 (-> f2) -> r with the marks spread over it.
        let hops = rng.random_range(1..=2usize);
        let parts: Vec<u64> = (0..hops).map(|_| m & rng.random_range(0..4u64)).collect();
        let last = m & !parts.iter().fold(0, |a, b| a | b) | (m & rng.random_range(0..4u64));
        let mut from = q;
        for &p in &parts {
            let fresh = split.len() as u32;
            split.push(Vec::new());
            unmarked.push(Vec::new());
            split[from as usize].push((eps.clone(), fresh, p));
            unmarked[from as usize].push((eps.clone(), fresh, 0));
            from = fresh;
            count += 1;
        }
        split[from as usize].push((label(ls, aps), r, last));
        unmarked[from as usize].push((label(ls, aps), r, last));
    }
    (
        text(aps, sets, acc, &orig),
        text(aps, sets, acc, &split),
        text(aps, sets, acc, &unmarked),
        count,
    )
}

fn differ<R: Rng>(a: &Automaton, b: &Automaton, rng: &mut R) -> bool {
    let letters = 1u64 << a.aps.len();
    (0..60).any(|_| {
        let prefix: Vec<u64> = (0..rng.random_range(0..4))
            .map(|_| rng.random_range(0..letters))
            .collect();
        let cycle: Vec<u64> = (0..rng.random_range(1..5))
            .map(|_| rng.random_range(0..letters))
            .collect();
        accepts_lasso(a, &prefix, &cycle) != accepts_lasso(b, &prefix, &cycle)
    })
}

#[test]
fn marked_epsilon_edges_keep_the_language() {
    let mut rng = Pcg64::seed_from_u64(20_261_218);
    let (mut folded, mut kept, mut control) = (0usize, 0usize, 0usize);
    let cases = 400;
    for i in 0..cases {
        let (orig, split, unmarked, count) = case(&mut rng);
        let a = from_hoa(&orig).unwrap();
        let b = from_hoa(&split).unwrap_or_else(|e| panic!("{split}\n{e}"));
        assert!(
            !differ(&a, &b, &mut rng),
            "case {i}: languages differ\n{orig}\n{split}"
        );
        let jumps: usize = b.states.iter().map(|s| s.epsilon.len()).sum();
        kept += jumps;
        folded += count - jumps;
        control += usize::from(differ(&a, &from_hoa(&unmarked).unwrap(), &mut rng));
    }
    println!("{cases} cases: {folded} ε-edges folded, {kept} kept as jumps; without their marks {control} cases differ");
    assert!(folded > 100 && kept > 100, "{folded} folded, {kept} kept");
    assert!(control > cases / 10, "{control} of {cases}");
}
