//! Deterministic policies on the product and rollouts (paper Alg. 1).

use super::trainer::{argmax, lex_argmax};
use crate::product::{ActionKind, Product, ProductMode};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use std::sync::Arc;

/// A memoryless deterministic policy on the product: one action per product state.
#[derive(Clone, Debug)]
pub struct Policy {
    /// The product it acts on.
    pub product: Arc<Product>,
    /// Action index per product state.
    pub actions: Vec<u32>,
}

/// One rollout step: the state before the move, the choice, and what it brought.
#[derive(Clone, Debug, PartialEq)]
pub struct RolloutStep {
    /// MDP state.
    pub s: u32,
    /// Label index within the state's label distribution.
    pub label: u32,
    /// Automaton state.
    pub q: u32,
    /// Frontier.
    pub frontier: u64,
    /// Global MDP action index, or `u32::MAX` for an ε-jump.
    pub action: u32,
    /// Automaton edge index, or the ε-jump target for ε-jumps.
    pub edge: u32,
    /// Whether the move was an ε-jump.
    pub epsilon: bool,
    /// Reward.
    pub reward: f64,
    /// Violation cost.
    pub cost: u32,
    /// Whether the move earned.
    pub earned: bool,
    /// Whether the move completed a frontier round.
    pub round: bool,
    /// Whether the move ended the run in the hard task's sink (the rollout stops).
    pub terminal: bool,
}

impl Policy {
    /// The greedy policy of a Q-table; ties broken uniformly at random from `seed`.
    pub fn greedy(product: Arc<Product>, q: &[f64], seed: u64) -> Policy {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let standard = product.mode == ProductMode::Standard;
        let actions = (0..product.num_states())
            .map(|x| {
                let (off, len) = product.row(x);
                if len == 0 {
                    0
                } else {
                    argmax(&product, x, &q[off..off + len], standard, &mut rng)
                }
            })
            .collect();
        Policy { product, actions }
    }

    /// The lexicographic greedy policy of a satisfaction table and a second table: in each
    /// state the best second value among the actions within `tol` of the best satisfaction
    /// value (docs/objective.md); ties broken uniformly at random from `seed`.
    pub fn greedy_lexicographic(
        product: Arc<Product>,
        q_sat: &[f64],
        q: &[f64],
        tol: f64,
        seed: u64,
    ) -> Policy {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let standard = product.mode == ProductMode::Standard;
        let actions = (0..product.num_states())
            .map(|x| {
                let (off, len) = product.row(x);
                let (a, b) = (off, off + len);
                if len == 0 {
                    0
                } else {
                    lex_argmax(&product, x, &q_sat[a..b], &q[a..b], tol, standard, &mut rng).0
                }
            })
            .collect();
        Policy { product, actions }
    }

    /// Follow the policy for `steps` steps from the start state (label sampled).
    pub fn rollout(&self, steps: usize, seed: u64) -> Vec<RolloutStep> {
        let p = &*self.product;
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let mut x = p.sample_start(&mut rng, false);
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            let (_, len) = p.row(x);
            if len == 0 || (p.mode == ProductMode::Standard && p.is_sink(x)) {
                break;
            }
            let u = self.actions[x as usize];
            let parts = p.decode(x);
            let (action, edge, epsilon) = match p.action_kind(x, u) {
                ActionKind::Move { action, edge } => {
                    (p.global_action(parts.s, action), edge, false)
                }
                ActionKind::Epsilon { target } => (u32::MAX, target, true),
            };
            let st = p.step(x, u, &mut rng);
            out.push(RolloutStep {
                s: parts.s,
                label: parts.label,
                q: parts.q,
                frontier: parts.frontier,
                action,
                edge,
                epsilon,
                reward: st.reward,
                cost: st.cost,
                earned: st.earned,
                round: st.round,
                terminal: st.terminal,
            });
            if st.terminal {
                break;
            }
            x = st.next;
        }
        out
    }
}
