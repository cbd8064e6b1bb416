//! Maximal end components of an explicit model and the accepting ones for the model's
//! acceptance condition in DNF (docs/analysis.md): generalized Büchi is one pair with no
//! Fin-set, a Rabin condition one pair per Rabin pair.
//!
//! An end component is a set of states with, per state, a non-empty set of kept choices
//! whose successors stay inside, strongly connected under those choices. The decomposition is
//! the standard iterated-SCC algorithm: compute SCCs of the current sub-MDP, drop choices
//! that can leave their SCC, drop states left without a choice, repeat until stable. After
//! the first round every kept choice stays inside its SCC, so a later round decomposes again
//! only the SCCs that lost something; the SCCs are an iterative Tarjan over the flat choice
//! and successor arrays, with no allocation per state.

use super::explicit::ExplicitModel;
use std::collections::VecDeque;

/// One maximal end component.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mec {
    /// Its states, ascending.
    pub states: Vec<u32>,
    /// Its kept choices (indices into the model's choice arrays), ascending.
    pub choices: Vec<u32>,
    /// Union of the acceptance marks of the kept choices.
    pub marks: u64,
}

impl Mec {
    /// Whether the component can see every acceptance set (with no set, any end component
    /// accepts: every infinite run does).
    pub fn is_accepting(&self, all_sets: u64) -> bool {
        self.marks & all_sets == all_sets
    }
}

/// The part of a sparse MDP a decomposition reads, in compressed rows: the choices of state
/// `x` are `state_start[x]..state_start[x + 1]`, the successors of choice `c` are
/// `target[choice_start[c]..choice_start[c + 1]]`, and `marks[c]` its acceptance marks.
#[derive(Clone, Copy)]
pub(crate) struct Graph<'a> {
    /// Choice offsets per state (one more entry than states).
    pub state_start: &'a [u32],
    /// Successor offsets per choice (one more entry than choices).
    pub choice_start: &'a [u32],
    /// Successor states.
    pub target: &'a [u32],
    /// Acceptance marks per choice.
    pub marks: &'a [u64],
}

impl<'a> Graph<'a> {
    /// The graph of an explicit model.
    pub fn of(m: &'a ExplicitModel) -> Graph<'a> {
        Graph {
            state_start: &m.state_start,
            choice_start: &m.choice_start,
            target: &m.target,
            marks: &m.marks,
        }
    }

    fn num_states(&self) -> usize {
        self.state_start.len() - 1
    }

    #[inline]
    fn choices(&self, x: usize) -> std::ops::Range<usize> {
        self.state_start[x] as usize..self.state_start[x + 1] as usize
    }

    #[inline]
    fn targets(&self, c: usize) -> &'a [u32] {
        &self.target[self.choice_start[c] as usize..self.choice_start[c + 1] as usize]
    }
}

/// Maximal end components of the sub-MDP on the states `within` admits (all if `None`);
/// choices with a successor outside are never kept.
pub fn mec_decomposition(m: &ExplicitModel, within: Option<&[bool]>) -> Vec<Mec> {
    mec_decomposition_where(m, within, |_| true)
}

/// [`mec_decomposition`] keeping only the choices `keep` admits.
pub fn mec_decomposition_where(
    m: &ExplicitModel,
    within: Option<&[bool]>,
    keep: impl Fn(usize) -> bool,
) -> Vec<Mec> {
    decompose(Graph::of(m), within, keep)
}

