//! Independent runs in parallel: each run owns its random stream, so results do not depend on
//! the number of threads.

use super::trainer::Trainer;
use rayon::prelude::*;

/// Advance every run by up to `episodes` episodes, on `threads` threads (`None`: all cores).
pub fn run_parallel(
    trainers: &mut [Trainer],
    episodes: u64,
    threads: Option<usize>,
) -> Result<(), String> {
    let work = |ts: &mut [Trainer]| {
        ts.par_iter_mut().for_each(|t| {
            t.run(episodes);
        })
    };
    match threads {
        None => work(trainers),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| format!("cannot start {n} threads: {e}"))?
            .install(|| work(trainers)),
    }
    Ok(())
}
