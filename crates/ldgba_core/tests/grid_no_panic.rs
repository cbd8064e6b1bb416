//! The grid map parser and the grid-world builders return `Ok` or `Err` on any map, legend,
//! start and probability and never panic (the LTL, HOA and MDP JSON loaders are covered by
//! `no_panic.rs`, `hoa.rs` and the unit tests of `mdp/json.rs`).

use ldgba_core::mdp::{csrl_grid, slippery_lcrl, unicycle, GridMap};
use proptest::prelude::*;

type Legend = Vec<(String, Vec<(String, f64)>)>;

/// Map tokens: free cells, walls, legend symbols, and noise that is none of these.
fn token() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        ".", ".", ".", "#", "A", "B", "obs", "é", "..", "#.", "\t", "?", "1",
    ])
    .prop_map(str::to_string)
}

/// Rows of tokens, separated by spaces, newlines and the odd blank or ragged line.
fn map_text() -> impl Strategy<Value = String> {
    prop::collection::vec(
        (prop::collection::vec(token(), 0..7), prop::bool::ANY),
        0..6,
    )
    .prop_map(|rows| {
        rows.into_iter()
            .map(|(cells, blank)| {
                let line = cells.join(" ");
                if blank {
                    format!("{line}\n   ")
                } else {
                    line
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    })
}

/// Legends with reserved or empty symbols, empty AP names and out-of-range probabilities.
fn legend() -> impl Strategy<Value = Legend> {
    let sym = prop::sample::select(vec!["A", "B", "obs", ".", "#", "", "a b"]);
    let ap = prop::sample::select(vec!["a", "b", "c", ""]);
    let p = prop_oneof![
        0.0..=1.0f64,
        Just(f64::NAN),
        Just(-0.5),
        Just(1.5),
        Just(f64::INFINITY)
    ];
    prop::collection::vec(
        (
            sym.prop_map(str::to_string),
            prop::collection::vec((ap.prop_map(str::to_string), p), 0..4),
        ),
        0..4,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn grid_parser_and_builders_never_panic(
        map in map_text(),
        legend in legend(),
        start in (0usize..8, 0usize..8, 0u8..10),
        p in prop_oneof![0.0..=1.0f64, Just(f64::NAN), Just(-1.0), Just(2.0)],
        k in 0usize..4,
    ) {
        let Ok(g) = GridMap::parse(&map, &legend) else { return Ok(()); };
        let _ = unicycle(&g, start);
        let _ = slippery_lcrl(&g, (start.0, start.1), p);
        let _ = csrl_grid(&g, (start.0, start.1), p);
        if let Ok(r) = g.refine(k) {
            prop_assert_eq!(r.rows(), g.rows() * k);
            let _ = csrl_grid(&r, (start.0, start.1), p);
        }
    }

    #[test]
    fn arbitrary_text_maps_never_panic(map in "\\PC{0,120}") {
        let legend: Legend = vec![("A".into(), vec![("a".into(), 0.5)])];
        if let Ok(g) = GridMap::parse(&map, &legend) {
            let _ = csrl_grid(&g, (0, 0), 0.8);
        }
    }
}

#[test]
fn refine_refuses_absurd_factors_with_an_error() {
    let g = GridMap::parse(". .\n. .", &[]).unwrap();
    assert!(g.refine(usize::MAX).is_err());
    assert!(g.refine(1 << 20).is_err());
}
