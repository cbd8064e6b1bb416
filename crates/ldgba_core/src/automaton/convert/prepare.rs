//! Normal forms the constructions start from: no ε-jumps, one start state, the acceptance
//! as a small DNF of `(Fin, Inf)` pairs, and the part of the automaton that accepting runs
//! end in.

use super::ConvertError;
use crate::automaton::model::{AccCond, Automaton, Edge, Guard, State};
use crate::automaton::sccs;

/// Most disjuncts the acceptance's DNF may have (each becomes a copy of the automaton).
pub const MAX_DISJUNCTS: usize = 256;

/// Whether some letter enables both guards.
pub fn overlap(a: &Guard, b: &Guard) -> bool {
    a.cubes
        .iter()
        .any(|x| b.cubes.iter().any(|y| x.and(y).is_some()))
}

/// Whether no letter enables two of a state's edges.
pub fn deterministic_state(s: &State) -> bool {
    s.epsilon.is_empty()
        && s.edges.iter().enumerate().all(|(i, a)| {
            s.edges[i + 1..]
                .iter()
                .all(|b| !overlap(&a.guard, &b.guard))
        })
}

/// The same language without ε-jumps and with exactly one start state.
///
/// A jump `q → p` is replaced by copies of the letter edges of every state ε-reachable from
/// `q` (a run `q -ε-> p -a-> r` is the step `q -a-> r`). Several start states get a fresh
/// start state carrying the union of their (folded) edges; it has no incoming edge, so the
/// marks it copies are seen at most once and cannot change acceptance.
///
/// Folding can copy many edges; more than `max_edges` in all is a state-limit error.
pub fn epsilon_free_single_start(
    aut: &Automaton,
    max_edges: u64,
    limit: usize,
) -> Result<Automaton, ConvertError> {
    let n = aut.states.len();
    let mut out = aut.clone();
    let mut total = 0u64;
    if aut.num_epsilon_edges() > 0 {
        for (q, st) in out.states.iter_mut().enumerate() {
            let mut seen = vec![false; n];
            seen[q] = true;
            let mut stack = aut.states[q].epsilon.clone();
            let mut edges = aut.states[q].edges.clone();
            while let Some(p) = stack.pop() {
                if std::mem::replace(&mut seen[p as usize], true) {
                    continue;
                }
                edges.extend(aut.states[p as usize].edges.iter().cloned());
                stack.extend(aut.states[p as usize].epsilon.iter().copied());
                total += aut.states[p as usize].edges.len() as u64 + 1;
                if total > max_edges {
                    return Err(ConvertError::StateLimit { limit });
                }
            }
            st.edges = dedup_edges(edges);
            st.epsilon.clear();
        }
    }
    let mut starts = out.initial.clone();
    starts.sort_unstable();
    starts.dedup();
    match starts.len() {
        0 => {
            out.states.push(State::default());
            out.initial = vec![n as u32];
        }
        1 => out.initial = starts,
        _ => {
            let edges = starts
                .iter()
                .flat_map(|&q| out.states[q as usize].edges.clone())
                .collect();
            out.states.push(State {
                name: None,
                edges: dedup_edges(edges),
                epsilon: Vec::new(),
            });
            out.initial = vec![n as u32];
        }
    }
    Ok(out)
}

/// Drop repeated `(target, marks, guard)` edges.
fn dedup_edges(edges: Vec<Edge>) -> Vec<Edge> {
    let mut out: Vec<Edge> = Vec::with_capacity(edges.len());
    for e in edges {
        if !e.guard.is_false() && !out.contains(&e) {
            out.push(e);
        }
    }
    out
}

