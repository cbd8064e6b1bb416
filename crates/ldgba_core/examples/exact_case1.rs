//! Exact analysis of the paper's case 1 (docs/reproduction.md): max Pr(φ1), the optimal scheduler's
//! figures, and the optimum of the training objective, with timings.
//!
//! `cargo run --release -p ldgba_core --example exact_case1 -- [K] [paper BETA]`: K refines
//! every cell into K×K cells (Table I uses 3, 5, 8); the optimum of the training objective is
//! only computed for K = 1.

use ldgba_core::analysis::{compare_q, evaluate, feasibility, guidance, OptimumOptions};
use ldgba_core::learn::Policy;
use ldgba_core::mdp::{unicycle, GridMap};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let k: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(1);
    let reward = match args.get(1).map(String::as_str) {
        Some("paper") => {
            RewardConfig::paper(args.get(2).and_then(|s| s.parse().ok()).unwrap_or(8.0))
        }
        _ => RewardConfig::default(),
    };
    let map = ". . . . B3\n. O . . .\n. . S . .\n. . . o .\nB1 . . . B2";
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("b1".into(), 1.0)]),
        ("B2".into(), vec![("b2".into(), 1.0)]),
        ("B3".into(), vec![("b3".into(), 1.0)]),
        ("S".into(), vec![("sply".into(), 0.8)]),
        ("O".into(), vec![("obs".into(), 1.0)]),
        ("o".into(), vec![("obs".into(), 0.1)]),
    ];
    let grid = GridMap::parse(map, &legend).expect("map");
    let grid = if k > 1 {
        grid.refine(k).expect("refine")
    } else {
        grid
    };
    let mdp = unicycle(&grid, (0, 0, 0)).expect("mdp");
    let aut = translate(
        "GF b1 & GF b2 & GF b3 & G !obs",
        &TranslateOptions::default(),
    )
    .expect("formula");
    println!(
        "case 1 on {}x{}: {} MDP states; automaton {} states, {} sets; reward {:?}",
        grid.rows(),
        grid.cols(),
        mdp.num_states(),
        aut.num_states(),
        aut.num_sets,
        reward
    );
    let t = Instant::now();
    let f = feasibility(&mdp, &aut).expect("feasibility");
    println!(
        "feasibility: max Pr(phi) = {:.12} in [{:.12}, {:.12}], feasible {}, {} accepting MECs, \
         {} product states ({:.2}s)",
        f.max_p_phi,
        f.lower,
        f.upper,
        f.feasible,
        f.accepting_mecs,
        f.product_states,
        t.elapsed().as_secs_f64()
    );
    let p = Arc::new(
        Product::new(&mdp, &aut, ProductMode::Relaxed, reward, DEFAULT_MAX_PAIRS).expect("product"),
    );
    let t = Instant::now();
    let sched = f.scheduler.to_policy(p.clone()).expect("policy");
    let e = evaluate(&sched).expect("evaluate");
    println!(
        "optimal scheduler on the relaxed product: p_accept {:.12}, p_exact {:.12}, J_V {}, \
         violation rate {}, value {:.9}, {} chain states, {} BSCCs ({:.2}s)",
        e.p_accept,
        e.p_exact,
        e.discounted_violation,
        e.violation_rate,
        e.value,
        e.states,
        e.bsccs.len(),
        t.elapsed().as_secs_f64()
    );
    let t = Instant::now();
    let g = guidance(&p, Some(&sched)).expect("guidance");
    print!("{}", g.explain());
    println!("(guidance {:.2}s)", t.elapsed().as_secs_f64());
    if k > 1 {
        return;
    }
    let t = Instant::now();
    let opts = OptimumOptions::default();
    let c = compare_q(&p, &vec![0.0; p.num_pairs()], &opts).expect("compare");
    let best = Policy::greedy(p.clone(), &c.optimum.q, 0);
    let e = evaluate(&best).expect("evaluate");
    println!(
        "optimum of the training objective: V*(start) = {:.9} ({} sweeps, residual {:.1e}); its \
         greedy policy: p_accept {:.9}, p_exact {:.9}, J_V {:.6}, violation rate {:.6}, value \
         {:.9} ({:.2}s)",
        c.optimal_value,
        c.optimum.sweeps,
        c.optimum.residual,
        e.p_accept,
        e.p_exact,
        e.discounted_violation,
        e.violation_rate,
        e.value,
        t.elapsed().as_secs_f64()
    );
    let c = compare_q(&p, &c.optimum.q, &opts).expect("compare");
    println!(
        "V* greedy against the optimum: gap {:.2e}, optimal actions {:.4} of {} states",
        c.gap, c.fraction_optimal_actions, c.states_compared
    );
}
