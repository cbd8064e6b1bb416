//! Hard constraints (the paper's Remark after Theorem 1): a deterministic monitor of a safety
//! task that the product reads with the real label and never relaxes.
//!
//! The monitor is the subset construction of the task's automaton restricted to its *live*
//! states (those from which an accepting run still exists), over the labels the MDP can show.
//! A label sequence empties the subset exactly when no continuation satisfies the task, so
//! the monitor's missing edges are the rejecting sink. That sink catches every violation only
//! for a safety task; [`safety_monitor`] proves this with the automaton of the negation (no
//! word that avoids the sink may satisfy ¬φ), so liveness parts are refused with a clear
//! error instead of being silently weakened to their safety closure.

use crate::automaton::sccs;
use crate::automaton::{AccCond, Automaton, Cube, Edge, Guard, State};
use crate::mdp::Mdp;
use rustc_hash::FxHashMap;

/// Why a hard task cannot be monitored.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HardError {
    /// The hard task mentions an AP the MDP does not label.
    #[error(
        "atomic proposition '{name}' of the hard task is not an AP of the MDP (known: {})",
        .aps.join(", ")
    )]
    UnknownAp {
        /// The missing AP.
        name: String,
        /// The MDP's APs.
        aps: Vec<String>,
    },
    /// The hard task's LTL text does not translate.
    #[error(transparent)]
    Translate(#[from] crate::TranslateError),
    /// The automaton cannot serve (acceptance, start states, ε-jumps of a monitor).
    #[error("hard task automaton unsuitable: {0}")]
    Automaton(String),
    /// Some label sequence never reaches the sink yet violates the task.
    #[error(
        "the hard task is not a safety property over the model's labels: some label sequence \
         never makes it false at a finite step yet violates it; a hard task must be violated \
         by a finite prefix (G !obs, G (a -> X b), ...) — put liveness parts such as GF into \
         the soft task"
    )]
    NotSafety,
    /// Even the empty prefix has no satisfying continuation.
    #[error("no label sequence of the model satisfies the hard task")]
    Unsatisfiable,
    /// The subset construction or the safety check outgrew its cap.
    #[error("the hard task's monitor needs more than {limit} states")]
    TooLarge {
        /// The cap.
        limit: usize,
    },
}

/// Cap on the states of a hard task's monitor and of its safety check.
pub const HARD_MAX_STATES: usize = 100_000;

/// The monitor of a hard task given as LTL: the formula's automaton, proved safety over the
/// MDP's labels through the automaton of its negation (module docs).
pub fn monitor_from_ltl(text: &str, mdp: &Mdp, max_states: usize) -> Result<Automaton, HardError> {
    let opts = crate::TranslateOptions::default();
    let aut = crate::translate(text, &opts)?;
    ap_bits(&aut, mdp).map_err(|name| HardError::UnknownAp {
        name,
        aps: mdp.aps.clone(),
    })?;
    let neg = crate::translate(&format!("!({text})"), &opts)?;
    safety_monitor(&aut, Some(&neg), mdp, max_states)
}

/// The monitor of a hard task given as an automaton: safety by its own marks.
pub fn monitor_from_automaton(
    aut: &Automaton,
    mdp: &Mdp,
    max_states: usize,
) -> Result<Automaton, HardError> {
    ap_bits(aut, mdp).map_err(|name| HardError::UnknownAp {
        name,
        aps: mdp.aps.clone(),
    })?;
    safety_monitor(aut, None, mdp, max_states)
}

