//! Why an exact analysis cannot be carried out.

use crate::product::ProductError;

/// Errors of the exact analyses.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AnalysisError {
    /// The reachable part is larger than the configured cap.
    #[error("the reachable product has more than {limit} states; raise the state cap or use a smaller model")]
    TooManyStates {
        /// The cap that was hit.
        limit: usize,
    },
    /// The product could not be built.
    #[error(transparent)]
    Product(#[from] ProductError),
    /// The MDP is invalid.
    #[error("invalid MDP: {0}")]
    Mdp(String),
    /// A policy, scheduler or Q-table does not fit the product it is used with.
    #[error("mismatch: {0}")]
    Mismatch(String),
    /// An iteration hit its sweep cap before meeting its precision (never a silent value).
    #[error("not converged: {0}; raise the sweep cap or the tolerance")]
    NotConverged(String),
}
