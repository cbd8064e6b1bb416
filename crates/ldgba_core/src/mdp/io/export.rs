//! Export of an MDP to Storm's explicit DRN format and to the PRISM language (docs/analysis.md), so
//! that max Pr(φ) can be cross-checked with Storm.
//!
//! Our labels are probabilistic and resampled at every visit, which neither format has. So
//! the exported state space is the (state, label) pairs: entering s' draws its label l' as
//! part of the transition, and the AP labels of (s', l') are those of l'. Storm then reads
//! the label of the current state exactly as our product does. When the start state has
//! several labels, an extra start state draws the first label; a formula must then be
//! checked as `X φ` from it ([`Export::pseudo_start`] says so).
//!
//! Label and action names are made identifiers (Storm's property parser takes nothing
//! else); [`Export::labels`] maps each AP to its exported name.

use super::flat::ACTION_RESERVED;
use super::flat::{absent_labels, identifiers, ix, reachable_first, Flat, FlatChoice};
use super::write::{write_drn, write_prism};
use crate::mdp::{Mdp, MdpError};

/// An exported model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Export {
    /// The file contents.
    pub text: String,
    /// Whether an extra start state was added (check `X φ` instead of `φ`).
    pub pseudo_start: bool,
    /// `(AP, exported label name)` for every AP.
    pub labels: Vec<(String, String)>,
    /// What each exported state (in DRN order) stands for: the (state, label) index `sl`
    /// of the product's numbering for an MDP export, the explicit state for a product
    /// export; `None` for the extra start state.
    pub origin: Vec<Option<u32>>,
    /// Exported label names no exported state carries. The DRN format has no label
    /// declarations, so Storm does not know these: a property must say `false` for them.
    /// (The PRISM export declares them as `false`.)
    pub absent: Vec<String>,
}

impl Export {
    /// The export of `flat` with the text left empty (the caller writes it).
    pub(crate) fn of(flat: &Flat, pseudo_start: bool, labels: Vec<(String, String)>) -> Export {
        Export {
            text: String::new(),
            pseudo_start,
            labels,
            origin: flat.origin.clone(),
            absent: absent_labels(flat),
        }
    }
}

/// The (state, label) space of an MDP: index of each pair, and each pair's label bitmask.
struct LabelSpace {
    first: Vec<u32>,
    dist: Vec<Vec<(u64, f64)>>,
}

impl LabelSpace {
    fn new(mdp: &Mdp) -> Result<LabelSpace, MdpError> {
        let mut first = vec![0u32];
        let mut next = 0u32;
        let dist: Vec<Vec<(u64, f64)>> = (0..mdp.num_states())
            .map(|s| mdp.labels(s))
            .map(|d| {
                if d.is_empty() {
                    vec![(0, 1.0)]
                } else {
                    d.to_vec()
                }
            })
            .collect();
        for d in &dist {
            let len = u32::try_from(d.len()).unwrap_or(u32::MAX);
            next = next.checked_add(len).ok_or_else(|| {
                MdpError::too_large(
                    "number of (state, label) pairs",
                    u64::MAX,
                    u32::MAX as usize,
                )
            })?;
            first.push(next);
        }
        Ok(LabelSpace { first, dist })
    }

    fn len(&self) -> u32 {
        self.first.last().copied().unwrap_or(0)
    }

    /// Index of the first pair of state `s`.
    fn first(&self, s: usize) -> u32 {
        self.first.get(s).copied().unwrap_or(0)
    }

    /// The label distribution of state `s`.
    fn dist(&self, s: usize) -> &[(u64, f64)] {
        self.dist.get(s).map_or(&[], Vec::as_slice)
    }

    /// Entering `s2` with probability `p` draws its label: one successor per (s2, l2).
    fn draw(&self, succ: &mut Vec<(u32, f64)>, s2: usize, p: f64) {
        for (j, &(_, pl)) in (0u32..).zip(self.dist(s2)) {
            if p * pl > 0.0 {
                succ.push((self.first(s2) + j, p * pl));
            }
        }
    }
}

impl Mdp {
    /// The MDP with labels folded into the state, in DRN.
    pub fn export_drn(&self) -> Result<Export, MdpError> {
        let (flat, ex) = flatten_mdp(self)?;
        Ok(Export {
            text: write_drn(&flat),
            ..ex
        })
    }

    /// The MDP with labels folded into the state, in the PRISM language.
    pub fn export_prism(&self) -> Result<Export, MdpError> {
        let (flat, ex) = flatten_mdp(self)?;
        Ok(Export {
            text: write_prism(&flat),
            ..ex
        })
    }
}

fn flatten_mdp(mdp: &Mdp) -> Result<(Flat, Export), MdpError> {
    let mdp = mdp.clone().normalized()?;
    let space = LabelSpace::new(&mdp)?;
    let ap_names = identifiers(&mdp.aps, "ap_", &["init", "deadlock"]);
    let act_names = identifiers(&mdp.action_names, "a_", ACTION_RESERVED);
    let s0 = ix(mdp.initial);
    let pseudo = space.dist(s0).len() > 1;
    let max_label = space.dist.iter().map(Vec::len).max().unwrap_or(1);
    let num_states = u32::try_from(mdp.num_states()).unwrap_or(u32::MAX);
    let mut flat = Flat {
        states: Vec::new(),
        initial: if pseudo { space.len() } else { space.first(s0) },
        reward_names: Vec::new(),
        vars: vec![
            ("s".into(), num_states - u32::from(!pseudo)),
            ("l".into(), u32::try_from(max_label).unwrap_or(u32::MAX) - 1),
        ],
        values: Vec::new(),
        origin: Vec::new(),
        all_labels: ap_names.clone(),
        comment: format!(
            "labeled MDP: a state is (MDP state s, index l of its current label); {}",
            if pseudo {
                "the last state draws the start state's label: check X phi from it"
            } else {
                "the start state has a single label"
            }
        ),
    };
    for (s, st) in (0u32..).zip(0..mdp.num_states()) {
        let choices: Vec<(String, Vec<(u32, f64)>)> = mdp
            .choices(st)
            .map(|c| {
                let mut succ = Vec::new();
                for t in c.transitions {
                    space.draw(&mut succ, ix(t.next), t.prob);
                }
                let name = act_names.get(ix(c.action)).cloned().unwrap_or_default();
                (name, succ)
            })
            .collect();
        for (l, &(bits, _)) in (0u32..).zip(space.dist(ix(s))) {
            let labels = ap_names
                .iter()
                .enumerate()
                .filter(|&(i, _)| bits >> i & 1 == 1)
                .map(|(_, name)| name.clone())
                .collect();
            let choices = choices
                .iter()
                .map(|(name, succ)| FlatChoice {
                    name: name.clone(),
                    rewards: vec![],
                    succ: succ.clone(),
                })
                .collect();
            flat.states.push((labels, choices));
            flat.values.push(vec![s, l]);
            flat.origin.push(Some(space.first(ix(s)) + l));
        }
    }
    if pseudo {
        let mut succ = Vec::new();
        space.draw(&mut succ, s0, 1.0);
        flat.states.push((
            vec![],
            vec![FlatChoice {
                name: "start".into(),
                rewards: vec![],
                succ,
            }],
        ));
        flat.values.push(vec![num_states, 0]);
        flat.origin.push(None);
    }
    let flat = reachable_first(flat);
    let labels = mdp.aps.iter().cloned().zip(ap_names).collect();
    let ex = Export::of(&flat, pseudo, labels);
    Ok((flat, ex))
}
