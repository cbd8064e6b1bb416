//! The translator against the reference evaluator: random formulas over all operators, the
//! 785 literature formulas of Owl's size snapshot, and their total automaton size.
//!
//! `LDGBA_PROP_CASES` sets the number of random formulas (default 2000) and
//! `LDGBA_PROP_SEED` the seed.

mod common;

use common::*;
use ldgba_core::{
    translate, translate_formula, Arena, Automaton, Construction, FId, TranslateOptions,
};
use rand::Rng;
use std::sync::OnceLock;

const SEED: u64 = 0x1DBA_5EED;
const MAX_SIZE: usize = 20;
/// Total of `owl_ldgba_symmetric` states in the data file (docs/translator.md).
const OWL_SYMMETRIC_TOTAL: u64 = 6544;

fn options(construction: Construction) -> TranslateOptions {
    TranslateOptions {
        construction,
        ..TranslateOptions::default()
    }
}

/// Translate, turning errors and panics into messages.
fn translate_arena(
    arena: &mut Arena,
    f: FId,
    opts: &TranslateOptions,
) -> Result<Automaton, String> {
    catching("translate_formula", || translate_formula(arena, f, opts))?
        .map_err(|e| format!("translate_formula failed: {e}"))
}

/// Translate every way and check each automaton (the others only when they differ).
fn check_all(arena: &mut Arena, f: FId, cfg: CheckConfig, rng: &mut TestRng) -> Result<(), String> {
    let text = formula_text(arena, f);
    let ctx = |e: String| format!("{e}\n  formula: {text}");
    let default = translate_arena(arena, f, &options(Construction::Auto)).map_err(&ctx)?;
    let symmetric = translate_arena(arena, f, &options(Construction::Symmetric)).map_err(&ctx)?;
    let asymmetric = translate_arena(arena, f, &options(Construction::Asymmetric)).map_err(&ctx)?;
    let checker = Checker::new(arena, f, cfg, rng);
    checker.check(&default, "default")?;
    if symmetric != default {
        checker.check(&symmetric, "symmetric")?;
    }
    if asymmetric != default && asymmetric != symmetric {
        checker.check(&asymmetric, "asymmetric")?;
    }
    Ok(())
}

#[test]
fn random_formulas_match_the_evaluator() {
    let n = env_usize("LDGBA_PROP_CASES", 2000);
    let seed = env_usize("LDGBA_PROP_SEED", SEED as usize) as u64;
    let failures = parallel_failures(n, |i| {
        let mut rng = rng_for(seed, i as u64);
        let (mut arena, aps) = arena_with_aps(rng.random_range(3..=4));
        let size = rng.random_range(1..=MAX_SIZE);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        check_all(&mut arena, f, CheckConfig::STANDARD, &mut rng)
    });
    assert_no_failures(&format!("random formulas (seed {seed:#x})"), n, &failures);
}

/// One formula of the Owl snapshot with Owl's state counts.
struct BenchFormula {
    text: String,
    owl_symmetric: u64,
    owl_portfolio: u64,
}

fn bench_formulas() -> Vec<BenchFormula> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/owl_ldgba_sizes.json"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("read the Owl snapshot"))
            .expect("valid JSON");
    let states = |e: &serde_json::Value, key: &str| {
        e[key]["states"]
            .as_u64()
            .unwrap_or_else(|| panic!("{key} in {e}"))
    };
    json["formulas"]
        .as_array()
        .expect("a formulas array")
        .iter()
        .map(|e| BenchFormula {
            text: e["formula"].as_str().expect("formula text").to_string(),
            owl_symmetric: states(e, "owl_ldgba_symmetric"),
            owl_portfolio: states(e, "owl_ldgba_symmetric_portfolio"),
        })
        .collect()
}

/// A bench formula with our translations of its text.
struct Translated {
    bench: BenchFormula,
    default: Result<Automaton, String>,
    symmetric: Result<Automaton, String>,
    asymmetric: Result<Automaton, String>,
}

/// The bench formulas translated once per test binary (shared by the tests below).
fn translated() -> &'static [Translated] {
    static CELL: OnceLock<Vec<Translated>> = OnceLock::new();
    CELL.get_or_init(|| {
        let run = |text: &str, c: Construction| {
            catching("translate", || translate(text, &options(c)))
                .and_then(|r| r.map_err(|e| format!("translate failed: {e}")))
        };
        let bench = bench_formulas();
        let results = parallel_map(bench.len(), |i| {
            (
                run(&bench[i].text, Construction::Auto),
                run(&bench[i].text, Construction::Symmetric),
                run(&bench[i].text, Construction::Asymmetric),
            )
        });
        bench
            .into_iter()
            .zip(results)
            .map(|(bench, (default, symmetric, asymmetric))| Translated {
                bench,
                default,
                symmetric,
                asymmetric,
            })
            .collect()
    })
}

