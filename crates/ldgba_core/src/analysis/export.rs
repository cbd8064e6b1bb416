//! Export to Storm's explicit DRN format and to the PRISM language (docs/analysis.md), so that
//! max Pr(φ) and the products can be cross-checked with Storm. The MDP export and both
//! writers live with the other model formats in [`crate::mdp::io`]; this file adds the
//! product exports and keeps the analysis-side names of the MDP export.

use super::error::AnalysisError;
use super::explicit::{ExplicitModel, ModelKind};
use crate::mdp::io::flat::{identifiers, reachable_first, Flat, FlatChoice, ACTION_RESERVED};
use crate::mdp::io::write::{write_drn, write_prism};
pub use crate::mdp::io::Export;
use crate::mdp::Mdp;
use crate::product::{ActionKind, Product};

/// The MDP with labels folded into the state, in DRN (see [`Mdp::export_drn`]).
pub fn mdp_to_drn(mdp: &Mdp) -> Result<Export, AnalysisError> {
    mdp.export_drn()
        .map_err(|e| AnalysisError::Mdp(e.to_string()))
}

/// The MDP with labels folded into the state, in the PRISM language (see
/// [`Mdp::export_prism`]).
pub fn mdp_to_prism(mdp: &Mdp) -> Result<Export, AnalysisError> {
    mdp.export_prism()
        .map_err(|e| AnalysisError::Mdp(e.to_string()))
}

/// An enumerated product (engine or LDGBA product) in DRN, with the training reward and
/// the violation cost as action reward models `reward` and `cost`.
pub fn product_to_drn(p: &Product, m: &ExplicitModel) -> Export {
    let (flat, ex) = flatten_product(p, m);
    Export {
        text: write_drn(&flat),
        ..ex
    }
}

/// An enumerated product in the PRISM language (one variable `x`, the explicit state).
pub fn product_to_prism(p: &Product, m: &ExplicitModel) -> Export {
    let (flat, ex) = flatten_product(p, m);
    Export {
        text: write_prism(&flat),
        ..ex
    }
}

