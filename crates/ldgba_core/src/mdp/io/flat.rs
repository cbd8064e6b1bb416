//! The model shape both export formats write (states with label names, named choices with
//! action rewards), and the helpers that shape it: identifiers and breadth-first renumbering.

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
pub(crate) const ACTION_RESERVED: &[&str] = &["s", "l", "x", "start", "deadlock", "hard_violation"];

/// Distinct identifiers for `names`, avoiding `reserved` (keywords, built-in labels).
pub(crate) fn identifiers(names: &[String], prefix: &str, reserved: &[&str]) -> Vec<String> {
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
pub(crate) struct Flat {
    /// Per state: label names and choices.
    pub states: Vec<(Vec<String>, Vec<FlatChoice>)>,
    /// The start state.
    pub initial: u32,
    /// Names of the action reward models (one value per name in every choice).
    pub reward_names: Vec<String>,
    /// PRISM variables: `(name, upper bound)`.
    pub vars: Vec<(String, u32)>,
    /// Each state's values of [`Flat::vars`].
    pub values: Vec<Vec<u32>>,
    /// What each state stands for (see `Export::origin`).
    pub origin: Vec<Option<u32>>,
    /// Every label name, so that PRISM can declare those that hold nowhere.
    pub all_labels: Vec<String>,
    /// A one-line description written as the first comment.
    pub comment: String,
}

/// One choice of a [`Flat`] state.
pub(crate) struct FlatChoice {
    /// Action name (an identifier).
    pub name: String,
    /// One value per reward model.
    pub rewards: Vec<f64>,
    /// Successors and probabilities.
    pub succ: Vec<(u32, f64)>,
}

/// Label names that no state carries.
pub(crate) fn absent_labels(f: &Flat) -> Vec<String> {
    f.all_labels
        .iter()
        .filter(|l| !f.states.iter().any(|st| st.0.contains(l)))
        .cloned()
        .collect()
}

/// `i` as a `usize` index (u32 always fits on the platforms we build for).
pub(crate) fn ix(i: u32) -> usize {
    usize::try_from(i).unwrap_or(usize::MAX)
}

/// Keep the states reachable from the start, numbered in breadth-first order from it.
///
/// Besides dropping what cannot matter, this puts the start state first and gives every
/// other state an incoming transition: Storm's LTL checker (stormpy 2.0) fails on a DRN
/// model whose last state has none ("Invalid item count of state labeling"). Successors
/// outside the model are dropped (the builders never make them).
pub(crate) fn reachable_first(f: Flat) -> Flat {
    let n = f.states.len();
    let mut pos = vec![u32::MAX; n];
    let mut order: Vec<u32> = Vec::new();
    if let Some(p) = pos.get_mut(ix(f.initial)) {
        *p = 0;
        order.push(f.initial);
    }
    let mut head = 0;
    while let Some(&x) = order.get(head) {
        head += 1;
        let Some(st) = f.states.get(ix(x)) else {
            continue;
        };
        for &(t, _) in st.1.iter().flat_map(|c| c.succ.iter()) {
            if let Some(p) = pos.get_mut(ix(t)) {
                if *p == u32::MAX {
                    *p = u32::try_from(order.len()).unwrap_or(u32::MAX);
                    order.push(t);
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
        let x = ix(x);
        if let Some((labels, mut choices)) = states.get_mut(x).and_then(Option::take) {
            for c in &mut choices {
                c.succ.retain_mut(|e| match pos.get(ix(e.0)) {
                    Some(&p) => {
                        e.0 = p;
                        true
                    }
                    None => false,
                });
            }
            out.states.push((labels, choices));
        }
        out.values
            .push(f.values.get(x).cloned().unwrap_or_default());
        out.origin.push(f.origin.get(x).copied().flatten());
    }
    out
}
