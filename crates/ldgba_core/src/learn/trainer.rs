//! Tabular Q-learning on the product (paper Alg. 3) with the discount of the taken move.
//!
//! The loop does no allocation, hashing or dynamic dispatch per step: the product is flat
//! arrays, the Q-table and visit counts are indexed by row offsets, and α comes from a table.

use super::schedule::{Exploration, LearningRate};
use crate::product::{Product, ProductMode};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

mod checkpoint;
mod counterfactual;
pub use counterfactual::Scope;
mod lexicographic;
pub use checkpoint::{CheckpointError, CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
pub(crate) use lexicographic::lex_argmax;

/// Hyper-parameters of a training run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainConfig {
    /// Number of episodes.
    pub episodes: u64,
    /// Episode length τ.
    pub horizon: u32,
    /// Exploration schedule ε_k.
    pub exploration: Exploration,
    /// Learning-rate schedule α(N).
    pub learning_rate: LearningRate,
    /// Start each episode in a uniformly random MDP state (the paper's choice).
    pub random_start: bool,
    /// Probability that an exploratory action is drawn among the zero-cost actions only.
    pub zero_cost_exploration: f64,
    /// Seed of the run's random stream.
    pub seed: u64,
    /// Counterfactual updates: after each real move, also update every other (automaton
    /// state, frontier, edge) with the same MDP action and sampled successor (sound because
    /// the MDP's transition does not depend on them; Toro Icarte et al., JAIR 2022).
    #[serde(default)]
    pub counterfactual: bool,
    /// Most counterfactual updates per step ([`Scope`]): above it only the run's frontier
    /// is updated counterfactually, and above that nothing.
    #[serde(default = "default_counterfactual_cap")]
    pub counterfactual_cap: u64,
    /// Initial value of every Q entry (optimistic when above the values reachable).
    #[serde(default)]
    pub q_init: f64,
    /// Lexicographic reward: slack within which an action's satisfaction value counts as
    /// the best (the learned values are estimates).
    #[serde(default = "default_sat_tolerance")]
    pub sat_tolerance: f64,
}

fn default_counterfactual_cap() -> u64 {
    crate::config::Params::default().counterfactual_cap
}

fn default_sat_tolerance() -> f64 {
    crate::config::Params::default().sat_tolerance
}

impl Default for TrainConfig {
    fn default() -> Self {
        crate::config::Params::default().train_config()
    }
}

impl TrainConfig {
    /// The paper's schedules: ε_k = 1/k, α = 1/N, random starts.
    pub fn paper(episodes: u64, horizon: u32, seed: u64) -> TrainConfig {
        TrainConfig {
            episodes,
            horizon,
            exploration: Exploration::Inverse,
            learning_rate: LearningRate::Inverse,
            random_start: true,
            zero_cost_exploration: 0.0,
            seed,
            counterfactual: false,
            counterfactual_cap: default_counterfactual_cap(),
            q_init: 0.0,
            sat_tolerance: default_sat_tolerance(),
        }
    }

    /// Check the parameters against their ranges in [`crate::config`].
    pub fn validate(&self) -> Result<(), String> {
        let mut p = crate::config::Params::default();
        p.set_train_config(self);
        p.validate_group(crate::config::Group::Train)
            .map_err(|e| e.to_string())
    }
}

/// Per-episode statistics for learning curves.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeStats {
    /// Sum of rewards.
    pub ret: Vec<f64>,
    /// Number of earning (accepting) moves.
    pub accepting: Vec<u32>,
    /// Sum of violation costs.
    pub violation: Vec<f64>,
    /// Number of completed frontier rounds.
    pub rounds: Vec<u32>,
}

const ALPHA_TABLE: usize = super::schedule::SQRT_FROM as usize;

/// A Q-learning run in progress; `run` continues it, so training can go in chunks.
#[derive(Clone, Debug)]
pub struct Trainer {
    product: Arc<Product>,
    cfg: TrainConfig,
    q: Vec<f64>,
    visits: Vec<u32>,
    /// Cached max_u Q(x, u) and its argument per product state, so a step reads O(1)
    /// entries instead of two full rows.
    vmax: Vec<f64>,
    amax: Vec<u32>,
    /// Lexicographic reward only (else empty): the satisfaction Q-table, its row max and
    /// that max's action; `vmax`/`amax` then hold the lexicographic best.
    q_sat: Vec<f64>,
    vsat: Vec<f64>,
    asat: Vec<u32>,
    /// The counterfactual updates' scope, from the config and the product.
    scope: Scope,
    alpha: Vec<f64>,
    rng: Pcg64Mcg,
    episode: u64,
    steps: u64,
    /// Q-updates so far (one per step, more with counterfactual updates).
    updates: u64,
    stats: EpisodeStats,
}

