//! Export to Storm's explicit DRN format and to the PRISM language (SPEC §8), so that
//! max Pr(φ) and the products can be cross-checked with Storm.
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

use super::error::AnalysisError;
use super::explicit::{ExplicitModel, ModelKind};
use crate::mdp::Mdp;
use crate::product::{ActionKind, Product};
use std::fmt::Write;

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

/// Words the PRISM language reserves (an action named so would not parse).
const PRISM_KEYWORDS: &[&str] = &[
    "A",
    "bool",
    "clock",
    "const",
    "ctmc",
    "C",
    "double",
    "dtmc",
    "E",
    "endinit",
    "endinvariant",
    "endmodule",
    "endrewards",
    "endsystem",
    "false",
    "formula",
    "filter",
    "func",
    "F",
    "global",
    "G",
    "init",
    "invariant",
    "I",
    "int",
    "label",
    "max",
    "mdp",
    "min",
    "module",
    "X",
    "nondeterministic",
    "Pmax",
    "Pmin",
    "P",
    "probabilistic",
    "prob",
    "pta",
    "rate",
    "rewards",
    "Rmax",
    "Rmin",
    "R",
    "S",
    "stochastic",
    "system",
    "true",
    "U",
    "W",
    "smg",
    "player",
    "endplayer",
    "rate",
    "ceil",
    "floor",
    "pow",
    "mod",
    "log",
];

/// Names an MDP action may not take: the PRISM variables (an action label may not share a
/// variable's name) and the actions the exporters add.
const ACTION_RESERVED: &[&str] = &["s", "l", "x", "start", "deadlock"];

/// Append formatted text; writing into a `String` cannot fail.
macro_rules! out {
    ($s:expr, $($arg:tt)*) => {{
        let _ = writeln!($s, $($arg)*);
    }};
}

/// Distinct identifiers for `names`, avoiding `reserved` (keywords, built-in labels).
fn identifiers(names: &[String], prefix: &str, reserved: &[&str]) -> Vec<String> {
    let mut used: Vec<String> = Vec::new();
    names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut id: String = n
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if id.is_empty()
                || id.starts_with(|c: char| c.is_ascii_digit())
                || reserved.contains(&id.as_str())
                || PRISM_KEYWORDS.contains(&id.as_str())
            {
                id = format!("{prefix}{id}");
            }
            if used.contains(&id) {
                id = format!("{id}_{i}");
            }
            used.push(id.clone());
            id
        })
        .collect()
}

/// The (state, label) space of an MDP: index of each pair, and each pair's label bitmask.
struct LabelSpace {
    first: Vec<u32>,
    dist: Vec<Vec<(u64, f64)>>,
}

impl LabelSpace {
    fn new(mdp: &Mdp) -> LabelSpace {
        let mut first = vec![0u32];
        let dist: Vec<Vec<(u64, f64)>> = mdp
            .labels
            .iter()
            .map(|d| {
                if d.is_empty() {
                    vec![(0, 1.0)]
                } else {
                    d.clone()
                }
            })
            .collect();
        for d in &dist {
            first.push(first.last().copied().unwrap_or(0) + d.len() as u32);
        }
        LabelSpace { first, dist }
    }

    fn len(&self) -> u32 {
        self.first.last().copied().unwrap_or(0)
    }
}

/// A model in the shape both formats write: states with label names, choices with a name,
/// action rewards and successors.
struct Flat {
    /// Per state: label names and choices `(name, rewards, successors)`.
    states: Vec<(Vec<String>, Vec<FlatChoice>)>,
    initial: u32,
    reward_names: Vec<String>,
    /// PRISM variables: `(name, upper bound)` and each state's values.
    vars: Vec<(String, u32)>,
    values: Vec<Vec<u32>>,
    origin: Vec<Option<u32>>,
    /// Every label name, so that PRISM can declare those that hold nowhere.
    all_labels: Vec<String>,
    comment: String,
}

struct FlatChoice {
    name: String,
    rewards: Vec<f64>,
    succ: Vec<(u32, f64)>,
}

/// The MDP with labels folded into the state, in DRN.
pub fn mdp_to_drn(mdp: &Mdp) -> Result<Export, AnalysisError> {
    let (flat, ex) = flatten_mdp(mdp)?;
    Ok(Export {
        text: write_drn(&flat),
        ..ex
    })
}

/// The MDP with labels folded into the state, in the PRISM language.
pub fn mdp_to_prism(mdp: &Mdp) -> Result<Export, AnalysisError> {
    let (flat, ex) = flatten_mdp(mdp)?;
    Ok(Export {
        text: write_prism(&flat),
        ..ex
    })
}

