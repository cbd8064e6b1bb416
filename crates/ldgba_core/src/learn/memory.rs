//! Memory estimates checked before Q-tables and product arrays are allocated: a run that
//! cannot fit fails at once with a clear error instead of being killed by the OS (or
//! aborting on a failed allocation) minutes later.
//!
//! The limit is, in order: the environment variable [`MEMORY_ENV`] (bytes, or with a `K`,
//! `M`, `G` or `T` suffix, powers of 1024), the `MemAvailable` line of `/proc/meminfo`
//! (Linux), or [`DEFAULT_MEMORY_CAP`] elsewhere.

use crate::product::Product;

/// Bytes a trainer keeps per state-action pair: the f64 Q-value and the u32 visit count.
pub const BYTES_PER_PAIR: u64 = 8 + 4;
/// Bytes a trainer keeps per product state: the cached maximum (f64) and its argument (u32).
pub const BYTES_PER_STATE: u64 = 8 + 4;
/// The limit where neither the environment nor `/proc/meminfo` gives one.
pub const DEFAULT_MEMORY_CAP: u64 = 8 << 30;
/// Environment variable that overrides the memory limit.
pub const MEMORY_ENV: &str = "LDGBA_RL_MAX_MEMORY";

/// Where a memory limit comes from, for the error message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitSource {
    /// The [`MEMORY_ENV`] environment variable.
    Env,
    /// `MemAvailable` of `/proc/meminfo`.
    Available,
    /// [`DEFAULT_MEMORY_CAP`].
    Default,
}

impl std::fmt::Display for LimitSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LimitSource::Env => "limit set by LDGBA_RL_MAX_MEMORY",
            LimitSource::Available => "memory available on this machine",
            LimitSource::Default => "default memory cap (set LDGBA_RL_MAX_MEMORY to change it)",
        })
    }
}

/// An allocation that would not fit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what} needs about {} of memory, more than the {} {origin}", human(*needed), human(*limit))]
pub struct MemoryError {
    /// What would be allocated.
    pub what: String,
    /// Estimated bytes.
    pub needed: u64,
    /// The limit in bytes.
    pub limit: u64,
    /// Where the limit comes from.
    pub origin: LimitSource,
}

/// Bytes as a short human-readable quantity (binary units).
pub fn human(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = bytes as f64;
    let mut unit = UNITS[0];
    for u in &UNITS[1..] {
        if v < 1024.0 {
            break;
        }
        v /= 1024.0;
        unit = u;
    }
    if unit == "B" {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {unit}")
    }
}

/// A size like `512M` or `2G` (powers of 1024), or plain bytes.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let (digits, shift) = match t.char_indices().last()? {
        (i, 'k' | 'K') => (&t[..i], 10),
        (i, 'm' | 'M') => (&t[..i], 20),
        (i, 'g' | 'G') => (&t[..i], 30),
        (i, 't' | 'T') => (&t[..i], 40),
        _ => (t, 0),
    };
    digits.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

/// `MemAvailable` of a `/proc/meminfo` text, in bytes.
fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The current memory limit and where it comes from (read on each call, so that a
/// long-lived process sees the memory available now).
pub fn memory_limit() -> (u64, LimitSource) {
    if let Some(v) = std::env::var(MEMORY_ENV).ok().and_then(|v| parse_size(&v)) {
        return (v, LimitSource::Env);
    }
    match std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| mem_available(&t))
    {
        Some(v) => (v, LimitSource::Available),
        None => (DEFAULT_MEMORY_CAP, LimitSource::Default),
    }
}

/// Refuse an allocation of `needed` bytes that exceeds the current limit.
pub fn check_bytes(what: impl FnOnce() -> String, needed: u64) -> Result<(), MemoryError> {
    let (limit, source) = memory_limit();
    if needed > limit {
        return Err(MemoryError {
            what: what(),
            needed,
            limit,
            origin: source,
        });
    }
    Ok(())
}

/// Bytes that `runs` trainers on `product` allocate for their tables.
pub fn training_bytes(product: &Product, runs: u64) -> u64 {
    let per_run = (product.num_pairs() as u64)
        .saturating_mul(BYTES_PER_PAIR)
        .saturating_add(u64::from(product.num_states()).saturating_mul(BYTES_PER_STATE));
    per_run.saturating_mul(runs)
}

/// Refuse to start `runs` trainers on `product` whose tables cannot fit in memory.
pub fn check_training_memory(product: &Product, runs: usize) -> Result<(), MemoryError> {
    let runs = runs as u64;
    check_bytes(
        || {
            format!(
                "training {runs} run(s) on {} state-action pairs",
                product.num_pairs()
            )
        },
        training_bytes(product, runs),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes() {
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size(" 2k "), Some(2048));
        assert_eq!(parse_size("3M"), Some(3 << 20));
        assert_eq!(parse_size("1G"), Some(1 << 30));
        assert_eq!(parse_size("G"), None);
        assert_eq!(parse_size("-1"), None);
        assert_eq!(parse_size("99999999999T"), None);
    }

    #[test]
    fn meminfo_available_line_is_read() {
        let text = "MemTotal:       24000000 kB\nMemAvailable:   1000 kB\n";
        assert_eq!(mem_available(text), Some(1_024_000));
        assert_eq!(mem_available("MemTotal: 1 kB\n"), None);
    }

    #[test]
    fn human_sizes() {
        assert_eq!(human(12), "12 B");
        assert_eq!(human(3 << 30), "3.0 GiB");
    }

    #[test]
    fn absurd_allocation_is_refused_with_its_size() {
        let e = check_bytes(|| "a test table".into(), u64::MAX).unwrap_err();
        assert_eq!(e.needed, u64::MAX);
        assert!(e.to_string().starts_with("a test table needs about"), "{e}");
    }
}
