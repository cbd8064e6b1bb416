//! Probabilistic labeled MDPs: model, validation, JSON, grid-world and region-graph builders.

mod model;

pub use model::{Choice, Mdp, Transition};
