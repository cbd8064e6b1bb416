//! Language-preserving reductions of the working automaton: dropping states with no
//! accepting future, dropping jumps whose language another jump contains, replacing an
//! initial state by a jump target of the same language, removing implied acceptance sets,
//! and merging bisimilar states.

use super::bdd::{Bdd, Ref, FALSE};
use super::raw::{Raw, RawEdge};
use crate::automaton::sccs;
use rustc_hash::FxHashMap;

const DEAD: u32 = u32::MAX;

/// Run all reductions until nothing changes or the BDD work budget is spent.
///
/// Inclusion checks answer "no" once the budget is spent, which only keeps states and
/// jumps, so a reduction cut short still leaves an automaton of the same language.
pub fn reduce(raw: &mut Raw, bdd: &mut Bdd) {
    prune_useless(raw);
    clear_transient_marks(raw);
    while !bdd.exhausted() {
        let before = (raw.states.len(), raw.num_sets, edge_count(raw));
        let mut incl = Inclusion::default();
        subsume_jumps(raw, bdd, &mut incl);
        drop_delayable_jumps(raw, bdd, &mut incl);
        redirect_initial(raw, bdd, &mut incl);
        raw.compact();
        prune_useless(raw);
        reduce_sets(raw);
        if !bdd.exhausted() {
            bisimulation(raw, bdd);
        }
        raw.compact();
        prune_useless(raw);
        clear_transient_marks(raw);
        if (raw.states.len(), raw.num_sets, edge_count(raw)) == before {
            break;
        }
    }
}

fn edge_count(raw: &Raw) -> usize {
    raw.states.iter().map(|s| s.edges.len() + s.eps.len()).sum()
}

fn successors(raw: &Raw, v: usize) -> Vec<usize> {
    let st = &raw.states[v];
    st.eps
        .iter()
        .map(|&t| t as usize)
        .chain(st.edges.iter().map(|e| e.target as usize))
        .collect()
}

/// Remove every state that cannot reach a cycle seeing all acceptance sets.
pub fn prune_useless(raw: &mut Raw) {
    let n = raw.states.len();
    let comp = sccs(n, |v| successors(raw, v));
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen = vec![0u64; ncomp];
    let mut cyclic = vec![false; ncomp];
    for (v, st) in raw.states.iter().enumerate() {
        for e in &st.edges {
            if comp[e.target as usize] == comp[v] {
                seen[comp[v]] |= e.marks;
                cyclic[comp[v]] = true;
            }
        }
    }
    let all = raw.all_sets();
    // Components are numbered in reverse topological order: successors first.
    let mut useful_comp = vec![false; ncomp];
    let mut by_comp: Vec<Vec<usize>> = vec![Vec::new(); ncomp];
    for v in 0..n {
        by_comp[comp[v]].push(v);
    }
    for c in 0..ncomp {
        let mut u = cyclic[c] && seen[c] & all == all;
        if !u {
            u = by_comp[c].iter().any(|&v| {
                successors(raw, v)
                    .iter()
                    .any(|&t| comp[t] != c && useful_comp[comp[t]])
            });
        }
        useful_comp[c] = u;
    }
    let useful: Vec<bool> = (0..n).map(|v| useful_comp[comp[v]]).collect();
    for st in &mut raw.states {
        st.edges.retain(|e| useful[e.target as usize]);
        st.eps.retain(|&t| useful[t as usize]);
    }
    if !useful[raw.initial as usize] {
        for st in &mut raw.states {
            st.edges.clear();
            st.eps.clear();
        }
    }
    raw.compact();
}

/// Marks on edges between SCCs cannot matter for acceptance; drop them so that more states
/// become bisimilar.
fn clear_transient_marks(raw: &mut Raw) {
    let n = raw.states.len();
    let comp = sccs(n, |v| successors(raw, v));
    for v in 0..n {
        for e in &mut raw.states[v].edges {
            if comp[e.target as usize] != comp[v] {
                e.marks = 0;
            }
        }
    }
}

/// Memoised language inclusion between deterministic-part states.
#[derive(Default)]
struct Inclusion {
    memo: FxHashMap<(u32, u32), bool>,
}

