//! Maximal end components of an explicit model and the accepting ones for the model's
//! acceptance condition in DNF (docs/analysis.md): generalized Büchi is one pair with no
//! Fin-set, a Rabin condition one pair per Rabin pair.
//!
//! An end component is a set of states with, per state, a non-empty set of kept choices
//! whose successors stay inside, strongly connected under those choices. The decomposition is
//! the standard iterated-SCC algorithm: compute SCCs of the current sub-MDP, drop choices
//! that can leave their SCC, drop states left without a choice, repeat until stable.

use super::explicit::ExplicitModel;
use crate::automaton::sccs;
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
    let n = m.num_states();
    let mut state_alive: Vec<bool> = match within {
        Some(w) => w.to_vec(),
        None => vec![true; n],
    };
    let mut choice_alive = vec![false; m.num_choices()];
    for x in 0..n as u32 {
        if state_alive[x as usize] {
            for c in m.choices(x) {
                choice_alive[c] = keep(c) && m.targets(c).iter().all(|&t| state_alive[t as usize]);
            }
        }
    }
    loop {
        let ca = &choice_alive;
        let comp = sccs(n, |x| {
            let alive = state_alive[x];
            m.choices(x as u32)
                .filter(move |&c| alive && ca[c])
                .flat_map(|c| m.targets(c).iter().map(|&t| t as usize))
        });
        let mut changed = false;
        for x in 0..n as u32 {
            if !state_alive[x as usize] {
                continue;
            }
            let mut any = false;
            for c in m.choices(x) {
                if !choice_alive[c] {
                    continue;
                }
                let cx = comp[x as usize];
                if m.targets(c)
                    .iter()
                    .any(|&t| !state_alive[t as usize] || comp[t as usize] != cx)
                {
                    choice_alive[c] = false;
                    changed = true;
                } else {
                    any = true;
                }
            }
            if !any {
                state_alive[x as usize] = false;
                changed = true;
            }
        }
        if !changed {
            return collect(m, &comp, &state_alive, &choice_alive);
        }
    }
}

/// Group the surviving states by SCC into components.
fn collect(m: &ExplicitModel, comp: &[usize], alive: &[bool], choice_alive: &[bool]) -> Vec<Mec> {
    let mut slot: Vec<usize> = vec![usize::MAX; comp.len()];
    let mut out: Vec<Mec> = Vec::new();
    for x in 0..m.num_states() as u32 {
        if !alive[x as usize] {
            continue;
        }
        let k = comp[x as usize];
        if slot[k] == usize::MAX {
            slot[k] = out.len();
            out.push(Mec {
                states: Vec::new(),
                choices: Vec::new(),
                marks: 0,
            });
        }
        let mec = &mut out[slot[k]];
        mec.states.push(x);
        for c in m.choices(x) {
            if choice_alive[c] {
                mec.choices.push(c as u32);
                mec.marks |= m.marks[c];
            }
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
            index: (0..rows.len() as u32).map(|i| (i, i)).collect(),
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
}
