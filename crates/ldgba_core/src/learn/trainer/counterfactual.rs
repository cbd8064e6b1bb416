//! Counterfactual updates: one real MDP transition teaches every automaton state, frontier
//! and edge that could have taken the same MDP action from the same (state, label).
//!
//! The product's MDP part does not depend on the automaton part, so the sampled successor
//! `(s', l')` is a sample for all of them; only the automaton move (deterministic given the
//! edge) and the reward differ. ε-jumps are left to the real steps.

use super::{Trainer, Update};
use crate::product::Product;
use rand::Rng;

/// Which other (automaton state, frontier, edge) triples a real move updates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scope {
    /// None: one update per step.
    Off,
    /// Every automaton state and edge at the run's frontier.
    Frontier,
    /// Every automaton state, frontier and edge.
    All,
}

impl Scope {
    /// The widest scope whose updates per step stay within `cap` on product `p`: the
    /// frontiers multiply the count (2^sets − 1 of them), and case 4a's 63 frontiers × 64
    /// edges made a step 350× dearer than a plain one.
    pub fn for_product(p: &Product, on: bool, cap: u64) -> Scope {
        let edges: u64 = (0..p.num_automaton_states())
            .map(|q| u64::from(p.n_moves(q)))
            .sum();
        if !on {
            Scope::Off
        } else if edges * u64::from(p.n_t) <= cap {
            Scope::All
        } else if edges <= cap {
            Scope::Frontier
        } else {
            Scope::Off
        }
    }
}

impl Trainer {
    /// Update every (q', T', edge) other than the real one with MDP action `u / nm(q)` from
    /// `sl` to the sampled `sl2`; returns the number of updates.
    pub(super) fn counterfactual<const LEX: bool, R: Rng>(
        &mut self,
        p: &Product,
        (sl, q, fr): (u32, u32, u64),
        u: u32,
        sl2: u32,
        standard: bool,
        rng: &mut R,
    ) -> u64 {
        let nm = p.n_moves(q);
        let na = p.num_actions_sl(sl);
        if u >= na * nm {
            return 0;
        }
        let action = u / nm;
        let mut count = 0;
        let all = self.scope == Scope::All;
        let frontiers = if all { p.n_t } else { 1 };
        for q2 in 0..p.num_automaton_states() {
            let nm2 = p.n_moves(q2);
            for t in 0..frontiers {
                let fr2 = if all { p.frontier_of(t) } else { fr };
                let (x, off, len) = p.locate(sl, q2, fr2);
                for m in 0..nm2 {
                    let u2 = action * nm2 + m;
                    if q2 == q && fr2 == fr && u2 == u {
                        continue;
                    }
                    let mv = p.edge_effect(sl, q2, fr2, m);
                    if standard && mv.cost > 0 {
                        continue;
                    }
                    let (x2, off2, len2) = p.locate(sl2, mv.q, mv.frontier);
                    let target = mv.reward + mv.discount * self.vmax[x2 as usize];
                    let sat_target = if LEX {
                        self.sat_target(p, &mv, (x2, off2, len2))
                    } else {
                        0.0
                    };
                    let up = Update {
                        x,
                        off,
                        len,
                        u: u2,
                        target,
                        sat_target,
                    };
                    self.update::<LEX, _>(p, up, standard, rng);
                    count += 1;
                }
            }
        }
        count
    }
}
