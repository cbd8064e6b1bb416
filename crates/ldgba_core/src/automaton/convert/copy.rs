//! The limit-deterministic copy construction, for automata whose accepting part is
//! deterministic (deterministic and limit-deterministic automata with any Emerson–Lei
//! acceptance: parity, Rabin, Streett, DNF).
//!
//! With the acceptance in DNF `⋁_i (⋀_{f∈F_i} Fin(f) ∧ ⋀_{j} Inf(I_i[j]))`, the result is
//! * the initial part: the subset construction of the input, without marks (`subset.rs`;
//!   for a deterministic input, the input itself);
//! * for each disjunct i, an accepting copy of the accepting part D (see
//!   [`super::prepare::accepting_part`]) entered by an ε-jump from every subset holding the
//!   state: edges carrying a set of F_i are removed, and an edge is put in set j when
//!   it carries `I_i[j]`; sets `|I_i| .. K` mark every edge of copy i (K = max_i |I_i|, at
//!   least 1), so that copy i is accepting exactly when its own Inf sets are.
//!
//! Language: an accepting run of the input is, from some point on, inside D (D holds every
//! component an accepting run can end in and is closed under successors) and sees no set of
//! some F_i; the subset reached at that point holds the run's state, and jumping into copy i
//! there follows the same run and sees all I_i sets infinitely often, i.e. all K sets.
//! Conversely a run that ends in copy i follows an input run (the subsets hold exactly the
//! states the input can be in) that from the jump on avoids F_i and sees every `I_i[j]`
//! infinitely often.
//!
//! Limit-determinism: the copies hold every marked edge and every ε-target, are closed under
//! successors (D is), and are deterministic because D is and removing edges keeps that; the
//! initial part has no marks, is deterministic, and no edge into it leaves a copy. For an
//! input that is only limit-deterministic, D lies in its deterministic part, which is why the
//! copies are built from D and never from the nondeterministic rest.

use super::subset::SubsetPart;
use super::Mutation;
use crate::automaton::model::{Automaton, Edge, State};

/// Sets `i` of `mask`, lowest first.
fn set_bits(mut mask: u64) -> Vec<u32> {
    let mut v = Vec::new();
    while mask != 0 {
        v.push(mask.trailing_zeros());
        mask &= mask - 1;
    }
    v
}

/// Number of generalized Büchi sets of the result: the most Inf sets of a disjunct, at least 1.
pub fn sets_needed(dnf: &[(u64, u64)]) -> u32 {
    dnf.iter()
        .map(|&(_, inf)| inf.count_ones())
        .max()
        .unwrap_or(0)
        .max(1)
}

/// Build the copies behind the deterministic initial part `part` (the caller checked that D
/// is deterministic and the size fits).
pub fn build(
    aut: &Automaton,
    dnf: &[(u64, u64)],
    in_d: &[bool],
    part: &SubsetPart,
    mutation: Mutation,
) -> Automaton {
    let n = aut.states.len();
    let k = sets_needed(dnf);
    let all = if k >= 64 { u64::MAX } else { (1u64 << k) - 1 };
    let mut out = super::subset::initial_automaton(aut, part, k);
    let members: Vec<usize> = (0..n).filter(|&q| in_d[q]).collect();
    // Jumps of subset s: to the copies of its members in D (numbered below).
    let mut jumps_of: Vec<Vec<(usize, usize)>> = vec![Vec::new(); n];
    let mut id = vec![u32::MAX; n];
    for (i, &(fin, inf)) in dnf.iter().enumerate() {
        let base = out.states.len() as u32;
        for (r, &q) in members.iter().enumerate() {
            id[q] = base + r as u32;
        }
        let order = set_bits(inf);
        let pad = if mutation == Mutation::SkipPadding {
            0
        } else {
            all & !1u64
                .checked_shl(order.len() as u32)
                .map_or(u64::MAX, |b| b - 1)
        };
        for &q in &members {
            let st = &aut.states[q];
            let edges = st
                .edges
                .iter()
                .filter(|e| mutation == Mutation::KeepFinEdges || e.marks & fin == 0)
                .map(|e| {
                    let mut marks = pad;
                    for (j, &s) in order.iter().enumerate() {
                        if e.marks >> s & 1 == 1 {
                            marks |= 1 << j;
                        }
                    }
                    Edge {
                        target: id[e.target as usize],
                        guard: e.guard.clone(),
                        marks,
                    }
                })
                .collect();
            let label = st.name.clone().unwrap_or_else(|| q.to_string());
            out.states.push(State {
                name: Some(format!("{label} #{i}")),
                edges,
                epsilon: Vec::new(),
            });
            jumps_of[q].push((i, id[q] as usize));
        }
    }
    for (s, m) in part.members.iter().enumerate() {
        for &q in m {
            for &(_, t) in &jumps_of[q as usize] {
                out.states[s].epsilon.push(t as u32);
            }
        }
    }
    out
}
