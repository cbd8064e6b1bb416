//! HOA write/read round trips keep the language (and, with ε kept, limit-determinism), for
//! random LDGBA-shaped automata, translated random formulas and the bench formulas.
//!
//! `LDGBA_HOA_CASES` sets the number of random formulas (default 300).

mod common;

use common::*;
use ldgba_core::automaton::{accepts_lasso, from_hoa, is_limit_deterministic, to_hoa, EpsilonMode};
use ldgba_core::{translate, translate_formula, Automaton, TranslateOptions};
use rand::Rng;

/// The HOA text shortened for failure messages.
fn excerpt(text: &str) -> String {
    match text.char_indices().nth(4000) {
        Some((i, _)) => format!("{}\n[... {} more bytes]", &text[..i], text.len() - i),
        None => text.to_string(),
    }
}

/// Compare the languages of `orig` and `back` on `n` random lassos (plus the small exhaustive
/// ones for at most 3 APs), mapping APs by name.
fn same_language(
    orig: &Automaton,
    back: &Automaton,
    n: usize,
    rng: &mut TestRng,
) -> Result<(), String> {
    let (mut a, mut b) = (orig.aps.clone(), back.aps.clone());
    a.sort();
    b.sort();
    if a != b {
        return Err(format!(
            "AP lists differ: written {:?}, read back {:?}",
            orig.aps, back.aps
        ));
    }
    let map: Vec<usize> = orig
        .aps
        .iter()
        .map(|name| back.aps.iter().position(|x| x == name).expect("same names"))
        .collect();
    let project = |l: u64| {
        map.iter()
            .enumerate()
            .fold(0u64, |acc, (j, &k)| acc | (l >> j & 1) << k)
    };
    let mask = if orig.aps.len() >= 64 {
        u64::MAX
    } else {
        (1u64 << orig.aps.len()) - 1
    };
    let mut words: Vec<Lasso> = (0..n).map(|_| random_lasso(rng, mask)).collect();
    if orig.aps.len() <= 3 {
        let bits: Vec<u32> = (0..orig.aps.len() as u32).collect();
        words.extend(small_lassos(&letters_over(&bits)));
    }
    for w in words {
        let bw = w.map(project);
        let (x, y) = (
            accepts_lasso(orig, &w.prefix, &w.cycle),
            accepts_lasso(back, &bw.prefix, &bw.cycle),
        );
        if x != y {
            return Err(format!(
                "verdicts differ on {}: original accepts {x}, read-back accepts {y}",
                w.show(&orig.aps)
            ));
        }
    }
    Ok(())
}

/// Write `aut` in both modes, read it back and compare.
fn roundtrip(aut: &Automaton, lassos: usize, rng: &mut TestRng) -> Result<(), String> {
    for mode in [EpsilonMode::Keep, EpsilonMode::Fold] {
        let text = catching("to_hoa", || to_hoa(aut, mode))?;
        let fail = |what: String| {
            format!(
                "{mode:?}: {what}\n--- HOA ---\n{}\n{}",
                excerpt(&text),
                summary(aut)
            )
        };
        let back = catching("from_hoa", || from_hoa(&text))
            .map_err(&fail)?
            .map_err(|e| fail(format!("from_hoa rejected the writer's output: {e}")))?;
        match mode {
            EpsilonMode::Keep => {
                if is_limit_deterministic(aut) && !is_limit_deterministic(&back) {
                    return Err(fail(
                        "read-back automaton is no longer limit-deterministic".into(),
                    ));
                }
                if aut.num_epsilon_edges() > 0 && !text.contains("\"epsilon\"") {
                    return Err(fail("ε-jumps kept but no AP \"epsilon\" written".into()));
                }
            }
            EpsilonMode::Fold => {
                if back.num_epsilon_edges() > 0 {
                    return Err(fail("folded output read back with ε-jumps".into()));
                }
                if !aut.aps.iter().any(|a| a == "epsilon") && text.contains("\"epsilon\"") {
                    return Err(fail("folded output mentions the AP \"epsilon\"".into()));
                }
            }
        }
        catching("accepts_lasso", || same_language(aut, &back, lassos, rng))
            .and_then(|r| r)
            .map_err(|e| fail(format!("{e}\n  read back:\n{}", summary(&back))))?;
    }
    Ok(())
}

#[test]
fn random_ldgba_automata_roundtrip() {
    let n = 1000;
    let failures = parallel_failures(n, |i| {
        let mut rng = rng_for(0x40A, i as u64);
        let num_aps = rng.random_range(0..=4);
        let aut = random_ldgba(&mut rng, num_aps);
        roundtrip(&aut, 30, &mut rng)
    });
    assert_no_failures("random automata", n, &failures);
}

#[test]
fn translated_random_formulas_roundtrip() {
    let n = env_usize("LDGBA_HOA_CASES", 300);
    let failures = parallel_failures(n, |i| {
        let mut rng = rng_for(0x40B, i as u64);
        let (mut arena, aps) = arena_with_aps(rng.random_range(3..=4));
        let size = rng.random_range(1..=20);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        let text = formula_text(&arena, f);
        let aut = catching("translate_formula", || {
            translate_formula(&mut arena, f, &TranslateOptions::default())
        })?
        .map_err(|e| format!("translate_formula failed: {e}\n  formula: {text}"))?;
        roundtrip(&aut, 30, &mut rng).map_err(|e| format!("{e}\n  formula: {text}"))
    });
    assert_no_failures("translated random formulas", n, &failures);
}

#[test]
fn translated_bench_formulas_roundtrip() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/owl_ldgba_sizes.json"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read the Owl snapshot"))
            .expect("valid JSON");
    let formulas: Vec<String> = json["formulas"]
        .as_array()
        .expect("a formulas array")
        .iter()
        .map(|e| e["formula"].as_str().expect("formula text").to_string())
        .collect();
    let failures = parallel_failures(formulas.len(), |i| {
        let text = &formulas[i];
        let aut = catching("translate", || {
            translate(text, &TranslateOptions::default())
        })?
        .map_err(|e| format!("translate failed: {e}\n  formula: {text}"))?;
        roundtrip(&aut, 20, &mut rng_for(0x40C, i as u64))
            .map_err(|e| format!("{e}\n  formula: {text}"))
    });
    assert_no_failures("bench formulas", formulas.len(), &failures);
}
