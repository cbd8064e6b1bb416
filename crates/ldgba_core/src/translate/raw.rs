//! The translator's working automaton: guards are BDDs over the AP variables, so that
//! reductions can intersect and compare them exactly.

use super::bdd::{Bdd, Ref, FALSE};
use crate::automaton::{AccCond, Automaton, Cube, Edge, Guard, State};

/// A guarded edge; `guard` is a BDD over AP variables only.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RawEdge {
    /// Letters enabling the edge.
    pub guard: Ref,
    /// Target state.
    pub target: u32,
    /// Acceptance marks.
    pub marks: u64,
}

/// A state of the working automaton.
#[derive(Clone, Debug, Default)]
pub struct RawState {
    /// In the deterministic accepting part Q_D.
    pub det: bool,
    /// Letter edges (guards of a Q_D state are pairwise disjoint).
    pub edges: Vec<RawEdge>,
    /// ε-jump targets (only from Q_N).
    pub eps: Vec<u32>,
}

/// The working automaton.
#[derive(Clone, Debug, Default)]
pub struct Raw {
    /// States; unused ones are dropped by [`Raw::compact`].
    pub states: Vec<RawState>,
    /// Start state.
    pub initial: u32,
    /// Number of generalized Büchi sets.
    pub num_sets: u32,
}

impl Raw {
    /// Mask of all acceptance sets.
    pub fn all_sets(&self) -> u64 {
        if self.num_sets >= 64 {
            u64::MAX
        } else {
            (1u64 << self.num_sets) - 1
        }
    }

    /// Add an edge, merging its guard into an existing edge with the same target and marks.
    pub fn add_edge(bdd: &mut Bdd, edges: &mut Vec<RawEdge>, guard: Ref, target: u32, marks: u64) {
        if guard == FALSE {
            return;
        }
        if let Some(e) = edges
            .iter_mut()
            .find(|e| e.target == target && e.marks == marks)
        {
            e.guard = bdd.or(e.guard, guard);
        } else {
            edges.push(RawEdge {
                guard,
                target,
                marks,
            });
        }
    }

    /// Keep only the states reachable from the start, renumbered in BFS order.
    pub fn compact(&mut self) {
        let n = self.states.len();
        let mut order = vec![u32::MAX; n];
        let mut queue = vec![self.initial];
        order[self.initial as usize] = 0;
        let mut i = 0;
        while i < queue.len() {
            let q = queue[i] as usize;
            i += 1;
            let st = &self.states[q];
            let targets: Vec<u32> = st
                .eps
                .iter()
                .copied()
                .chain(st.edges.iter().map(|e| e.target))
                .collect();
            for t in targets {
                if order[t as usize] == u32::MAX {
                    order[t as usize] = queue.len() as u32;
                    queue.push(t);
                }
            }
        }
        let mut states = Vec::with_capacity(queue.len());
        for &q in &queue {
            let mut st = std::mem::take(&mut self.states[q as usize]);
            for e in &mut st.edges {
                e.target = order[e.target as usize];
            }
            for t in &mut st.eps {
                *t = order[*t as usize];
            }
            st.eps.sort_unstable();
            st.eps.dedup();
            states.push(st);
        }
        self.states = states;
        self.initial = 0;
    }

    /// Convert to the public model, turning guards into irredundant cube covers.
    pub fn to_automaton(&self, bdd: &mut Bdd, aps: Vec<String>) -> Automaton {
        let mut aut = Automaton::new(aps, self.num_sets);
        aut.acceptance = AccCond::generalized_buchi(self.num_sets);
        aut.initial = vec![self.initial];
        for st in &self.states {
            let edges = st
                .edges
                .iter()
                .map(|e| Edge {
                    target: e.target,
                    marks: e.marks,
                    guard: Guard {
                        cubes: bdd
                            .isop(e.guard)
                            .into_iter()
                            .map(|(care, value)| Cube { care, value })
                            .collect(),
                    },
                })
                .collect();
            aut.states.push(State {
                name: None,
                edges,
                epsilon: st.eps.clone(),
            });
        }
        aut
    }
}
