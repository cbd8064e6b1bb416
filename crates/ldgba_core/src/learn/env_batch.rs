//! A batch of product episodes stepped together: the episode machine behind the Gymnasium
//! environments (docs/gym.md), here so that it is tested from Rust and the binding only
//! converts arrays.
//!
//! Each episode owns its PCG stream, so episode `i` of a batch evolves exactly like a batch
//! of one seeded the same way: the vector environment equals N single ones by construction.

use std::sync::Arc;

use crate::product::{Product, ProductMode};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// One step's outputs, column by column (one entry per episode).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepColumns {
    /// Next product state.
    pub next: Vec<i64>,
    /// Reward of the move.
    pub reward: Vec<f64>,
    /// Violation cost of the move.
    pub cost: Vec<f64>,
    /// Discount of the move.
    pub discount: Vec<f64>,
    /// Whether the move earned.
    pub earned: Vec<bool>,
    /// Whether the move completed a frontier round.
    pub round: Vec<bool>,
    /// Whether the episode ended in a state without allowed moves or a hard-task sink.
    pub terminated: Vec<bool>,
    /// Whether the episode hit the horizon.
    pub truncated: Vec<bool>,
    /// The product action taken (-1 for a restart or no move).
    pub taken: Vec<i64>,
    /// Action masks of the new states, row-major.
    pub mask: Vec<i8>,
}

/// Episodes of one product, each with its state, step count and random stream.
#[derive(Clone, Debug)]
pub struct EnvBatch {
    product: Arc<Product>,
    random_start: bool,
    /// 0: never truncate.
    horizon: u32,
    /// Invalid actions wrap to an allowed one instead of being refused.
    wrap: bool,
    max_actions: u32,
    state: Vec<u32>,
    elapsed: Vec<u32>,
    /// Ended at the last step: the next autoresetting step restarts it.
    ended: Vec<bool>,
    /// Action masks of the current states, row-major: kept so that a step reads them.
    mask: Vec<i8>,
    rngs: Vec<Pcg64Mcg>,
}

impl EnvBatch {
    /// `num_envs` episodes of `product` seeded 0, 1, …; `horizon = None` never truncates;
    /// with `wrap`, an invalid action takes allowed move `u mod k`, else it is refused.
    pub fn new(
        product: Arc<Product>,
        num_envs: usize,
        random_start: bool,
        horizon: Option<u32>,
        wrap: bool,
    ) -> Result<EnvBatch, String> {
        if num_envs == 0 {
            return Err("num_envs must be at least 1".into());
        }
        if horizon == Some(0) {
            return Err("horizon must be at least 1 (or None)".into());
        }
        let longest = (0..product.num_states())
            .map(|x| product.row(x).1)
            .max()
            .unwrap_or(0) as u32;
        let max_actions = longest.max(1);
        let mut batch = EnvBatch {
            random_start,
            horizon: horizon.unwrap_or(0),
            wrap,
            max_actions,
            state: vec![0; num_envs],
            elapsed: vec![0; num_envs],
            ended: vec![false; num_envs],
            mask: vec![0; num_envs * max_actions as usize],
            rngs: (0..num_envs as u64).map(Pcg64Mcg::seed_from_u64).collect(),
            product,
        };
        for i in 0..num_envs {
            batch.restart(i);
        }
        Ok(batch)
    }

    /// Number of episodes.
    pub fn num_envs(&self) -> usize {
        self.state.len()
    }

    /// Size of the action space: the longest row of the product.
    pub fn max_actions(&self) -> u32 {
        self.max_actions
    }

    /// Most labels any MDP state has.
    pub fn max_labels(&self) -> u32 {
        let p = &self.product;
        (0..p.num_mdp_states())
            .map(|s| p.num_labels(s))
            .max()
            .unwrap_or(1)
    }

    /// Current product state of every episode.
    pub fn states(&self) -> &[u32] {
        &self.state
    }

    /// Action masks of the current states, row-major (`max_actions` per episode).
    pub fn masks(&self) -> &[i8] {
        &self.mask
    }

