//! LDGBA → LDBA: the counter construction, applied to the deterministic part only.
//!
//! A state (q, i) of the deterministic part waits for set i; an edge seeing sets i, i+1, …
//! advances the counter past all of them, and the edge that completes the round (passes
//! the last set) carries the single Büchi mark. The initial part and the ε-jumps are kept,
//! jumps entering with counter 0, so the result is limit-deterministic again.

use super::BaselineError;
use crate::automaton::{deterministic_part, is_limit_deterministic};
use crate::automaton::{AccCond, Automaton, Edge, State};

/// The counter after reading `marks` with counter `i` of `k`, and whether a round completed.
fn advance(i: u32, k: u32, marks: u64) -> (u32, bool) {
    let mut j = i;
    while j < k && marks >> j & 1 == 1 {
        j += 1;
    }
    if j == k {
        (0, true)
    } else {
        (j, false)
    }
}

/// The single-set LDBA of a limit-deterministic generalized Büchi automaton.
pub fn degeneralize(aut: &Automaton) -> Result<Automaton, BaselineError> {
    if !is_limit_deterministic(aut) {
        return Err(BaselineError::NotLimitDeterministic);
    }
    let in_d = deterministic_part(aut).ok_or(BaselineError::NotLimitDeterministic)?;
    let k = aut.num_sets;
    if k <= 1 {
        let mut out = aut.clone();
        if k == 0 {
            // Every infinite run accepts, and limit-determinism made the automaton
            // deterministic: one set seen by every edge says the same.
            out.num_sets = 1;
            for s in &mut out.states {
                for e in &mut s.edges {
                    e.marks = 1;
                }
            }
        }
        out.acceptance = AccCond::Inf(0);
        out.acc_name = Some("Buchi".into());
        return Ok(out);
    }
    // Initial-part states keep one copy; deterministic-part states get k copies.
    let mut index = vec![u32::MAX; aut.states.len()];
    let mut next = 0u32;
    for (q, &d) in in_d.iter().enumerate() {
        index[q] = next;
        next += if d { k } else { 1 };
    }
    let id = |q: u32, i: u32| index[q as usize] + if in_d[q as usize] { i } else { 0 };
    let mut states: Vec<State> = Vec::with_capacity(next as usize);
    for (q, s) in aut.states.iter().enumerate() {
        let copies = if in_d[q] { k } else { 1 };
        for i in 0..copies {
            let edges = s
                .edges
                .iter()
                .map(|e| {
                    let (j, round) = if in_d[q] {
                        advance(i, k, e.marks)
                    } else {
                        (0, false)
                    };
                    Edge {
                        target: id(e.target, j),
                        guard: e.guard.clone(),
                        marks: u64::from(round),
                    }
                })
                .collect();
            let name = s.name.as_ref().map(|n| {
                if in_d[q] {
                    format!("{n} [{i}]")
                } else {
                    n.clone()
                }
            });
            states.push(State {
                name,
                edges,
                epsilon: s.epsilon.iter().map(|&t| id(t, 0)).collect(),
            });
        }
    }
    Ok(Automaton {
        aps: aut.aps.clone(),
        states,
        initial: aut.initial.iter().map(|&q| id(q, 0)).collect(),
        num_sets: 1,
        acceptance: AccCond::Inf(0),
        acc_name: Some("Buchi".into()),
        name: aut.name.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counter_skips_every_set_seen_at_once() {
        assert_eq!(advance(0, 3, 0b111), (0, true));
        assert_eq!(advance(0, 3, 0b011), (2, false));
        assert_eq!(advance(1, 3, 0b001), (1, false));
        assert_eq!(advance(2, 3, 0b100), (0, true));
    }
}
