//! Exact analysis on the known model: optimal values of the training objective.

mod value_iteration;

pub use value_iteration::{policy_value, reachable, start_states, value_iteration, Optimum};