fn flatten_product(p: &Product, m: &ExplicitModel) -> (Flat, Export) {
    let ap_names = identifiers(&p.mdp.aps, "ap_", &["init", "deadlock", "hard_violation"]);
    let act_names = identifiers(&p.mdp.action_names, "a_", ACTION_RESERVED);
    let n = m.num_states() as u32;
    let pseudo = m.initial.len() != 1;
    let what = match m.kind {
        ModelKind::Product(mode) => format!("{mode:?} product, with frontier"),
        ModelKind::Ldgba => "MDP x LDGBA product, no frontier".into(),
    };
    let mut flat = Flat {
        states: Vec::new(),
        initial: if pseudo { n } else { m.initial[0].0 },
        reward_names: vec!["reward".into(), "cost".into()],
        vars: vec![("x".into(), n - u32::from(!pseudo))],
        values: Vec::new(),
        origin: Vec::new(),
        all_labels: ap_names.clone(),
        comment: format!(
            "{what}; {n} states; variable x is the explicit state of ldgba_core::analysis{}",
            if pseudo {
                "; the last state draws the start label: check X phi from it"
            } else {
                ""
            }
        ),
    };
    for x in 0..n {
        let id = m.ids[x as usize];
        let parts = p.decode(id);
        let mut labels: Vec<String> = p
            .label_names(parts.s, parts.label)
            .iter()
            .filter_map(|a| p.mdp.ap_index(a).map(|i| ap_names[i].clone()))
            .collect();
        if p.is_terminal(id) {
            // The hard task ended the run here: no label, no reward, one self-loop (the
            // engine's −penalty with discount 0 has no per-step form in the tools).
            flat.states.push((
                vec!["hard_violation".into()],
                vec![FlatChoice {
                    name: "hard_violation".into(),
                    rewards: vec![0.0, 0.0],
                    succ: vec![(x, 1.0)],
                }],
            ));
            flat.values.push(vec![x]);
            flat.origin.push(Some(x));
            continue;
        }
        let mut choices: Vec<FlatChoice> = m
            .choices(x)
            .map(|c| {
                let name = match p.action_kind(id, m.action[c]) {
                    ActionKind::Move { action, edge } => format!(
                        "{}_e{edge}",
                        act_names[p.global_action(parts.s, action) as usize]
                    ),
                    ActionKind::Epsilon { target } => format!("eps_q{target}"),
                };
                FlatChoice {
                    name,
                    rewards: vec![m.reward[c], m.cost[c] as f64],
                    succ: m.successors(c).collect(),
                }
            })
            .collect();
        if choices.is_empty() {
            // Both tools want a choice everywhere: a rejecting sink loops on itself.
            labels.push("deadlock".into());
            choices.push(FlatChoice {
                name: "deadlock".into(),
                rewards: vec![0.0, 0.0],
                succ: vec![(x, 1.0)],
            });
        }
        flat.states.push((labels, choices));
        flat.values.push(vec![x]);
        flat.origin.push(Some(x));
    }
    if pseudo {
        flat.states.push((
            vec![],
            vec![FlatChoice {
                name: "start".into(),
                rewards: vec![0.0, 0.0],
                succ: m.initial.clone(),
            }],
        ));
        flat.values.push(vec![n]);
        flat.origin.push(None);
    }
    let flat = reachable_first(flat);
    let labels = p.mdp.aps.iter().cloned().zip(ap_names).collect();
    let ex = Export::of(&flat, pseudo, labels);
    (flat, ex)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{Choice, Transition};

    fn mdp() -> Mdp {
        Mdp::new(
            vec!["b1".into(), "door open".into()],
            vec!["s0".into(), "s1".into()],
            vec!["go".into(), "max".into()],
            vec![
                vec![Choice {
                    action: 0,
                    transitions: vec![
                        Transition { next: 1, prob: 0.5 },
                        Transition { next: 0, prob: 0.5 },
                    ],
                }],
                vec![Choice {
                    action: 1,
                    transitions: vec![Transition { next: 0, prob: 1.0 }],
                }],
            ],
            vec![vec![(0, 1.0)], vec![(1, 0.25), (3, 0.75)]],
            0,
        )
    }

    #[test]
    fn drn_folds_labels_into_states() {
        let e = mdp_to_drn(&mdp()).unwrap();
        assert!(!e.pseudo_start);
        assert_eq!(e.labels[1], ("door open".into(), "door_open".into()));
        let t = &e.text;
        assert!(t.contains("@nr_states\n3\n"), "{t}");
        assert!(
            t.contains("state 0 init\n\taction go\n\t\t0 : 0.5\n\t\t1 : 0.125\n\t\t2 : 0.375\n")
        );
        assert!(t.contains("state 2 b1 door_open\n\taction a_max\n\t\t0 : 1"));
    }

    #[test]
    fn prism_guards_on_the_state_and_draws_the_label() {
        let mut m = mdp();
        m.initial = 1;
        let e = mdp_to_prism(&m).unwrap();
        assert!(e.pseudo_start);
        let t = &e.text;
        assert!(t.contains("s : [0..2] init 2;"), "{t}");
        let go = t.lines().find(|l| l.contains("[go] s=0 -> ")).unwrap();
        for term in [
            "0.5:(s'=0)&(l'=0)",
            "0.125:(s'=1)&(l'=0)",
            "0.375:(s'=1)&(l'=1)",
        ] {
            assert!(go.contains(term), "{go}");
        }
        // The extra start state comes first, so Storm's DRN numbering starts there.
        assert_eq!(e.origin[0], None);
        assert!(t.contains("[start] s=2 -> 0.25:(s'=1)&(l'=0) + 0.75:(s'=1)&(l'=1);"));
        assert!(t.contains("label \"door_open\" = (s=1 & l=1);"));
    }
}