    /// Restart episode `i`, re-seeding its stream first when `seed` is given; its new state.
    pub fn reset(&mut self, i: usize, seed: Option<u64>) -> Result<u32, String> {
        if i >= self.state.len() {
            return Err(format!(
                "episode {i} out of range: the batch has {} episodes",
                self.state.len()
            ));
        }
        if let Some(seed) = seed {
            self.rngs[i] = Pcg64Mcg::seed_from_u64(seed);
        }
        self.restart(i);
        Ok(self.state[i])
    }

    /// Step every episode with `actions` (indices into the action space). With
    /// `autoreset`, an episode that ended at the previous step restarts instead (reward 0,
    /// `taken` -1), as Gymnasium's next-step autoreset does; an episode in a state without
    /// allowed moves terminates in place. An invalid action fails before any episode moves.
    pub fn step(&mut self, actions: &[i64], autoreset: bool) -> Result<StepColumns, String> {
        let n = self.state.len();
        if actions.len() != n {
            return Err(format!(
                "expected {n} actions, one per episode, got {}",
                actions.len()
            ));
        }
        let mut taken = Vec::with_capacity(n);
        for (i, &u) in actions.iter().enumerate() {
            if autoreset && self.ended[i] {
                taken.push(None);
                continue;
            }
            let u = self.resolve(i, u).map_err(|e| {
                if n == 1 {
                    e
                } else {
                    format!("episode {i}: {e}")
                }
            })?;
            taken.push(u);
        }
        Ok(self.step_all(&taken, autoreset))
    }

    fn row_mask(&self, i: usize) -> &[i8] {
        let a = self.max_actions as usize;
        &self.mask[i * a..(i + 1) * a]
    }

    /// The product action that action `u` of the action space takes in episode `i` (`None`
    /// in a state without allowed moves), or why the action is refused.
    fn resolve(&self, i: usize, u: i64) -> Result<Option<u32>, String> {
        if u < 0 || u >= i64::from(self.max_actions) {
            return Err(format!(
                "action {u} is outside the action space Discrete({})",
                self.max_actions
            ));
        }
        let row = self.row_mask(i);
        let allowed = || row.iter().enumerate().filter(|(_, &m)| m == 1);
        let n_allowed = allowed().count();
        if n_allowed == 0 {
            return Ok(None);
        }
        if row[u as usize] == 1 {
            return Ok(Some(u as u32));
        }
        if !self.wrap {
            return Err(format!(
                "action {u} is not a valid move of product state {} ({n_allowed} allowed \
                 moves; see info[\"action_mask\"]), and invalid_action=\"raise\"",
                self.state[i]
            ));
        }
        // Cycling through the allowed moves keeps every action index meaningful for agents
        // that ignore the mask, and leaves the set of reachable moves unchanged.
        Ok(allowed().nth(u as usize % n_allowed).map(|(v, _)| v as u32))
    }

    /// Recompute the mask of episode `i`'s state; whether it allows any move.
    fn refresh_mask(&mut self, i: usize) -> bool {
        let a = self.max_actions as usize;
        let (p, x) = (&self.product, self.state[i]);
        let row = &mut self.mask[i * a..(i + 1) * a];
        let len = p.row(x).1;
        row.fill(0);
        if p.mode == ProductMode::Standard {
            for (u, m) in row[..len].iter_mut().enumerate() {
                *m = i8::from(p.allowed(x, u as u32));
            }
        } else {
            row[..len].fill(1);
        }
        row.contains(&1)
    }

    fn restart(&mut self, i: usize) {
        self.state[i] = self
            .product
            .sample_start(&mut self.rngs[i], self.random_start);
        self.elapsed[i] = 0;
        self.ended[i] = false;
        self.refresh_mask(i);
    }

