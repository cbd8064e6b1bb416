//! Semi-determinization by the breakpoint construction (Courcoubetis–Yannakakis; the
//! generalized levels as in Seminator, Blahoudek–Duret-Lutz–Strejček, CAV 2020), for
//! automata whose accepting part is nondeterministic.
//!
//! Per disjunct i of the acceptance's DNF, `G_i` is the input without the edges carrying a
//! Fin set of i, with the Inf sets `I_i[0..m]` as generalized Büchi sets (none: every edge
//! counts, m = 1). The result is
//! * the initial part: the subset construction of the input, without marks (`subset.rs`);
//! * from each subset, for each of its states q in the accepting part, an ε-jump to `(i, {q}, ∅, 0)` of a
//!   deterministic component whose states `(i, P, Q, ℓ)` follow, on a letter, every
//!   `G_i`-run from the jump point (`P' = succ(P)`) and those that have seen set `I_i[ℓ]`
//!   since the last breakpoint (`Q' = succ(Q) ∪ succ_ℓ(P)`). When `Q' = P'` (a breakpoint)
//!   the edge is in set 0, `ℓ` moves on round robin and `Q'` is reset to ∅.
//!
//! Infinitely many breakpoints mean (König's lemma) a run from the jump point through every
//! level, i.e. an accepting run of `G_i`; conversely an accepting run of the input avoids
//! `F_i` from some point on, and the jump taken at the right state of it reaches infinitely
//! many breakpoints (the subset at that point holds the state). The result is Büchi (one set)
//! and limit-deterministic: the components are deterministic, closed, hold every mark and
//! every ε-target, and the initial part is deterministic too (cut-deterministic).

use rustc_hash::FxHashMap;

use super::bisim::{guard_of, guard_ref};
use super::subset::{initial_automaton, SubsetPart};
use super::{ConvertError, Mutation};
use crate::automaton::model::{Automaton, Cube, Edge, Guard, State};
use crate::translate::bdd::Bdd;

/// Most APs the edges leaving one subset state may mention (their letters are enumerated).
pub const MAX_SUPPORT: u32 = 12;

/// A component state: disjunct, sorted `P`, sorted `Q ⊆ P`, level.
type Key = (usize, Vec<u32>, Vec<u32>, u32);

struct Builder<'a> {
    aut: &'a Automaton,
    dnf: &'a [(u64, u64)],
    /// Per disjunct, the level masks (0: every edge counts).
    levels: Vec<Vec<u64>>,
    keys: Vec<Key>,
    index: FxHashMap<Key, u32>,
    /// Number of the first component state (after the initial part).
    base: usize,
    max_states: usize,
    work: u64,
    budget: u64,
    mutation: Mutation,
}

impl Builder<'_> {
    /// State number of a key (offset by the initial part), created on first use.
    fn id(&mut self, key: Key) -> Result<u32, ConvertError> {
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        if self.base + self.keys.len() >= self.max_states {
            return Err(ConvertError::StateLimit {
                limit: self.max_states,
            });
        }
        let i = (self.base + self.keys.len()) as u32;
        self.index.insert(key.clone(), i);
        self.keys.push(key);
        Ok(i)
    }

    /// The letter edges of a component state, as `(letter cube, target key, marks)`.
    fn moves(&mut self, key: &Key) -> Result<Vec<(Cube, Key, u64)>, ConvertError> {
        let (i, p, q, level) = key;
        let fin = self.dnf[*i].0;
        let live = |e: &&Edge| e.marks & fin == 0;
        let support = p
            .iter()
            .flat_map(|&s| self.aut.states[s as usize].edges.iter().filter(live))
            .fold(0u64, |m, e| {
                m | e.guard.cubes.iter().fold(0, |c, x| c | x.care)
            });
        if support.count_ones() > MAX_SUPPORT {
            return Err(ConvertError::TooManyLetters {
                count: support.count_ones(),
                limit: MAX_SUPPORT,
            });
        }
        let levels = &self.levels[*i];
        let lvl = levels[*level as usize % levels.len()];
        let bits: Vec<u32> = (0..64).filter(|b| support >> b & 1 == 1).collect();
        let mut out = Vec::new();
        for assignment in 0u64..1 << bits.len() {
            let letter = bits
                .iter()
                .enumerate()
                .fold(0u64, |l, (j, &b)| l | (assignment >> j & 1) << b);
            self.work += (p.len() + 1) as u64;
            if self.work > self.budget {
                return Err(ConvertError::StateLimit {
                    limit: self.max_states,
                });
            }
            let (mut np, mut nq) = (Vec::new(), Vec::new());
            for &s in p {
                for e in self.aut.states[s as usize].edges.iter().filter(live) {
                    if e.guard.matches(letter) {
                        np.push(e.target);
                        if lvl == 0 || e.marks & lvl != 0 || q.binary_search(&s).is_ok() {
                            nq.push(e.target);
                        }
                    }
                }
            }
            if np.is_empty() {
                continue;
            }
            np.sort_unstable();
            np.dedup();
            nq.sort_unstable();
            nq.dedup();
            let breakpoint = match self.mutation {
                Mutation::EarlyBreakpoint => !nq.is_empty(),
                _ => nq == np,
            };
            let (nq, next, marks) = if breakpoint {
                let keep = self.mutation == Mutation::NoReset;
                let nq = if keep { nq } else { Vec::new() };
                (nq, (level + 1) % levels.len() as u32, 1)
            } else {
                (nq, *level, 0)
            };
            let cube = Cube {
                care: support,
                value: letter,
            };
            out.push((cube, (*i, np, nq, next), marks));
        }
        Ok(out)
    }
}

