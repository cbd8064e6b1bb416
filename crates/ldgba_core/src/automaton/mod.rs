//! Automata over 2^AP: model, lasso acceptance, structural checks, conversion to an LDGBA,
//! HOA and DOT formats.

mod accepts;
pub mod convert;
mod dot;
mod hoa_body;
mod hoa_eps;
mod hoa_label;
mod hoa_lex;
mod hoa_read;
mod hoa_write;
mod json;
mod model;
mod structure;

pub use accepts::accepts_lasso;
pub use convert::{for_product, is_product_ready, ConvertError};
pub use dot::{guard_to_string, to_dot};
pub use hoa_read::{from_hoa, from_hoa_guessing, from_hoa_index, hoa_count, HoaError};
pub use hoa_write::{to_hoa, EpsilonMode};
pub use json::{automaton_from_json, automaton_to_json};
pub use model::{AccCond, Automaton, Cube, Edge, Guard, State};
pub use structure::{deterministic_part, is_limit_deterministic, sccs};