    /// Step every episode; `taken` are resolved product actions (ignored for restarts).
    fn step_all(&mut self, taken: &[Option<u32>], autoreset: bool) -> StepColumns {
        let mut c = StepColumns::default();
        for (i, &u) in taken.iter().enumerate() {
            let restart = autoreset && self.ended[i];
            let Some(u) = u.filter(|_| !restart) else {
                // A restart, or a start state that is already the standard product's sink:
                // like the trainer, the episode ends there without a move.
                if restart {
                    self.restart(i);
                } else {
                    self.ended[i] = true;
                }
                c.push(i64::from(self.state[i]), None, !restart, false);
                continue;
            };
            let st = self.product.step(self.state[i], u, &mut self.rngs[i]);
            self.state[i] = st.next;
            self.elapsed[i] = self.elapsed[i].saturating_add(1);
            // The standard product has states without allowed moves; a hard task has terminal
            // states.
            let terminated = !self.refresh_mask(i) || st.terminal;
            let truncated = !terminated && self.horizon > 0 && self.elapsed[i] >= self.horizon;
            self.ended[i] = terminated || truncated;
            c.push(i64::from(st.next), Some((u, &st)), terminated, truncated);
        }
        c.mask = self.mask.clone();
        c
    }
}

impl StepColumns {
    /// Append one episode's outcome; `moved` is `None` for a restart or no move.
    fn push(
        &mut self,
        next: i64,
        moved: Option<(u32, &crate::product::Step)>,
        terminated: bool,
        truncated: bool,
    ) {
        self.next.push(next);
        match moved {
            Some((u, st)) => {
                self.reward.push(st.reward);
                self.cost.push(f64::from(st.cost));
                self.discount.push(st.discount);
                self.earned.push(st.earned);
                self.round.push(st.round);
                self.taken.push(i64::from(u));
            }
            None => {
                self.reward.push(0.0);
                self.cost.push(0.0);
                self.discount.push(1.0);
                self.earned.push(false);
                self.round.push(false);
                self.taken.push(-1);
            }
        }
        self.terminated.push(terminated);
        self.truncated.push(truncated);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{paper_case1, PAPER_CASE1_TASK};
    use crate::product::{RewardConfig, DEFAULT_MAX_PAIRS};
    use crate::{translate, TranslateOptions};

    fn product(mode: ProductMode) -> Arc<Product> {
        let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
        let mdp = paper_case1().unwrap();
        Arc::new(
            Product::new(&mdp, &aut, mode, RewardConfig::default(), DEFAULT_MAX_PAIRS).unwrap(),
        )
    }

    #[test]
    fn a_batch_steps_like_single_episodes_seeded_alike() {
        let p = product(ProductMode::Relaxed);
        let mut batch = EnvBatch::new(p.clone(), 4, true, Some(7), true).unwrap();
        let mut singles: Vec<EnvBatch> = (0..4)
            .map(|i| {
                let mut b = EnvBatch::new(p.clone(), 1, true, Some(7), true).unwrap();
                b.reset(0, Some(i)).unwrap();
                b
            })
            .collect();
        for t in 0..40i64 {
            let actions: Vec<i64> = (0..4).map(|i| (t * 3 + i) % 5).collect();
            let c = batch.step(&actions, true).unwrap();
            for (i, s) in singles.iter_mut().enumerate() {
                let one = s.step(&actions[i..=i], true).unwrap();
                assert_eq!(one.next[0], c.next[i]);
                assert_eq!(one.reward[0], c.reward[i]);
                assert_eq!(one.truncated[0], c.truncated[i]);
            }
        }
    }

    #[test]
    fn horizon_truncates_and_autoreset_restarts() {
        let mut b = EnvBatch::new(product(ProductMode::Relaxed), 1, false, Some(2), true).unwrap();
        assert!(!b.step(&[0], true).unwrap().truncated[0]);
        assert!(b.step(&[0], true).unwrap().truncated[0]);
        let restart = b.step(&[0], true).unwrap();
        assert_eq!((restart.taken[0], restart.reward[0]), (-1, 0.0));
    }

    #[test]
    fn invalid_actions_wrap_or_fail_before_moving() {
        let p = product(ProductMode::Standard);
        let mut strict = EnvBatch::new(p.clone(), 2, false, None, false).unwrap();
        let before = strict.states().to_vec();
        let outside = strict.max_actions() as i64;
        let e = strict.step(&[0, outside], true).unwrap_err();
        assert!(e.starts_with("episode 1: action"), "{e}");
        assert_eq!(strict.states(), &before[..]);
        assert!(EnvBatch::new(p, 0, false, None, true).is_err());
    }
}