/// The maximal end components of `g` on the states `within` admits, through the choices
/// `keep` admits.
pub(crate) fn decompose(
    g: Graph,
    within: Option<&[bool]>,
    keep: impl Fn(usize) -> bool,
) -> Vec<Mec> {
    let n = g.num_states();
    let mut state_alive: Vec<bool> = match within {
        Some(w) => w.to_vec(),
        None => vec![true; n],
    };
    let mut choice_alive = vec![false; g.choice_start.len() - 1];
    for x in (0..n).filter(|&x| state_alive[x]) {
        for c in g.choices(x) {
            choice_alive[c] = keep(c) && g.targets(c).iter().all(|&t| state_alive[t as usize]);
        }
    }
    let mut scc = Tarjan::new(n);
    // The states to decompose again: every live one at first, then those of changed SCCs.
    let mut scope: Vec<u32> = (0..n as u32).filter(|&x| state_alive[x as usize]).collect();
    let mut changed_comp: Vec<bool> = Vec::new();
    while !scope.is_empty() {
        scc.run(g, &scope, &state_alive, &choice_alive);
        changed_comp.clear();
        changed_comp.resize(scc.next_comp as usize, false);
        for &x in &scope {
            let x = x as usize;
            let cx = scc.comp[x];
            let mut any = false;
            for c in g.choices(x) {
                if !choice_alive[c] {
                    continue;
                }
                let leaves = g
                    .targets(c)
                    .iter()
                    .any(|&t| !state_alive[t as usize] || scc.comp[t as usize] != cx);
                if leaves {
                    choice_alive[c] = false;
                    changed_comp[cx as usize] = true;
                } else {
                    any = true;
                }
            }
            if !any {
                state_alive[x] = false;
                changed_comp[cx as usize] = true;
            }
        }
        scope.retain(|&x| state_alive[x as usize] && changed_comp[scc.comp[x as usize] as usize]);
    }
    collect(g, &scc, &state_alive, &choice_alive)
}

/// Iterative Tarjan SCCs of the live states over the live choices, on reusable arrays.
struct Tarjan {
    /// SCC number of each state, fresh numbers in each run (`u32::MAX` before any).
    comp: Vec<u32>,
    index: Vec<u32>,
    low: Vec<u32>,
    on_stack: Vec<bool>,
    stack: Vec<u32>,
    /// Depth-first frames: state, current choice, current successor position.
    call: Vec<(u32, u32, u32)>,
    next_comp: u32,
}

const UNSET: u32 = u32::MAX;

impl Tarjan {
    fn new(n: usize) -> Tarjan {
        Tarjan {
            comp: vec![UNSET; n],
            index: vec![UNSET; n],
            low: vec![0; n],
            on_stack: vec![false; n],
            stack: Vec::new(),
            call: Vec::new(),
            next_comp: 0,
        }
    }

    /// Number the SCCs of the states of `scope`, following the live choices to live states
    /// (which, after a first run, never leave the scope's own SCCs).
    fn run(&mut self, g: Graph, scope: &[u32], alive: &[bool], choice_alive: &[bool]) {
        for &x in scope {
            self.index[x as usize] = UNSET;
        }
        let mut next_index = 0u32;
        for &root in scope {
            if self.index[root as usize] != UNSET {
                continue;
            }
            self.open(g, root, &mut next_index);
            while let Some(&mut (v, ref mut c, ref mut k)) = self.call.last_mut() {
                let v = v as usize;
                let end = g.state_start[v + 1];
                // The next successor of a live choice of v, if any.
                let mut w = None;
                while *c < end {
                    if choice_alive[*c as usize] && *k < g.choice_start[*c as usize + 1] {
                        let t = g.target[*k as usize];
                        *k += 1;
                        if alive[t as usize] {
                            w = Some(t as usize);
                            break;
                        }
                        continue;
                    }
                    *c += 1;
                    if *c < end {
                        *k = g.choice_start[*c as usize];
                    }
                }
                match w {
                    Some(w) if self.index[w] == UNSET => self.open(g, w as u32, &mut next_index),
                    Some(w) => {
                        if self.on_stack[w] {
                            self.low[v] = self.low[v].min(self.index[w]);
                        }
                    }
                    None => self.close(v),
                }
            }
        }
    }

