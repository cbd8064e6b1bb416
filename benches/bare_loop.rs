//! The bare-loop limit: per step only the work no tabular Q-learner on this product can skip
//! (pick an action, sample p_S, sample p_L, max over the next Q row, one update), on the
//! product's own Q layout and cumulative arrays of the MDP's distributions (sampled
//! branch-free, as the product does). Run beside the real
//! training loop on the same grids, so that criterion reports both times per step in one run.
//!
//! `bare_cached` replaces the row max by a per-state cached max (kept up to date on increase
//! only, so it is not a correct learner): the floor for a loop that, like ours, caches it.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ldgba_core::learn::{Exploration, TrainConfig, Trainer};
use ldgba_core::mdp::{lcrl_bench_grid, LCRL_BENCH_TASK};
use ldgba_core::product::{Product, ProductMode, RewardConfig, DEFAULT_MAX_PAIRS};
use ldgba_core::{translate, TranslateOptions};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::hint::black_box;
use std::sync::Arc;

/// The MDP as flat arrays: successors and labels as cumulative distributions.
struct Bare {
    product: Arc<Product>,
    act_start: Vec<u32>,
    succ_start: Vec<u32>,
    succ_state: Vec<u32>,
    succ_cum: Vec<f64>,
    lab_start: Vec<u32>,
    lab_cum: Vec<f64>,
    q: Vec<f64>,
    vmax: Vec<f64>,
    rng: Pcg64Mcg,
}

fn cumulative(out: &mut Vec<f64>, probs: impl Iterator<Item = f64>) {
    let mut acc = 0.0;
    for p in probs {
        acc += p;
        out.push(acc);
    }
    // The last bucket catches rounding.
    if let Some(last) = out.last_mut() {
        *last = f64::INFINITY;
    }
}

/// Bucket of `r`: the number of entries at or below it, with no branch on `r`.
#[inline]
fn sample(cum: &[f64], r: f64) -> usize {
    let head = &cum[..cum.len() - 1];
    head.iter().map(|&c| (c <= r) as usize).sum()
}

impl Bare {
    fn new(product: Arc<Product>) -> Bare {
        let mdp = &product.mdp;
        let (mut act_start, mut succ_start) = (vec![0u32], vec![0u32]);
        let (mut succ_state, mut succ_cum) = (Vec::new(), Vec::new());
        for s in 0..mdp.num_states() {
            for c in mdp.choices(s) {
                succ_state.extend(c.transitions.iter().map(|t| t.next));
                cumulative(&mut succ_cum, c.transitions.iter().map(|t| t.prob));
                succ_start.push(succ_state.len() as u32);
            }
            act_start.push(succ_start.len() as u32 - 1);
        }
        let (mut lab_start, mut lab_cum) = (vec![0u32], Vec::new());
        for dist in (0..mdp.num_states()).map(|s| mdp.labels(s)) {
            if dist.is_empty() {
                lab_cum.push(f64::INFINITY);
            } else {
                cumulative(&mut lab_cum, dist.iter().map(|d| d.1));
            }
            lab_start.push(lab_cum.len() as u32);
        }
        Bare {
            q: vec![0.0; product.num_pairs()],
            vmax: vec![0.0; product.num_states() as usize],
            product,
            act_start,
            succ_start,
            succ_state,
            succ_cum,
            lab_start,
            lab_cum,
            rng: Pcg64Mcg::seed_from_u64(1),
        }
    }

    /// `episodes` episodes of `horizon` steps from random states; returns a checksum.
    fn run<const CACHED: bool>(&mut self, episodes: u64, horizon: u32) -> f64 {
        let p = &*self.product;
        let (q0, all) = (p.automaton_start(), p.all_sets());
        let n = p.num_mdp_states();
        let mut sum = 0.0;
        for _ in 0..episodes {
            let mut s = self.rng.random_range(0..n) as usize;
            let mut sl = self.lab_start[s];
            let (mut x, mut off, _) = p.locate(sl, q0, all);
            for _ in 0..horizon {
                let first = self.act_start[s];
                let na = self.act_start[s + 1] - first;
                let u = self.rng.random_range(0..na);
                let c = (first + u) as usize;
                let (a, b) = (self.succ_start[c] as usize, self.succ_start[c + 1] as usize);
                let r = self.rng.random::<f64>();
                let s2 = self.succ_state[a + sample(&self.succ_cum[a..b], r)] as usize;
                let (la, lb) = (self.lab_start[s2] as usize, self.lab_start[s2 + 1] as usize);
                let sl2 = if lb - la == 1 {
                    la as u32
                } else {
                    (la + sample(&self.lab_cum[la..lb], self.rng.random::<f64>())) as u32
                };
                let (x2, off2, len2) = p.locate(sl2, q0, all);
                let next = if CACHED {
                    self.vmax[x2 as usize]
                } else {
                    let row = &self.q[off2..off2 + len2 as usize];
                    row.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                };
                let reward = if sl2 == sl { 0.0 } else { 0.01 };
                let i = off + u as usize;
                let v = self.q[i] + 0.1 * (reward + 0.99 * next - self.q[i]);
                self.q[i] = v;
                if CACHED && v > self.vmax[x as usize] {
                    self.vmax[x as usize] = v;
                }
                sum += reward;
                (s, sl, x, off) = (s2, sl2, x2, off2);
            }
        }
        sum
    }
}

fn product(n: usize) -> Arc<Product> {
    let aut = translate(LCRL_BENCH_TASK, &TranslateOptions::default()).expect("task");
    let mdp = lcrl_bench_grid(n, 0.1).expect("grid");
    let p = Product::new(
        &mdp,
        &aut,
        ProductMode::Relaxed,
        // The one-table reward the bare loop mirrors.
        RewardConfig {
            mode: ldgba_core::product::RewardMode::MultiDiscount,
            ..RewardConfig::default()
        },
        DEFAULT_MAX_PAIRS,
    );
    Arc::new(p.expect("product"))
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("bare_vs_train");
    for (n, horizon) in [(5usize, 100u32), (25, 500), (40, 1000)] {
        let p = product(n);
        let episodes = 200_000 / horizon as u64;
        g.throughput(Throughput::Elements(episodes * horizon as u64));
        let mut bare = Bare::new(p.clone());
        bare.run::<false>(10 * episodes, horizon);
        g.bench_function(format!("bare_{n}x{n}"), |b| {
            b.iter(|| black_box(bare.run::<false>(episodes, horizon)))
        });
        let mut cached = Bare::new(p.clone());
        cached.run::<true>(10 * episodes, horizon);
        g.bench_function(format!("bare_cached_{n}x{n}"), |b| {
            b.iter(|| black_box(cached.run::<true>(episodes, horizon)))
        });
        // The same steady state as benches/train.rs: a long run at a small fixed ε.
        let cfg = TrainConfig {
            episodes: u64::MAX,
            horizon,
            exploration: Exploration::Constant(0.1),
            // One update per step: the loop these benches (and the bare loop) measure.
            counterfactual: false,
            ..TrainConfig::default()
        };
        let mut t = Trainer::new(p, cfg).expect("config");
        t.run(10 * episodes);
        g.bench_function(format!("train_{n}x{n}"), |b| b.iter(|| t.run(episodes)));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
