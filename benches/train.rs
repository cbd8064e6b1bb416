//! Training-loop throughput: Q-learning steps per second on the paper's case 1 and on the
//! LCRL-compatible slippery grids (5×5, 25×25, 40×40) with the benchmark task, for the
//! one-table multi-discount reward (group `train`) and the two-table lexicographic default
//! (group `train_lexicographic`), so their ratio comes from one run.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ldgba_core::learn::{Exploration, TrainConfig, Trainer};
use ldgba_core::mdp::{lcrl_bench_grid, paper_case1, Mdp, LCRL_BENCH_TASK, PAPER_CASE1_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, RewardMode, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

fn product(mdp: &Mdp, task: &str, mode: RewardMode) -> Arc<Product> {
    let aut = translate(task, &TranslateOptions::default()).expect("task");
    let reward = RewardConfig {
        mode,
        ..RewardConfig::default()
    };
    let p = Product::new(mdp, &aut, ProductMode::Relaxed, reward, DEFAULT_MAX_PAIRS);
    Arc::new(p.expect("product"))
}

fn bench(c: &mut Criterion) {
    for (group, mode) in [
        ("train", RewardMode::MultiDiscount),
        ("train_lexicographic", RewardMode::Lexicographic),
    ] {
        bench_group(c, group, mode);
    }
}

fn bench_group(c: &mut Criterion, group: &str, mode: RewardMode) {
    let cases = vec![
        (
            "case1",
            product(&paper_case1().expect("case 1"), PAPER_CASE1_TASK, mode),
            100,
        ),
        (
            "lcrl_5x5",
            product(
                &lcrl_bench_grid(5, 0.1).expect("grid"),
                LCRL_BENCH_TASK,
                mode,
            ),
            100,
        ),
        (
            "lcrl_25x25",
            product(
                &lcrl_bench_grid(25, 0.1).expect("grid"),
                LCRL_BENCH_TASK,
                mode,
            ),
            500,
        ),
        (
            "lcrl_40x40",
            product(
                &lcrl_bench_grid(40, 0.1).expect("grid"),
                LCRL_BENCH_TASK,
                mode,
            ),
            1000,
        ),
    ];
    let mut g = c.benchmark_group(group);
    for (name, p, horizon) in cases {
        let episodes = 200_000 / horizon as u64;
        g.throughput(Throughput::Elements(episodes * horizon as u64));
        // Steady state late in training: one long run, a fixed small exploration rate.
        let cfg = TrainConfig {
            episodes: u64::MAX,
            horizon,
            exploration: Exploration::Constant(0.1),
            // One update per step: the loop these benches (and the bare loop) measure.
            counterfactual: false,
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(p.clone(), cfg).expect("config");
        t.run(10 * episodes);
        g.bench_function(name, |b| b.iter(|| t.run(episodes)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
