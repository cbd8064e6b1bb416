//! Baseline automata for the paper's comparisons (docs/learning.md): the LDBA of an LDGBA
//! (degeneralized) and a deterministic Rabin automaton (DRA) for the same language.

mod degeneralize;
mod rabin;

pub use degeneralize::degeneralize;
pub use rabin::{ldba_to_dra, MAX_APS};

use crate::automaton::Automaton;

/// Default cap on DRA states.
pub const DEFAULT_MAX_DRA_STATES: usize = 100_000;

/// Why a baseline automaton cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BaselineError {
    /// The input is not a limit-deterministic generalized Büchi automaton.
    #[error("the automaton is not limit-deterministic with generalized Büchi acceptance")]
    NotLimitDeterministic,
    /// The DRA construction needs a single Büchi set.
    #[error("the DRA construction needs a Büchi automaton (1 acceptance set), got {0} sets")]
    NotBuchi(u32),
    /// Letters are enumerated: too many APs.
    #[error(
        "the DRA construction enumerates letters and supports at most {limit} APs, got {count}"
    )]
    TooManyAps {
        /// APs of the automaton.
        count: usize,
        /// The supported maximum.
        limit: usize,
    },
    /// The DRA needs more states than allowed.
    #[error("state limit of {limit} exceeded while building the DRA")]
    StateLimit {
        /// The configured cap.
        limit: usize,
    },
    /// More Rabin pairs than a mark bitmask holds.
    #[error("the DRA needs {0} Rabin pairs; at most 32 are supported")]
    TooManyPairs(u32),
}

/// The LDBA baseline: an LDGBA degeneralized to one Büchi set.
pub fn ldba(aut: &Automaton) -> Result<Automaton, BaselineError> {
    degeneralize(aut)
}

/// The DRA baseline of an LDGBA: degeneralize, then the LDBA → DPA → DRA construction.
pub fn dra(aut: &Automaton, max_states: usize) -> Result<Automaton, BaselineError> {
    ldba_to_dra(&degeneralize(aut)?, max_states)
}