/// The value of the standard product's rejecting sink: a hair below 0, so that an action
/// seen to end the run there loses its tie with the untried actions of its row (all 0 with
/// Q = 0). At exactly 0 the cached greedy action of such a row kept leading into the sink, and
/// the runs on Mungojerrie's frozen lake ended in the first holes (docs/performance.md,
/// "A sink worth a hair less than nothing"). The bias, at most 1e-9 in any value, is far below
/// any difference a learned policy is judged by.
pub(crate) const SINK_VALUE: f64 = -1e-9;

impl Trainer {
    /// A fresh run with Q = 0.
    pub fn new(product: Arc<Product>, cfg: TrainConfig) -> Result<Trainer, String> {
        cfg.validate()?;
        // Refused before allocating Q, visits and caches, rather than aborting on OOM.
        super::check_training_memory(&product, 1).map_err(|e| e.to_string())?;
        let n = product.num_pairs();
        let alpha = (0..ALPHA_TABLE)
            .map(|i| cfg.learning_rate.at((i as u32).max(1)))
            .collect();
        let mut rng = Pcg64Mcg::seed_from_u64(cfg.seed);
        let standard = product.mode == ProductMode::Standard;
        let q = vec![cfg.q_init; n];
        let amax: Vec<u32> = (0..product.num_states())
            .map(|x| {
                let (off, len) = product.row(x);
                if len == 0 {
                    0
                } else {
                    argmax(&product, x, &q[off..off + len], standard, &mut rng)
                }
            })
            .collect();
        // A state without actions has value 0 whatever Q starts at; the standard product's
        // sink a hair less (see SINK_VALUE).
        let vmax: Vec<f64> = (0..product.num_states())
            .map(|x| {
                if product.row(x).1 == 0 {
                    0.0
                } else if standard && product.is_sink(x) {
                    SINK_VALUE
                } else {
                    cfg.q_init
                }
            })
            .collect();
        let lex = product.reward.mode == crate::product::RewardMode::Lexicographic;
        // The satisfaction table starts at 0 whatever `q_init`: with its discount near 1 on
        // non-earning moves an optimistic start would take very long to wash out of a loop;
        // optimism in the second table is what drives exploration (docs/objective.md).
        let (q_sat, vsat, asat) = if lex {
            (vec![0.0; n], vec![0.0; vmax.len()], amax.clone())
        } else {
            (Vec::new(), Vec::new(), Vec::new())
        };
        let scope = Scope::for_product(&product, cfg.counterfactual, cfg.counterfactual_cap);
        Ok(Trainer {
            scope,
            rng,
            q,
            visits: vec![0; n],
            vmax,
            amax,
            q_sat,
            vsat,
            asat,
            alpha,
            product,
            cfg,
            episode: 0,
            steps: 0,
            updates: 0,
            stats: EpisodeStats::default(),
        })
    }

    /// The product being learned on.
    pub fn product(&self) -> &Arc<Product> {
        &self.product
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.cfg
    }

    /// Q-values, indexed by `product.row(x).0 + u`.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// The satisfaction Q-table of the lexicographic reward (empty for other rewards).
    pub fn q_sat(&self) -> &[f64] {
        &self.q_sat
    }

    /// The greedy policy of the learned values (lexicographic for that reward); ties
    /// broken uniformly at random from `seed`.
    pub fn greedy_policy(&self, seed: u64) -> super::Policy {
        if self.q_sat.is_empty() {
            super::Policy::greedy(self.product.clone(), &self.q, seed)
        } else {
            let tol = self.cfg.sat_tolerance;
            super::Policy::greedy_lexicographic(
                self.product.clone(),
                &self.q_sat,
                &self.q,
                tol,
                seed,
            )
        }
    }

    /// Visit counts N(x, u).
    pub fn visits(&self) -> &[u32] {
        &self.visits
    }

    /// Episodes completed so far.
    pub fn episodes_done(&self) -> u64 {
        self.episode
    }

    /// Steps taken so far.
    pub fn steps_done(&self) -> u64 {
        self.steps
    }

    /// Q-updates so far: the steps, plus the counterfactual updates when enabled.
    pub fn updates_done(&self) -> u64 {
        self.updates
    }

    /// Whether all configured episodes have run.
    pub fn finished(&self) -> bool {
        self.episode >= self.cfg.episodes
    }

