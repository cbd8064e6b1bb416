//! File output shared by policies, checkpoints and reports.

mod atomic;
mod policy_actions;

pub use atomic::atomic_write;
pub use policy_actions::policy_from_actions;
