//! The deterministic initial part of a conversion: the subset construction of the (ε-free)
//! input from its start state, without marks.
//!
//! Why not the input itself: a product resolves the automaton's nondeterminism step by step,
//! without seeing the future, so a nondeterministic letter edge into the accepting part is a
//! commitment the learner may have to make too early (an NBA for `GF p | GF !p` that picks
//! its disjunct at the first step gives 0.5 on an MDP whose coin decides after that step,
//! where 1 is right). With a deterministic initial part every choice is an ε-jump, which can
//! always be delayed: from the subset S the jumps of every state of S are available, so the
//! learner jumps once the run it follows has reached the point where it would have jumped.

use rustc_hash::FxHashMap;

use super::bisim::{guard_of, guard_ref};
use super::breakpoint::MAX_SUPPORT;
use super::prepare::deterministic_state;
use super::ConvertError;
use crate::automaton::model::{Automaton, Cube, Edge, Guard, State};
use crate::translate::bdd::Bdd;

/// The subset states (sorted members) and their letter edges between subsets (no marks).
pub struct SubsetPart {
    /// Members of each subset state; subset 0 is the start state.
    pub members: Vec<Vec<u32>>,
    /// Letter edges of each subset state, targets numbered as subsets.
    pub edges: Vec<Vec<Edge>>,
}

/// Subset construction from the start state, at most `max_states` subsets.
///
/// Letters are enumerated for subsets of several states (or one nondeterministic state); more
/// than `budget` state-letter steps in all is a state-limit error.
pub fn build(aut: &Automaton, max_states: usize, budget: u64) -> Result<SubsetPart, ConvertError> {
    let start = vec![aut.initial.first().copied().unwrap_or(0)];
    let mut members = vec![start.clone()];
    let mut index: FxHashMap<Vec<u32>, u32> = FxHashMap::default();
    index.insert(start, 0);
    let mut edges = Vec::new();
    let mut bdd = Bdd::new();
    let mut next = 0;
    let mut work = 0u64;
    while next < members.len() {
        let s = members[next].clone();
        next += 1;
        let moves = successors(aut, &s, &mut bdd, &mut work)?;
        if work > budget {
            return Err(ConvertError::StateLimit { limit: max_states });
        }
        let mut out = Vec::with_capacity(moves.len());
        for (targets, guard) in moves {
            let t = match index.get(&targets) {
                Some(&t) => t,
                None => {
                    if members.len() >= max_states {
                        return Err(ConvertError::StateLimit { limit: max_states });
                    }
                    let t = members.len() as u32;
                    index.insert(targets.clone(), t);
                    members.push(targets);
                    t
                }
            };
            out.push(Edge {
                target: t,
                guard,
                marks: 0,
            });
        }
        edges.push(out);
    }
    Ok(SubsetPart { members, edges })
}

/// The letter successors of a subset, as (sorted target subset, guard) pairs.
fn successors(
    aut: &Automaton,
    s: &[u32],
    bdd: &mut Bdd,
    work: &mut u64,
) -> Result<Vec<(Vec<u32>, Guard)>, ConvertError> {
    if let [q] = s {
        let st = &aut.states[*q as usize];
        if deterministic_state(st) {
            // One state with disjoint guards: its edges as they are.
            return Ok(st
                .edges
                .iter()
                .map(|e| (vec![e.target], e.guard.clone()))
                .collect());
        }
    }
    let support = s
        .iter()
        .flat_map(|&q| aut.states[q as usize].edges.iter())
        .fold(0u64, |m, e| {
            m | e.guard.cubes.iter().fold(0, |c, x| c | x.care)
        });
    if support.count_ones() > MAX_SUPPORT {
        return Err(ConvertError::TooManyLetters {
            count: support.count_ones(),
            limit: MAX_SUPPORT,
        });
    }
    let bits: Vec<u32> = (0..64).filter(|b| support >> b & 1 == 1).collect();
    let mut groups: Vec<(Vec<u32>, Vec<Cube>)> = Vec::new();
    *work += (s.len() as u64 + 1) << bits.len();
    for assignment in 0u64..1 << bits.len() {
        let letter = bits
            .iter()
            .enumerate()
            .fold(0u64, |l, (j, &b)| l | (assignment >> j & 1) << b);
        let mut targets: Vec<u32> = s
            .iter()
            .flat_map(|&q| aut.successors(q, letter).map(|(t, _)| t))
            .collect();
        if targets.is_empty() {
            continue;
        }
        targets.sort_unstable();
        targets.dedup();
        let cube = Cube {
            care: support,
            value: letter,
        };
        match groups.iter_mut().find(|g| g.0 == targets) {
            Some(g) => g.1.push(cube),
            None => groups.push((targets, vec![cube])),
        }
    }
    Ok(groups
        .into_iter()
        .map(|(targets, cubes)| {
            let f = guard_ref(bdd, &Guard { cubes });
            (targets, guard_of(bdd, f))
        })
        .collect())
}

/// An automaton whose states are the subset states (no marks, no jumps yet), `k` sets.
pub fn initial_automaton(aut: &Automaton, part: &SubsetPart, k: u32) -> Automaton {
    let mut out = Automaton::new(aut.aps.clone(), k);
    out.name = aut.name.clone();
    out.initial = vec![0];
    out.states = part
        .members
        .iter()
        .zip(&part.edges)
        .map(|(m, edges)| State {
            name: match m[..] {
                [q] => aut.states[q as usize].name.clone(),
                _ => Some(format!("{m:?}")),
            },
            edges: edges.clone(),
            epsilon: Vec::new(),
        })
        .collect();
    out
}