fn flatten_mdp(mdp: &Mdp) -> Result<(Flat, Export), AnalysisError> {
    let mdp = mdp
        .clone()
        .normalized()
        .map_err(|e| AnalysisError::Mdp(e.to_string()))?;
    let space = LabelSpace::new(&mdp);
    let ap_names = identifiers(&mdp.aps, "ap_", &["init", "deadlock"]);
    let act_names = identifiers(&mdp.action_names, "a_", ACTION_RESERVED);
    let s0 = mdp.initial as usize;
    let pseudo = space.dist[s0].len() > 1;
    let max_label = space.dist.iter().map(|d| d.len()).max().unwrap_or(1) as u32;
    let mut flat = Flat {
        states: Vec::new(),
        initial: if pseudo { space.len() } else { space.first[s0] },
        reward_names: Vec::new(),
        vars: vec![
            ("s".into(), mdp.num_states() as u32 - u32::from(!pseudo)),
            ("l".into(), max_label - 1),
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
    // Entering s' draws its label: one successor per (s', l').
    let draw = |succ: &mut Vec<(u32, f64)>, s2: usize, p: f64| {
        for (j, &(_, pl)) in space.dist[s2].iter().enumerate() {
            if p * pl > 0.0 {
                succ.push((space.first[s2] + j as u32, p * pl));
            }
        }
    };
    for s in 0..mdp.num_states() {
        for (l, &(bits, _)) in space.dist[s].iter().enumerate() {
            let labels = (0..mdp.aps.len())
                .filter(|&i| bits >> i & 1 == 1)
                .map(|i| ap_names[i].clone())
                .collect();
            let choices = mdp.choices[s]
                .iter()
                .map(|c| {
                    let mut succ = Vec::new();
                    for t in &c.transitions {
                        draw(&mut succ, t.next as usize, t.prob);
                    }
                    FlatChoice {
                        name: act_names[c.action as usize].clone(),
                        rewards: vec![],
                        succ,
                    }
                })
                .collect();
            flat.states.push((labels, choices));
            flat.values.push(vec![s as u32, l as u32]);
            flat.origin.push(Some(space.first[s] + l as u32));
        }
    }
    if pseudo {
        let mut succ = Vec::new();
        draw(&mut succ, s0, 1.0);
        flat.states.push((
            vec![],
            vec![FlatChoice {
                name: "start".into(),
                rewards: vec![],
                succ,
            }],
        ));
        flat.values.push(vec![mdp.num_states() as u32, 0]);
        flat.origin.push(None);
    }
    let flat = reachable_first(flat);
    let labels = mdp.aps.iter().cloned().zip(ap_names).collect();
    let origin = flat.origin.clone();
    let absent = absent_labels(&flat);
    Ok((
        flat,
        Export {
            text: String::new(),
            pseudo_start: pseudo,
            labels,
            origin,
            absent,
        },
    ))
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
    let ap_names = identifiers(&p.mdp.aps, "ap_", &["init", "deadlock"]);
    let act_names = identifiers(&p.action_names, "a_", ACTION_RESERVED);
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
    let origin = flat.origin.clone();
    let absent = absent_labels(&flat);
    (
        flat,
        Export {
            text: String::new(),
            pseudo_start: pseudo,
            labels,
            origin,
            absent,
        },
    )
}

/// Label names that no state carries.
fn absent_labels(f: &Flat) -> Vec<String> {
    f.all_labels
        .iter()
        .filter(|l| !f.states.iter().any(|st| st.0.contains(l)))
        .cloned()
        .collect()
}

/// Keep the states reachable from the start, numbered in breadth-first order from it.
///
/// Besides dropping what cannot matter, this puts the start state first and gives every
/// other state an incoming transition: Storm's LTL checker (stormpy 2.0) fails on a DRN
/// model whose last state has none ("Invalid item count of state labeling").
fn reachable_first(f: Flat) -> Flat {
    let n = f.states.len();
    let mut pos = vec![u32::MAX; n];
    let mut order = vec![f.initial as usize];
    pos[f.initial as usize] = 0;
    let mut head = 0;
    while head < order.len() {
        let x = order[head];
        head += 1;
        for c in &f.states[x].1 {
            for &(t, _) in &c.succ {
                if pos[t as usize] == u32::MAX {
                    pos[t as usize] = order.len() as u32;
                    order.push(t as usize);
                }
            }
        }
    }
    let mut states: Vec<Option<(Vec<String>, Vec<FlatChoice>)>> =
        f.states.into_iter().map(Some).collect();
    let mut out = Flat {
        states: Vec::with_capacity(order.len()),
        initial: 0,
        reward_names: f.reward_names,
        vars: f.vars,
        values: Vec::with_capacity(order.len()),
        origin: Vec::with_capacity(order.len()),
        all_labels: f.all_labels,
        comment: f.comment,
    };
    for &x in &order {
        if let Some((labels, mut choices)) = states[x].take() {
            for c in &mut choices {
                for e in &mut c.succ {
                    e.0 = pos[e.0 as usize];
                }
            }
            out.states.push((labels, choices));
        }
        out.values.push(f.values[x].clone());
        out.origin.push(f.origin[x]);
    }
    out
}

fn rewards_text(r: &[f64]) -> String {
    if r.is_empty() {
        String::new()
    } else {
        let v: Vec<String> = r.iter().map(|x| format!("{x}")).collect();
        format!(" [{}]", v.join(", "))
    }
}

/// Successors by ascending target with duplicates merged (Storm's matrix builder wants
/// the columns of a row in order).
fn sorted(succ: &[(u32, f64)]) -> Vec<(u32, f64)> {
    let mut v = succ.to_vec();
    v.sort_by_key(|e| e.0);
    let mut out: Vec<(u32, f64)> = Vec::with_capacity(v.len());
    for (t, p) in v {
        match out.last_mut() {
            Some(last) if last.0 == t => last.1 += p,
            _ => out.push((t, p)),
        }
    }
    out
}

fn write_drn(f: &Flat) -> String {
    let mut s = String::new();
    out!(s, "// ldgba-rl export: {}", f.comment);
    out!(s, "@type: MDP");
    out!(s, "@parameters\n");
    out!(s, "@reward_models\n{}", f.reward_names.join(" "));
    out!(s, "@nr_states\n{}", f.states.len());
    let nc: usize = f.states.iter().map(|st| st.1.len()).sum();
    out!(s, "@nr_choices\n{nc}");
    out!(s, "@model");
    let zero = vec![0.0; f.reward_names.len()];
    for (x, (labels, choices)) in f.states.iter().enumerate() {
        let mut line = format!("state {x}{}", rewards_text(&zero));
        if x as u32 == f.initial {
            line.push_str(" init");
        }
        for l in labels {
            line.push(' ');
            line.push_str(l);
        }
        out!(s, "{line}");
        for c in choices {
            out!(s, "\taction {}{}", c.name, rewards_text(&c.rewards));
            for (t, p) in sorted(&c.succ) {
                out!(s, "\t\t{t} : {p}");
            }
        }
    }
    s
}

fn write_prism(f: &Flat) -> String {
    let mut s = String::new();
    out!(s, "// ldgba-rl export: {}", f.comment);
    out!(s, "mdp\n\nmodule ldgba_export");
    let init = &f.values[f.initial as usize];
    for (k, (name, hi)) in f.vars.iter().enumerate() {
        out!(s, "  {name} : [0..{hi}] init {};", init[k]);
    }
    let guard = |vals: &[u32]| -> String {
        f.vars
            .iter()
            .zip(vals)
            .map(|((n, _), v)| format!("{n}={v}"))
            .collect::<Vec<_>>()
            .join(" & ")
    };
    let update = |vals: &[u32]| -> String {
        f.vars
            .iter()
            .zip(vals)
            .map(|((n, _), v)| format!("({n}'={v})"))
            .collect::<Vec<_>>()
            .join("&")
    };
    // In the labeled MDP every label of a state has the same choices: one command per
    // (state, action) guarded by the state alone.
    let share_label = f.vars.len() == 2;
    let mut done = vec![false; f.vars[0].1 as usize + 1];
    for (x, (_, choices)) in f.states.iter().enumerate() {
        let vals = &f.values[x];
        if share_label {
            if done[vals[0] as usize] {
                continue;
            }
            done[vals[0] as usize] = true;
        }
        let g = if share_label {
            format!("{}={}", f.vars[0].0, vals[0])
        } else {
            guard(vals)
        };
        for c in choices {
            let body: Vec<String> = sorted(&c.succ)
                .into_iter()
                .map(|(t, p)| format!("{p}:{}", update(&f.values[t as usize])))
                .collect();
            out!(s, "  [{}] {g} -> {};", c.name, body.join(" + "));
        }
    }
    out!(s, "endmodule\n");
    for (k, name) in f.reward_names.iter().enumerate() {
        out!(s, "rewards \"{name}\"");
        let mut any = false;
        for (x, (_, choices)) in f.states.iter().enumerate() {
            for c in choices {
                if c.rewards[k] != 0.0 {
                    any = true;
                    out!(
                        s,
                        "  [{}] {} : {};",
                        c.name,
                        guard(&f.values[x]),
                        c.rewards[k]
                    );
                }
            }
        }
        if !any {
            // PRISM wants at least one item in a reward structure.
            out!(s, "  true : 0;");
        }
        out!(s, "endrewards\n");
    }
    let mut names: Vec<&String> = f.states.iter().flat_map(|st| st.0.iter()).collect();
    names.extend(f.all_labels.iter());
    names.sort();
    names.dedup();
    for name in names {
        let holds: Vec<String> = f
            .states
            .iter()
            .enumerate()
            .filter(|(_, st)| st.0.contains(name))
            .map(|(x, _)| format!("({})", guard(&f.values[x])))
            .collect();
        let expr = if holds.is_empty() {
            "false".to_string()
        } else {
            holds.join(" | ")
        };
        out!(s, "label \"{name}\" = {expr};");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{Choice, Transition};

    fn mdp() -> Mdp {
        Mdp {
            aps: vec!["b1".into(), "door open".into()],
            state_names: vec!["s0".into(), "s1".into()],
            action_names: vec!["go".into(), "max".into()],
            choices: vec![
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
            labels: vec![vec![(0, 1.0)], vec![(1, 0.25), (3, 0.75)]],
            initial: 0,
        }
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
