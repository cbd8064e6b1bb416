//! The grid-world builders of docs/formats.md on a [`GridMap`]: the paper's unicycle robot and the
//! slippery grids of LCRL and csrl, for side-by-side comparisons with those tools.

use super::error::{MdpError, MAX_STATES};
use super::grid_map::GridMap;
use super::model::{Choice, Mdp, Transition};
use super::validate::len_u64;

/// Cell offset of each heading (row, col): 0 = east, counter-clockwise in steps of π/4;
/// north is towards row 0.
const HEADINGS: [(isize, isize); 8] = [
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// The paper's robot (docs/formats.md (a)): states (free cell, heading), actions FR, BK, TR, TL, ST.
///
/// FR/BK move one cell along/against the heading (diagonally for odd headings) with 0.9 and
/// stay with 0.1; TR/TL turn clockwise/counter-clockwise by π/2 with 0.9, π/4 with 0.05 and
/// 3π/4 with 0.05; ST stays. Moves off the map or into a wall stay. `start` is
/// (row, col, heading) with heading in 0..8. State names are `r{row}c{col}h{heading}`.
pub fn unicycle(map: &GridMap, start: (usize, usize, u8)) -> Result<Mdp, MdpError> {
    const B: &str = "unicycle";
    let (sr, sc, sh) = start;
    if sh >= 8 {
        return Err(MdpError::param(
            B,
            format!("start heading {sh} is not in 0..8 (multiples of π/4, 0 = east)"),
        ));
    }
    map.check_start(B, (sr, sc))?;
    let (number, coords) = map.free_cells();
    let n = coords.len().saturating_mul(8);
    if n > MAX_STATES {
        return Err(MdpError::too_large(
            "number of states",
            len_u64(n),
            MAX_STATES,
        ));
    }
    let id = |cell: (usize, usize), h: usize| -> u32 {
        let k = map
            .offset(cell.0, cell.1)
            .and_then(|o| number.get(o).copied().flatten());
        // Only free cells are passed here, and n ≤ MAX_STATES fits in u32.
        u32::try_from(k.unwrap_or(0) * 8 + h).unwrap_or(u32::MAX)
    };
    let step = |pairs: &[(u32, f64)]| -> Vec<Transition> {
        pairs
            .iter()
            .map(|&(next, prob)| Transition { next, prob })
            .collect()
    };
    let mut state_names = Vec::with_capacity(n);
    let mut choices = Vec::with_capacity(n);
    let mut labels = Vec::with_capacity(n);
    for &cell in &coords {
        let dist = map.labels(cell.0, cell.1).unwrap_or(&[]).to_vec();
        for (h, &(dr, dc)) in HEADINGS.iter().enumerate() {
            let here = id(cell, h);
            let fwd = id(map.moved(cell, (dr, dc)), h);
            let back = id(map.moved(cell, (-dr, -dc)), h);
            let turn = |by: usize| id(cell, (h + by) % 8);
            // Right is clockwise, i.e. the heading decreases: by 6 ≡ -2 (mod 8) and so on.
            let actions = [
                step(&[(fwd, 0.9), (here, 0.1)]),
                step(&[(back, 0.9), (here, 0.1)]),
                step(&[(turn(6), 0.9), (turn(7), 0.05), (turn(5), 0.05)]),
                step(&[(turn(2), 0.9), (turn(1), 0.05), (turn(3), 0.05)]),
                step(&[(here, 1.0)]),
            ];
            choices.push(
                (0u32..)
                    .zip(actions)
                    .map(|(action, transitions)| Choice {
                        action,
                        transitions,
                    })
                    .collect(),
            );
            state_names.push(format!("r{}c{}h{h}", cell.0, cell.1));
            labels.push(dist.clone());
        }
    }
    Mdp::new(
        map.aps().to_vec(),
        state_names,
        ["FR", "BK", "TR", "TL", "ST"].map(String::from).to_vec(),
        choices,
        labels,
        id((sr, sc), usize::from(sh)),
    )
    .normalized()
}

/// Cell offsets of the four moves and `stay`, in LCRL's action order.
const RIGHT: (isize, isize) = (0, 1);
const UP: (isize, isize) = (-1, 0);
const LEFT: (isize, isize) = (0, -1);
const DOWN: (isize, isize) = (1, 0);
const STAY: (isize, isize) = (0, 0);

/// LCRL's slippery grid: actions right, up, left, down, stay; with probability `p` the chosen
/// action is replaced by one drawn uniformly from the five, so the intended one has
/// 1 − p + p/5. Moves off the map or into walls stay. State names are `r{row}c{col}`.
pub fn slippery_lcrl(map: &GridMap, start: (usize, usize), p: f64) -> Result<Mdp, MdpError> {
    const B: &str = "slippery_lcrl";
    check_prob(B, "slip probability p", p)?;
    let moves = [RIGHT, UP, LEFT, DOWN, STAY];
    let effects: Vec<Vec<(usize, f64)>> = (0..5)
        .map(|a| {
            (0..5)
                .map(|b| (b, if a == b { 1.0 - p + p / 5.0 } else { p / 5.0 }))
                .collect()
        })
        .collect();
    four_way(
        map,
        start,
        B,
        &["right", "up", "left", "down", "stay"],
        &moves,
        &effects,
    )
}

/// csrl's grid: actions up, down, left, right move as intended with probability `p` and to
/// each perpendicular side with (1 − p)/2; `stay` stays with probability 1. Moves off the map
/// or into walls stay. State names are `r{row}c{col}`.
pub fn csrl_grid(map: &GridMap, start: (usize, usize), p: f64) -> Result<Mdp, MdpError> {
    const B: &str = "csrl_grid";
    check_prob(B, "success probability p", p)?;
    let moves = [UP, DOWN, LEFT, RIGHT, STAY];
    let side = (1.0 - p) / 2.0;
    let effects = vec![
        vec![(0, p), (2, side), (3, side)],
        vec![(1, p), (2, side), (3, side)],
        vec![(2, p), (0, side), (1, side)],
        vec![(3, p), (0, side), (1, side)],
        vec![(4, 1.0)],
    ];
    four_way(
        map,
        start,
        B,
        &["up", "down", "left", "right", "stay"],
        &moves,
        &effects,
    )
}

/// Error unless `p` is a probability.
fn check_prob(builder: &'static str, what: &str, p: f64) -> Result<(), MdpError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(MdpError::param(
            builder,
            format!("{what} = {p} is not in [0, 1]"),
        ))
    }
}