    /// Statistics of the completed episodes.
    pub fn stats(&self) -> &EpisodeStats {
        &self.stats
    }

    /// Run up to `max_episodes` more episodes (stopping at the configured total); returns
    /// the number run.
    pub fn run(&mut self, max_episodes: u64) -> u64 {
        let todo = max_episodes.min(self.cfg.episodes.saturating_sub(self.episode));
        if self.q_sat.is_empty() {
            for _ in 0..todo {
                self.episode_once::<false>();
            }
        } else {
            for _ in 0..todo {
                self.episode_once::<true>();
            }
        }
        todo
    }

    /// One episode; `LEX` selects the lexicographic reward's two-table update at compile
    /// time, so the single-table loop pays nothing for it.
    fn episode_once<const LEX: bool>(&mut self) {
        // A handle of our own, so that `p` does not borrow `self` across the updates.
        let product = Arc::clone(&self.product);
        let p = &*product;
        let eps = self.cfg.exploration.at(self.episode, self.cfg.episodes);
        let zero = self.cfg.zero_cost_exploration;
        let standard = p.mode == ProductMode::Standard;
        // The random stream and the step count live in locals during the episode: written
        // through `self` on every step, they would sit in cache lines shared with the
        // neighbouring trainer of `run_parallel`'s slice (false sharing between threads).
        let mut rng = self.rng.clone();
        let mut steps = 0u64;
        let mut extra = 0u64;
        let (mut sl, mut q, mut fr) = p.sample_start_parts(&mut rng, self.cfg.random_start);
        let (mut x, mut off, mut len) = p.locate(sl, q, fr);
        let (mut ret, mut acc, mut viol, mut rounds) = (0.0, 0u32, 0.0, 0u32);
        for _ in 0..self.cfg.horizon {
            if len == 0 || (standard && p.free_count(sl, q) == 0) {
                break;
            }
            let u = if rng.random::<f64>() < eps {
                let free = standard || (zero > 0.0 && rng.random::<f64>() < zero);
                let nf = if free { p.free_count(sl, q) } else { 0 };
                if nf > 0 {
                    p.free_action(sl, q, rng.random_range(0..nf))
                } else {
                    rng.random_range(0..len)
                }
            } else {
                self.amax[x as usize]
            };
            let mv = p.transition(sl, q, fr, u, &mut rng);
            let (x2, off2, len2) = p.locate(mv.sl, mv.q, mv.frontier);
            // Sinks are never updated: their cached value stays SINK_VALUE (0 at a dead end).
            let next_value = self.vmax[x2 as usize];
            let step = Update {
                x,
                off,
                len,
                u,
                target: mv.reward + mv.discount * next_value,
                sat_target: if LEX {
                    self.sat_target(p, &mv, (x2, off2, len2))
                } else {
                    0.0
                },
            };
            self.update::<LEX, _>(p, step, standard, &mut rng);
            if self.scope != Scope::Off && !mv.terminal {
                extra +=
                    self.counterfactual::<LEX, _>(p, (sl, q, fr), u, mv.sl, standard, &mut rng);
            }
            ret += mv.reward;
            acc += mv.earned as u32;
            viol += mv.cost as f64;
            rounds += mv.round as u32;
            steps += 1;
            if mv.terminal {
                break;
            }
            (sl, q, fr) = (mv.sl, mv.q, mv.frontier);
            (x, off, len) = (x2, off2, len2);
        }
        self.rng = rng;
        self.steps += steps;
        self.updates += steps + extra;
        self.stats.ret.push(ret);
        self.stats.accepting.push(acc);
        self.stats.violation.push(viol);
        self.stats.rounds.push(rounds);
        self.episode += 1;
    }
}

/// One Q-update: row `off..off + len` of state `x`, action `u`, toward `target`.
#[derive(Clone, Copy)]
struct Update {
    x: u32,
    off: usize,
    len: u32,
    u: u32,
    target: f64,
    /// Target of the satisfaction table (lexicographic reward only).
    sat_target: f64,
}

impl Trainer {
    /// Apply one update with the visit-count learning rate and keep the cached row max.
    #[inline]
    fn update<const LEX: bool, R: Rng>(
        &mut self,
        p: &Product,
        up: Update,
        standard: bool,
        rng: &mut R,
    ) {
        if LEX {
            return self.update_lex(p, up, standard, rng);
        }
        let Update {
            x,
            off,
            len,
            u,
            target,
            ..
        } = up;
        let i = off + u as usize;
        let a = self.visit(i);
        let v = self.q[i] + a * (target - self.q[i]);
        self.q[i] = v;
        let xi = x as usize;
        if v > self.vmax[xi] || (v == self.vmax[xi] && self.amax[xi] == u) {
            self.vmax[xi] = v;
            self.amax[xi] = u;
        } else if self.amax[xi] == u {
            // The best action got worse: find the new best (ties at random).
            let row = &self.q[off..off + len as usize];
            let b = argmax(p, x, row, standard, rng);
            self.amax[xi] = b;
            self.vmax[xi] = row[b as usize];
        }
    }
}