/// A guard from letter cubes, as an irredundant cover.
fn cover(bdd: &mut Bdd, cubes: Vec<Cube>) -> Guard {
    let f = guard_ref(bdd, &Guard { cubes });
    guard_of(bdd, f)
}

/// The deterministic initial part, each subset jumping to `(i, {q}, ∅, 0)` for each of its
/// members q in the accepting part.
fn initial_part(
    b: &mut Builder<'_>,
    part: &SubsetPart,
    in_acc: &[bool],
) -> Result<Automaton, ConvertError> {
    let mut out = initial_automaton(b.aut, part, 1);
    for (s, m) in part.members.iter().enumerate() {
        for &q in m.iter().filter(|&&q| in_acc[q as usize]) {
            for i in 0..b.dnf.len() {
                let t = b.id((i, vec![q], Vec::new(), 0))?;
                out.states[s].epsilon.push(t);
            }
        }
    }
    Ok(out)
}

/// Build the semi-deterministic automaton (initial part, jumps, breakpoint components).
pub fn build(
    aut: &Automaton,
    dnf: &[(u64, u64)],
    in_acc: &[bool],
    part: &SubsetPart,
    max_states: usize,
    mutation: Mutation,
) -> Result<Automaton, ConvertError> {
    let levels = dnf
        .iter()
        .map(|&(_, inf)| {
            let v: Vec<u64> = (0..64)
                .filter(|b| inf >> b & 1 == 1)
                .map(|b| 1u64 << b)
                .collect();
            if v.is_empty() {
                vec![0]
            } else {
                v
            }
        })
        .collect();
    let mut b = Builder {
        aut,
        dnf,
        levels,
        keys: Vec::new(),
        index: FxHashMap::default(),
        base: part.members.len(),
        max_states,
        work: 0,
        budget: crate::translate::work_budget(max_states),
        mutation,
    };
    let mut out = initial_part(&mut b, part, in_acc)?;
    let mut bdd = Bdd::new();
    let mut next = 0;
    while next < b.keys.len() {
        let key = b.keys[next].clone();
        next += 1;
        let mut groups: Vec<((u32, u64), Vec<Cube>)> = Vec::new();
        for (cube, target, marks) in b.moves(&key)? {
            let t = b.id(target)?;
            match groups.iter_mut().find(|g| g.0 == (t, marks)) {
                Some(g) => g.1.push(cube),
                None => groups.push(((t, marks), vec![cube])),
            }
        }
        let edges = groups
            .into_iter()
            .map(|((target, marks), cubes)| Edge {
                target,
                guard: cover(&mut bdd, cubes),
                marks,
            })
            .collect();
        let (i, p, q, l) = &key;
        out.states.push(State {
            name: Some(format!("#{i} {p:?} {q:?} {l}")),
            edges,
            epsilon: Vec::new(),
        });
    }
    Ok(out)
}
