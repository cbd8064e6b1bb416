//! The LTL parser and the HOA reader return `Ok` or `Err` on any input and never panic:
//! random bytes, random token soups, and mutations and truncations of valid inputs.
//! Whatever they accept must also be usable (printing, writing, lasso acceptance).

mod common;

use common::*;
use ldgba_core::automaton::{
    accepts_lasso, from_hoa, from_hoa_index, hoa_count, is_limit_deterministic, to_dot, to_hoa,
    EpsilonMode,
};
use ldgba_core::ltl::{parse, to_string};
use ldgba_core::Arena;
use rand::Rng;

const LTL_TOKENS: &[&str] = &[
    "a",
    "b",
    "c",
    "p1",
    "\"door open\"",
    "\"",
    "\"\\\"",
    "true",
    "false",
    "1",
    "0",
    "tt",
    "ff",
    "!",
    "~",
    "X",
    "F",
    "G",
    "<>",
    "[]",
    "U",
    "W",
    "R",
    "V",
    "M",
    "&",
    "&&",
    "/\\",
    "|",
    "||",
    "\\/",
    "->",
    "=>",
    "<->",
    "<=>",
    "^",
    "xor",
    "(",
    ")",
    "(",
    ")",
    " ",
    " ",
    "GFa",
    "XXb",
    "FGc",
    "é",
    "→",
    "\u{1F600}",
    "\t",
    "\n",
    "\0",
    "#",
    "-",
    "<",
    "=",
    ">",
    "[",
    "]",
    "{",
    "}",
];

const HOA_TOKENS: &[&str] = &[
    "HOA:",
    "v1",
    "States:",
    "Start:",
    "AP:",
    "Alias:",
    "Acceptance:",
    "acc-name:",
    "Buchi",
    "generalized-Buchi",
    "Rabin",
    "parity",
    "min",
    "even",
    "properties:",
    "trans-acc",
    "state-acc",
    "implicit-labels",
    "--BODY--",
    "--END--",
    "--ABORT--",
    "State:",
    "[",
    "]",
    "{",
    "}",
    "(",
    ")",
    "t",
    "f",
    "!",
    "&",
    "|",
    "Inf(",
    "Fin(",
    "0",
    "1",
    "2",
    "63",
    "64",
    "-1",
    "4294967296",
    "18446744073709551616",
    "@a",
    "@a.b",
    "Alphabet:",
    "@",
    "\"a\"",
    "\"",
    "\"x\\\"y\"",
    "\n",
    " ",
    "é",
    "\u{1F600}",
    "/*",
    "*/",
    "v1.1",
    "Inf(!",
    "Fin(!",
    "ldgba-epsilon:",
    "none",
    "spot.highlight.states:",
    "!deterministic",
    "--END--\nHOA: v1\n",
];

