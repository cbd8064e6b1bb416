//! Reading explicit models: a DRN file of 10⁶ states and 3·10⁶ transitions (two actions per
//! state, 1 and 2 successors, a label on every tenth state), read from memory, and the same
//! model as PRISM `.tra`/`.lab` files. The target: the DRN read in at most 2 s.

use std::fmt::Write;

use criterion::{criterion_group, criterion_main, Criterion};
use ldgba_core::mdp::{read_drn, read_explicit, ReadOptions};

const N: usize = 1_000_000;

/// Successors of state `s`: action `a` goes one step on; `b` splits 0.25/0.75.
fn succ(s: usize) -> [(usize, usize); 3] {
    [((s + 1) % N, 0), ((s + 7) % N, 1), ((s * 31 + 3) % N, 1)]
}

fn drn() -> String {
    let mut t = String::with_capacity(N * 60);
    t.push_str("@type: MDP\n@parameters\n\n@reward_models\n\n");
    let _ = write!(t, "@nr_states\n{N}\n@nr_choices\n{}\n@model\n", 2 * N);
    for s in 0..N {
        let init = if s == 0 { " init" } else { "" };
        let label = if s % 10 == 0 { " goal" } else { "" };
        let [a, b1, b2] = succ(s);
        let _ = write!(
            t,
            "state {s}{init}{label}\n\taction a\n\t\t{} : 1\n\taction b\n\t\t{} : 0.25\n\t\t{} : 0.75\n",
            a.0, b1.0, b2.0
        );
    }
    t
}

fn explicit() -> (String, String) {
    let mut tra = String::with_capacity(N * 40);
    let _ = writeln!(tra, "{N} {} {}", 2 * N, 3 * N);
    let mut lab = String::from("0=\"init\" 1=\"deadlock\" 2=\"goal\"\n0: 0 2\n");
    for s in 0..N {
        let [a, b1, b2] = succ(s);
        let _ = write!(
            tra,
            "{s} 0 {} 1 a\n{s} 1 {} 0.25 b\n{s} 1 {} 0.75 b\n",
            a.0, b1.0, b2.0
        );
        if s % 10 == 0 && s > 0 {
            let _ = writeln!(lab, "{s}: 2");
        }
    }
    (tra, lab)
}

fn bench(c: &mut Criterion) {
    let opts = ReadOptions::default();
    let mut g = c.benchmark_group("model_input");
    g.sample_size(10);
    let text = drn();
    g.bench_function("drn_1e6_states_3e6_transitions", |b| {
        b.iter(|| read_drn(text.as_bytes(), &opts).map(|m| m.num_transitions()))
    });
    drop(text);
    let (tra, lab) = explicit();
    g.bench_function("tra_lab_1e6_states_3e6_transitions", |b| {
        b.iter(|| {
            read_explicit(tra.as_bytes(), lab.as_bytes(), None::<&[u8]>, &opts)
                .map(|m| m.num_transitions())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
