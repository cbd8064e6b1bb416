//! Graphviz export for looking at automata: guards in AP names, marks as coloured `{0,2}`
//! sets (one parallel line per set), ε-jumps dashed.

use std::fmt::{self, Write as _};

use super::hoa_write::{acc_to_string, bits};
use super::model::{Automaton, Guard};

/// One colour per acceptance set (cycled), chosen to stay distinguishable when drawn side by side.
const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// A guard in readable form over AP names, e.g. `a & !b | c` (`true`, `false` for constants).
///
/// Names that are not plain identifiers are double-quoted so that `"x > 2"` stays one atom;
/// indices without a name print as `#i`.
pub fn guard_to_string(guard: &Guard, aps: &[String]) -> String {
    if guard.is_false() {
        return "false".into();
    }
    let name = |i: u32| match aps.get(i as usize) {
        None => format!("#{i}"),
        Some(n) if plain(n) => n.clone(),
        Some(n) => format!("\"{}\"", n.replace('\\', "\\\\").replace('"', "\\\"")),
    };
    let cubes: Vec<String> = guard
        .cubes
        .iter()
        .map(|c| {
            if c.care == 0 {
                return "true".to_string();
            }
            let lits: Vec<String> = bits(c.care)
                .map(|i| {
                    if c.value >> i & 1 == 1 {
                        name(i)
                    } else {
                        format!("!{}", name(i))
                    }
                })
                .collect();
            lits.join(" & ")
        })
        .collect();
    cubes.join(" | ")
}

/// Whether an AP name can be printed bare without being misread as an operator or constant.
fn plain(n: &str) -> bool {
    n.bytes()
        .next()
        .is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && n.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
        && n != "true"
        && n != "false"
}

/// Text inside a DOT double-quoted string; `\n` in our own labels stays a DOT line break.
fn esc(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

/// Graphviz text showing states, guards, marks and ε-jumps.
pub fn to_dot(aut: &Automaton) -> String {
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = write_dot(&mut out, aut);
    out
}

fn write_dot(out: &mut String, aut: &Automaton) -> fmt::Result {
    let title = aut.name.as_deref().unwrap_or("automaton");
    writeln!(out, "digraph \"{}\" {{", esc(title))?;
    writeln!(out, "  rankdir=LR;")?;
    let acc = format!("{} [{} sets]", acc_to_string(&aut.acceptance), aut.num_sets);
    writeln!(
        out,
        "  label=\"{}\\n{}\"; labelloc=\"t\";",
        esc(title),
        esc(&acc)
    )?;
    writeln!(out, "  node [shape=circle, fontname=\"Helvetica\"];")?;
    writeln!(out, "  edge [fontname=\"Helvetica\"];")?;
    for (i, q) in aut.initial.iter().enumerate() {
        writeln!(
            out,
            "  init{i} [label=\"\", shape=none, width=0, height=0];"
        )?;
        writeln!(out, "  init{i} -> {q};")?;
    }
    for (q, s) in aut.states.iter().enumerate() {
        match &s.name {
            Some(n) => writeln!(out, "  {q} [label=\"{q}\\n{}\"];", esc(n))?,
            None => writeln!(out, "  {q} [label=\"{q}\"];")?,
        }
    }
    for (q, s) in aut.states.iter().enumerate() {
        for e in &s.edges {
            if e.guard.is_false() {
                continue;
            }
            let mut label = esc(&guard_to_string(&e.guard, &aut.aps));
            let mut attrs = String::new();
            if e.marks != 0 {
                let sets: Vec<String> = bits(e.marks).map(|i| i.to_string()).collect();
                label.push_str(&format!("\\n{{{}}}", sets.join(",")));
                let colours: Vec<&str> = bits(e.marks)
                    .map(|i| PALETTE[i as usize % PALETTE.len()])
                    .collect();
                attrs = format!(", color=\"{}\"", colours.join(":"));
            }
            writeln!(out, "  {q} -> {} [label=\"{label}\"{attrs}];", e.target)?;
        }
        for p in &s.epsilon {
            writeln!(out, "  {q} -> {p} [label=\"ε\", style=dashed];")?;
        }
    }
    writeln!(out, "}}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::automaton::{Cube, Edge, State};

    #[test]
    fn guards_read_naturally() {
        let aps: Vec<String> = vec!["a".into(), "b".into(), "x > 2".into()];
        let g = Guard {
            cubes: vec![Cube { care: 3, value: 1 }, Cube { care: 4, value: 4 }],
        };
        assert_eq!(guard_to_string(&g, &aps), "a & !b | \"x > 2\"");
        assert_eq!(guard_to_string(&Guard::tt(), &aps), "true");
        assert_eq!(guard_to_string(&Guard::ff(), &aps), "false");
        let g = Guard {
            cubes: vec![Cube { care: 8, value: 0 }],
        };
        assert_eq!(guard_to_string(&g, &aps), "!#3");
    }

    #[test]
    fn dot_shows_marks_jumps_and_start() {
        let mut a = Automaton::new(vec!["a".into()], 2);
        a.initial = vec![0];
        a.states = vec![
            State {
                name: Some("F\"a\"".into()),
                edges: vec![],
                epsilon: vec![1],
            },
            State {
                name: None,
                edges: vec![Edge {
                    target: 1,
                    guard: Guard {
                        cubes: vec![Cube { care: 1, value: 1 }],
                    },
                    marks: 0b11,
                }],
                epsilon: vec![],
            },
        ];
        let d = to_dot(&a);
        assert!(d.starts_with("digraph \"automaton\" {\n"));
        assert!(d.contains("init0 -> 0;"));
        assert!(d.contains("0 [label=\"0\\nF\\\"a\\\"\"];"));
        assert!(d.contains("1 -> 1 [label=\"a\\n{0,1}\", color=\"#1f77b4:#d62728\"];"));
        assert!(d.contains("0 -> 1 [label=\"ε\", style=dashed];"));
        assert!(d.contains("Inf(0)&Inf(1) [2 sets]"));
        assert!(d.trim_end().ends_with('}'));
    }
}
