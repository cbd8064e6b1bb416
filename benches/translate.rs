//! Translation speed: all 785 literature formulas of the Owl size benchmark, one iteration
//! translating every formula with the default (portfolio) options.

use criterion::{criterion_group, criterion_main, Criterion};
use ldgba_core::{translate, TranslateOptions};

fn formulas() -> Vec<String> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/owl_ldgba_sizes.json"
    );
    let text = std::fs::read_to_string(path).expect("benchmark formulas");
    let v: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    v["formulas"]
        .as_array()
        .expect("formula list")
        .iter()
        .map(|f| f["formula"].as_str().expect("formula text").to_string())
        .collect()
}

fn bench(c: &mut Criterion) {
    let fs = formulas();
    let opts = TranslateOptions::default();
    let mut g = c.benchmark_group("translate");
    g.sample_size(10);
    g.bench_function("owl_785_formulas", |b| {
        b.iter(|| {
            let mut states = 0;
            for f in &fs {
                states += translate(f, &opts).map(|a| a.num_states()).unwrap_or(0);
            }
            states
        })
    });
    g.bench_function("case1_formula", |b| {
        b.iter(|| translate("GF b1 & GF b2 & GF b3 & G !obs", &opts).map(|a| a.num_states()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
