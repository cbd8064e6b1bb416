//! Feasibility of a task: max Pr(φ) over all schedulers of the MDP, through the LDGBA
//! product (docs/analysis.md), and an optimal scheduler.
//!
//! A limit-deterministic automaton is good for MDPs (the scheduler resolves the ε-jumps
//! knowing only the past and still loses nothing), so the maximal probability of φ equals
//! the maximal probability that a run of MDP × LDGBA sees every acceptance set infinitely
//! often, which is the maximal probability of reaching an accepting maximal end component.
//! For an automaton that is not limit-deterministic (e.g. imported from HOA) the figure is
//! only a lower bound: every accepting product run is an accepting run on its word.

use super::error::AnalysisError;
use super::explicit::{LdgbaProduct, DEFAULT_MAX_STATES};
use super::mec::{accepting_mecs, mec_decomposition, steer_toward_sets, Mec};
use super::reach::{max_reachability, DEFAULT_EPSILON};
use crate::automaton::Automaton;
use crate::learn::Policy;
use crate::mdp::Mdp;
use crate::product::{Product, ProductMode};
use std::sync::Arc;

/// Parameters of the feasibility analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeasibilityOptions {
    /// Precision: the bounds are at most 2ε apart at every state.
    pub epsilon: f64,
    /// Cap on the number of product states.
    pub max_states: usize,
    /// Cap on value-iteration sweeps.
    pub max_sweeps: usize,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        FeasibilityOptions {
            epsilon: DEFAULT_EPSILON,
            max_states: DEFAULT_MAX_STATES,
            max_sweeps: 10_000_000,
        }
    }
}

/// The outcome of the feasibility analysis.
#[derive(Clone, Debug)]
pub struct Feasibility {
    /// max Pr(φ) from the MDP's start state (midpoint of the bounds).
    pub max_p_phi: f64,
    /// Lower bound of max Pr(φ).
    pub lower: f64,
    /// Upper bound of max Pr(φ).
    pub upper: f64,
    /// Whether some scheduler satisfies φ with positive probability (decided on the graph,
    /// so exact).
    pub feasible: bool,
    /// Whether the bounds met the precision within the sweep cap.
    pub converged: bool,
    /// Number of accepting maximal end components.
    pub accepting_mecs: usize,
    /// Number of reachable states of the LDGBA product.
    pub product_states: usize,
    /// The optimal scheduler.
    pub scheduler: Scheduler,
}

/// An optimal scheduler on the LDGBA product, with one piece of memory: the acceptance set
/// it is currently heading for.
///
/// Outside the accepting MECs it plays the memoryless maximal-reachability choice. Inside an
/// accepting MEC no memoryless deterministic choice need see every set, so it steers, with
/// the MEC's own choices, towards an edge of the set it pursues, then the next. The engine's
/// frontier is exactly such a memory (the lowest set still missing in the round), which is
/// how [`Scheduler::to_policy`] turns it into a memoryless [`Policy`] of the relaxed or
/// standard product.
#[derive(Clone, Debug)]
pub struct Scheduler {
    /// The product the scheduler acts on.
    pub product: LdgbaProduct,
    /// Maximal-reachability choice per state (model choice index, `u32::MAX` if none).
    pub reach: Vec<u32>,
    /// Index of the accepting MEC of each state, `u32::MAX` outside them.
    pub mec_of: Vec<u32>,
    /// Per acceptance set (one entry if there is none), the choice per accepting-MEC state
    /// that heads for an edge of that set without leaving the MEC.
    pub toward: Vec<Vec<u32>>,
}

impl Scheduler {
    /// Model choice in state `x` when the sets in `frontier` are still to be seen.
    pub fn choice(&self, x: u32, frontier: u64) -> Option<u32> {
        let c = if self.mec_of[x as usize] != u32::MAX {
            let pending = frontier & self.product.model.all_sets;
            let set = if pending == 0 {
                0
            } else {
                pending.trailing_zeros() as usize
            };
            self.toward[set][x as usize]
        } else {
            self.reach[x as usize]
        };
        (c != u32::MAX).then_some(c)
    }

    /// Product action index (column of the Q-row) in state `x` under `frontier`.
    pub fn action(&self, x: u32, frontier: u64) -> Option<u32> {
        self.choice(x, frontier)
            .map(|c| self.product.model.action[c as usize])
    }