    fn open(&mut self, g: Graph, x: u32, next_index: &mut u32) {
        let xi = x as usize;
        self.index[xi] = *next_index;
        self.low[xi] = *next_index;
        *next_index += 1;
        self.stack.push(x);
        self.on_stack[xi] = true;
        let c = g.state_start[xi];
        let k = g.choice_start.get(c as usize).copied().unwrap_or(0);
        self.call.push((x, c, k));
    }

    fn close(&mut self, v: usize) {
        self.call.pop();
        if let Some(&(u, _, _)) = self.call.last() {
            let u = u as usize;
            self.low[u] = self.low[u].min(self.low[v]);
        }
        if self.low[v] == self.index[v] {
            while let Some(w) = self.stack.pop() {
                self.on_stack[w as usize] = false;
                self.comp[w as usize] = self.next_comp;
                if w as usize == v {
                    break;
                }
            }
            self.next_comp += 1;
        }
    }
}

/// Group the surviving states by SCC into components.
fn collect(g: Graph, scc: &Tarjan, alive: &[bool], choice_alive: &[bool]) -> Vec<Mec> {
    let comp = &scc.comp;
    let mut slot: Vec<u32> = vec![UNSET; scc.next_comp as usize];
    let mut out: Vec<Mec> = Vec::new();
    for x in (0..g.num_states()).filter(|&x| alive[x]) {
        let k = comp[x] as usize;
        if slot[k] == UNSET {
            slot[k] = out.len() as u32;
            out.push(Mec {
                states: Vec::new(),
                choices: Vec::new(),
                marks: 0,
            });
        }
        let mec = &mut out[slot[k] as usize];
        mec.states.push(x as u32);
        for c in g.choices(x).filter(|&c| choice_alive[c]) {
            mec.choices.push(c as u32);
            mec.marks |= g.marks[c];
        }
    }
    out
}

/// The accepting end components among `mecs`: for a pair `(fin, inf)` of the model's DNF,
/// the MECs of each MEC without the choices that see `fin`, if they see all of `inf`.
pub fn accepting_mecs(m: &ExplicitModel, mecs: Vec<Mec>) -> Vec<Mec> {
    if let [(0, inf)] = m.accept[..] {
        return mecs.into_iter().filter(|e| e.is_accepting(inf)).collect();
    }
    let mut within = vec![false; m.num_states()];
    for e in &mecs {
        for &x in &e.states {
            within[x as usize] = true;
        }
    }
    let mut out: Vec<Mec> = Vec::new();
    for &(fin, inf) in &m.accept {
        let sub = mec_decomposition_where(m, Some(&within), |c| m.marks[c] & fin == 0);
        out.extend(sub.into_iter().filter(|e| e.is_accepting(inf)));
    }
    out.sort_by(|a, b| a.states.cmp(&b.states));
    out.dedup();
    out
}

