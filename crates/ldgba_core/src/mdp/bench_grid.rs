//! The slippery-grid benchmark shared with LCRL comparisons: bases in three corners and an
//! unsafe block in the middle, task `GF base1 & GF base2 & GF base3 & G !unsafe`.

use super::error::MdpError;
use super::grid::GridMap;
use super::grid_world::slippery_lcrl;
use super::model::Mdp;

/// The benchmark task.
pub const LCRL_BENCH_TASK: &str = "GF base1 & GF base2 & GF base3 & G !unsafe";

/// The `n`×`n` LCRL-compatible slippery grid (slip probability `slip`), start bottom-right.
pub fn lcrl_bench_grid(n: usize, slip: f64) -> Result<Mdp, MdpError> {
    if n < 3 {
        return Err(MdpError::param(
            "lcrl_bench_grid",
            format!("the grid needs at least 3x3 cells, got {n}x{n}"),
        ));
    }
    // The unsafe block covers the middle fifth of each axis (at least one cell).
    let w = (n / 5).max(1);
    let lo = (n - w) / 2;
    let mut text = String::new();
    for r in 0..n {
        for c in 0..n {
            let cell = match (r, c) {
                (0, 0) => "B1",
                (0, x) if x == n - 1 => "B2",
                (y, 0) if y == n - 1 => "B3",
                (y, x) if (lo..lo + w).contains(&y) && (lo..lo + w).contains(&x) => "U",
                _ => ".",
            };
            text.push_str(cell);
            text.push(' ');
        }
        text.push('\n');
    }
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("base1".into(), 1.0)]),
        ("B2".into(), vec![("base2".into(), 1.0)]),
        ("B3".into(), vec![("base3".into(), 1.0)]),
        ("U".into(), vec![("unsafe".into(), 1.0)]),
    ];
    let map = GridMap::parse(&text, &legend)?;
    slippery_lcrl(&map, (n - 1, n - 1), slip)
}
