//! The exact analysis of a large model, call by call, without Python (docs/performance.md,
//! "At scale"): the seconds of the product, `compare_policy` (the optimum of the training
//! objective against the policy that always takes action 0), `feasibility`, and both at once
//! on two threads (as the exact phase of `train` runs them), and the figures they print, to
//! compare two builds.
//!
//! `cargo run --release -p ldgba_core --example exact_scale -- MODEL.drn ['F stop']`

use ldgba_core::analysis::{compare_policy, feasibility, OptimumOptions};
use ldgba_core::learn::Policy;
use ldgba_core::mdp::{read_drn, ReadOptions};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::io::BufReader;
use std::sync::Arc;
use std::time::Instant;

/// Run `f`, print its seconds, return its result.
fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    println!("{what:16} {:8.3} s", t.elapsed().as_secs_f64());
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: exact_scale MODEL.drn [FORMULA]");
        std::process::exit(2);
    };
    let formula = args.get(1).map_or("F stop", String::as_str);
    let mdp = timed("load", || {
        let file = std::fs::File::open(path).expect("model file");
        read_drn(BufReader::new(file), &ReadOptions::default()).expect("DRN")
    });
    let aut = translate(formula, &TranslateOptions::default()).expect("formula");
    let product = timed("product", || {
        let p = Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        );
        Arc::new(p.expect("product"))
    });
    let policy = Policy {
        actions: vec![0; product.num_states() as usize],
        product: product.clone(),
    };
    let c = timed("compare_policy", || {
        compare_policy(&policy, &OptimumOptions::default()).expect("optimum")
    });
    let f = timed("feasibility", || {
        feasibility(&mdp, &aut).expect("feasibility")
    });
    // As `train` and `evaluate` run them: max Pr(φ) on a second thread meanwhile.
    timed("both at once", || {
        std::thread::scope(|s| {
            let f = s.spawn(|| feasibility(&mdp, &aut).expect("feasibility"));
            compare_policy(&policy, &OptimumOptions::default()).expect("optimum");
            f.join().expect("feasibility thread");
        })
    });
    println!(
        "product states {}, optimal_value {:.12}, greedy_value {:.12}, sweeps {}, \
         fraction_optimal {:.9} of {}, optimal_sat {:?}",
        product.num_states(),
        c.optimal_value,
        c.greedy_value,
        c.optimum.sweeps,
        c.fraction_optimal_actions,
        c.states_compared,
        c.optimal_sat_value,
    );
    let q_sum: f64 = c.optimum.q.iter().filter(|v| v.is_finite()).sum();
    println!(
        "q sum {q_sum:.9}, max_p_phi {:.12} [{:.12}, {:.12}], feasible {}, accepting mecs {}, \
         ldgba states {}, converged {}",
        f.max_p_phi, f.lower, f.upper, f.feasible, f.accepting_mecs, f.product_states, f.converged,
    );
}
