//! Probabilistic labeled MDPs: model, validation, the file formats (JSON, DRN, PRISM explicit
//! files, PRISM-language export) and the grid-world and region-graph builders.
//!
//! Everything here reads user input (model files, maps, scenario parameters), so nothing may
//! panic on it: the lints below are denied for the whole module, tests excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

mod benchmarks;
mod error;
mod grid_map;
mod grid_world;
pub mod io;
mod model;
mod office;
mod validate;

pub use benchmarks::{lcrl_bench_grid, paper_case1, LCRL_BENCH_TASK, PAPER_CASE1_TASK};
pub use error::{MdpError, MAX_APS, MAX_STATES, MAX_UNCERTAIN_APS, SUM_TOLERANCE};
pub use grid_map::GridMap;
pub use grid_world::{csrl_grid, slippery_lcrl, unicycle};
pub use io::{read_arrays, read_drn, read_explicit, Export, ReadOptions, SparseModel, Variable};
pub use model::{Choice, ChoiceRef, Choices, Mdp, Transition};
pub use office::{office_case, region_graph};