/// A grid MDP on free cells where action `a` performs move `b` with probability
/// `effects[a]` lists; duplicates (several moves blocked into "stay") merge on normalization.
fn four_way(
    map: &GridMap,
    start: (usize, usize),
    builder: &'static str,
    actions: &[&str],
    moves: &[(isize, isize)],
    effects: &[Vec<(usize, f64)>],
) -> Result<Mdp, MdpError> {
    map.check_start(builder, start)?;
    let (number, coords) = map.free_cells();
    let id = |cell: (usize, usize)| -> u32 {
        let k = map
            .offset(cell.0, cell.1)
            .and_then(|o| number.get(o).copied().flatten());
        // Only free cells are passed here, and their count ≤ MAX_STATES fits in u32.
        u32::try_from(k.unwrap_or(0)).unwrap_or(u32::MAX)
    };
    let mut choices = Vec::with_capacity(coords.len());
    for &cell in &coords {
        let state: Vec<Choice> = (0u32..)
            .zip(effects)
            .map(|(action, effect)| Choice {
                action,
                transitions: effect
                    .iter()
                    .map(|&(b, prob)| {
                        let delta = moves.get(b).copied().unwrap_or(STAY);
                        Transition {
                            next: id(map.moved(cell, delta)),
                            prob,
                        }
                    })
                    .collect(),
            })
            .collect();
        choices.push(state);
    }
    Mdp::new(
        map.aps().to_vec(),
        coords.iter().map(|(r, c)| format!("r{r}c{c}")).collect(),
        actions.iter().map(|a| a.to_string()).collect(),
        choices,
        coords
            .iter()
            .map(|&(r, c)| map.labels(r, c).unwrap_or(&[]).to_vec())
            .collect(),
        id(start),
    )
    .normalized()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::mdp::grid_map::tests::case1;

    /// Probability of moving from state `from` to state `to` under `action`.
    fn prob(m: &Mdp, from: &str, action: &str, to: &str) -> f64 {
        let s = m.state_index(from).unwrap();
        let t = u32::try_from(m.state_index(to).unwrap()).unwrap();
        let c = m.choice(s, action).unwrap();
        c.transitions
            .iter()
            .filter(|x| x.next == t)
            .map(|x| x.prob)
            .sum()
    }

    #[test]
    fn case1_unicycle() {
        let m = unicycle(&case1(), (0, 0, 0)).unwrap();
        assert_eq!(m.num_states(), 200);
        assert_eq!(m.num_choices(), 200 * 5);
        assert!(m.choice_lists().iter().all(|c| c.len() == 5));
        for c in m.choice_lists().iter().flatten() {
            let sum: f64 = c.transitions.iter().map(|t| t.prob).sum();
            assert!((sum - 1.0).abs() < 1e-12);
        }
        for dist in &m.label_lists() {
            let sum: f64 = dist.iter().map(|e| e.1).sum();
            assert!((sum - 1.0).abs() < 1e-12);
        }
        assert_eq!(m.state_names[m.initial as usize], "r0c0h0");
        // FR heading east from (0,0): to (0,1) with 0.9, else stay.
        assert_eq!(prob(&m, "r0c0h0", "FR", "r0c1h0"), 0.9);
        assert_eq!(prob(&m, "r0c0h0", "FR", "r0c0h0"), 0.1);
        // FR heading north from row 0 is blocked by the map edge.
        assert_eq!(prob(&m, "r0c2h2", "FR", "r0c2h2"), 1.0);
        // BK heading east from (0,0) would leave the map.
        assert_eq!(prob(&m, "r0c0h0", "BK", "r0c0h0"), 1.0);
        // Diagonal: heading south-east (7) from (2,2) to (3,3); north-west (3) to (1,1).
        assert_eq!(prob(&m, "r2c2h7", "FR", "r3c3h7"), 0.9);
        assert_eq!(prob(&m, "r2c2h3", "FR", "r1c1h3"), 0.9);
        assert_eq!(prob(&m, "r2c2h7", "BK", "r1c1h7"), 0.9);
        // Turns: right is clockwise (east → south), left counter-clockwise (east → north).
        assert_eq!(prob(&m, "r0c0h0", "TR", "r0c0h6"), 0.9);
        assert_eq!(prob(&m, "r0c0h0", "TR", "r0c0h7"), 0.05);
        assert_eq!(prob(&m, "r0c0h0", "TR", "r0c0h5"), 0.05);
        assert_eq!(prob(&m, "r0c0h0", "TL", "r0c0h2"), 0.9);
        assert_eq!(prob(&m, "r0c0h0", "TL", "r0c0h1"), 0.05);
        assert_eq!(prob(&m, "r0c0h0", "TL", "r0c0h3"), 0.05);
        assert_eq!(prob(&m, "r0c0h7", "TL", "r0c0h1"), 0.9);
        assert_eq!(prob(&m, "r3c3h5", "ST", "r3c3h5"), 1.0);
        // Labels follow the cell, whatever the heading.
        let s = m.state_index("r3c3h4").unwrap();
        assert_eq!(m.labels(s), vec![(0, 0.9), (16, 0.1)]);
    }

    #[test]
    fn walls_block_and_are_not_states() {
        let g = GridMap::parse(". # .\n. . .", &[]).unwrap();
        let m = unicycle(&g, (0, 0, 0)).unwrap();
        assert_eq!(m.num_states(), 5 * 8);
        assert_eq!(prob(&m, "r0c0h0", "FR", "r0c0h0"), 1.0);
        assert_eq!(prob(&m, "r1c0h1", "FR", "r1c0h1"), 1.0);
        assert_eq!(prob(&m, "r1c0h0", "FR", "r1c1h0"), 0.9);
        assert!(m.state_index("r0c1h0").is_none());
        assert_eq!(
            unicycle(&g, (0, 1, 0)).unwrap_err(),
            MdpError::param("unicycle", "start cell (0, 1) is a wall")
        );
    }

    #[test]
    fn slippery_lcrl_moves() {
        let g = GridMap::parse(". . .\n. . .\n. . .", &[]).unwrap();
        let m = slippery_lcrl(&g, (1, 1), 0.5).unwrap();
        assert_eq!(m.action_names, ["right", "up", "left", "down", "stay"]);
        assert!((prob(&m, "r1c1", "right", "r1c2") - 0.6).abs() < 1e-12);
        assert!((prob(&m, "r1c1", "right", "r0c1") - 0.1).abs() < 1e-12);
        assert!((prob(&m, "r1c1", "right", "r1c1") - 0.1).abs() < 1e-12);
        // In a corner, up, left and stay all stay.
        assert!((prob(&m, "r0c0", "up", "r0c0") - (0.6 + 0.1 + 0.1)).abs() < 1e-12);
        assert!((prob(&m, "r0c0", "stay", "r0c0") - 0.8).abs() < 1e-12);
        let m = slippery_lcrl(&g, (1, 1), 0.0).unwrap();
        assert_eq!(m.choice(4, "down").unwrap().transitions.len(), 1);
        assert_eq!(m.state_names[m.initial as usize], "r1c1");
    }

    #[test]
    fn csrl_grid_moves() {
        let g = GridMap::parse(". . .\n. . .\n. # .", &[]).unwrap();
        let m = csrl_grid(&g, (0, 0), 0.8).unwrap();
        assert_eq!(m.num_states(), 8);
        assert_eq!(m.action_names, ["up", "down", "left", "right", "stay"]);
        assert!((prob(&m, "r1c1", "up", "r0c1") - 0.8).abs() < 1e-12);
        assert!((prob(&m, "r1c1", "up", "r1c0") - 0.1).abs() < 1e-12);
        assert!((prob(&m, "r1c1", "up", "r1c2") - 0.1).abs() < 1e-12);
        // Down from (1,1) hits the wall and stays.
        assert!((prob(&m, "r1c1", "down", "r1c1") - 0.8).abs() < 1e-12);
        assert!((prob(&m, "r0c0", "left", "r0c0") - 0.9).abs() < 1e-12);
        assert_eq!(prob(&m, "r2c2", "stay", "r2c2"), 1.0);
    }

    #[test]
    fn bad_builder_parameters() {
        let g = GridMap::parse(". .", &[]).unwrap();
        for p in [-0.1, 1.1, f64::NAN] {
            assert!(matches!(
                slippery_lcrl(&g, (0, 0), p).unwrap_err(),
                MdpError::InvalidParameter {
                    builder: "slippery_lcrl",
                    ..
                }
            ));
            assert!(matches!(
                csrl_grid(&g, (0, 0), p).unwrap_err(),
                MdpError::InvalidParameter {
                    builder: "csrl_grid",
                    ..
                }
            ));
        }
        assert!(matches!(
            unicycle(&g, (0, 0, 8)).unwrap_err(),
            MdpError::InvalidParameter { .. }
        ));
        let e = csrl_grid(&g, (3, 0), 0.5).unwrap_err();
        assert_eq!(
            e.to_string(),
            "invalid parameter of csrl_grid: start cell (3, 0) is outside the 1×2 map"
        );
    }

    #[test]
    fn too_many_states() {
        let g = GridMap::parse(". .", &[]).unwrap();
        let g = g.refine(800).unwrap(); // 800 × 1600 cells: fine as a map ...
        let e = unicycle(&g, (0, 0, 0)).unwrap_err(); // ... but 8 headings are too many
        assert!(
            matches!(
                e,
                MdpError::TooLarge {
                    count: 10_240_000,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn refined_case1_scales() {
        for (k, side) in [(3, 15), (5, 25), (8, 40)] {
            let m = unicycle(&case1().refine(k).unwrap(), (0, 0, 0)).unwrap();
            assert_eq!(m.num_states(), side * side * 8);
        }
    }
}
