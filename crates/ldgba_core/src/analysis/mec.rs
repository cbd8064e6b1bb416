//! Maximal end components of an explicit model and the accepting ones for generalized
//! Büchi acceptance (SPEC §8).
//!
//! An end component is a set of states with, per state, a non-empty set of kept choices
//! whose successors stay inside, strongly connected under those choices. The decomposition is
//! the standard iterated-SCC algorithm: compute SCCs of the current sub-MDP, drop choices
//! that can leave their SCC, drop states left without a choice, repeat until stable.

use super::explicit::ExplicitModel;
use crate::automaton::sccs;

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
    let n = m.num_states();
    let mut state_alive: Vec<bool> = match within {
        Some(w) => w.to_vec(),
        None => vec![true; n],
    };
    let mut choice_alive = vec![false; m.num_choices()];
    for x in 0..n as u32 {
        if state_alive[x as usize] {
            for c in m.choices(x) {
                choice_alive[c] = m.targets(c).iter().all(|&t| state_alive[t as usize]);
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

/// The MECs that see every acceptance set of the model's automaton.
pub fn accepting_mecs(m: &ExplicitModel, mecs: Vec<Mec>) -> Vec<Mec> {
    mecs.into_iter()
        .filter(|e| e.is_accepting(m.all_sets))
        .collect()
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
    fn deadlock_is_in_no_component() {
        let m = model(&[vec![(0, vec![(1, 1.0)])], vec![]], 0);
        assert!(mec_decomposition(&m, None).is_empty());
    }
}
