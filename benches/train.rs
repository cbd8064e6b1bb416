//! Training-loop throughput: Q-learning steps per second on the paper's case 1 and on the
//! LCRL-compatible slippery grids (5×5, 25×25, 40×40) with the benchmark task.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ldgba_core::learn::{Exploration, TrainConfig, Trainer};
use ldgba_core::mdp::{lcrl_bench_grid, unicycle, GridMap, Mdp, LCRL_BENCH_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use std::sync::Arc;

fn case1() -> Mdp {
    let map = ". . . . B3\n. O . . .\n. . S . .\n. . . o .\nB1 . . . B2";
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("b1".into(), 1.0)]),
        ("B2".into(), vec![("b2".into(), 1.0)]),
        ("B3".into(), vec![("b3".into(), 1.0)]),
        ("S".into(), vec![("sply".into(), 0.8)]),
        ("O".into(), vec![("obs".into(), 1.0)]),
        ("o".into(), vec![("obs".into(), 0.1)]),
    ];
    unicycle(&GridMap::parse(map, &legend).expect("map"), (0, 0, 0)).expect("mdp")
}

fn product(mdp: &Mdp, task: &str) -> Arc<Product> {
    let aut = translate(task, &TranslateOptions::default()).expect("task");
    let p = Product::new(
        mdp,
        &aut,
        ProductMode::Relaxed,
        RewardConfig::default(),
        DEFAULT_MAX_PAIRS,
    );
    Arc::new(p.expect("product"))
}

fn bench(c: &mut Criterion) {
    let cases = vec![
        (
            "case1",
            product(&case1(), "GF b1 & GF b2 & GF b3 & G !obs"),
            100,
        ),
        (
            "lcrl_5x5",
            product(&lcrl_bench_grid(5, 0.1).expect("grid"), LCRL_BENCH_TASK),
            100,
        ),
        (
            "lcrl_25x25",
            product(&lcrl_bench_grid(25, 0.1).expect("grid"), LCRL_BENCH_TASK),
            500,
        ),
        (
            "lcrl_40x40",
            product(&lcrl_bench_grid(40, 0.1).expect("grid"), LCRL_BENCH_TASK),
            1000,
        ),
    ];
    let mut g = c.benchmark_group("train");
    for (name, p, horizon) in cases {
        let episodes = 200_000 / horizon as u64;
        g.throughput(Throughput::Elements(episodes * horizon as u64));
        // Steady state late in training: one long run, a fixed small exploration rate.
        let cfg = TrainConfig {
            episodes: u64::MAX,
            horizon,
            exploration: Exploration::Constant(0.1),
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
