//! The DRN and PRISM-language writers of a [`Flat`] model (used by the MDP export here and
//! by the product exports of `analysis`).

use std::fmt::Write;

use super::flat::{ix, Flat};

/// Append formatted text; writing into a `String` cannot fail.
macro_rules! out {
    ($s:expr, $($arg:tt)*) => {{
        let _ = writeln!($s, $($arg)*);
    }};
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

/// The model in Storm's DRN format.
pub(crate) fn write_drn(f: &Flat) -> String {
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
        if x == ix(f.initial) {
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

/// `x=1 & l=0`: the guard of a state with values `vals`.
fn guard(f: &Flat, vals: &[u32]) -> String {
    f.vars
        .iter()
        .zip(vals)
        .map(|((n, _), v)| format!("{n}={v}"))
        .collect::<Vec<_>>()
        .join(" & ")
}

/// `(x'=1)&(l'=0)`: the update to a state with values `vals`.
fn update(f: &Flat, vals: &[u32]) -> String {
    f.vars
        .iter()
        .zip(vals)
        .map(|((n, _), v)| format!("({n}'={v})"))
        .collect::<Vec<_>>()
        .join("&")
}

/// The values of state `x` (empty if out of range).
fn values(f: &Flat, x: u32) -> &[u32] {
    f.values.get(ix(x)).map_or(&[], Vec::as_slice)
}

/// The model in the PRISM language: one module, one command per (state, action).
pub(crate) fn write_prism(f: &Flat) -> String {
    let mut s = String::new();
    out!(s, "// ldgba-rl export: {}", f.comment);
    out!(s, "mdp\n\nmodule ldgba_export");
    let init = values(f, f.initial);
    for ((name, hi), v) in f.vars.iter().zip(init) {
        out!(s, "  {name} : [0..{hi}] init {v};");
    }
    write_commands(&mut s, f);
    out!(s, "endmodule\n");
    write_rewards(&mut s, f);
    write_labels(&mut s, f);
    s
}

fn write_commands(s: &mut String, f: &Flat) {
    // In the labeled MDP every label of a state has the same choices: one command per
    // (state, action) guarded by the state alone.
    let first = f.vars.first();
    let share_label = f.vars.len() == 2;
    let mut done = vec![false; first.map_or(0, |v| ix(v.1).saturating_add(1))];
    for (x, (_, choices)) in f.states.iter().enumerate() {
        let vals = f.values.get(x).map_or(&[][..], Vec::as_slice);
        let g = match (share_label, first, vals.first()) {
            (true, Some((name, _)), Some(&v)) => {
                match done.get_mut(ix(v)) {
                    Some(seen) if !*seen => *seen = true,
                    _ => continue,
                }
                format!("{name}={v}")
            }
            _ => guard(f, vals),
        };
        for c in choices {
            let body: Vec<String> = sorted(&c.succ)
                .into_iter()
                .map(|(t, p)| format!("{p}:{}", update(f, values(f, t))))
                .collect();
            out!(s, "  [{}] {g} -> {};", c.name, body.join(" + "));
        }
    }
}

fn write_rewards(s: &mut String, f: &Flat) {
    for (k, name) in f.reward_names.iter().enumerate() {
        out!(s, "rewards \"{name}\"");
        let mut any = false;
        for (x, (_, choices)) in f.states.iter().enumerate() {
            let vals = f.values.get(x).map_or(&[][..], Vec::as_slice);
            for c in choices {
                let r = c.rewards.get(k).copied().unwrap_or(0.0);
                if r != 0.0 {
                    any = true;
                    out!(s, "  [{}] {} : {r};", c.name, guard(f, vals));
                }
            }
        }
        if !any {
            // PRISM wants at least one item in a reward structure.
            out!(s, "  true : 0;");
        }
        out!(s, "endrewards\n");
    }
}

fn write_labels(s: &mut String, f: &Flat) {
    let mut names: Vec<&String> = f.states.iter().flat_map(|st| st.0.iter()).collect();
    names.extend(f.all_labels.iter());
    names.sort();
    names.dedup();
    for name in names {
        let holds: Vec<String> = f
            .states
            .iter()
            .zip(&f.values)
            .filter(|(st, _)| st.0.contains(name))
            .map(|(_, vals)| format!("({})", guard(f, vals)))
            .collect();
        let expr = if holds.is_empty() {
            "false".to_string()
        } else {
            holds.join(" | ")
        };
        out!(s, "label \"{name}\" = {expr};");
    }
}
