//! Exact analysis on the known model (docs/analysis.md): explicit products, maximal end components,
//! maximal reachability, feasibility (max Pr φ), exact policy evaluation, optimal values of
//! the training objective, the least-violation optimum, Storm/PRISM export and Theorem 1 parameter guidance.

mod chain;
mod error;
mod evaluate;
mod explicit;
mod export;
mod feasibility;
mod guidance;
mod least_violation;
mod least_violation_policy;
mod lexicographic;
mod mean_payoff;
mod mec;
mod optimum;
mod prob01;
mod reach;
mod rows;
mod value_iteration;

pub use error::AnalysisError;
pub use evaluate::{evaluate, evaluate_with, Bscc, EvalOptions, Evaluation};
pub use explicit::{
    explicit_product, product_start, ExplicitModel, LdgbaProduct, ModelKind, DEFAULT_MAX_STATES,
    UNREACHED,
};
pub use export::{mdp_to_drn, mdp_to_prism, product_to_drn, product_to_prism, Export};
pub use feasibility::{
    feasibility, feasibility_hard, feasibility_of, feasibility_shared, feasibility_with,
    Feasibility, FeasibilityOptions, Scheduler,
};
pub use guidance::{guidance, Binding, Bounds, Guidance, Witness};
pub use least_violation::{least_violation, LeastViolation, LeastViolationOptions};
pub use lexicographic::{lexicographic_optimum, SatOptimum, SatValue, SAT_ACTION_TOLERANCE};
pub use mec::{accepting_mecs, mec_decomposition, Mec};
pub use optimum::{compare_policy, compare_q, optimal_policy, Comparison, OptimumOptions};
pub use reach::{can_reach, max_reachability, prob1_states, Reachability, DEFAULT_EPSILON};
pub use value_iteration::{policy_value, start_states, value_iteration, Optimum};

/// Runs `f` on a thread of rayon's global pool while the caller waits, so that analyses
/// started from several threads at once share the pool's threads instead of adding to them.
///
/// rayon's threads take the halves of a split analysis (another thread's queued work) before
/// a job that was started later from outside the pool, so a call queued behind a split
/// analysis runs when one of its threads frees (docs/performance.md, "The exact phase on the
/// pool").
pub fn on_pool<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::scope(|_| f())
}

#[cfg(test)]
mod tests {
    #[test]
    fn on_pool_runs_on_a_pool_thread_and_returns_the_result() {
        assert_eq!(rayon::current_thread_index(), None);
        let (inside, v) = super::on_pool(|| (rayon::current_thread_index().is_some(), 7));
        assert!(inside);
        assert_eq!(v, 7);
    }

    #[test]
    fn a_panic_on_the_pool_reaches_the_callers_guard_with_its_message() {
        let e = crate::panic_guard::catch("evaluate", || {
            super::on_pool(|| -> u8 { panic!("bad chain {}", 3) })
        })
        .unwrap_err();
        assert!(
            e.starts_with("internal error in evaluate: bad chain 3 ("),
            "{e}"
        );
    }
}