/// Per acceptance set (`sets` entries; one if the model has none), a choice per state of
/// the end components `ecs` that reaches, with probability 1 and without leaving its
/// component, a kept choice carrying that set: a backward breadth-first search from those
/// choices over the components' kept choices (a component is strongly connected under them,
/// so every state gets one if the component shows the set). `u32::MAX` elsewhere.
///
/// Following the choice for the lowest set still missing (the E-LDGBA frontier, or a
/// scheduler's own memory of it) sees every set the component shows infinitely often.
pub(crate) fn steer_toward_sets(m: &ExplicitModel, ecs: &[Mec], sets: usize) -> Vec<Vec<u32>> {
    let n = m.num_states();
    let mut kept = vec![false; m.num_choices()];
    for e in ecs {
        for &c in &e.choices {
            kept[c as usize] = true;
        }
    }
    let owner = m.choice_states();
    let mut preds: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    for e in ecs {
        for &c in &e.choices {
            for &t in m.targets(c as usize) {
                preds[t as usize].push((owner[c as usize], c));
            }
        }
    }
    let mut out = Vec::with_capacity(sets);
    for set in 0..sets {
        // With no acceptance set every kept choice will do.
        let bit = if m.all_sets == 0 {
            u64::MAX
        } else {
            1u64 << set
        };
        let mut choice = vec![u32::MAX; n];
        let mut queue: VecDeque<u32> = VecDeque::new();
        for e in ecs {
            for &c in &e.choices {
                let x = owner[c as usize];
                if (m.all_sets == 0 || m.marks[c as usize] & bit != 0)
                    && choice[x as usize] == u32::MAX
                {
                    choice[x as usize] = c;
                    queue.push_back(x);
                }
            }
        }
        while let Some(t) = queue.pop_front() {
            for &(x, c) in &preds[t as usize] {
                if choice[x as usize] == u32::MAX && kept[c as usize] {
                    choice[x as usize] = c;
                    queue.push_back(x);
                }
            }
        }
        out.push(choice);
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::analysis::explicit::ModelKind;
    use crate::product::ProductMode;

    /// One choice of a hand-made model: its marks and successors `(target, prob)`.
    pub(crate) type Row = (u64, Vec<(u32, f64)>);

    /// A small explicit model from per-state choice lists.
    pub(crate) fn model(rows: &[Vec<Row>], all_sets: u64) -> ExplicitModel {
        let mut m = ExplicitModel {
            kind: ModelKind::Product(ProductMode::Relaxed),
            ids: (0..rows.len() as u32).collect(),
            index: (0..rows.len() as u32).collect(),
            initial: vec![(0, 1.0)],
            state_start: vec![0],
            action: Vec::new(),
            cost: Vec::new(),
            marks: Vec::new(),
            earned: Vec::new(),
            reward: Vec::new(),
            discount: Vec::new(),
            choice_start: vec![0],
            target: Vec::new(),
            prob: Vec::new(),
            all_sets,
            accept: vec![(0, all_sets)],
        };
        for row in rows {
            for (u, (marks, succ)) in row.iter().enumerate() {
                m.action.push(u as u32);
                m.cost.push(0);
                m.marks.push(*marks);
                m.earned.push(false);
                m.reward.push(0.0);
                m.discount.push(0.9);
                for &(t, p) in succ {
                    m.target.push(t);
                    m.prob.push(p);
                }
                m.choice_start.push(m.target.len() as u32);
            }
            m.state_start.push(m.action.len() as u32);
        }
        m
    }

    #[test]
    fn leaving_choices_split_components() {
        // 0 <-> 1 by deterministic choices; 1 also has a risky choice to 2 (absorbing).
        let m = model(
            &[
                vec![(0b01, vec![(1, 1.0)])],
                vec![(0, vec![(0, 1.0)]), (0b10, vec![(0, 0.5), (2, 0.5)])],
                vec![(0, vec![(2, 1.0)])],
            ],
            0b11,
        );
        let mecs = mec_decomposition(&m, None);
        assert_eq!(mecs.len(), 2);
        let a = mecs.iter().find(|e| e.states == vec![0, 1]).unwrap();
        // The risky choice (index 2) can leave: not kept, so set 1 is not seen inside.
        assert_eq!(a.choices, vec![0, 1]);
        assert_eq!(a.marks, 0b01);
        assert!(!a.is_accepting(0b11));
        assert_eq!(accepting_mecs(&m, mecs).len(), 0);
    }

    #[test]
    fn transient_state_is_in_no_component() {
        // 0 goes to 1 or 2 (both absorbing with a self-loop).
        let m = model(
            &[
                vec![(0, vec![(1, 0.5), (2, 0.5)])],
                vec![(0b1, vec![(1, 1.0)])],
                vec![(0, vec![(2, 1.0)])],
            ],
            0b1,
        );
        let mecs = mec_decomposition(&m, None);
        assert_eq!(mecs.len(), 2);
        assert!(mecs.iter().all(|e| e.states.len() == 1 && e.states[0] != 0));
        let acc = accepting_mecs(&m, mecs);
        assert_eq!(acc.len(), 1);
        assert_eq!(acc[0].states, vec![1]);
    }

    #[test]
    fn rabin_pairs_drop_their_fin_choices() {
        // One state, two self-loops: one sees E and F of the pair (Fin(0) & Inf(1)), the other
        // nothing. Seeing F needs the loop that also sees E: not accepting.
        let mut m = model(&[vec![(0b11, vec![(0, 1.0)]), (0, vec![(0, 1.0)])]], 0b11);
        m.accept = vec![(0b01, 0b10)];
        assert!(accepting_mecs(&m, mec_decomposition(&m, None)).is_empty());
        // A second pair Inf(0) alone accepts through the first loop.
        m.accept.push((0, 0b01));
        let acc = accepting_mecs(&m, mec_decomposition(&m, None));
        assert_eq!(acc.len(), 1);
        assert_eq!(acc[0].choices, vec![0, 1]);
    }

    #[test]
    fn deadlock_is_in_no_component() {
        let m = model(&[vec![(0, vec![(1, 1.0)])], vec![]], 0);
        assert!(mec_decomposition(&m, None).is_empty());
    }

    /// The decomposition as it was computed before (SCCs of the whole sub-MDP in every
    /// round, until no choice or state is dropped), the reference of the incremental one.
    fn reference(m: &ExplicitModel) -> Vec<Mec> {
        let n = m.num_states();
        let mut state_alive = vec![true; n];
        let mut choice_alive = vec![true; m.num_choices()];
        loop {
            let ca = &choice_alive;
            let sa = &state_alive;
            let comp = crate::automaton::sccs(n, |x| {
                m.choices(x as u32)
                    .filter(move |&c| sa[x] && ca[c])
                    .flat_map(|c| m.targets(c).iter().map(|&t| t as usize))
            });
            let mut changed = false;
            for x in 0..n {
                if !state_alive[x] {
                    continue;
                }
                let mut any = false;
                for c in m.choices(x as u32) {
                    if !choice_alive[c] {
                        continue;
                    }
                    let out = m
                        .targets(c)
                        .iter()
                        .any(|&t| !state_alive[t as usize] || comp[t as usize] != comp[x]);
                    choice_alive[c] = !out;
                    changed |= out;
                    any |= !out;
                }
                if !any {
                    state_alive[x] = false;
                    changed = true;
                }
            }
            if !changed {
                let mut out: Vec<Mec> = Vec::new();
                let mut slot = vec![usize::MAX; n];
                for x in (0..n).filter(|&x| state_alive[x]) {
                    if slot[comp[x]] == usize::MAX {
                        slot[comp[x]] = out.len();
                        out.push(Mec {
                            states: vec![],
                            choices: vec![],
                            marks: 0,
                        });
                    }
                    let e = &mut out[slot[comp[x]]];
                    e.states.push(x as u32);
                    for c in m.choices(x as u32).filter(|&c| choice_alive[c]) {
                        e.choices.push(c as u32);
                        e.marks |= m.marks[c];
                    }
                }
                return out;
            }
        }
    }

    proptest::proptest! {
        /// On random sparse MDPs (dead ends, self-loops, choices that leave), the
        /// incremental decomposition finds exactly the components of the reference.
        #[test]
        fn incremental_decomposition_matches_the_reference(
            spec in proptest::collection::vec(
                proptest::collection::vec(
                    (0u64..4, proptest::collection::vec(0u32..12, 1..3)), 0..3),
                1..12)
        ) {
            let n = spec.len() as u32;
            let rows: Vec<Vec<Row>> = spec
                .iter()
                .map(|choices| {
                    choices
                        .iter()
                        .map(|(marks, succ)| (*marks, succ.iter().map(|&t| (t % n, 0.5)).collect()))
                        .collect()
                })
                .collect();
            let m = model(&rows, 0b11);
            proptest::prop_assert_eq!(mec_decomposition(&m, None), reference(&m));
        }
    }
}
