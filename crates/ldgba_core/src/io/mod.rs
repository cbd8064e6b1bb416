//! File output shared by policies, checkpoints and reports.

mod atomic;

pub use atomic::atomic_write;