impl Inclusion {
    /// Whether L(a) ⊆ L(b) for states a, b of Q_D (b may be `DEAD`).
    ///
    /// Decided on the product of a and b, a pair being included iff it reaches no cycle
    /// that sees every set on a's side and misses a set on b's. That settles every pair
    /// the product visits, so all of them are memoised, and pairs already known to be
    /// included are not expanded again.
    fn check(&mut self, raw: &Raw, bdd: &mut Bdd, a: u32, b: u32) -> bool {
        if a == b {
            return true;
        }
        if let Some(&r) = self.memo.get(&(a, b)) {
            return r;
        }
        if bdd.exhausted() {
            return false;
        }
        let mut index: FxHashMap<(u32, u32), usize> = FxHashMap::default();
        let mut nodes = vec![(a, b)];
        index.insert((a, b), 0);
        let mut adj: Vec<Vec<(usize, u64, u64)>> = Vec::new();
        let mut i = 0;
        while i < nodes.len() {
            if bdd.exhausted() {
                // Unsettled: nothing is memoised, so later calls also answer "no".
                return false;
            }
            let (x, y) = nodes[i];
            i += 1;
            match self.memo.get(&(x, y)) {
                // A counterexample reachable from (a, b).
                Some(false) => {
                    self.memo.insert((a, b), false);
                    return false;
                }
                Some(true) => {
                    adj.push(Vec::new());
                    continue;
                }
                None if x == y => {
                    adj.push(Vec::new());
                    continue;
                }
                None => {}
            }
            let mut out = Vec::new();
            for (pair, ma, mb) in product_edges(raw, bdd, x, y) {
                let j = *index.entry(pair).or_insert_with(|| {
                    nodes.push(pair);
                    nodes.len() - 1
                });
                out.push((j, ma, mb));
            }
            adj.push(out);
        }
        let bad = bad_nodes(raw, &adj);
        for (v, &pair) in nodes.iter().enumerate() {
            self.memo.insert(pair, !bad[v]);
        }
        !bad[0]
    }
}

/// Nodes of a product graph that reach a counterexample cycle: one that avoids some set j
/// on b's side (the third component) and sees every set on a's side (the second).
fn bad_nodes(raw: &Raw, adj: &[Vec<(usize, u64, u64)>]) -> Vec<bool> {
    let n = adj.len();
    let all = raw.all_sets();
    let mut bad = vec![false; n];
    for j in 0..raw.num_sets {
        let bit = 1u64 << j;
        let comp = sccs(n, |v| {
            adj[v]
                .iter()
                .filter(|e| e.2 & bit == 0)
                .map(|e| e.0)
                .collect::<Vec<_>>()
        });
        let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
        let mut seen = vec![0u64; ncomp];
        let mut cyclic = vec![false; ncomp];
        for (v, out) in adj.iter().enumerate() {
            for &(w, ma, mb) in out {
                if mb & bit == 0 && comp[v] == comp[w] {
                    seen[comp[v]] |= ma;
                    cyclic[comp[v]] = true;
                }
            }
        }
        for v in 0..n {
            let c = comp[v];
            if cyclic[c] && seen[c] & all == all {
                bad[v] = true;
            }
        }
    }
    // Everything that reaches a bad node is bad.
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (v, out) in adj.iter().enumerate() {
        for &(w, _, _) in out {
            preds[w].push(v);
        }
    }
    let mut stack: Vec<usize> = (0..n).filter(|&v| bad[v]).collect();
    while let Some(w) = stack.pop() {
        for &v in &preds[w] {
            if !bad[v] {
                bad[v] = true;
                stack.push(v);
            }
        }
    }
    bad
}

/// Product edges of two deterministic states: `(target pair, marks of a, marks of b)`.
fn product_edges(raw: &Raw, bdd: &mut Bdd, x: u32, y: u32) -> Vec<((u32, u32), u64, u64)> {
    let mut out = Vec::new();
    for ea in &raw.states[x as usize].edges {
        let mut rest = ea.guard;
        if y != DEAD {
            for eb in &raw.states[y as usize].edges {
                if bdd.and(ea.guard, eb.guard) != FALSE {
                    out.push(((ea.target, eb.target), ea.marks, eb.marks));
                }
                let nb = bdd.not(eb.guard);
                rest = bdd.and(rest, nb);
            }
        }
        if rest != FALSE {
            out.push(((ea.target, DEAD), ea.marks, 0));
        }
    }
    out
}

