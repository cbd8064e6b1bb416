//! Merging bisimilar states: two states are merged when, for every class of targets and every
//! set of marks, they reach that class on the same letters, and their ε-jumps reach the same
//! classes. The quotient accepts the same language (runs map to runs with the same marks, and
//! back), and it stays limit-deterministic: states of the deterministic part are only merged
//! with each other, and edges of a deterministic state into merged targets with equal marks
//! become one edge on the union of their (disjoint) guards.

use rustc_hash::FxHashMap;

use crate::automaton::model::{Automaton, Cube, Edge, Guard, State};
use crate::automaton::structure::deterministic_part;
use crate::translate::bdd::{Bdd, Ref, FALSE, TRUE};

/// A state's class, its ε-targets' classes and its grouped edges.
type Signature = (u32, Vec<u32>, Vec<(u32, u64, Ref)>);

/// Most state and edge visits of the refinement (each round visits all of them).
const MAX_WORK: usize = 50_000_000;

/// The guard as a BDD (equal functions give equal references).
pub fn guard_ref(bdd: &mut Bdd, g: &Guard) -> Ref {
    let mut f = FALSE;
    for c in &g.cubes {
        let mut x = TRUE;
        for b in 0..64 {
            if c.care >> b & 1 == 1 {
                let v = if c.value >> b & 1 == 1 {
                    bdd.ithvar(b)
                } else {
                    bdd.nithvar(b)
                };
                x = bdd.and(x, v);
            }
        }
        f = bdd.or(f, x);
    }
    f
}

/// A BDD as an irredundant cube cover.
pub fn guard_of(bdd: &mut Bdd, f: Ref) -> Guard {
    let mut g = Guard {
        cubes: bdd
            .isop(f)
            .into_iter()
            .map(|(care, value)| Cube { care, value })
            .collect(),
    };
    g.simplify();
    g
}

/// Edges of a state grouped by `(target class, marks)`, guards joined, sorted.
fn grouped(bdd: &mut Bdd, guards: &[Ref], st: &State, class: &[u32]) -> Vec<(u32, u64, Ref)> {
    let mut v: Vec<(u32, u64, Ref)> = Vec::new();
    for (e, &g) in st.edges.iter().zip(guards) {
        let key = (class[e.target as usize], e.marks);
        match v.iter_mut().find(|x| (x.0, x.1) == key) {
            Some(x) => x.2 = bdd.or(x.2, g),
            None => v.push((key.0, key.1, g)),
        }
    }
    v.sort_unstable();
    v
}

/// The quotient by the coarsest bisimulation that keeps the deterministic part apart.
pub fn merge_bisimilar(aut: &Automaton) -> Automaton {
    let n = aut.states.len();
    let Some(in_d) = deterministic_part(aut) else {
        return aut.clone();
    };
    let mut bdd = Bdd::new();
    let guards: Vec<Vec<Ref>> = aut
        .states
        .iter()
        .map(|s| {
            s.edges
                .iter()
                .map(|e| guard_ref(&mut bdd, &e.guard))
                .collect()
        })
        .collect();
    let mut class: Vec<u32> = in_d.iter().map(|&d| u32::from(d)).collect();
    let mut count = 0;
    let mut work = 0usize;
    loop {
        // A partition cut short is no bisimulation: past the budget nothing is merged.
        work += n + aut.states.iter().map(|s| s.edges.len()).sum::<usize>();
        if work > MAX_WORK {
            return aut.clone();
        }
        let mut ids: FxHashMap<Signature, u32> = FxHashMap::default();
        let mut next = vec![0u32; n];
        for q in 0..n {
            let st = &aut.states[q];
            let mut eps: Vec<u32> = st.epsilon.iter().map(|&t| class[t as usize]).collect();
            eps.sort_unstable();
            eps.dedup();
            let sig = (class[q], eps, grouped(&mut bdd, &guards[q], st, &class));
            let fresh = ids.len() as u32;
            next[q] = *ids.entry(sig).or_insert(fresh);
        }
        class = next;
        if ids.len() == count {
            break;
        }
        count = ids.len();
    }
    if count == n {
        return aut.clone();
    }
    // Representatives in order of first appearance, so the start state's class comes first
    // when the start state is state 0.
    let mut rep: Vec<Option<usize>> = vec![None; count];
    for q in 0..n {
        rep[class[q] as usize].get_or_insert(q);
    }
    let mut out = aut.clone();
    out.initial = aut.initial.iter().map(|&q| class[q as usize]).collect();
    out.states = rep
        .iter()
        .map(|r| {
            let q = r.unwrap_or(0);
            let st = &aut.states[q];
            let edges = grouped(&mut bdd, &guards[q], st, &class)
                .into_iter()
                .filter(|x| x.2 != FALSE)
                .map(|(target, marks, g)| Edge {
                    target,
                    guard: guard_of(&mut bdd, g),
                    marks,
                })
                .collect();
            let mut epsilon: Vec<u32> = st.epsilon.iter().map(|&t| class[t as usize]).collect();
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