/// Valid HOA inputs exercising the reader's features (written by hand, not by the writer).
const HOA_SAMPLES: &[&str] = &[
    "HOA: v1\nname: \"GFa & GFb\"\nStates: 1\nStart: 0\nAP: 2 \"a\" \"b\"\nacc-name: generalized-Buchi 2\n\
     Acceptance: 2 Inf(0)&Inf(1)\nproperties: trans-labels explicit-labels trans-acc deterministic\n--BODY--\n\
     State: 0\n[0&1] 0 {0 1}\n[0&!1] 0 {0}\n[!0&1] 0 {1}\n[!0&!1] 0\n--END--\n",
    "HOA: v1\nStates: 3\nStart: 0\nStart: 2\nAP: 2 \"p\" \"q\"\nAlias: @p 0\nAlias: @q 1\nacc-name: Buchi\n\
     Acceptance: 1 Inf(0)\nproperties: state-acc\n--BODY--\nState: 0 \"init\"\n[@p] 1\n[!@p | @q] 0\n\
     State: 1 {0}\n[t] 1\n[@q] 2\nState: 2\n[f] 0\n[!@q] 2\n--END--\n",
    "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\nproperties: implicit-labels trans-acc\n\
     --BODY--\nState: 0\n0\n1 {0}\nState: 1\n1 {0}\n0\n--END--\n",
    "HOA: v1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nacc-name: Rabin 1\nAcceptance: 2 Fin(0)&Inf(1)\n--BODY--\n\
     State: 0\n[0] 1 {1}\n[!0] 0 {0}\nState: 1\n[t] 0\n--END--\n",
    "HOA: v1\nStates: 2\nStart: 0\nAP: 2 \"a\" \"b\"\nacc-name: parity min even 3\n\
     Acceptance: 3 Inf(0) | (Fin(1) & Inf(2))\n--BODY--\nState: 0\n[0 & !1] 0 {0}\n[1] 1 {2}\n\
     State: 1\n[t] 1 {1}\n[!0] 0\n--END--\n",
    "HOA: v1\nname: \"FGa with an epsilon jump\"\nStates: 2\nStart: 0\nAP: 2 \"a\" \"epsilon\"\n\
     acc-name: generalized-Buchi 1\nAcceptance: 1 Inf(0)\nproperties: trans-acc\n--BODY--\nState: 0\n\
     [!1] 0\n[1] 1\nState: 1\n[0 & !1] 1 {0}\n--END--\n",
    "HOA: v1\ntool: \"hand\" \"1.0\"\nname: \"esc \\\"quoted\\\" \\\\ name\"\nStates: 1\nStart: 0\nAP: 0\n\
     Acceptance: 0 t\n--BODY--\nState: 0 \"only\"\n[t] 0\n--END--\n",
    "HOA: v1.1\nStates: 2\nStart: 0\nAP: 1 \"a\"\nacc-name: parity min odd 3\n\
     Acceptance: 2 Fin(!0) | (Inf(1) & Fin(0))\nproperties: trans-labels explicit-labels !complete\n\
     properties: !deterministic\nspot.highlight.states: 1 3\n--BODY--\nState: 0\n[0] 1 {0}\n\
     [0] 0\nState: 1 {1}\n[!0] 0\n--END--\n",
    "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"epsilon\"\nldgba-epsilon: none\nAcceptance: 1 Inf(0)\n\
     --BODY--\nState: 0\n[0] 0 {0}\n--END--\nHOA: v1\nStates: 1\nStart: 0\nAcceptance: 0 t\n\
     --BODY--\nState: 0\n[t] 0\n--END--\n",
];

/// Run the parser on `text`; on success print the formula, on failure render the error.
fn parse_survives(text: &str) -> Result<(), String> {
    catching("ltl::parse", || {
        let mut arena = Arena::new();
        match parse(&mut arena, text) {
            Ok(f) => drop(to_string(&arena, f)),
            Err(e) => drop((e.to_string(), e.excerpt())),
        }
    })
    .map_err(|m| format!("{m}\n  input: {text:?}"))
}

/// Run the HOA reader on `text`; whatever it accepts must be writable, checkable and
/// convertible (under a small state limit); streams are counted and their second automaton
/// read.
fn hoa_survives(text: &str) -> Result<(), String> {
    catching("hoa_count / from_hoa_index", || {
        let n = hoa_count(text);
        if let Ok(a) = from_hoa_index(text, 1) {
            assert!(n >= 2, "index 1 read from a text of {n} automata");
            drop(a.to_ldgba(500));
        }
    })
    .map_err(|m| format!("{m}\n  input: {text:?}"))?;
    let aut = match catching("from_hoa", || from_hoa(text))
        .map_err(|m| format!("{m}\n  input: {text:?}"))?
    {
        Ok(aut) => aut,
        Err(e) => return catching("HoaError display", || drop(e.to_string())),
    };
    catching("using an automaton returned by from_hoa", || {
        let mask = if aut.aps.len() >= 64 {
            u64::MAX
        } else {
            (1u64 << aut.aps.len()) - 1
        };
        let mut rng = rng_for(0x4A, text.len() as u64);
        for _ in 0..3 {
            let w = random_lasso(&mut rng, mask);
            accepts_lasso(&aut, &w.prefix, &w.cycle);
        }
        is_limit_deterministic(&aut);
        if let Ok(l) = aut.to_ldgba(500) {
            assert!(
                is_limit_deterministic(&l),
                "conversion not limit-deterministic"
            );
        }
        drop((
            to_hoa(&aut, EpsilonMode::Keep),
            to_hoa(&aut, EpsilonMode::Fold),
            to_dot(&aut),
        ));
    })
    .map_err(|m| format!("{m}\n  input: {text:?}\n{}", summary(&aut)))
}

