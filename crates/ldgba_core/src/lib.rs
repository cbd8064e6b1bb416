//! ldgba_core: LTL → limit-deterministic generalized Büchi automata, and (later) learning
//! policies under soft LTL constraints on probabilistic labeled MDPs. Pure Rust, no Python.

pub mod analysis;
pub mod automaton;
pub mod baselines;
pub mod config;
pub mod io;
pub mod learn;
pub mod ltl;
pub mod mdp;
pub mod panic_guard;
pub mod product;
pub mod translate;

pub use automaton::{AccCond, Automaton, Cube, Edge, Guard, State};
pub use ltl::{Arena, FId, Node, ParseError};
pub use translate::{translate, translate_formula, Construction, TranslateError, TranslateOptions};
