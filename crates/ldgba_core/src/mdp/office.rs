//! Region graphs (docs/formats.md (c)) and the paper's office (docs/reproduction.md case 4): regions are states,
//! moving to an adjacent region succeeds with `success` and otherwise ends in one of the other
//! adjacent regions, as a navigation controller that takes a wrong door would.

use std::collections::{BTreeSet, HashMap};

use super::error::{MdpError, MAX_STATES};
use super::grid_map::ApTable;
use super::model::{Choice, Mdp, Transition};
use super::validate::len_u64;

/// Most transitions a region graph may have: `go_r` from a region of degree d has d
/// successors, so a dense graph has Σ d² transitions and a large one would exhaust memory.
const MAX_TRANSITIONS: usize = 100_000_000;

/// An MDP whose states are named regions with label legends (as in [`super::GridMap::parse`]:
/// each AP independently with its probability), connected by undirected `edges`.
///
/// Actions: `go_<r>` for each region r adjacent to the current one, then `stay`. `go_r`
/// reaches r with probability `success` and otherwise moves uniformly to one of the *other*
/// adjacent regions, or stays if there is none; `stay` stays with probability 1. Repeated
/// edges count once.
pub fn region_graph(
    regions: &[(String, Vec<(String, f64)>)],
    edges: &[(String, String)],
    start: &str,
    success: f64,
) -> Result<Mdp, MdpError> {
    const B: &str = "region_graph";
    if !(0.0..=1.0).contains(&success) {
        return Err(MdpError::param(
            B,
            format!("success probability {success} is not in [0, 1]"),
        ));
    }
    if regions.len() > MAX_STATES {
        return Err(MdpError::too_large(
            "number of regions",
            len_u64(regions.len()),
            MAX_STATES,
        ));
    }
    let mut index: HashMap<&str, usize> = HashMap::with_capacity(regions.len());
    for (i, (name, _)) in regions.iter().enumerate() {
        if name.is_empty() {
            return Err(MdpError::param(B, format!("region {i} has an empty name")));
        }
        if index.insert(name, i).is_some() {
            return Err(MdpError::param(
                B,
                format!("region '{name}' is defined twice"),
            ));
        }
    }
    let find = |name: &str, what: &str| {
        index
            .get(name)
            .copied()
            .ok_or_else(|| MdpError::param(B, format!("{what} '{name}' is not one of the regions")))
    };
    let initial = find(start, "start region")?;
    let mut adjacent: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); regions.len()];
    for (a, b) in edges {
        let (i, j) = (find(a, "edge end")?, find(b, "edge end")?);
        if i == j {
            return Err(MdpError::param(
                B,
                format!("edge ('{a}', '{b}') is a self-loop; `stay` already exists"),
            ));
        }
        for (x, y) in [(i, j), (j, i)] {
            if let Some(set) = adjacent.get_mut(x) {
                set.insert(y);
            }
        }
    }
    let transitions = adjacent
        .iter()
        .map(|s| s.len().saturating_mul(s.len()))
        .fold(0usize, usize::saturating_add);
    if transitions > MAX_TRANSITIONS {
        return Err(MdpError::too_large(
            "number of transitions of the region graph",
            len_u64(transitions),
            MAX_TRANSITIONS,
        ));
    }
    let table = ApTable::collect(regions.iter().map(|(_, e)| e.as_slice()))?;
    let labels = regions
        .iter()
        .map(|(name, entry)| table.distribution(B, name, entry))
        .collect::<Result<Vec<_>, _>>()?;
    // Region counts fit in u32: there are at most MAX_STATES of them.
    let id = |i: usize| u32::try_from(i).unwrap_or(u32::MAX);
    let stay = id(regions.len());
    let mut choices = Vec::with_capacity(regions.len());
    for (s, near) in adjacent.iter().enumerate() {
        let mut state: Vec<Choice> = near
            .iter()
            .map(|&r| {
                let others: Vec<usize> = near.iter().copied().filter(|&o| o != r).collect();
                let mut t = vec![Transition {
                    next: id(r),
                    prob: success,
                }];
                if others.is_empty() {
                    t.push(Transition {
                        next: id(s),
                        prob: 1.0 - success,
                    });
                } else {
                    let share = (1.0 - success) / others.len() as f64;
                    t.extend(others.iter().map(|&o| Transition {
                        next: id(o),
                        prob: share,
                    }));
                }
                Choice {
                    action: id(r),
                    transitions: t,
                }
            })
            .collect();
        state.push(Choice {
            action: stay,
            transitions: vec![Transition {
                next: id(s),
                prob: 1.0,
            }],
        });
        choices.push(state);
    }
    let mut action_names: Vec<String> = regions.iter().map(|(n, _)| format!("go_{n}")).collect();
    action_names.push("stay".into());
    Mdp::new(
        table.names,
        regions.iter().map(|(n, _)| n.clone()).collect(),
        action_names,
        choices,
        labels,
        id(initial),
    )
    .normalized()
}

