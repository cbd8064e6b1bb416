//! Sizes of `Automaton::to_ldgba` on the DRAs of `baselines::dra` (our LDGBA → LDBA → DRA)
//! for a list of formulas, on hand-written parity automata and on random deterministic
//! parity automata; prints the Markdown tables of docs/translator.md.
//!
//! `cargo run --release -p ldgba_core --example convert_sizes`

use ldgba_core::automaton::from_hoa;
use ldgba_core::baselines;
use ldgba_core::{translate, Automaton, TranslateOptions};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const FORMULAS: [&str; 12] = [
    "GF a",
    "FG a",
    "F(a & X a)",
    "GF a & GF b",
    "FG a | GF b",
    "GF a -> GF b",
    "G(a -> F b)",
    "FG a & GF b",
    "a U (b & GF c)",
    "G(a -> X(b U c))",
    "GF a & GF b & GF c",
    "(GF a & FG b) | (FG !a & GF c)",
];

/// Hand-written deterministic parity automata: (description, HOA).
const PARITY: [(&str, &str); 3] = [
    (
        "FG a, parity min odd 2",
        "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nacc-name: parity min odd 2\n\
         Acceptance: 2 Fin(0) & Inf(1)\n--BODY--\nState: 0\n[0] 0 {1}\n[!0] 0 {0}\n--END--\n",
    ),
    (
        "GF a -> GF b, parity max even 3",
        "HOA: v1\nStates: 1\nStart: 0\nAP: 2 \"a\" \"b\"\nacc-name: parity max even 3\n\
         Acceptance: 3 Inf(2) | (Fin(1) & Inf(0))\n--BODY--\nState: 0\n[1] 0 {2}\n\
         [0&!1] 0 {1}\n[!0&!1] 0 {0}\n--END--\n",
    ),
    (
        "a 3-state DPA, parity min even 4",
        "HOA: v1\nStates: 3\nStart: 0\nAP: 2 \"a\" \"b\"\nacc-name: parity min even 4\n\
         Acceptance: 4 Inf(0) | (Fin(1) & (Inf(2) | Fin(3)))\n--BODY--\n\
         State: 0\n[0&1] 1 {0}\n[0&!1] 2 {1}\n[!0] 0 {3}\nState: 1\n[0] 0 {2}\n[!0] 2 {3}\n\
         State: 2\n[1] 1 {1}\n[!1] 0 {2}\n--END--\n",
    ),
];

fn sizes(a: &Automaton) -> String {
    format!("{} / {}", a.num_states(), a.num_sets)
}

/// A random complete deterministic transition-based parity automaton (min even), each edge
/// with one priority.
fn random_parity(rng: &mut Pcg64, n: u32, aps: u32, priorities: u32) -> String {
    let mut acc = String::new();
    for p in (0..priorities).rev() {
        let atom = if p % 2 == 0 {
            format!("Inf({p})")
        } else {
            format!("Fin({p})")
        };
        acc = if acc.is_empty() {
            atom
        } else if p % 2 == 0 {
            format!("{atom} | ({acc})")
        } else {
            format!("{atom} & ({acc})")
        };
    }
    let mut t = format!("HOA: v1\nStates: {n}\nStart: 0\nAP: {aps}");
    for i in 0..aps {
        t += &format!(" \"p{i}\"");
    }
    t += &format!("\nAcceptance: {priorities} {acc}\n--BODY--\n");
    for q in 0..n {
        t += &format!("State: {q}\n");
        for _ in 0..1u32 << aps {
            let (to, p) = (rng.random_range(0..n), rng.random_range(0..priorities));
            t += &format!("{to} {{{p}}}\n");
        }
    }
    t + "--END--\n"
}

fn main() {
    let opts = TranslateOptions::default();
    println!("| Formula | our LDGBA | DRA (states / pairs) | DRA → LDGBA |");
    println!("|---|---|---|---|");
    for f in FORMULAS {
        let ldgba = translate(f, &opts).expect("formula translates");
        let dra = baselines::dra(&ldgba, 100_000).expect("DRA");
        let conv = dra.to_ldgba(100_000).expect("conversion");
        println!(
            "| `{}` | {} | {} / {} | {} |",
            f.replace('|', "\\|"),
            sizes(&ldgba),
            dra.num_states(),
            dra.num_sets / 2,
            sizes(&conv)
        );
    }
    println!();
    println!("| Parity automaton | states / sets | LDGBA |");
    println!("|---|---|---|");
    for (what, text) in PARITY {
        let a = from_hoa(text).expect("hand-written HOA");
        let conv = a.to_ldgba(100_000).expect("conversion");
        println!("| {what} | {} | {} |", sizes(&a), sizes(&conv));
    }
    println!();
    println!("| Random DPAs (20 each, 2 APs) | mean LDGBA states | max | mean sets |");
    println!("|---|---|---|---|");
    let mut rng = Pcg64::seed_from_u64(2026);
    for (n, k) in [(4, 3), (4, 5), (8, 3), (8, 5), (16, 3), (16, 5)] {
        let (mut total, mut most, mut sets) = (0usize, 0usize, 0u32);
        for _ in 0..20 {
            let a = from_hoa(&random_parity(&mut rng, n, 2, k)).expect("random HOA");
            let conv = a.to_ldgba(100_000).expect("conversion");
            total += conv.num_states();
            most = most.max(conv.num_states());
            sets += conv.num_sets;
        }
        println!(
            "| {n} states, {k} priorities | {:.1} | {most} | {:.1} |",
            total as f64 / 20.0,
            f64::from(sets) / 20.0
        );
    }
}