/// The acceptance as `(fin, inf)` pairs, bounded in size: contradictory pairs (a set both
/// finitely and infinitely often) and pairs implied by another are dropped.
pub fn small_dnf(c: &AccCond) -> Result<Vec<(u64, u64)>, ConvertError> {
    let too_large = || ConvertError::AcceptanceTooLarge {
        limit: MAX_DISJUNCTS,
    };
    let v: Vec<(u64, u64)> = match c {
        AccCond::True => vec![(0, 0)],
        AccCond::False => vec![],
        AccCond::Inf(i) => vec![(0, 1u64 << (i & 63))],
        AccCond::Fin(i) => vec![(1u64 << (i & 63), 0)],
        AccCond::Or(a, b) => {
            let mut v = small_dnf(a)?;
            v.extend(small_dnf(b)?);
            v
        }
        AccCond::And(a, b) => {
            let (x, y) = (small_dnf(a)?, small_dnf(b)?);
            if x.len().saturating_mul(y.len()) > MAX_DISJUNCTS * MAX_DISJUNCTS {
                return Err(too_large());
            }
            x.iter()
                .flat_map(|&(f1, i1)| y.iter().map(move |&(f2, i2)| (f1 | f2, i1 | i2)))
                .collect()
        }
    };
    let mut v: Vec<(u64, u64)> = v.into_iter().filter(|&(f, i)| f & i == 0).collect();
    v.sort_unstable_by_key(|&(f, i)| (f.count_ones() + i.count_ones(), f, i));
    v.dedup();
    // (f1, i1) ⊆ (f2, i2) componentwise: disjunct 2 asks more, so disjunct 1 covers it.
    let mut kept: Vec<(u64, u64)> = Vec::with_capacity(v.len());
    for (f, i) in v {
        if !kept.iter().any(|&(kf, ki)| kf & !f == 0 && ki & !i == 0) {
            kept.push((f, i));
        }
    }
    if kept.len() > MAX_DISJUNCTS {
        return Err(too_large());
    }
    Ok(kept)
}

/// The DNF with the sets that mark no edge resolved: `Fin` of such a set holds, `Inf` of it
/// fails (its disjunct is dropped).
pub fn restrict_to_used(dnf: Vec<(u64, u64)>, aut: &Automaton) -> Vec<(u64, u64)> {
    let used = aut
        .states
        .iter()
        .flat_map(|s| s.edges.iter())
        .fold(0u64, |m, e| m | e.marks);
    let v: Vec<(u64, u64)> = dnf
        .into_iter()
        .filter(|&(_, inf)| inf & !used == 0)
        .map(|(fin, inf)| (fin & used, inf))
        .collect();
    let mut kept: Vec<(u64, u64)> = Vec::with_capacity(v.len());
    for (f, i) in v {
        if !kept.iter().any(|&(kf, ki)| kf & !f == 0 && ki & !i == 0) {
            kept.retain(|&(kf, ki)| !(f & !kf == 0 && i & !ki == 0));
            kept.push((f, i));
        }
    }
    kept
}

/// States where an accepting run may stay forever, closed under successors: every state of
/// a strongly connected component that holds a cycle avoiding some disjunct's Fin sets and
/// seeing all of its Inf sets, and everything reachable from one. Every accepting run of an
/// ε-free automaton ends inside this part.
pub fn accepting_part(aut: &Automaton, dnf: &[(u64, u64)]) -> Vec<bool> {
    let n = aut.states.len();
    let mut seed = vec![false; n];
    for &(fin, inf) in dnf {
        let keep = |e: &Edge| e.marks & fin == 0;
        let comp = sccs(n, |v| {
            aut.states[v]
                .edges
                .iter()
                .filter(|e| keep(e))
                .map(|e| e.target as usize)
                .collect::<Vec<_>>()
        });
        let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut seen = vec![0u64; ncomp];
        let mut cyclic = vec![false; ncomp];
        for (v, st) in aut.states.iter().enumerate() {
            for e in st.edges.iter().filter(|e| keep(e)) {
                if comp[e.target as usize] == comp[v] {
                    seen[comp[v]] |= e.marks;
                    cyclic[comp[v]] = true;
                }
            }
        }
        for v in 0..n {
            seed[v] |= cyclic[comp[v]] && seen[comp[v]] & inf == inf;
        }
    }
    let mut stack: Vec<usize> = (0..n).filter(|&v| seed[v]).collect();
    while let Some(v) = stack.pop() {
        for e in &aut.states[v].edges {
            let t = e.target as usize;
            if !seed[t] {
                seed[t] = true;
                stack.push(t);
            }
        }
    }
    seed
}