impl Trainer {
    /// Count a visit of pair `i`; the learning rate of this update (from the table while it
    /// lasts). Both update rules go through it.
    #[inline]
    fn visit(&mut self, i: usize) -> f64 {
        let n = self.visits[i].saturating_add(1);
        self.visits[i] = n;
        match self.alpha.get(n as usize) {
            Some(&a) => a,
            None => self.cfg.learning_rate.at(n),
        }
    }
}

/// Greedy action with ties broken uniformly at random.
///
/// One random draw per call with ties, not one per tie: early in training whole rows tie at
/// 0 and the trainer rescans a row whenever its best action gets worse, so this is hot. The
/// standard product's scan visits only its allowed (zero-cost) actions.
#[inline]
pub(crate) fn argmax<R: Rng>(p: &Product, x: u32, row: &[f64], standard: bool, rng: &mut R) -> u32 {
    if standard {
        argmax_over(row, || p.free_actions(x), rng)
    } else {
        argmax_over(row, || 0..row.len() as u32, rng)
    }
}

/// [`argmax`] over the actions `actions` yields (in increasing order, the same each call).
#[inline]
pub(super) fn argmax_over<I, R>(row: &[f64], actions: impl Fn() -> I, rng: &mut R) -> u32
where
    I: Iterator<Item = u32>,
    R: Rng,
{
    // The first pass keeps the first few tied actions, so that a tie among them (every
    // update of an optimistically initialised row) needs no second pass over the actions.
    let mut tied = [0u32; KEPT_TIES];
    let (mut best, mut arg, mut ties) = (f64::NEG_INFINITY, 0u32, 0usize);
    for u in actions() {
        let v = row[u as usize];
        if v > best {
            (best, arg, ties) = (v, u, 1);
            tied[0] = u;
        } else if v == best {
            if let Some(slot) = tied.get_mut(ties) {
                *slot = u;
            }
            ties += 1;
        }
    }
    if ties > 1 {
        // The k-th tie in index order, k uniform.
        let k = rng.random_range(0..ties as u32) as usize;
        arg = match tied.get(k) {
            Some(&u) if ties <= KEPT_TIES => u,
            _ => actions()
                .filter(|&u| row[u as usize] == best)
                .nth(k)
                .unwrap_or(arg),
        };
    }
    arg
}

/// Tied actions [`argmax_over`] keeps from its first pass.
const KEPT_TIES: usize = 8;

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64Mcg;

    /// The two-pass scan `argmax_over` replaced: the k-th tie in index order, k uniform.
    fn two_pass(row: &[f64], actions: &[u32], rng: &mut Pcg64Mcg) -> u32 {
        let best = actions
            .iter()
            .map(|&u| row[u as usize])
            .fold(f64::NEG_INFINITY, f64::max);
        let tied: Vec<u32> = actions
            .iter()
            .copied()
            .filter(|&u| row[u as usize] == best)
            .collect();
        if tied.len() > 1 {
            tied[rng.random_range(0..tied.len() as u32) as usize]
        } else {
            tied.first().copied().unwrap_or(0)
        }
    }

    #[test]
    fn kept_ties_choose_as_the_two_pass_scan() {
        // Rows of 1 to 20 entries over 3 values (many ties, more than KEPT_TIES too), all
        // actions or every other one: the same choice and the same random stream.
        let mut gen = Pcg64Mcg::seed_from_u64(7);
        for case in 0..2000u64 {
            let len = gen.random_range(1..21usize);
            let row: Vec<f64> = (0..len)
                .map(|_| f64::from(gen.random_range(0..3u8)))
                .collect();
            let step = if case % 2 == 0 { 1 } else { 2 };
            let actions: Vec<u32> = (0..len as u32).step_by(step).collect();
            let (mut a, mut b) = (Pcg64Mcg::seed_from_u64(case), Pcg64Mcg::seed_from_u64(case));
            let got = argmax_over(&row, || actions.iter().copied(), &mut a);
            assert_eq!(got, two_pass(&row, &actions, &mut b), "{row:?} {actions:?}");
            assert_eq!(a.random::<u64>(), b.random::<u64>());
        }
    }
}