/// Corridors of the paper's office, in chain order.
const CORRIDOR: [&str; 5] = ["S1", "S4", "S7", "S8", "S12"];

/// Rooms of the paper's office and the corridor region each one's door opens to.
const ROOMS: [(&str, &str); 7] = [
    ("S0", "S1"),
    ("S2", "S1"),
    ("S3", "S4"),
    ("S5", "S4"),
    ("Obs", "S7"),
    ("S9", "S8"),
    ("S10", "S12"),
];

/// The office of docs/reproduction.md case 4 (12 regions, start S1, success 0.9); region `Si` carries AP
/// `si` and `Obs` carries `obs`, each with probability 1.
///
/// A room named in `doors_closed` loses its edge to the corridor: it stays a state (so the
/// AP still exists for the formula) but cannot be reached. Case 4b is `&["S5", "S10"]`.
pub fn office_case(doors_closed: &[&str]) -> Result<Mdp, MdpError> {
    const B: &str = "office_case";
    for d in doors_closed {
        if !ROOMS.iter().any(|(room, _)| room == d) {
            let rooms: Vec<&str> = ROOMS.iter().map(|(r, _)| *r).collect();
            return Err(MdpError::param(
                B,
                format!("'{d}' is not a room with a door; the rooms are {rooms:?}"),
            ));
        }
    }
    let names = [
        "S0", "S1", "S2", "S3", "S4", "S5", "S7", "S8", "S9", "S10", "S12", "Obs",
    ];
    let regions: Vec<(String, Vec<(String, f64)>)> = names
        .iter()
        .map(|n| (n.to_string(), vec![(n.to_lowercase(), 1.0)]))
        .collect();
    let corridor = CORRIDOR.iter().zip(CORRIDOR.iter().skip(1));
    let doors = ROOMS
        .iter()
        .filter(|(room, _)| !doors_closed.contains(room))
        .map(|(room, hall)| (room, hall));
    let edges: Vec<(String, String)> = corridor
        .chain(doors)
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    region_graph(&regions, &edges, "S1", 0.9)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    /// The successor distribution of `action` in region `from`, by region name.
    fn dist(m: &Mdp, from: &str, action: &str) -> Vec<(String, f64)> {
        let s = m.state_index(from).unwrap();
        let c = m.choice(s, action).unwrap();
        c.transitions
            .iter()
            .map(|t| (m.state_names[t.next as usize].clone(), t.prob))
            .collect()
    }

    fn close(a: &[(String, f64)], b: &[(&str, f64)]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| x.0 == y.0 && (x.1 - y.1).abs() < 1e-12)
    }

    #[test]
    fn open_office() {
        let m = office_case(&[]).unwrap();
        assert_eq!(m.num_states(), 12);
        assert_eq!(m.state_names[m.initial as usize], "S1");
        assert_eq!(
            m.aps,
            ["s0", "s1", "s2", "s3", "s4", "s5", "s7", "s8", "s9", "s10", "s12", "obs"]
        );
        let obs = m.state_index("Obs").unwrap();
        assert_eq!(m.labels(obs), vec![(1 << 11, 1.0)]);
        let s1 = m.state_index("S1").unwrap();
        let names: Vec<String> = m
            .choices(s1)
            .map(|c| m.action_names[c.action as usize].clone())
            .collect();
        assert_eq!(names, ["go_S0", "go_S2", "go_S4", "stay"]);
        let d = dist(&m, "S1", "go_S4");
        assert!(
            close(&d, &[("S0", 0.05), ("S2", 0.05), ("S4", 0.9)]),
            "{d:?}"
        );
        let d = dist(&m, "S7", "go_S8");
        assert!(
            close(&d, &[("S4", 0.05), ("S8", 0.9), ("Obs", 0.05)]),
            "{d:?}"
        );
        let d = dist(&m, "S0", "go_S1");
        assert!(close(&d, &[("S0", 0.1), ("S1", 0.9)]), "{d:?}");
        let d = dist(&m, "S12", "go_S10");
        assert!(close(&d, &[("S8", 0.1), ("S10", 0.9)]), "{d:?}");
        assert!(close(&dist(&m, "S9", "stay"), &[("S9", 1.0)]));
    }

    #[test]
    fn closed_doors_case_4b() {
        let m = office_case(&["S5", "S10"]).unwrap();
        assert_eq!(m.num_states(), 12);
        let s5 = m.state_index("S5").unwrap();
        assert_eq!(m.choices(s5).len(), 1);
        assert!(m.choice(m.state_index("S4").unwrap(), "go_S5").is_none());
        let d = dist(&m, "S4", "go_S7");
        assert!(
            close(&d, &[("S1", 0.05), ("S3", 0.05), ("S7", 0.9)]),
            "{d:?}"
        );
        let d = dist(&m, "S12", "go_S8");
        assert!(close(&d, &[("S8", 0.9), ("S12", 0.1)]), "{d:?}");
        // No region other than S5 itself moves into S5.
        let into_s5 = m
            .choice_lists()
            .iter()
            .enumerate()
            .filter(|(s, _)| *s != s5)
            .flat_map(|(_, c)| c.iter().flat_map(|c| &c.transitions))
            .any(|t| t.next as usize == s5);
        assert!(!into_s5);
        assert!(matches!(
            office_case(&["S4"]).unwrap_err(),
            MdpError::InvalidParameter {
                builder: "office_case",
                ..
            }
        ));
    }

    fn regions(names: &[&str]) -> Vec<(String, Vec<(String, f64)>)> {
        names.iter().map(|n| (n.to_string(), vec![])).collect()
    }

    fn edges(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    #[test]
    fn generic_graph_and_uncertain_labels() {
        let mut r = regions(&["A", "B"]);
        r[1].1 = vec![("wet".into(), 0.3)];
        let m = region_graph(&r, &edges(&[("A", "B"), ("B", "A")]), "B", 1.0).unwrap();
        assert_eq!(m.initial, 1);
        assert_eq!(m.aps, ["wet"]);
        assert_eq!(m.labels(1), [(0, 0.7), (1, 0.3)]);
        // success 1: the failure branch has probability 0 and is dropped.
        assert_eq!(dist(&m, "A", "go_B"), vec![("B".to_string(), 1.0)]);
        let lone = region_graph(&regions(&["A"]), &[], "A", 0.9).unwrap();
        assert_eq!(lone.num_choices(), 1);
    }

    #[test]
    fn bad_parameters() {
        let r = regions(&["A", "B"]);
        let e = |regions: &[(String, Vec<(String, f64)>)], es: &[(&str, &str)], s: &str, p| {
            region_graph(regions, &edges(es), s, p).unwrap_err()
        };
        let cases = [
            e(&r, &[], "A", 1.5),
            e(&r, &[], "C", 0.9),
            e(&r, &[("A", "C")], "A", 0.9),
            e(&r, &[("A", "A")], "A", 0.9),
            e(&regions(&["A", "A"]), &[], "A", 0.9),
            e(&regions(&[""]), &[], "", 0.9),
            e(&[("A".into(), vec![("x".into(), -1.0)])], &[], "A", 0.9),
        ];
        for err in cases {
            assert!(
                matches!(
                    err,
                    MdpError::InvalidParameter {
                        builder: "region_graph",
                        ..
                    }
                ),
                "{err}"
            );
        }
        assert_eq!(
            e(&r, &[("A", "Q")], "A", 0.9).to_string(),
            "invalid parameter of region_graph: edge end 'Q' is not one of the regions"
        );
    }

    #[test]
    fn dense_graphs_are_refused() {
        let names: Vec<String> = (0..10_001).map(|i| format!("R{i}")).collect();
        let r: Vec<(String, Vec<(String, f64)>)> =
            names.iter().map(|n| (n.clone(), vec![])).collect();
        // A star with 10 000 leaves: the hub alone has 10^8 transitions.
        let es: Vec<(String, String)> = names
            .iter()
            .skip(1)
            .map(|n| (names[0].clone(), n.clone()))
            .collect();
        assert!(matches!(
            region_graph(&r, &es, "R0", 0.9).unwrap_err(),
            MdpError::TooLarge { .. }
        ));
    }
}
