//! LDBA → deterministic parity → deterministic Rabin automaton (Esparza, Křetínský, Raskin,
//! Sickert, TACAS 2017).
//!
//! A DPA state is the subset S of initial-part states the LDBA may be in, and a list of the
//! deterministic-part states its runs may be in, oldest first (a ranking). On a letter, S
//! takes its subset successor; each listed state takes its unique successor; a state whose
//! successor is missing, or already taken by an older entry, dies; states newly entered from
//! S (by a letter edge or an ε-jump) join at the end. With ranks from 1, the transition's
//! priority is the least of 2i for an accepting move of rank i and 2i − 1 for a death at
//! rank i (2L + 1 when nothing happens), and a word is accepted iff the least priority seen
//! infinitely often is even: the oldest run that never dies keeps its rank from some point on.
//!
//! The parity condition becomes Rabin pairs (Fin(E_i) ∧ Inf(F_i)), i = 1..L: F_i holds the
//! transitions of priority 2i, E_i those of an odd priority below 2i.

use super::BaselineError;
use crate::automaton::{deterministic_part, AccCond, Automaton, Edge, Guard, State};
use crate::translate::bdd::{Bdd, Ref, FALSE, TRUE};
use rustc_hash::FxHashMap;

/// Largest number of APs whose letters the construction enumerates.
pub const MAX_APS: usize = 14;

/// A DPA state: sorted initial-part subset, ranked deterministic-part states.
type Key = (Vec<u32>, Vec<u32>);

struct Ldba<'a> {
    aut: &'a Automaton,
    in_d: Vec<bool>,
}

impl Ldba<'_> {
    /// The ε-closure of initial-part states inside the initial part, and the
    /// deterministic-part states that closure jumps to.
    fn close(&self, states: impl IntoIterator<Item = u32>, entered: &mut Vec<u32>) -> Vec<u32> {
        let mut seen: Vec<u32> = Vec::new();
        let mut stack: Vec<u32> = states.into_iter().collect();
        while let Some(q) = stack.pop() {
            if self.in_d[q as usize] {
                entered.push(q);
                continue;
            }
            if seen.contains(&q) {
                continue;
            }
            seen.push(q);
            stack.extend(self.aut.states[q as usize].epsilon.iter().copied());
        }
        seen.sort_unstable();
        seen
    }

    fn start(&self) -> Key {
        let mut entered = Vec::new();
        let s = self.close(self.aut.initial.iter().copied(), &mut entered);
        entered.sort_unstable();
        entered.dedup();
        (s, entered)
    }

    /// Successor key and priority (0 = no event) on `letter`.
    fn step(&self, key: &Key, letter: u64, k: u64) -> (Key, u32) {
        let (subset, ranking) = key;
        let mut priority = u32::MAX;
        let mut list: Vec<u32> = Vec::with_capacity(ranking.len() + 2);
        for (r, &q) in ranking.iter().enumerate() {
            let rank = r as u32 + 1;
            match self.aut.successors(q, letter).next() {
                Some((t, marks)) if !list.contains(&t) => {
                    if marks & k != 0 {
                        priority = priority.min(2 * rank);
                    }
                    list.push(t);
                }
                _ => priority = priority.min(2 * rank - 1),
            }
        }
        let mut targets: Vec<u32> = Vec::new();
        for &q in subset {
            targets.extend(self.aut.successors(q, letter).map(|(t, _)| t));
        }
        let mut entered = Vec::new();
        let next = self.close(targets, &mut entered);
        entered.sort_unstable();
        entered.dedup();
        for t in entered {
            if !list.contains(&t) {
                list.push(t);
            }
        }
        (
            (next, list),
            if priority == u32::MAX { 0 } else { priority },
        )
    }
}

/// The guard holding exactly the letters (over `n` APs) whose bit is set in `table`.
fn guard_of(bdd: &mut Bdd, table: &[bool], n: usize) -> Guard {
    fn build(bdd: &mut Bdd, table: &[bool], var: u32, n: u32, base: usize) -> Ref {
        if var == n {
            return if table[base] { TRUE } else { FALSE };
        }
        let lo = build(bdd, table, var + 1, n, base);
        let hi = build(bdd, table, var + 1, n, base | 1 << var);
        let v = bdd.ithvar(var);
        bdd.ite(v, hi, lo)
    }
    let f = build(bdd, table, 0, n as u32, 0);
    let mut g = Guard {
        cubes: bdd
            .isop(f)
            .into_iter()
            .map(|(care, value)| crate::automaton::Cube { care, value })
            .collect(),
    };
    g.simplify();
    g
}

