//! Measure learning schedules against the exact optimum on the paper's case 1.
//!
//! `cargo run --release -p ldgba_core --example schedules -- EPISODES HORIZON OMEGA EPS_END
//! ZERO_COST SEEDS [random|fixed] [multi|paper:BETA] [ours|paper-schedules]`
//!
//! OMEGA = 1 with `paper-schedules` gives the paper's α = 1/N and ε = 1/k.

use ldgba_core::analysis::{policy_value, start_states, value_iteration};
use ldgba_core::learn::{Exploration, LearningRate, Policy, TrainConfig, Trainer};
use ldgba_core::mdp::{paper_case1, PAPER_CASE1_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize, d: f64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let episodes = num(0, 100_000.0) as u64;
    let horizon = num(1, 100.0) as u32;
    let omega = num(2, 0.6);
    let eps_end = num(3, 0.05);
    let zero = num(4, 0.0);
    let seeds = num(5, 3.0) as u64;
    let random_start = args.get(6).map(|s| s != "fixed").unwrap_or(true);
    let reward = match args.get(7).and_then(|s| s.strip_prefix("paper:")) {
        Some(beta) => RewardConfig::paper(beta.parse().expect("beta")),
        None => RewardConfig::default(),
    };
    let paper_schedules = args.get(8).is_some_and(|s| s == "paper-schedules");
    let mdp = paper_case1().expect("case 1");
    let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).expect("formula");
    let p = Arc::new(
        Product::new(&mdp, &aut, ProductMode::Relaxed, reward, DEFAULT_MAX_PAIRS).expect("product"),
    );
    let starts = start_states(&p, true);
    let t0 = std::time::Instant::now();
    let opt = value_iteration(&p, &starts, 1e-9, 1_000_000);
    let x0 = *starts
        .iter()
        .find(|&&x| p.decode(x).s == mdp.initial)
        .expect("start");
    let vstar = opt.values[x0 as usize];
    println!(
        "product states {} pairs {}; VI {} sweeps in {:.1}s; V*(start) = {vstar:.5}",
        p.num_states(),
        p.num_pairs(),
        opt.sweeps,
        t0.elapsed().as_secs_f64(),
    );
    for seed in 0..seeds {
        let cfg = if paper_schedules {
            TrainConfig::paper(episodes, horizon, seed)
        } else {
            TrainConfig {
                episodes,
                horizon,
                exploration: Exploration::Linear {
                    start: 1.0,
                    end: eps_end,
                    fraction: 0.5,
                },
                learning_rate: LearningRate::Polynomial(omega),
                random_start,
                zero_cost_exploration: zero,
                seed,
                ..TrainConfig::default()
            }
        };
        let mut t = Trainer::new(p.clone(), cfg).expect("config");
        let t1 = std::time::Instant::now();
        t.run(u64::MAX);
        let secs = t1.elapsed().as_secs_f64();
        let pol = Policy::greedy(p.clone(), t.q(), seed);
        let v = policy_value(&p, &pol.actions, &starts, 1e-9, 1_000_000);
        let roll = pol.rollout(10_000, 7);
        let rounds: u32 = roll.iter().map(|r| r.round as u32).sum();
        let viol: u32 = roll.iter().map(|r| r.cost).sum();
        let obs = roll
            .iter()
            .filter(|r| p.label_names(r.s, r.label).iter().any(|a| a == "obs"))
            .count();
        println!(
            "seed {seed}: {:.2} Msteps/s; V(start) {:.5} = {:.2}% of optimum; 10k-step rollout: {rounds} rounds, violation {viol}, obs visits {obs}",
            t.steps_done() as f64 / secs / 1e6,
            v[x0 as usize],
            100.0 * v[x0 as usize] / vstar
        );
    }
}