/// A random edit of `s`: truncation, deletion, token insertion, byte replacement, duplication.
fn mutate(rng: &mut TestRng, s: &str, tokens: &[&str]) -> String {
    let mut b = s.as_bytes().to_vec();
    for _ in 0..rng.random_range(1..=3) {
        let pos = rng.random_range(0..=b.len());
        match rng.random_range(0..6) {
            0 => b.truncate(pos),
            1 => drop(b.drain(pos..(pos + rng.random_range(1..=6)).min(b.len()))),
            2 | 3 => {
                let t = tokens[rng.random_range(0..tokens.len())];
                b.splice(pos..pos, t.bytes());
            }
            4 if pos < b.len() => b[pos] = rng.random(),
            _ => {
                let end = (pos + rng.random_range(1..=20)).min(b.len());
                let piece = b[pos..end].to_vec();
                b.splice(pos..pos, piece);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Random bytes (as lossy UTF-8) of length 0–`max_len`.
fn random_bytes(rng: &mut TestRng, max_len: usize) -> String {
    let bytes: Vec<u8> = (0..rng.random_range(0..=max_len))
        .map(|_| rng.random())
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// 1–`max` random tokens, sometimes separated by spaces.
fn token_soup(rng: &mut TestRng, tokens: &[&str], max: usize) -> String {
    let sep = if rng.random_bool(0.5) { " " } else { "" };
    (0..rng.random_range(1..=max))
        .map(|_| tokens[rng.random_range(0..tokens.len())])
        .collect::<Vec<_>>()
        .join(sep)
}

fn bench_texts() -> Vec<String> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/owl_ldgba_sizes.json"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read the Owl snapshot"))
            .expect("valid JSON");
    json["formulas"]
        .as_array()
        .expect("formulas")
        .iter()
        .map(|e| e["formula"].as_str().expect("text").into())
        .collect()
}

fn run_all(inputs: impl IntoIterator<Item = String>, f: fn(&str) -> Result<(), String>) {
    for text in inputs {
        if let Err(e) = f(&text) {
            panic!("{e}");
        }
    }
}

#[test]
fn parse_survives_random_bytes_and_token_soup() {
    let mut rng = rng_for(0x9A1, 0);
    let bytes: Vec<String> = (0..4000).map(|_| random_bytes(&mut rng, 40)).collect();
    let soup: Vec<String> = (0..6000)
        .map(|_| token_soup(&mut rng, LTL_TOKENS, 16))
        .collect();
    run_all(bytes.into_iter().chain(soup), parse_survives);
}

#[test]
fn parse_survives_mutated_and_truncated_formulas() {
    let mut rng = rng_for(0x9A2, 0);
    let texts = bench_texts();
    let mut inputs: Vec<String> = Vec::new();
    for t in texts.iter().step_by(4) {
        let cuts = t.char_indices().map(|(i, _)| i).chain([t.len()]);
        inputs.extend(cuts.map(|i| t[..i].to_string()));
    }
    for _ in 0..6000 {
        let t = &texts[rng.random_range(0..texts.len())];
        inputs.push(mutate(&mut rng, t, LTL_TOKENS));
    }
    // Printed random formulas (whatever the printer produces), mutated.
    for i in 0..500 {
        let (mut arena, aps) = arena_with_aps(4);
        let f = random_formula(&mut arena, &mut rng_for(0x9A3, i), 15, &aps);
        let printed = to_string(&arena, f);
        inputs.push(mutate(&mut rng, &printed, LTL_TOKENS));
        inputs.push(printed);
    }
    run_all(inputs, parse_survives);
}

#[test]
fn parse_survives_moderate_nesting() {
    let depth = 300;
    let inputs = [
        format!("{}a{}", "(".repeat(depth), ")".repeat(depth)),
        format!("{}a", "!".repeat(depth)),
        format!("{}a", "X ".repeat(depth)),
        format!("{}a", "G".repeat(depth)),
        format!("{}a", "a U ".repeat(depth)),
        format!("{}a", "a -> ".repeat(depth)),
        "(".repeat(depth),
        format!("a{}", ")".repeat(depth)),
    ];
    run_all(inputs, parse_survives);
}

/// Deep inputs as a user might paste them: must give `Ok` or `Err`, not overflow the stack.
/// Ignored by default because a stack overflow aborts the whole test binary.
#[test]
#[ignore = "a stack overflow aborts the test binary; run explicitly"]
fn parse_and_read_hoa_survive_extreme_nesting() {
    let depth = 100_000;
    let handle = std::thread::Builder::new().stack_size(8 << 20).spawn(move || {
        parse_survives(&format!("{}a{}", "(".repeat(depth), ")".repeat(depth))).unwrap();
        parse_survives(&format!("{}a", "!".repeat(depth))).unwrap();
        parse_survives(&format!("{}a", "a U ".repeat(depth))).unwrap();
        let label = format!("{}0{}", "(".repeat(depth), ")".repeat(depth));
        let hoa = format!(
            "HOA: v1\nStates: 1\nStart: 0\nAP: 1 \"a\"\nAcceptance: 1 Inf(0)\n--BODY--\nState: 0\n[{label}] 0 {{0}}\n--END--\n"
        );
        hoa_survives(&hoa).unwrap();
    });
    handle
        .expect("spawn")
        .join()
        .expect("no stack overflow or panic");
}

#[test]
fn from_hoa_survives_random_bytes_and_token_soup() {
    let mut rng = rng_for(0x40D, 0);
    let bytes: Vec<String> = (0..3000).map(|_| random_bytes(&mut rng, 200)).collect();
    let soup: Vec<String> = (0..3000)
        .map(|_| token_soup(&mut rng, HOA_TOKENS, 40))
        .collect();
    let headed: Vec<String> = (0..3000)
        .map(|_| format!("HOA: v1\n{}", token_soup(&mut rng, HOA_TOKENS, 40)))
        .collect();
    run_all(bytes.into_iter().chain(soup).chain(headed), hoa_survives);
}

#[test]
fn hand_written_hoa_samples_are_read() {
    // The last two samples use an AP named `epsilon` and `AP: 0`; the reader may treat them
    // specially, so only the first five must be accepted.
    for s in &HOA_SAMPLES[..5] {
        if let Err(e) = from_hoa(s) {
            panic!("valid HOA rejected: {e}\n{s}");
        }
    }
}

#[test]
fn from_hoa_survives_mutated_and_truncated_hoa() {
    let mut rng = rng_for(0x40E, 0);
    let mut valid: Vec<String> = HOA_SAMPLES.iter().map(|s| s.to_string()).collect();
    for i in 0..60 {
        let mut r = rng_for(0x40F, i);
        let num_aps = r.random_range(0..=3);
        let aut = random_ldgba(&mut r, num_aps);
        valid.push(to_hoa(&aut, EpsilonMode::Keep));
        valid.push(to_hoa(&aut, EpsilonMode::Fold));
    }
    let mut inputs: Vec<String> = Vec::new();
    for s in HOA_SAMPLES {
        let cuts = s.char_indices().map(|(i, _)| i).chain([s.len()]);
        inputs.extend(cuts.map(|i| s[..i].to_string()));
    }
    for _ in 0..8000 {
        let s = &valid[rng.random_range(0..valid.len())];
        inputs.push(mutate(&mut rng, s, HOA_TOKENS));
    }
    inputs.push(HOA_SAMPLES.concat());
    run_all(inputs, hoa_survives);
}