/// Drop ε-jumps whose target language is contained in another jump target's.
fn subsume_jumps(raw: &mut Raw, bdd: &mut Bdd, incl: &mut Inclusion) {
    for q in 0..raw.states.len() {
        let targets = raw.states[q].eps.clone();
        if targets.len() < 2 {
            continue;
        }
        let mut keep: Vec<u32> = Vec::new();
        for (i, &t) in targets.iter().enumerate() {
            let dominated = targets.iter().enumerate().any(|(j, &u)| {
                j != i && incl.check(raw, bdd, t, u) && (!incl.check(raw, bdd, u, t) || j < i)
            });
            if !dominated {
                keep.push(t);
            }
        }
        raw.states[q].eps = keep;
    }
}

/// Drop jumps that could as well be taken one letter later: a jump q → p goes when, for
/// every letter p reads, q moves to a state that accepts what p accepts after that letter —
/// a deterministic state, or one of its remaining jumps other than this one. Dropping one
/// jump at a time against the jumps still present keeps the language.
fn drop_delayable_jumps(raw: &mut Raw, bdd: &mut Bdd, incl: &mut Inclusion) {
    for q in (0..raw.states.len()).rev() {
        if raw.states[q].det {
            continue;
        }
        let mut i = 0;
        while i < raw.states[q].eps.len() {
            let p = raw.states[q].eps[i];
            if delayable(raw, bdd, incl, q as u32, p) {
                raw.states[q].eps.remove(i);
            } else {
                i += 1;
            }
        }
    }
}

fn delayable(raw: &Raw, bdd: &mut Bdd, incl: &mut Inclusion, q: u32, p: u32) -> bool {
    if bdd.exhausted() {
        return false;
    }
    for ep in &raw.states[p as usize].edges {
        let mut rest = ep.guard;
        for eq in &raw.states[q as usize].edges {
            if bdd.and(ep.guard, eq.guard) == FALSE {
                continue;
            }
            let nq = bdd.not(eq.guard);
            rest = bdd.and(rest, nq);
            let tq = eq.target;
            let ok = if raw.states[tq as usize].det {
                incl.check(raw, bdd, ep.target, tq)
            } else {
                raw.states[tq as usize]
                    .eps
                    .iter()
                    .any(|&t| !(tq == q && t == p) && incl.check(raw, bdd, ep.target, t))
            };
            if !ok {
                return false;
            }
        }
        if rest != FALSE {
            return false;
        }
    }
    true
}

/// Replace initial-part states by a jump target that accepts everything they accept.
fn redirect_initial(raw: &mut Raw, bdd: &mut Bdd, incl: &mut Inclusion) {
    let n = raw.states.len();
    let mut replaced: Vec<u32> = (0..n as u32).collect();
    for (q, slot) in replaced.iter_mut().enumerate() {
        if raw.states[q].det {
            continue;
        }
        for &p in &raw.states[q].eps {
            if covers(raw, bdd, incl, q as u32, p) {
                *slot = p;
                break;
            }
        }
    }
    if replaced.iter().enumerate().all(|(i, &r)| i as u32 == r) {
        return;
    }
    for st in &mut raw.states {
        let mut edges: Vec<RawEdge> = Vec::new();
        for e in std::mem::take(&mut st.edges) {
            Raw::add_edge(
                bdd,
                &mut edges,
                e.guard,
                replaced[e.target as usize],
                e.marks,
            );
        }
        st.edges = edges;
        for t in &mut st.eps {
            *t = replaced[*t as usize];
        }
    }
    raw.initial = replaced[raw.initial as usize];
}

/// Whether L(q) ⊆ L(p) for q in Q_N and p in Q_D: every jump q can take after a word u must
/// lead into a language contained in the one of p after u.
fn covers(raw: &Raw, bdd: &mut Bdd, incl: &mut Inclusion, q: u32, p: u32) -> bool {
    let mut seen: FxHashMap<(u32, u32), ()> = FxHashMap::default();
    let mut stack = vec![(q, p)];
    seen.insert((q, p), ());
    while let Some((x, y)) = stack.pop() {
        if bdd.exhausted() {
            return false;
        }
        for &t in &raw.states[x as usize].eps {
            if !incl.check(raw, bdd, t, y) {
                return false;
            }
        }
        for ex in raw.states[x as usize].edges.clone() {
            let mut rest: Ref = ex.guard;
            for ey in &raw.states[y as usize].edges {
                if bdd.and(ex.guard, ey.guard) == FALSE {
                    continue;
                }
                let ny = bdd.not(ey.guard);
                rest = bdd.and(rest, ny);
                if raw.states[ex.target as usize].det {
                    if !incl.check(raw, bdd, ex.target, ey.target) {
                        return false;
                    }
                } else if seen.insert((ex.target, ey.target), ()).is_none() {
                    stack.push((ex.target, ey.target));
                }
            }
            // Every state left has an accepting future, so letters p cannot read are a loss.
            if rest != FALSE {
                return false;
            }
        }
    }
    true
}

