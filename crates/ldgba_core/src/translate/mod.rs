//! LTL → LDGBA translation (SPEC §3). PLACEHOLDER: being written.

use crate::automaton::Automaton;
use crate::ltl::{Arena, FId, ParseError};

/// Which construction to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Construction {
    /// Try the constructions and keep the smallest result.
    #[default]
    Auto,
    /// Esparza–Křetínský–Sickert (J.ACM 2020), "master theorem".
    Symmetric,
    /// Sickert–Esparza–Jaax–Křetínský (CAV 2016).
    Asymmetric,
}

/// Options of the translator.
#[derive(Clone, Debug)]
pub struct TranslateOptions {
    /// Construction to use.
    pub construction: Construction,
    /// Upper bound on explored states; exceeding it is an error.
    pub max_states: usize,
    /// Apply language-preserving formula and automaton simplifications.
    pub simplify: bool,
}

impl Default for TranslateOptions {
    fn default() -> Self {
        TranslateOptions { construction: Construction::Auto, max_states: 100_000, simplify: true }
    }
}

/// Why a translation failed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TranslateError {
    /// The formula text does not parse.
    #[error(transparent)]
    Parse(#[from] ParseError),
    /// The construction needed more states than allowed.
    #[error("state limit of {limit} exceeded while translating the formula")]
    StateLimit {
        /// The configured cap.
        limit: usize,
    },
    /// More atomic propositions than a letter bitmask holds.
    #[error("formula has {count} atomic propositions; at most 64 are supported")]
    TooManyAps {
        /// Number of APs in the formula.
        count: usize,
    },
    /// More acceptance sets than a mark bitmask holds.
    #[error("translation needs {count} acceptance sets; at most 64 are supported")]
    TooManySets {
        /// Number of sets needed.
        count: usize,
    },
}

/// Parse and translate an LTL formula.
pub fn translate(text: &str, opts: &TranslateOptions) -> Result<Automaton, TranslateError> {
    let mut arena = Arena::new();
    let f = crate::ltl::parse(&mut arena, text)?;
    translate_formula(&mut arena, f, opts)
}

/// Translate a formula already in an arena.
pub fn translate_formula(
    arena: &mut Arena,
    _f: FId,
    _opts: &TranslateOptions,
) -> Result<Automaton, TranslateError> {
    let aps: Vec<String> = arena.ap_names().to_vec();
    Ok(Automaton::new(aps, 1))
}
