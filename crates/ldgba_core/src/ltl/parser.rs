//! LTL parser (SPEC §2). PLACEHOLDER: being written in a helper branch.

use super::formula::{Arena, FId};

/// A syntax error with its byte offset in the input.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message} at {offset}: \"{input}\"")]
pub struct ParseError {
    /// What went wrong, e.g. "expected ')'".
    pub message: String,
    /// Byte offset of the problem in the input.
    pub offset: usize,
    /// The input (possibly shortened around the offset).
    pub input: String,
}

impl ParseError {
    /// Two lines: the input and a caret under the offending byte.
    pub fn excerpt(&self) -> String {
        format!("{}\n{}^", self.input, " ".repeat(self.offset))
    }
}

/// Parse an LTL formula into the arena.
pub fn parse(_arena: &mut Arena, text: &str) -> Result<FId, ParseError> {
    Err(ParseError { message: "parser not merged yet".into(), offset: 0, input: text.into() })
}
