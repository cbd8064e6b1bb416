//! Tabular Q-learning on the product, its schedules, greedy policies and rollouts.

mod many;
mod policy;
mod schedule;
mod trainer;

pub use many::run_parallel;
pub use policy::{Policy, RolloutStep};
pub use schedule::{Exploration, LearningRate};
pub use trainer::{EpisodeStats, TrainConfig, Trainer};
