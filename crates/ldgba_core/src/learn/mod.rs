//! Tabular Q-learning on the product, its schedules, greedy policies and rollouts.

mod many;
mod policy;
mod policy_io;
mod schedule;
mod trainer;

pub use many::run_parallel;
pub use policy::{Policy, RolloutStep};
pub use policy_io::{
    check_header, mode_name, parse_mode, parse_reward, product_from_json, product_json,
    reward_name, PolicyFileError, POLICY_FORMAT, POLICY_VERSION,
};
pub use schedule::{Exploration, LearningRate};
pub use trainer::{EpisodeStats, TrainConfig, Trainer};