#[test]
fn bench_formulas_match_the_evaluator() {
    let all = translated();
    let failures = parallel_failures(all.len(), |i| {
        let t = &all[i];
        let text = &t.bench.text;
        let (arena, f) = catching("ltl::parse", || parse_text(text))??;
        let cfg = match arena.aps_of(f).len() {
            0..=3 => CheckConfig {
                random: 20,
                exhaustive_max_aps: 3,
            },
            4 => CheckConfig {
                random: 60,
                exhaustive_max_aps: 0,
            },
            _ => CheckConfig {
                random: 30,
                exhaustive_max_aps: 0,
            },
        };
        let checker = Checker::new(&arena, f, cfg, &mut rng_for(SEED, i as u64));
        let ctx = |e: &String| format!("{e}\n  formula text: {text}");
        let default = t.default.as_ref().map_err(ctx)?;
        checker.check(default, &format!("default: {text}"))?;
        let symmetric = t.symmetric.as_ref().map_err(ctx)?;
        if symmetric != default {
            checker.check(symmetric, &format!("symmetric: {text}"))?;
        }
        let asymmetric = t.asymmetric.as_ref().map_err(ctx)?;
        if asymmetric != default && asymmetric != symmetric {
            checker.check(asymmetric, &format!("asymmetric: {text}"))?;
        }
        Ok(())
    });
    assert_no_failures("bench formulas", all.len(), &failures);
}

#[test]
fn state_totals_are_below_owl() {
    let all = translated();
    let owl_symmetric: u64 = all.iter().map(|t| t.bench.owl_symmetric).sum();
    let owl_portfolio: u64 = all.iter().map(|t| t.bench.owl_portfolio).sum();
    assert_eq!(
        owl_symmetric, OWL_SYMMETRIC_TOTAL,
        "the snapshot's own total changed"
    );
    let count = |r: &Result<Automaton, String>, text: &str| match r {
        Ok(a) => a.num_states() as u64,
        Err(e) => panic!("{text}: {e}"),
    };
    let ours: Vec<(u64, u64, u64)> = all
        .iter()
        .map(|t| {
            (
                count(&t.default, &t.bench.text),
                count(&t.symmetric, &t.bench.text),
                count(&t.asymmetric, &t.bench.text),
            )
        })
        .collect();
    let ours_default: u64 = ours.iter().map(|o| o.0).sum();
    let ours_symmetric: u64 = ours.iter().map(|o| o.1).sum();
    let ours_asymmetric: u64 = ours.iter().map(|o| o.2).sum();
    let asymmetric_wins = ours.iter().filter(|o| o.2 < o.1).count();
    let symmetric_wins = ours.iter().filter(|o| o.1 < o.2).count();
    println!(
        "states over {} formulas: ours default {ours_default}, ours symmetric {ours_symmetric}, \
         ours asymmetric {ours_asymmetric}; Owl symmetric {owl_symmetric}, Owl symmetric \
         portfolio {owl_portfolio}; asymmetric smaller on {asymmetric_wins} formulas, \
         symmetric smaller on {symmetric_wins}",
        all.len()
    );
    let mut larger: Vec<(u64, u64, &str)> = all
        .iter()
        .zip(&ours)
        .filter(|(t, o)| o.0 > t.bench.owl_symmetric)
        .map(|(t, o)| (o.0, t.bench.owl_symmetric, t.bench.text.as_str()))
        .collect();
    larger.sort_by_key(|l| std::cmp::Reverse(l.0 - l.1));
    for (o, w, text) in larger.iter().take(10) {
        println!("  larger than Owl symmetric: ours {o}, Owl {w}: {text}");
    }
    for (t, o) in all.iter().zip(&ours) {
        assert!(
            o.0 <= o.1.min(o.2),
            "the portfolio kept {} states, a single construction gives {}: {}",
            o.0,
            o.1.min(o.2),
            t.bench.text
        );
    }
    assert!(
        ours_default < owl_symmetric,
        "our default construction totals {ours_default} states, Owl's symmetric one {owl_symmetric}"
    );
}
