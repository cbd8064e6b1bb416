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
    let mut succ: Vec<Vec<(usize, u64, bool)>> = vec![Vec::new(); n * len];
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
            out.push((id(t as usize, p), 0, false));
        }
        let l = letter(p);
        for e in &st.edges {
            if e.guard.matches(l) {
                out.push((id(e.target as usize, next_pos(p)), e.marks, true));
            }
        }
        for &(w, _, _) in &out {
            if !seen[w] {
                seen[w] = true;
                stack.push(w);
            }
        }
        succ[v] = out;
    }
    // For each disjunct (Fin-sets, Inf-sets) of the acceptance condition: drop the edges
    // carrying a Fin-set, and look for a reachable SCC inside the cycle part that reads at
    // least one letter (ε-only cycles are not runs) and whose edges see every Inf-set.
    let total = n * len;
    aut.acceptance.to_dnf().into_iter().any(|(fin, inf)| {
        let keep = |m: u64| m & fin == 0;
        let comp = crate::automaton::structure::sccs(total, |v| {
            succ[v]
                .iter()
                .filter(|e| keep(e.1))
                .map(|e| e.0)
                .collect::<Vec<_>>()
        });
        let mut seen_marks = vec![0u64; total];
        let mut reads = vec![false; total];
        for v in 0..total {
            if !seen[v] {
                continue;
            }
            for &(w, m, letter) in &succ[v] {
                if keep(m) && comp[v] == comp[w] {
                    seen_marks[comp[v]] |= m;
                    reads[comp[v]] |= letter;
                }
            }
        }
        (0..total).any(|v| {
            seen[v] && v % len >= prefix.len() && reads[comp[v]] && seen_marks[comp[v]] & inf == inf
        })
    })
}
