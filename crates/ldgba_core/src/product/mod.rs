//! Relaxed and standard products of a labeled MDP with an LDGBA (docs/learning.md, §6).

mod acceptance;
mod allowed;
mod build;
mod config;
mod frontier;
mod hard;
mod serial;
mod stages;
mod step;

pub use acceptance::{ProductAcceptance, MAX_FRONTIER_SETS};
pub use allowed::FreeActions;
pub use build::{
    HardSpec, Product, ProductError, StateParts, Step, CONVERT_MAX_STATES, DEFAULT_MAX_PAIRS,
};
pub use config::{ProductMode, RewardConfig, RewardMode};
pub use frontier::advance as advance_frontier;
pub use hard::{
    monitor_from_automaton, monitor_from_ltl, safety_monitor, HardError, HARD_MAX_STATES,
};
pub use serial::{mode_name, parse_mode, parse_reward, reward_name};
pub use step::{ActionKind, Moved};
