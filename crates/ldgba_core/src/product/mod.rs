//! Relaxed and standard products of a labeled MDP with an LDGBA (SPEC §4, §6).

mod config;
mod frontier;
mod hard;
#[allow(clippy::module_inception)]
mod product;
mod step;

pub use config::{ProductMode, RewardConfig, RewardMode};
pub use frontier::advance as advance_frontier;
pub use hard::{safety_monitor, HardError};
pub use product::{HardSpec, Product, ProductError, StateParts, Step, DEFAULT_MAX_PAIRS};
pub use step::{ActionKind, Moved};
