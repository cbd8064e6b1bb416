//! Tabular Q-learning on the product, its schedules, greedy policies and rollouts.

mod policy;
mod schedule;
mod trainer;

pub use policy::{Policy, RolloutStep};
pub use schedule::{Exploration, LearningRate};
pub use trainer::{EpisodeStats, TrainConfig, Trainer};
