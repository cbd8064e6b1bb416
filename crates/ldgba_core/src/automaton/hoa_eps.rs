//! ε-edges that carry acceptance marks (Mungojerrie writes them: its `colored` parity
//! automata mark every edge, the `epsilon` ones included), made exact without marked jumps.
//!
//! A run takes ε-edges and letter edges; the marks of the ε-edges it takes count like those
//! of letter edges. Two exact rewrites remove them, so that jumps carry no marks:
//! - an ε-edge between two different SCCs (of the graph of all edges) is taken at most once
//!   by a run, so its marks cannot change acceptance: it becomes a plain ε-jump;
//! - an ε-edge inside an SCC is folded: for every ε-path from its target to a state `r`
//!   (marks collected on the way) and every letter edge of `r`, the source gets that letter
//!   edge with the union of the marks; the ε-edge goes. A run is a sequence of blocks
//!   (ε-edges then one letter edge), and a set is seen infinitely often iff it is in
//!   infinitely many blocks, so the language is kept. Paths made of ε-edges only read no
//!   word and are not runs.
//!
//! Complemented sets (`Fin(!x)`) are given to letter edges only, as for the plain jumps.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::HashSet;

use super::model::{Edge, State};
use super::structure::sccs;

/// One ε-edge with marks read from the file: `(source, target, marks)`.
pub(super) type MarkedEpsilon = (u32, u32, u64);

/// Replace the marked ε-edges of `states` by plain jumps or folded letter edges (module doc).
pub(super) fn resolve(states: &mut [State], marked: &[MarkedEpsilon]) {
    if marked.is_empty() {
        return;
    }
    let n = states.len();
    // Every ε-edge with its marks (plain jumps carry none), per source.
    let mut eps: Vec<Vec<(u32, u64)>> = vec![Vec::new(); n];
    for (q, st) in states.iter().enumerate() {
        if let Some(list) = eps.get_mut(q) {
            list.extend(st.epsilon.iter().map(|&t| (t, 0)));
        }
    }
    for &(q, t, m) in marked {
        if let Some(list) = eps.get_mut(q as usize) {
            list.push((t, m));
        }
    }
    let comp = sccs(n, |v| {
        let letters = states.get(v).map_or(&[][..], |s| &s.edges[..]);
        let jumps = eps.get(v).map_or(&[][..], |l| &l[..]);
        let mut succ: Vec<usize> = letters.iter().map(|e| e.target as usize).collect();
        succ.extend(jumps.iter().map(|&(t, _)| t as usize));
        succ
    });
    let letter_edges: Vec<Vec<Edge>> = states.iter().map(|s| s.edges.clone()).collect();
    for &(q, t, m) in marked {
        let (Some(cq), Some(ct)) = (comp.get(q as usize), comp.get(t as usize)) else {
            continue;
        };
        let folded = if cq == ct {
            fold(&eps, &letter_edges, t, m)
        } else {
            Vec::new()
        };
        let Some(st) = states.get_mut(q as usize) else {
            continue;
        };
        if cq != ct {
            if !st.epsilon.contains(&t) {
                st.epsilon.push(t);
            }
            continue;
        }
        for e in folded {
            if !st.edges.contains(&e) {
                st.edges.push(e);
            }
        }
    }
}

/// The letter edges that an ε-edge to `target` with marks `marks` stands for: every ε-path
/// from `target` (marks collected) followed by a letter edge of its last state.
fn fold(eps: &[Vec<(u32, u64)>], letter_edges: &[Vec<Edge>], target: u32, marks: u64) -> Vec<Edge> {
    let mut seen: HashSet<(u32, u64)> = HashSet::new();
    let mut todo = vec![(target, marks)];
    let mut out = Vec::new();
    while let Some((r, m)) = todo.pop() {
        if !seen.insert((r, m)) {
            continue;
        }
        for e in letter_edges.get(r as usize).map_or(&[][..], |l| &l[..]) {
            out.push(Edge {
                target: e.target,
                guard: e.guard.clone(),
                marks: e.marks | m,
            });
        }
        for &(t, mt) in eps.get(r as usize).map_or(&[][..], |l| &l[..]) {
            todo.push((t, m | mt));
        }
    }
    out
}
