//! Tabular Q-learning on the product, its schedules, greedy policies and rollouts.

mod many;
mod memory;
mod policy;
mod policy_io;
mod schedule;
mod trainer;

pub use many::run_parallel;
pub use memory::{
    check_bytes, check_training_memory, memory_limit, training_bytes, LimitSource, MemoryError,
    DEFAULT_MEMORY_CAP, MEMORY_ENV,
};
pub use policy::{Policy, RolloutStep};
pub use policy_io::{
    check_header, mode_name, parse_mode, parse_reward, product_from_json, product_json,
    reward_name, PolicyFileError, POLICY_FORMAT, POLICY_VERSION,
};
pub use schedule::{Exploration, LearningRate};
pub use trainer::{
    CheckpointError, EpisodeStats, TrainConfig, Trainer, CHECKPOINT_FORMAT, CHECKPOINT_VERSION,
};
