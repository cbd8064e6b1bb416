//! Fixed benchmark MDPs for benches and examples: the paper's case-1 grid (docs/reproduction.md) and the
//! slippery grid shared with LCRL comparisons (bases in three corners, an unsafe block in the
//! middle, task `GF base1 & GF base2 & GF base3 & G !unsafe`).

use super::error::MdpError;
use super::grid_map::GridMap;
use super::grid_world::{slippery_lcrl, unicycle};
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

/// The paper's case-1 task.
pub const PAPER_CASE1_TASK: &str = "GF b1 & GF b2 & GF b3 & G !obs";

/// The paper's case-1 world (docs/reproduction.md): 5×5 unicycle grid, bases at (4,0), (4,4), (0,4), supply
/// at (2,2) with probability 0.8, obstacles at (1,1) (certain) and (3,3) (0.1), start (0,0)
/// heading east.
pub fn paper_case1() -> Result<Mdp, MdpError> {
    let map = ". . . . B3\n. O . . .\n. . S . .\n. . . o .\nB1 . . . B2";
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("b1".into(), 1.0)]),
        ("B2".into(), vec![("b2".into(), 1.0)]),
        ("B3".into(), vec![("b3".into(), 1.0)]),
        ("S".into(), vec![("sply".into(), 0.8)]),
        ("O".into(), vec![("obs".into(), 1.0)]),
        ("o".into(), vec![("obs".into(), 0.1)]),
    ];
    unicycle(&GridMap::parse(map, &legend)?, (0, 0, 0))
}
