//! The standard product's allowed actions: a table per `(sl, q)` block, so that the learner's
//! step reads them with two loads (docs/performance.md, "The allowed actions as a table").

use super::build::Product;

impl Product {
    /// Fill the standard product's table of allowed actions per block.
    pub(crate) fn tabulate_allowed(&mut self) {
        let blocks = self.block_len.len() as u32;
        let mut start = Vec::with_capacity(blocks as usize + 1);
        let mut allowed = Vec::new();
        start.push(0u32);
        for b in 0..blocks {
            let (sl, q) = (b / self.n_q, b % self.n_q);
            allowed.extend(
                (0..self.free_count_by_shape(sl, q)).map(|r| self.free_action_by_shape(sl, q, r)),
            );
            let Ok(end) = u32::try_from(allowed.len()) else {
                return; // too many to index with u32: the arithmetic path stays
            };
            start.push(end);
        }
        self.allowed_start = start;
        self.allowed = allowed;
    }
}

/// The zero-cost actions of a product state ([`Product::free_actions`]).
pub enum FreeActions<'a> {
    /// From the standard product's table.
    Table(std::slice::Iter<'a, u32>),
    /// From the automaton's zero-cost moves.
    Shape {
        /// The product.
        p: &'a Product,
        /// The state-label pair.
        sl: u32,
        /// The automaton state.
        q: u32,
        /// The ranks still to yield.
        r: std::ops::Range<u32>,
    },
}

impl Iterator for FreeActions<'_> {
    type Item = u32;

    #[inline]
    fn next(&mut self) -> Option<u32> {
        match self {
            FreeActions::Table(it) => it.next().copied(),
            FreeActions::Shape { p, sl, q, r } => {
                r.next().map(|r| p.free_action_by_shape(*sl, *q, r))
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use crate::mdp::{paper_case1, PAPER_CASE1_TASK};
    use crate::product::{monitor_from_ltl, HardSpec, Product, ProductMode, RewardConfig};
    use crate::{translate, TranslateOptions};

    /// The table gives what the automaton's zero-cost moves give, block by block, with and
    /// without a hard task (whose rejected labels make every action allowed).
    #[test]
    fn the_table_lists_the_zero_cost_moves() {
        let mdp = paper_case1().unwrap();
        let aut = translate(PAPER_CASE1_TASK, &TranslateOptions::default()).unwrap();
        let monitor = monitor_from_ltl("G !b3", &mdp, 100).unwrap();
        let hard = HardSpec {
            monitor,
            penalty: None,
        };
        for hard in [None, Some(&hard)] {
            let p = Product::with_hard(
                &mdp,
                &aut,
                hard,
                ProductMode::Standard,
                RewardConfig::default(),
                crate::product::DEFAULT_MAX_PAIRS,
            )
            .unwrap();
            assert_eq!(p.allowed_start.len(), p.block_len.len() + 1);
            let mut dead = 0;
            for b in 0..p.block_len.len() as u32 {
                let (sl, q) = (b / p.n_q, b % p.n_q);
                dead += usize::from(p.is_dead_sl(sl));
                let n = p.free_count_by_shape(sl, q);
                assert_eq!(p.free_count(sl, q), n);
                for r in 0..n {
                    assert_eq!(p.free_action(sl, q, r), p.free_action_by_shape(sl, q, r));
                }
                for t in 0..p.n_t {
                    let by_shape: Vec<u32> =
                        (0..n).map(|r| p.free_action_by_shape(sl, q, r)).collect();
                    assert_eq!(p.free_actions(b * p.n_t + t).collect::<Vec<_>>(), by_shape);
                }
            }
            assert_eq!(dead > 0, hard.is_some());
        }
        let relaxed = Product::new(
            &mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            crate::product::DEFAULT_MAX_PAIRS,
        )
        .unwrap();
        assert!(relaxed.allowed_start.is_empty());
    }
}