/// Remove acceptance sets implied by the others: set j goes when no cycle of Q_D avoiding j
/// sees every other set. At least one set always stays, so that runs in Q_N stay rejecting.
fn reduce_sets(raw: &mut Raw) {
    let mut j = raw.num_sets;
    while j > 0 {
        j -= 1;
        if raw.num_sets <= 1 {
            break;
        }
        if set_redundant(raw, j) {
            let low = (1u64 << j) - 1;
            for st in &mut raw.states {
                for e in &mut st.edges {
                    e.marks = (e.marks & low) | ((e.marks >> 1) & !low);
                }
            }
            raw.num_sets -= 1;
        }
    }
}

fn set_redundant(raw: &Raw, j: u32) -> bool {
    let bit = 1u64 << j;
    let n = raw.states.len();
    let comp = sccs(n, |v| {
        raw.states[v]
            .edges
            .iter()
            .filter(|e| e.marks & bit == 0)
            .map(|e| e.target as usize)
            .collect::<Vec<_>>()
    });
    let ncomp = comp.iter().copied().max().map_or(0, |m| m + 1);
    let mut seen = vec![0u64; ncomp];
    let mut cyclic = vec![false; ncomp];
    for (v, st) in raw.states.iter().enumerate() {
        for e in &st.edges {
            if e.marks & bit == 0 && comp[e.target as usize] == comp[v] {
                seen[comp[v]] |= e.marks;
                cyclic[comp[v]] = true;
            }
        }
    }
    let others = raw.all_sets() & !bit;
    !(0..ncomp).any(|c| cyclic[c] && seen[c] & others == others)
}

/// Merge bisimilar states (same part, same ε-classes, same guard per target class and marks).
fn bisimulation(raw: &mut Raw, bdd: &mut Bdd) {
    let n = raw.states.len();
    let mut class: Vec<u32> = raw.states.iter().map(|s| s.det as u32).collect();
    let mut count = class
        .iter()
        .copied()
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    type Sig = (u32, Vec<(u32, u64, Ref)>, Vec<u32>);
    loop {
        let mut index: FxHashMap<Sig, u32> = FxHashMap::default();
        let mut next = vec![0u32; n];
        for (v, st) in raw.states.iter().enumerate() {
            let mut merged: Vec<RawEdge> = Vec::new();
            for e in &st.edges {
                Raw::add_edge(bdd, &mut merged, e.guard, class[e.target as usize], e.marks);
            }
            let mut edges: Vec<(u32, u64, Ref)> = merged
                .iter()
                .map(|e| (e.target, e.marks, e.guard))
                .collect();
            edges.sort_unstable();
            let mut eps: Vec<u32> = st.eps.iter().map(|&t| class[t as usize]).collect();
            eps.sort_unstable();
            eps.dedup();
            let sig = (class[v], edges, eps);
            let len = index.len() as u32;
            next[v] = *index.entry(sig).or_insert(len);
        }
        let new_count = index.len();
        class = next;
        if new_count == count {
            break;
        }
        count = new_count;
    }
    // Quotient: the first state of each class represents it.
    let mut rep: FxHashMap<u32, usize> = FxHashMap::default();
    for (v, &c) in class.iter().enumerate() {
        rep.entry(c).or_insert(v);
    }
    let mut new_states = Vec::with_capacity(count);
    let mut order: Vec<u32> = rep.keys().copied().collect();
    order.sort_unstable_by_key(|c| rep[c]);
    let pos: FxHashMap<u32, u32> = order
        .iter()
        .enumerate()
        .map(|(i, &c)| (c, i as u32))
        .collect();
    for c in &order {
        let st = &raw.states[rep[c]];
        let mut edges: Vec<RawEdge> = Vec::new();
        for e in &st.edges {
            Raw::add_edge(
                bdd,
                &mut edges,
                e.guard,
                pos[&class[e.target as usize]],
                e.marks,
            );
        }
        let mut eps: Vec<u32> = st.eps.iter().map(|&t| pos[&class[t as usize]]).collect();
        eps.sort_unstable();
        eps.dedup();
        new_states.push(super::raw::RawState {
            det: st.det,
            edges,
            eps,
        });
    }
    raw.initial = pos[&class[raw.initial as usize]];
    raw.states = new_states;
}
