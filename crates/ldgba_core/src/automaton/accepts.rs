//! Acceptance of ultimately periodic words `prefix · loop^ω` by (nondeterministic) automata.

use super::model::Automaton;

/// Whether the automaton accepts `prefix · cycle^ω` (letters are AP bitmasks, `cycle` non-empty).
///
/// Builds the product of the automaton with the lasso (ε-jumps keep the position) and looks
/// for a reachable strongly connected part inside the cycle whose edges satisfy the acceptance.
pub fn accepts_lasso(aut: &Automaton, prefix: &[u64], cycle: &[u64]) -> bool {
    assert!(
        !cycle.is_empty(),
        "the loop of a lasso word must not be empty"
    );
    let n = aut.states.len();
    let len = prefix.len() + cycle.len();
    let next_pos = |p: usize| if p + 1 < len { p + 1 } else { prefix.len() };
    let letter = |p: usize| {
        if p < prefix.len() {
            prefix[p]
        } else {
            cycle[p - prefix.len()]
        }
    };
    let id = |q: usize, p: usize| q * len + p;
    // Product edges: (target node, marks).
    let mut succ: Vec<Vec<(usize, u64)>> = vec![Vec::new(); n * len];
    let mut seen = vec![false; n * len];
    let mut stack: Vec<usize> = Vec::new();
    for &q in &aut.initial {
        let v = id(q as usize, 0);
        if !seen[v] {
            seen[v] = true;
            stack.push(v);
        }
    }
    while let Some(v) = stack.pop() {
        let (q, p) = (v / len, v % len);
        let st = &aut.states[q];
        let mut out = Vec::new();
        for &t in &st.epsilon {
            out.push((id(t as usize, p), 0));
        }
        let l = letter(p);
        for e in &st.edges {
            if e.guard.matches(l) {
                out.push((id(e.target as usize, next_pos(p)), e.marks));
            }
        }
        for &(w, _) in &out {
            if !seen[w] {
                seen[w] = true;
                stack.push(w);
            }
        }
        succ[v] = out;
    }
    // SCCs of the reachable product; an SCC counts when it is inside the cycle part and the
    // union of marks on its internal edges satisfies the acceptance condition.
    let comp = crate::automaton::sccs(n * len, |v| succ[v].iter().map(|e| e.0));
    let mut inf = vec![0u64; n * len];
    let mut nontrivial = vec![false; n * len];
    for v in 0..n * len {
        if !seen[v] {
            continue;
        }
        for &(w, m) in &succ[v] {
            if comp[v] == comp[w] {
                inf[comp[v]] |= m;
                nontrivial[comp[v]] = true;
            }
        }
    }
    (0..n * len).any(|v| {
        seen[v]
            && v % len >= prefix.len()
            && nontrivial[comp[v]]
            && aut.acceptance.holds(inf[comp[v]])
    })
}
