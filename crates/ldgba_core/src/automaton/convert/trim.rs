//! Language-preserving clean-up of a generalized Büchi automaton with ε-jumps: drop states
//! that are unreachable or cannot reach an accepting cycle, merge parallel edges.
//!
//! The translator's reductions (`translate/reduce.rs`) work on its BDD-guarded working
//! automaton during translation; conversions get these structure-only reductions and the
//! bisimulation quotient of `bisim.rs`.

use crate::automaton::model::{Automaton, Edge, State};
use crate::automaton::sccs;

/// Letter and ε successors of a state.
fn successors(aut: &Automaton, v: usize) -> Vec<usize> {
    let st = &aut.states[v];
    st.epsilon
        .iter()
        .map(|&t| t as usize)
        .chain(st.edges.iter().map(|e| e.target as usize))
        .collect()
}

/// States from which a cycle of letter edges seeing every set is reachable.
fn useful(aut: &Automaton) -> Vec<bool> {
    let n = aut.states.len();
    let comp = sccs(n, |v| successors(aut, v));
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen = vec![0u64; ncomp];
    let mut cyclic = vec![false; ncomp];
    for (v, st) in aut.states.iter().enumerate() {
        for e in &st.edges {
            if comp[e.target as usize] == comp[v] {
                seen[comp[v]] |= e.marks;
                cyclic[comp[v]] = true;
            }
        }
    }
    let all = aut.all_sets();
    let mut by_comp: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for v in 0..n {
        by_comp[comp[v]].push(v);
    }
    // Components are numbered successors first.
    let mut good = vec![false; ncomp];
    for c in 0..ncomp {
        good[c] = (cyclic[c] && seen[c] & all == all)
            || by_comp[c].iter().any(|&v| {
                successors(aut, v)
                    .iter()
                    .any(|&t| comp[t] != c && good[comp[t]])
            });
    }
    (0..n).map(|v| good[comp[v]]).collect()
}

/// Remove useless and unreachable states, renumber in BFS order from the start state, merge
/// edges with the same target and marks. The start state stays (without edges) when the
/// language is empty.
pub fn trim(aut: &Automaton) -> Automaton {
    let keep = useful(aut);
    let n = aut.states.len();
    let start = aut.initial.first().copied().unwrap_or(0) as usize;
    let mut order = vec![u32::MAX; n];
    let mut queue = vec![start];
    order[start] = 0;
    let mut i = 0;
    while i < queue.len() {
        let q = queue[i];
        i += 1;
        if !keep[q] {
            continue;
        }
        for t in successors(aut, q) {
            if keep[t] && order[t] == u32::MAX {
                order[t] = queue.len() as u32;
                queue.push(t);
            }
        }
    }
    let mut out = aut.clone();
    out.initial = vec![0];
    out.states = queue
        .iter()
        .map(|&q| {
            let st = &aut.states[q];
            if !keep[q] {
                return State {
                    name: st.name.clone(),
                    ..State::default()
                };
            }
            let mut edges: Vec<Edge> = Vec::new();
            for e in st.edges.iter().filter(|e| keep[e.target as usize]) {
                let target = order[e.target as usize];
                match edges
                    .iter_mut()
                    .find(|x| x.target == target && x.marks == e.marks)
                {
                    Some(x) => {
                        x.guard.cubes.extend(e.guard.cubes.iter().copied());
                        x.guard.simplify();
                    }
                    None => edges.push(Edge {
                        target,
                        ..e.clone()
                    }),
                }
            }
            let mut epsilon: Vec<u32> = st
                .epsilon
                .iter()
                .filter(|&&t| keep[t as usize])
                .map(|&t| order[t as usize])
                .collect();
            epsilon.sort_unstable();
            epsilon.dedup();
            State {
                name: st.name.clone(),
                edges,
                epsilon,
            }
        })
        .collect();
    out
}