/// The distinct labels the MDP can show (bitmasks over the MDP's APs); an empty label
/// distribution shows the empty label, as in the product.
pub(crate) fn mdp_labels(mdp: &Mdp) -> Vec<u64> {
    let mut out: Vec<u64> = (0..mdp.num_states())
        .map(|s| mdp.labels(s))
        .flat_map(|d| {
            let v: Vec<u64> = if d.is_empty() {
                vec![0]
            } else {
                d.iter().map(|x| x.0).collect()
            };
            v
        })
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Each MDP label as a letter over `aut`'s APs.
pub(crate) fn letters_of(
    aut: &Automaton,
    mdp: &Mdp,
    labels: &[u64],
) -> Result<Vec<u64>, HardError> {
    let map = ap_bits(aut, mdp).map_err(|name| HardError::UnknownAp {
        name,
        aps: mdp.aps.clone(),
    })?;
    Ok(labels.iter().map(|&label| to_letter(&map, label)).collect())
}

/// The MDP AP index of each AP of `aut`, or the name of the first one the MDP lacks.
pub(crate) fn ap_bits(aut: &Automaton, mdp: &Mdp) -> Result<Vec<usize>, String> {
    aut.aps
        .iter()
        .map(|name| mdp.ap_index(name).ok_or_else(|| name.clone()))
        .collect()
}

/// An MDP label (bits over the MDP's APs) as a letter over the automaton's APs.
pub(crate) fn to_letter(bits: &[usize], label: u64) -> u64 {
    bits.iter()
        .enumerate()
        .filter(|(_, &m)| label >> m & 1 == 1)
        .fold(0u64, |acc, (i, _)| acc | 1 << i)
}

/// The acceptance sets of a generalized Büchi automaton as one mask.
fn gba_sets(aut: &Automaton, what: &str) -> Result<u64, HardError> {
    let sets = aut.acceptance.as_generalized_buchi().ok_or_else(|| {
        HardError::Automaton(format!("{what} must have generalized Büchi acceptance"))
    })?;
    Ok(sets.iter().fold(0u64, |m, &i| m | 1 << i))
}

/// A graph with marked edges: `succ[v]` lists `(target, marks, reads a letter)`.
type Graph = Vec<Vec<(usize, u64, bool)>>;

/// Vertices of `g` from which a cycle seeing every set of `all` is reachable, and whether
/// some such cycle is reachable at all.
fn live(g: &Graph, all: u64) -> Vec<bool> {
    let n = g.len();
    let comp = sccs(n, |v| g[v].iter().map(|e| e.0).collect::<Vec<_>>());
    let nc = comp.iter().copied().max().map_or(0, |c| c + 1);
    let mut marks = vec![0u64; nc];
    let mut cycle = vec![false; nc];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); nc];
    for v in 0..n {
        members[comp[v]].push(v);
        for &(t, m, letter) in &g[v] {
            // A cycle of ε-jumps reads no letter: it is no run.
            if comp[t] == comp[v] && letter {
                cycle[comp[v]] = true;
                marks[comp[v]] |= m;
            }
        }
    }
    // Components are numbered so that successors come first.
    let mut live_c: Vec<bool> = (0..nc).map(|c| cycle[c] && marks[c] & all == all).collect();
    for c in 0..nc {
        if !live_c[c] {
            live_c[c] = members[c]
                .iter()
                .any(|&v| g[v].iter().any(|e| comp[e.0] != c && live_c[comp[e.0]]));
        }
    }
    (0..n).map(|v| live_c[comp[v]]).collect()
}

/// The automaton's graph over the given letters (edges no letter enables are left out).
fn graph(aut: &Automaton, letters: &[u64]) -> Graph {
    aut.states
        .iter()
        .map(|st| {
            let mut out: Vec<(usize, u64, bool)> = st
                .edges
                .iter()
                .filter(|e| letters.iter().any(|&l| e.guard.matches(l)))
                .map(|e| (e.target as usize, e.marks, true))
                .collect();
            out.extend(st.epsilon.iter().map(|&t| (t as usize, 0, false)));
            out
        })
        .collect()
}

/// ε-closure of `set` restricted to live states, sorted.
fn closure(aut: &Automaton, alive: &[bool], mut set: Vec<u32>) -> Vec<u32> {
    let mut i = 0;
    while i < set.len() {
        let q = set[i] as usize;
        i += 1;
        for &t in &aut.states[q].epsilon {
            if !set.contains(&t) {
                set.push(t);
            }
        }
    }
    set.retain(|&q| alive[q as usize]);
    set.sort_unstable();
    set.dedup();
    set
}

/// The deterministic monitor of `hard` over the MDP's labels: acceptance `t`, one edge per
/// (state, letter) that keeps a satisfying continuation; a missing edge is the sink.
///
/// With `negation` (an automaton of ¬φ) the task is proved to be safety over the model's
/// labels; without it, every edge between live states must carry every acceptance set (then
/// the language is the set of infinite live runs, a safety language).
pub fn safety_monitor(
    hard: &Automaton,
    negation: Option<&Automaton>,
    mdp: &Mdp,
    max_states: usize,
) -> Result<Automaton, HardError> {
    let all = gba_sets(hard, "the hard task's automaton")?;
    let labels = mdp_labels(mdp);
    let lh = letters_of(hard, mdp, &labels)?;
    let g = graph(hard, &lh);
    let alive = live(&g, all);
    if negation.is_none() {
        let unmarked = (0..g.len())
            .filter(|&v| alive[v])
            .any(|v| g[v].iter().any(|e| e.2 && alive[e.0] && e.1 & all != all));
        if unmarked {
            return Err(HardError::NotSafety);
        }
    }
    let start = closure(hard, &alive, hard.initial.clone());
    if start.is_empty() {
        return Err(HardError::Unsatisfiable);
    }
    let mut ids: FxHashMap<Vec<u32>, u32> = FxHashMap::default();
    let mut subsets = vec![start.clone()];
    ids.insert(start, 0);
    // next[d][k]: monitor successor of state d under MDP label k, None for the sink.
    let mut next: Vec<Vec<Option<u32>>> = Vec::new();
    let mut head = 0;
    while head < subsets.len() {
        let cur = subsets[head].clone();
        head += 1;
        let mut row = Vec::with_capacity(labels.len());
        for &l in &lh {
            let mut t: Vec<u32> = cur
                .iter()
                .flat_map(|&q| hard.successors(q, l).map(|(t, _)| t))
                .collect();
            t.sort_unstable();
            t.dedup();
            let t = closure(hard, &alive, t);
            if t.is_empty() {
                row.push(None);
                continue;
            }
            let id = match ids.get(&t) {
                Some(&id) => id,
                None => {
                    if subsets.len() >= max_states {
                        return Err(HardError::TooLarge { limit: max_states });
                    }
                    let id = subsets.len() as u32;
                    ids.insert(t.clone(), id);
                    subsets.push(t);
                    id
                }
            };
            row.push(Some(id));
        }
        next.push(row);
    }
    if let Some(neg) = negation {
        check_safety(&next, neg, mdp, &labels, max_states)?;
    }
    Ok(monitor_automaton(hard, &next, &lh))
}

