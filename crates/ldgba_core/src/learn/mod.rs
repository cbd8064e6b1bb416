//! Tabular Q-learning on the product, its schedules, greedy policies and rollouts.

mod env_batch;
mod many;
mod memory;
mod policy;
mod policy_io;
mod schedule;
mod trainer;

/// Mode names moved to `product`; kept here for one release.
pub use crate::product::{mode_name, parse_mode, parse_reward, reward_name};
pub use env_batch::{EnvBatch, StepColumns};
pub use many::run_parallel;
pub use memory::{
    check_bytes, check_training_memory, memory_limit, training_bytes, LimitSource, MemoryError,
    DEFAULT_MEMORY_CAP, MEMORY_ENV,
};
pub use policy::{Policy, RolloutStep};
pub use policy_io::{check_header, PolicyFileError, POLICY_FORMAT, POLICY_VERSION};
pub use schedule::{Exploration, LearningRate, EXPLORATION_KINDS, LEARNING_RATE_KINDS};
pub use trainer::{
    CheckpointError, EpisodeStats, TrainConfig, Trainer, CHECKPOINT_FORMAT, CHECKPOINT_VERSION,
};
