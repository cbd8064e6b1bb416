//! Shared helpers of the integration tests: a reference LTL evaluator on lassos, random
//! formulas, lassos and automata, and the automaton-versus-evaluator checker.
//!
//! Each test binary uses only part of this module.
#![allow(dead_code, unused_imports)]

pub mod check;
pub mod eval;
pub mod gen;

pub use check::{
    check_formula, check_text, formula_text, parse_text, summary, CheckConfig, Checker,
};
pub use eval::{eval, eval_all, eval_positions, identity_bits, Evaluator, Lasso};
pub use gen::{
    arena_with_aps, lasso, letters_over, prefix_formula, random_formula, random_lasso,
    random_ldgba, render, small_lassos, AP_NAMES,
};

use rand::SeedableRng;

/// The random generator of the tests.
pub type TestRng = rand_pcg::Pcg64;

/// A generator for case `index` of a test seeded with `seed` (independent of thread layout).
pub fn rng_for(seed: u64, index: u64) -> TestRng {
    TestRng::seed_from_u64(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// An integer from the environment variable `name`, or `default` when unset or malformed.
pub fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

/// The text of a panic payload.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "non-string panic payload".to_string()
    }
}

/// Run `f`, turning a panic into `Err("<what> panicked: <message>")`.
pub fn catching<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|p| format!("{what} panicked: {}", panic_text(p.as_ref())))
}

/// `f(i)` for `i in 0..n`, computed on all cores (index-striped, so the results do not
/// depend on the thread count), in index order.
pub fn parallel_map<T: Send>(n: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .min(n.max(1));
    let mut out: Vec<(usize, T)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let f = &f;
                s.spawn(move || {
                    (t..n)
                        .step_by(threads)
                        .map(|i| (i, f(i)))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("worker thread"))
            .collect()
    });
    out.sort_by_key(|x| x.0);
    out.into_iter().map(|x| x.1).collect()
}

/// Run `case(i)` for `i in 0..n` in parallel, turning panics into failures, and return the
/// failure messages in index order.
pub fn parallel_failures(
    n: usize,
    case: impl Fn(usize) -> Result<(), String> + Sync,
) -> Vec<String> {
    parallel_map(n, |i| {
        catching(&format!("case {i}"), || case(i)).and_then(|r| r)
    })
    .into_iter()
    .enumerate()
    .filter_map(|(i, r)| r.err().map(|e| format!("case {i}: {e}")))
    .collect()
}

/// Panic listing the first few failures if there are any.
pub fn assert_no_failures(what: &str, total: usize, failures: &[String]) {
    if failures.is_empty() {
        return;
    }
    let shown: Vec<&str> = failures.iter().take(5).map(String::as_str).collect();
    panic!(
        "{} of {total} {what} failed; the first {}:\n\n{}",
        failures.len(),
        shown.len(),
        shown.join("\n\n")
    );
}