/// A deterministic Rabin automaton for the language of a limit-deterministic Büchi
/// automaton (one acceptance set; see [`super::degeneralize`] for generalized ones).
pub fn ldba_to_dra(aut: &Automaton, max_states: usize) -> Result<Automaton, BaselineError> {
    let in_d = deterministic_part(aut).ok_or(BaselineError::NotLimitDeterministic)?;
    if aut.num_sets != 1 {
        return Err(BaselineError::NotBuchi(aut.num_sets));
    }
    let n = aut.aps.len();
    if n > MAX_APS {
        return Err(BaselineError::TooManyAps {
            count: n,
            limit: MAX_APS,
        });
    }
    let ldba = Ldba { aut, in_d };
    let mut keys: Vec<Key> = vec![ldba.start()];
    let mut index: FxHashMap<Key, u32> = FxHashMap::default();
    index.insert(keys[0].clone(), 0);
    // Per DPA state, per letter: (target, priority).
    let mut moves: Vec<Vec<(u32, u32)>> = Vec::new();
    let mut ranks = 0usize;
    let mut i = 0;
    while i < keys.len() {
        ranks = ranks.max(keys[i].1.len());
        let mut row = Vec::with_capacity(1 << n);
        for letter in 0..1u64 << n {
            let (key, priority) = ldba.step(&keys[i], letter, 1);
            let dead = key.0.is_empty() && key.1.is_empty();
            let t = if dead {
                u32::MAX
            } else if let Some(&t) = index.get(&key) {
                t
            } else {
                if keys.len() >= max_states {
                    return Err(BaselineError::StateLimit { limit: max_states });
                }
                let t = keys.len() as u32;
                index.insert(key.clone(), t);
                keys.push(key);
                t
            };
            row.push((t, priority));
        }
        moves.push(row);
        i += 1;
    }
    let pairs = ranks as u32;
    if 2 * pairs > 64 {
        return Err(BaselineError::TooManyPairs(pairs));
    }
    let marks_of = |p: u32| -> u64 {
        let mut m = 0u64;
        if p == 0 {
            return 0;
        }
        for pair in 1..=pairs {
            if p == 2 * pair {
                m |= 1 << (2 * (pair - 1) + 1);
            }
            if p % 2 == 1 && p < 2 * pair {
                m |= 1 << (2 * (pair - 1));
            }
        }
        m
    };
    let mut bdd = Bdd::new();
    let mut states = Vec::with_capacity(keys.len());
    for row in &moves {
        let mut groups: Vec<((u32, u32), Vec<bool>)> = Vec::new();
        for (letter, &(t, p)) in row.iter().enumerate() {
            if t == u32::MAX {
                continue;
            }
            let slot = match groups.iter().position(|g| g.0 == (t, p)) {
                Some(s) => s,
                None => {
                    groups.push(((t, p), vec![false; 1 << n]));
                    groups.len() - 1
                }
            };
            groups[slot].1[letter] = true;
        }
        let edges = groups
            .into_iter()
            .map(|((t, p), table)| Edge {
                target: t,
                guard: guard_of(&mut bdd, &table, n),
                marks: marks_of(p),
            })
            .collect();
        states.push(State {
            name: None,
            edges,
            epsilon: Vec::new(),
        });
    }
    let mut acceptance: Option<AccCond> = None;
    for pair in 0..pairs {
        let c = AccCond::And(
            Box::new(AccCond::Fin(2 * pair)),
            Box::new(AccCond::Inf(2 * pair + 1)),
        );
        acceptance = Some(match acceptance {
            None => c,
            Some(a) => AccCond::Or(Box::new(a), Box::new(c)),
        });
    }
    Ok(Automaton {
        aps: aut.aps.clone(),
        states,
        initial: vec![0],
        num_sets: 2 * pairs,
        acceptance: acceptance.unwrap_or(AccCond::False),
        acc_name: Some(format!("Rabin {pairs}")),
        name: aut.name.clone(),
    })
}
