//! LTL formulas: hash-consed representation, parser, printer, normal forms, simplification.

mod formula;
mod lexer;
mod nnf;
mod parser;
mod print;
mod simplify;

pub use formula::{Arena, FId, Node};
pub use nnf::{is_nnf, nnf};
pub use parser::{parse, ParseError};
pub use print::to_string;
pub use simplify::simplify;
