//! HOA v1 writer. PLACEHOLDER: being written in a helper branch.

use super::model::Automaton;

/// How ε-jumps are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpsilonMode {
    /// Standard HOA: each jump is replaced by copies of its target's edges.
    Fold,
    /// Jumps become edges labelled by the reserved AP `epsilon`.
    Keep,
}

/// Write the automaton in HOA v1 format.
pub fn to_hoa(_aut: &Automaton, _eps: EpsilonMode) -> String {
    String::new()
}
