//! The model shape both export formats write, and the DRN and PRISM writers.

use std::fmt::Write;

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
pub(super) const ACTION_RESERVED: &[&str] = &["s", "l", "x", "start", "deadlock", "hard_violation"];

/// Append formatted text; writing into a `String` cannot fail.
macro_rules! out {
    ($s:expr, $($arg:tt)*) => {{
        let _ = writeln!($s, $($arg)*);
    }};
}

/// Distinct identifiers for `names`, avoiding `reserved` (keywords, built-in labels).
pub(super) fn identifiers(names: &[String], prefix: &str, reserved: &[&str]) -> Vec<String> {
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

/// A model in the shape both formats write: states with label names, choices with a name,
/// action rewards and successors.
pub(super) struct Flat {
    /// Per state: label names and choices `(name, rewards, successors)`.
    pub states: Vec<(Vec<String>, Vec<FlatChoice>)>,
    pub initial: u32,
    pub reward_names: Vec<String>,
    /// PRISM variables: `(name, upper bound)` and each state's values.
    pub vars: Vec<(String, u32)>,
    pub values: Vec<Vec<u32>>,
    pub origin: Vec<Option<u32>>,
    /// Every label name, so that PRISM can declare those that hold nowhere.
    pub all_labels: Vec<String>,
    pub comment: String,
}

pub(super) struct FlatChoice {
    pub name: String,
    pub rewards: Vec<f64>,
    pub succ: Vec<(u32, f64)>,
}

/// Label names that no state carries.
pub(super) fn absent_labels(f: &Flat) -> Vec<String> {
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
pub(super) fn reachable_first(f: Flat) -> Flat {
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

pub(super) fn write_drn(f: &Flat) -> String {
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

pub(super) fn write_prism(f: &Flat) -> String {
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
