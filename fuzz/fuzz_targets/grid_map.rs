//! The grid map parser and the grid-world builders return `Ok` or `Err` on any input.
//!
//! Input: a first line of legend entries `SYM=ap:p,ap:p ...`, then the map.
#![no_main]

use ldgba_core::mdp::{csrl_grid, slippery_lcrl, unicycle, GridMap};
use libfuzzer_sys::fuzz_target;

type Legend = Vec<(String, Vec<(String, f64)>)>;

/// Legend entries of the first line; malformed pieces are passed through as they come so
/// that the parser's own checks (empty names, bad probabilities) are exercised.
fn legend(line: &str) -> Legend {
    line.split_whitespace()
        .take(8)
        .map(|entry| {
            let (sym, rest) = entry.split_once('=').unwrap_or((entry, ""));
            let aps = rest
                .split(',')
                .filter(|s| !s.is_empty())
                .take(8)
                .map(|ap| {
                    let (name, p) = ap.split_once(':').unwrap_or((ap, "1"));
                    (name.to_string(), p.parse().unwrap_or(f64::NAN))
                })
                .collect();
            (sym.to_string(), aps)
        })
        .collect()
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let (first, map) = text.split_once('\n').unwrap_or((text, ""));
    let Ok(g) = GridMap::parse(map, &legend(first)) else {
        return;
    };
    let start = (0..g.rows())
        .flat_map(|r| (0..g.cols()).map(move |c| (r, c)))
        .find(|&(r, c)| g.is_free(r, c))
        .unwrap_or((0, 0));
    let p = (data.len() % 11) as f64 / 10.0;
    let _ = unicycle(&g, (start.0, start.1, (data.len() % 5) as u8));
    let _ = slippery_lcrl(&g, start, p);
    let _ = csrl_grid(&g, start, p);
    if g.num_free() <= 64 {
        if let Ok(r) = g.refine(1 + data.len() % 3) {
            let _ = csrl_grid(&r, (start.0 * 2, start.1 * 2), p);
        }
    }
});