    /// The scheduler as a policy of an engine product of the same MDP and automaton, in
    /// relaxed or standard mode (the plain-LDGBA mode has no frontier to remember the set
    /// being pursued, so it is refused when there are two sets or more).
    pub fn to_policy(&self, product: Arc<Product>) -> Result<Policy, AnalysisError> {
        let base = &self.product.base;
        let monitor = |p: &Product| p.hard.as_ref().map(|h| h.0.clone());
        if !(Arc::ptr_eq(&product.mdp, &base.mdp) || product.mdp == base.mdp)
            || product.automaton != base.automaton
            || monitor(&product) != monitor(base)
        {
            return Err(AnalysisError::Mismatch(
                "the product is not built from the scheduler's MDP, automaton and hard task".into(),
            ));
        }
        if product.mode == ProductMode::PlainLdgba && product.automaton.num_sets >= 2 {
            return Err(AnalysisError::Mismatch(
                "a plain-LDGBA product has no frontier to remember which set to visit next".into(),
            ));
        }
        let model = &self.product.model;
        let actions = (0..product.num_states())
            .map(|x| {
                model
                    .state_of(product.block_of(x))
                    .and_then(|i| self.action(i, product.decode(x).frontier))
                    .unwrap_or(0)
            })
            .collect();
        Ok(Policy { product, actions })
    }
}

/// max Pr(φ) of an MDP and a generalized Büchi automaton for φ, with default options.
pub fn feasibility(mdp: &Mdp, aut: &Automaton) -> Result<Feasibility, AnalysisError> {
    feasibility_with(mdp, aut, &FeasibilityOptions::default())
}

/// max Pr(φ) with explicit options.
pub fn feasibility_with(
    mdp: &Mdp,
    aut: &Automaton,
    opts: &FeasibilityOptions,
) -> Result<Feasibility, AnalysisError> {
    feasibility_hard(mdp, aut, None, opts)
}

/// max Pr(φ ∧ hard task) with explicit options; `monitor` is the hard task's monitor
/// (see [`safety_monitor`](crate::product::safety_monitor)).
pub fn feasibility_hard(
    mdp: &Mdp,
    aut: &Automaton,
    monitor: Option<&Automaton>,
    opts: &FeasibilityOptions,
) -> Result<Feasibility, AnalysisError> {
    feasibility_shared(Arc::new(mdp.clone()), aut, monitor, opts)
}

/// [`feasibility_hard`] of a shared MDP: a normalized one (every model a reader returns) is
/// not copied (on a 1.9·10⁶-state model the copy and normalization took 1.3 s).
pub fn feasibility_shared(
    mdp: Arc<Mdp>,
    aut: &Automaton,
    monitor: Option<&Automaton>,
    opts: &FeasibilityOptions,
) -> Result<Feasibility, AnalysisError> {
    feasibility_on(
        LdgbaProduct::with_hard_shared(mdp, aut, monitor, opts.max_states)?,
        opts,
    )
}

/// max Pr(φ ∧ hard task) of an engine product's MDP, automaton and hard task: the figures
/// of [`feasibility_hard`] of them, without copying the MDP again.
pub fn feasibility_of(
    p: &Product,
    opts: &FeasibilityOptions,
) -> Result<Feasibility, AnalysisError> {
    feasibility_on(LdgbaProduct::of_product(p, opts.max_states)?, opts)
}

/// max Pr on an enumerated LDGBA product.
fn feasibility_on(
    product: LdgbaProduct,
    opts: &FeasibilityOptions,
) -> Result<Feasibility, AnalysisError> {
    let m = &product.model;
    let n = m.num_states();
    let amecs = accepting_mecs(m, mec_decomposition(m, None));
    let mut target = vec![false; n];
    let mut mec_of = vec![u32::MAX; n];
    for (k, e) in amecs.iter().enumerate() {
        for &x in &e.states {
            target[x as usize] = true;
            mec_of[x as usize] = k as u32;
        }
    }
    let r = max_reachability(m, &target, opts.epsilon, opts.max_sweeps);
    let weigh = |v: &[f64]| -> f64 { m.initial.iter().map(|&(x, p)| p * v[x as usize]).sum() };
    let (lower, upper) = (weigh(&r.lower), weigh(&r.upper));
    let feasible = m.initial.iter().any(|&(x, _)| !r.prob0[x as usize]);
    let toward = mec_strategies(&product, &amecs);
    let accepting = amecs.len();
    Ok(Feasibility {
        max_p_phi: 0.5 * (lower + upper),
        lower,
        upper,
        feasible,
        converged: r.converged,
        accepting_mecs: accepting,
        product_states: n,
        scheduler: Scheduler {
            reach: r.strategy,
            mec_of,
            toward,
            product,
        },
    })
}

/// Per acceptance set, a choice per accepting-MEC state that reaches, with probability 1 and
/// without leaving the MEC, a kept choice carrying that set ([`steer_toward_sets`]).
fn mec_strategies(product: &LdgbaProduct, amecs: &[Mec]) -> Vec<Vec<u32>> {
    let k = product.base.automaton.num_sets.max(1) as usize;
    steer_toward_sets(&product.model, amecs, k)
}