/// Refuse the task when some word of the monitor (a run that never meets the sink) is
/// accepted by the automaton of its negation: a reachable cycle of monitor × ¬φ that sees
/// every acceptance set of ¬φ.
fn check_safety(
    next: &[Vec<Option<u32>>],
    neg: &Automaton,
    mdp: &Mdp,
    labels: &[u64],
    max_states: usize,
) -> Result<(), HardError> {
    let all = gba_sets(neg, "the negation's automaton")?;
    let ln = letters_of(neg, mdp, labels)?;
    let nq = neg.states.len();
    let mut ids: FxHashMap<(u32, u32), usize> = FxHashMap::default();
    let mut states: Vec<(u32, u32)> = Vec::new();
    let mut g: Graph = Vec::new();
    let mut intern = |s: (u32, u32), states: &mut Vec<(u32, u32)>, g: &mut Graph| {
        if let Some(&i) = ids.get(&s) {
            return Ok(i);
        }
        if states.len() >= max_states.saturating_mul(nq.max(1)) {
            return Err(HardError::TooLarge { limit: max_states });
        }
        ids.insert(s, states.len());
        states.push(s);
        g.push(Vec::new());
        Ok(states.len() - 1)
    };
    for &n0 in &neg.initial {
        intern((0, n0), &mut states, &mut g)?;
    }
    let mut head = 0;
    while head < states.len() {
        let (d, n) = states[head];
        let mut out = Vec::new();
        for (k, &l) in ln.iter().enumerate() {
            let Some(d2) = next[d as usize][k] else {
                continue;
            };
            for (n2, marks) in neg.successors(n, l) {
                out.push((intern((d2, n2), &mut states, &mut g)?, marks, true));
            }
        }
        for &n2 in &neg.states[n as usize].epsilon {
            out.push((intern((d, n2), &mut states, &mut g)?, 0, false));
        }
        g[head] = out;
        head += 1;
    }
    if live(&g, all).iter().any(|&v| v) {
        return Err(HardError::NotSafety);
    }
    Ok(())
}

/// The monitor as an automaton over `hard`'s APs: edges labelled by the full cubes of the
/// letters that lead to each successor.
fn monitor_automaton(hard: &Automaton, next: &[Vec<Option<u32>>], lh: &[u64]) -> Automaton {
    let care = if hard.aps.len() >= 64 {
        u64::MAX
    } else {
        (1u64 << hard.aps.len()) - 1
    };
    let states = next
        .iter()
        .map(|row| {
            let mut edges: Vec<Edge> = Vec::new();
            for (k, t) in row.iter().enumerate() {
                let Some(t) = *t else { continue };
                let cube = Cube { care, value: lh[k] };
                match edges.iter_mut().find(|e| e.target == t) {
                    Some(e) if !e.guard.cubes.contains(&cube) => e.guard.cubes.push(cube),
                    Some(_) => {}
                    None => edges.push(Edge {
                        target: t,
                        guard: Guard { cubes: vec![cube] },
                        marks: 0,
                    }),
                }
            }
            State {
                name: None,
                edges,
                epsilon: Vec::new(),
            }
        })
        .collect();
    Automaton {
        aps: hard.aps.clone(),
        states,
        initial: vec![0],
        num_sets: 0,
        acceptance: AccCond::True,
        // As the JSON form reads back, so that a saved monitor compares equal.
        acc_name: Some("generalized-Buchi 0".into()),
        name: None,
    }
}

/// Check that `m` is a monitor: start state 0 only, no ε-jump, acceptance `t`, at most one
/// enabled edge per letter the MDP shows.
pub(crate) fn check_monitor(m: &Automaton, letters: &[u64]) -> Result<(), HardError> {
    let bad = |msg: &str| {
        Err(HardError::Automaton(format!(
            "not a hard-task monitor: {msg}"
        )))
    };
    if m.initial != [0] {
        return bad("its start state must be state 0, and the only one");
    }
    if m.num_epsilon_edges() > 0 {
        return bad("it has ε-jumps");
    }
    if m.acceptance != AccCond::True {
        return bad("its acceptance must be t (build it with safety_monitor)");
    }
    for st in &m.states {
        for &l in letters {
            if st.edges.iter().filter(|e| e.guard.matches(l)).count() > 1 {
                return bad("it is not deterministic");
            }
        }
    }
    Ok(())
}
