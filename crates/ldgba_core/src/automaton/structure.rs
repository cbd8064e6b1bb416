//! Graph structure: strongly connected components and the limit-determinism check.

use super::model::Automaton;

/// Tarjan's SCC decomposition (iterative); returns the component index of every vertex.
///
/// Components are numbered in reverse topological order (a component's successors have
/// smaller or equal numbers).
pub fn sccs<I, F>(n: usize, mut succ: F) -> Vec<usize>
where
    F: FnMut(usize) -> I,
    I: IntoIterator<Item = usize>,
{
    const UNSET: usize = usize::MAX;
    let mut index = vec![UNSET; n];
    let mut low = vec![0usize; n];
    let mut comp = vec![UNSET; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<usize> = Vec::new();
    let mut next_index = 0usize;
    let mut next_comp = 0usize;
    let mut adj: Vec<Option<Vec<usize>>> = vec![None; n];
    for root in 0..n {
        if index[root] != UNSET {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = next_index;
        low[root] = next_index;
        next_index += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut i)) = call.last_mut() {
            let list = adj[v].get_or_insert_with(|| succ(v).into_iter().collect());
            if *i < list.len() {
                let w = list[*i];
                *i += 1;
                if index[w] == UNSET {
                    index[w] = next_index;
                    low[w] = next_index;
                    next_index += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    call.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                call.pop();
                if let Some(&(u, _)) = call.last() {
                    low[u] = low[u].min(low[v]);
                }
                if low[v] == index[v] {
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        comp[w] = next_comp;
                        if w == v {
                            break;
                        }
                    }
                    next_comp += 1;
                }
                adj[v] = None;
            }
        }
    }
    comp
}

/// Whether two guards share a letter.
fn overlap(a: &super::Guard, b: &super::Guard) -> bool {
    a.cubes
        .iter()
        .any(|x| b.cubes.iter().any(|y| x.and(y).is_some()))
}

/// The smallest deterministic part Q_D: states from which marked edges leave and targets of
/// ε-jumps, closed under successors. `None` when that set is not deterministic, has ε-jumps, or acceptance is not
/// generalized Büchi.
pub fn deterministic_part(aut: &Automaton) -> Option<Vec<bool>> {
    if !aut.is_generalized_buchi() {
        return None;
    }
    let n = aut.states.len();
    let mut in_d = vec![false; n];
    let mut stack: Vec<usize> = Vec::new();
    for (q, s) in aut.states.iter().enumerate() {
        if s.edges.iter().any(|e| e.marks != 0) && !in_d[q] {
            in_d[q] = true;
            stack.push(q);
        }
        for &t in &s.epsilon {
            if !in_d[t as usize] {
                in_d[t as usize] = true;
                stack.push(t as usize);
            }
        }
    }
    while let Some(q) = stack.pop() {
        for e in &aut.states[q].edges {
            let t = e.target as usize;
            if !in_d[t] {
                in_d[t] = true;
                stack.push(t);
            }
        }
    }
    for (q, s) in aut.states.iter().enumerate() {
        if !in_d[q] {
            continue;
        }
        if !s.epsilon.is_empty() {
            return None;
        }
        for (i, a) in s.edges.iter().enumerate() {
            for b in &s.edges[i + 1..] {
                if overlap(&a.guard, &b.guard) {
                    return None;
                }
            }
        }
    }
    Some(in_d)
}

/// Structural limit-determinism (docs/translator.md): generalized Büchi acceptance, a deterministic part
/// closed under successors holding every marked edge, and ε-jumps only from Q_N into Q_D.
pub fn is_limit_deterministic(aut: &Automaton) -> bool {
    let Some(in_d) = deterministic_part(aut) else {
        return false;
    };
    if aut
        .acceptance
        .as_generalized_buchi()
        .is_some_and(|s| s.is_empty())
    {
        // Every infinite run is accepting (`t`, whatever the number of declared sets): limit-determinism needs the whole automaton to be
        // deterministic after some point, which holds trivially only if it is deterministic.
        return aut.states.iter().all(|s| {
            s.epsilon.is_empty()
                && s.edges.iter().enumerate().all(|(i, a)| {
                    s.edges[i + 1..]
                        .iter()
                        .all(|b| !overlap(&a.guard, &b.guard))
                })
        });
    }
    aut.states
        .iter()
        .enumerate()
        .all(|(q, s)| in_d[q] || s.epsilon.iter().all(|&t| in_d[t as usize]))
}
