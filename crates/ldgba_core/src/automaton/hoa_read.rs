//! HOA v1 reader. PLACEHOLDER: being written in a helper branch.

use super::model::Automaton;

/// A malformed or unsupported HOA input, with its position.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message} at line {line}, column {column}")]
pub struct HoaError {
    /// What went wrong.
    pub message: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

/// Read one automaton in HOA v1 format.
pub fn from_hoa(_text: &str) -> Result<Automaton, HoaError> {
    Err(HoaError {
        message: "HOA reader not merged yet".into(),
        line: 1,
        column: 1,
    })
}
