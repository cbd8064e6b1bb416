//! HOA v1 writer. ε-jumps are either folded away (standard HOA for other tools) or kept as
//! edges labelled by a reserved AP, the convention of Mungojerrie, so that learners can still
//! choose when to jump.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::HashSet;
use std::fmt::{self, Write as _};

use super::model::{AccCond, Automaton, Cube, Edge, Guard};

/// Name of the reserved AP marking ε-edges (also recognized by the reader).
pub(crate) const EPSILON_AP: &str = "epsilon";

/// Header item naming the AP that marks ε-edges (`"NAME"`), or saying none does (`none`).
/// Lowercase, so other tools may ignore it: they then see the marker as an ordinary AP.
pub(crate) const EPSILON_HEADER: &str = "ldgba-epsilon";

/// How ε-jumps are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpsilonMode {
    /// Standard HOA: each jump is replaced by copies of its target's edges.
    Fold,
    /// Jumps become edges labelled by the reserved AP `epsilon`.
    Keep,
}

/// Write the automaton in HOA v1 format.
///
/// With [`EpsilonMode::Keep`] an extra last AP `epsilon` is declared, each jump `q → p` is the
/// edge `[k] p` and every letter edge gets `!k` (k the index of that AP). If the automaton
/// already has an AP named `epsilon`, the reserved AP is named `epsilon_` (more underscores if
/// needed). The header item `ldgba-epsilon: "NAME"` names the reserved AP, so the reader
/// turns exactly those edges back into jumps; in Fold mode an automaton with an AP named
/// `epsilon` gets `ldgba-epsilon: none`, so that AP reads back as an ordinary AP. Both modes
/// therefore read back into the same language whatever the APs are called.
///
/// The header names the tool (`tool: "ldgba-rl" "VERSION"`), the automaton (`name:`, when
/// it has one) and, for a limit-deterministic automaton that is not deterministic, the
/// property `semi-deterministic`.
///
/// Marks outside `0..num_sets` are dropped, since HOA cannot express them.
pub fn to_hoa(aut: &Automaton, eps: EpsilonMode) -> String {
    let mut out = String::new();
    // Writing into a String cannot fail.
    let _ = write_hoa(&mut out, aut, eps);
    out
}

fn write_hoa(out: &mut String, aut: &Automaton, eps: EpsilonMode) -> fmt::Result {
    let edges: Vec<Vec<Edge>> = match eps {
        EpsilonMode::Fold => folded_edges(aut),
        EpsilonMode::Keep => aut.states.iter().map(|s| s.edges.clone()).collect(),
    };
    let eps_ap = (eps == EpsilonMode::Keep).then(|| reserved_name(&aut.aps));
    let mut starts: Vec<u32> = Vec::new();
    for &q in &aut.initial {
        if !starts.contains(&q) {
            starts.push(q);
        }
    }
    let jumps_written = eps == EpsilonMode::Keep && aut.num_epsilon_edges() > 0;

    writeln!(out, "HOA: v1")?;
    writeln!(out, "tool: \"ldgba-rl\" \"{}\"", env!("CARGO_PKG_VERSION"))?;
    if let Some(name) = &aut.name {
        writeln!(out, "name: {}", quote(name))?;
    }
    writeln!(out, "States: {}", aut.states.len())?;
    for q in &starts {
        writeln!(out, "Start: {q}")?;
    }
    write!(out, "AP: {}", aut.aps.len() + usize::from(eps_ap.is_some()))?;
    for ap in aut.aps.iter().chain(eps_ap.as_ref()) {
        write!(out, " {}", quote(ap))?;
    }
    writeln!(out)?;
    if let Some(ap) = &eps_ap {
        writeln!(out, "{EPSILON_HEADER}: {}", quote(ap))?;
    } else if aut.aps.iter().any(|a| a == EPSILON_AP) {
        writeln!(out, "{EPSILON_HEADER}: none")?;
    }
    if let Some(name) = acc_name(aut) {
        writeln!(out, "acc-name: {name}")?;
    }
    writeln!(
        out,
        "Acceptance: {} {}",
        aut.num_sets,
        acc_to_string(&aut.acceptance)
    )?;
    write!(out, "properties: trans-labels explicit-labels trans-acc")?;
    if starts.len() <= 1 && !jumps_written && edges.iter().all(|es| disjoint(es)) {
        write!(out, " deterministic")?;
    } else if starts.len() <= 1 && super::is_limit_deterministic(aut) {
        // Folding or keeping the jumps leaves the deterministic part and every accepting
        // cycle untouched, so the written automaton is semi-deterministic in HOA's sense.
        write!(out, " semi-deterministic")?;
    }
    writeln!(out)?;
    writeln!(out, "--BODY--")?;
    let k = eps_ap.is_some().then_some(aut.aps.len());
    let all_sets = aut.all_sets();
    for (q, s) in aut.states.iter().enumerate() {
        write!(out, "State: {q}")?;
        if let Some(name) = &s.name {
            write!(out, " {}", quote(name))?;
        }
        writeln!(out)?;
        for e in edges.get(q).into_iter().flatten() {
            if e.guard.is_false() {
                continue;
            }
            write!(out, "[{}] {}", hoa_guard(&e.guard, k), e.target)?;
            let marks = e.marks & all_sets;
            if marks != 0 {
                let sets: Vec<String> = bits(marks).map(|i| i.to_string()).collect();
                write!(out, " {{{}}}", sets.join(" "))?;
            }
            writeln!(out)?;
        }
        if let Some(k) = k {
            for p in &s.epsilon {
                writeln!(out, "[{k}] {p}")?;
            }
        }
    }
    writeln!(out, "--END--")
}

/// Indices of the set bits, lowest first.
pub(crate) fn bits(mut x: u64) -> impl Iterator<Item = u32> {
    std::iter::from_fn(move || {
        (x != 0).then(|| {
            let i = x.trailing_zeros();
            x &= x - 1;
            i
        })
    })
}

/// A HOA double-quoted string.
pub(crate) fn quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
    for c in s.chars() {
        match c {
            '"' => q.push_str("\\\""),
            '\\' => q.push_str("\\\\"),
            '\n' => q.push_str("\\n"),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

/// `epsilon`, or that name with enough trailing underscores to be free.
fn reserved_name(aps: &[String]) -> String {
    let mut name = EPSILON_AP.to_string();
    while aps.contains(&name) {
        name.push('_');
    }
    name
}

/// Each state's letter edges plus those of every state reachable by ε-jumps (with their
/// marks); a run `q -ε-> p -a-> r` is then the single step `q -a-> r`.
fn folded_edges(aut: &Automaton) -> Vec<Vec<Edge>> {
    let n = aut.states.len();
    // Visited stamps, reused across states to stay linear in memory.
    let mut stamp = vec![usize::MAX; n];
    (0..n)
        .map(|q| {
            let mut seen: HashSet<(u32, u64, &Guard)> = HashSet::new();
            let mut out: Vec<Edge> = Vec::new();
            let mut queue: Vec<usize> = vec![q];
            if let Some(st) = stamp.get_mut(q) {
                *st = q;
            }
            let mut i = 0;
            while let Some(&p) = queue.get(i) {
                i += 1;
                let Some(ps) = aut.states.get(p) else {
                    continue;
                };
                for e in &ps.edges {
                    if seen.insert((e.target, e.marks, &e.guard)) {
                        out.push(e.clone());
                    }
                }
                for &t in &ps.epsilon {
                    if let Some(st) = stamp.get_mut(t as usize) {
                        if *st != q {
                            *st = q;
                            queue.push(t as usize);
                        }
                    }
                }
            }
            out
        })
        .collect()
}

/// Whether no letter enables two of the edges.
fn disjoint(edges: &[Edge]) -> bool {
    edges.iter().enumerate().all(|(i, a)| {
        edges.iter().skip(i + 1).all(|b| {
            a.guard
                .cubes
                .iter()
                .all(|x| b.guard.cubes.iter().all(|y| x.and(y).is_none()))
        })
    })
}

/// A guard over AP indices; `neg` is an extra AP required false in every cube.
fn hoa_guard(g: &Guard, neg: Option<usize>) -> String {
    let cube = |c: &Cube| {
        let mut lits: Vec<String> = bits(c.care)
            .map(|i| {
                if c.value >> i & 1 == 1 {
                    i.to_string()
                } else {
                    format!("!{i}")
                }
            })
            .collect();
        if let Some(k) = neg {
            lits.push(format!("!{k}"));
        }
        if lits.is_empty() {
            "t".to_string()
        } else {
            lits.join("&")
        }
    };
    let cubes: Vec<String> = g.cubes.iter().map(cube).collect();
    cubes.join(" | ")
}

/// Canonical name for generalized Büchi conditions, else the stored name if well formed.
fn acc_name(aut: &Automaton) -> Option<String> {
    let k = aut.num_sets;
    if aut.acceptance.as_generalized_buchi() == Some((0..k).collect()) {
        return Some(match k {
            0 => "all".to_string(),
            1 => "Buchi".to_string(),
            k => format!("generalized-Buchi {k}"),
        });
    }
    if k == 0 && aut.acceptance == AccCond::False {
        return Some("none".to_string());
    }
    let name = aut.acc_name.as_deref()?;
    let ident = |w: &str| {
        w.bytes()
            .next()
            .is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
            && w.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
    };
    let mut words = name.split_whitespace();
    let ok = words
        .next()
        .is_some_and(|w| ident(w) && w != "t" && w != "f")
        && words.all(|w| ident(w) || (!w.is_empty() && w.bytes().all(|b| b.is_ascii_digit())));
    ok.then(|| name.split_whitespace().collect::<Vec<_>>().join(" "))
}

/// An acceptance condition in HOA syntax: `&` binds tighter than `|`, conjunctions inside
/// disjunctions are parenthesized for readability (`(Fin(0)&Inf(1))|(Fin(2)&Inf(3))`).
pub(crate) fn acc_to_string(c: &AccCond) -> String {
    // Chains are flattened with an explicit stack: conditions read from HOA can be long.
    fn leaves(c: &AccCond, or: bool) -> Vec<&AccCond> {
        let mut out = Vec::new();
        let mut stack = vec![c];
        while let Some(x) = stack.pop() {
            match (x, or) {
                (AccCond::And(a, b), false) | (AccCond::Or(a, b), true) => {
                    stack.push(b);
                    stack.push(a);
                }
                _ => out.push(x),
            }
        }
        out
    }
    match c {
        AccCond::True => "t".into(),
        AccCond::False => "f".into(),
        AccCond::Inf(i) => format!("Inf({i})"),
        AccCond::Fin(i) => format!("Fin({i})"),
        AccCond::And(..) => {
            let parts: Vec<String> = leaves(c, false)
                .into_iter()
                .map(|x| match x {
                    AccCond::Or(..) => format!("({})", acc_to_string(x)),
                    _ => acc_to_string(x),
                })
                .collect();
            parts.join("&")
        }
        AccCond::Or(..) => {
            let parts: Vec<String> = leaves(c, true)
                .into_iter()
                .map(|x| match x {
                    AccCond::And(..) => format!("({})", acc_to_string(x)),
                    _ => acc_to_string(x),
                })
                .collect();
            parts.join("|")
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use crate::automaton::State;

    fn lit(i: u32, v: bool) -> Guard {
        Guard {
            cubes: vec![Cube {
                care: 1 << i,
                value: if v { 1 << i } else { 0 },
            }],
        }
    }

    /// GFa & GFb with a nondeterministic initial part that jumps into the deterministic part.
    pub(crate) fn sample() -> Automaton {
        let mut a = Automaton::new(vec!["a".into(), "b \"q\"".into()], 2);
        a.name = Some("GFa & GFb".into());
        a.initial = vec![0];
        a.states = vec![
            State {
                name: Some("init".into()),
                edges: vec![Edge {
                    target: 0,
                    guard: Guard::tt(),
                    marks: 0,
                }],
                epsilon: vec![1],
            },
            State {
                name: None,
                edges: vec![
                    Edge {
                        target: 1,
                        guard: lit(0, true),
                        marks: 1,
                    },
                    Edge {
                        target: 1,
                        guard: Guard {
                            cubes: vec![Cube { care: 3, value: 2 }, Cube { care: 3, value: 0 }],
                        },
                        marks: 2,
                    },
                ],
                epsilon: vec![],
            },
        ];
        a
    }

    #[test]
    fn keep_mode_text() {
        let text = to_hoa(&sample(), EpsilonMode::Keep);
        let want = "HOA: v1\ntool: \"ldgba-rl\" \"VERSION\"\nname: \"GFa & GFb\"\nStates: 2\n\
            Start: 0\nAP: 3 \"a\" \"b \\\"q\\\"\" \"epsilon\"\nldgba-epsilon: \"epsilon\"\n\
            acc-name: generalized-Buchi 2\nAcceptance: 2 Inf(0)&Inf(1)\n\
            properties: trans-labels explicit-labels trans-acc semi-deterministic\n\
            --BODY--\nState: 0 \"init\"\n[!2] 0\n[2] 1\nState: 1\n[0&!2] 1 {0}\n\
            [!0&1&!2 | !0&!1&!2] 1 {1}\n--END--\n"
            .replace("VERSION", env!("CARGO_PKG_VERSION"));
        assert_eq!(text, want);
    }

    #[test]
    fn fold_mode_copies_jump_targets() {
        let text = to_hoa(&sample(), EpsilonMode::Fold);
        assert!(text.contains("AP: 2 \"a\" \"b \\\"q\\\"\"\n"));
        assert!(
            text.contains("State: 0 \"init\"\n[t] 0\n[0] 1 {0}\n[!0&1 | !0&!1] 1 {1}\nState: 1\n")
        );
        assert!(!text.contains(" deterministic"));
    }

    #[test]
    fn deterministic_only_when_true() {
        let mut a = sample();
        a.states[0].epsilon.clear();
        assert!(to_hoa(&a, EpsilonMode::Fold).contains("trans-acc deterministic\n"));
        // Keep mode without jumps stays deterministic.
        assert!(to_hoa(&a, EpsilonMode::Keep).contains("trans-acc deterministic\n"));
        a.initial = vec![0, 1, 0];
        let t = to_hoa(&a, EpsilonMode::Fold);
        assert!(t.contains("Start: 0\nStart: 1\nAP"));
        assert!(!t.contains("deterministic"));
    }

    #[test]
    fn acceptance_names_and_conditions() {
        let mut a = Automaton::new(vec![], 1);
        assert!(to_hoa(&a, EpsilonMode::Fold).contains("acc-name: Buchi\nAcceptance: 1 Inf(0)\n"));
        a = Automaton::new(vec![], 0);
        assert!(to_hoa(&a, EpsilonMode::Fold).contains("acc-name: all\nAcceptance: 0 t\n"));
        a.num_sets = 4;
        let pair = |f, i| AccCond::And(Box::new(AccCond::Fin(f)), Box::new(AccCond::Inf(i)));
        a.acceptance = AccCond::Or(Box::new(pair(0, 1)), Box::new(pair(2, 3)));
        a.acc_name = Some("Rabin 2".into());
        let t = to_hoa(&a, EpsilonMode::Fold);
        assert!(t.contains("acc-name: Rabin 2\nAcceptance: 4 (Fin(0)&Inf(1))|(Fin(2)&Inf(3))\n"));
        a.acceptance = AccCond::And(
            Box::new(AccCond::Or(
                Box::new(AccCond::Fin(0)),
                Box::new(AccCond::Inf(1)),
            )),
            Box::new(AccCond::Inf(2)),
        );
        a.acc_name = Some("my-name\n 3".into());
        let t = to_hoa(&a, EpsilonMode::Fold);
        assert!(t.contains("trans-acc deterministic\n"));
        assert!(t.contains("acc-name: my-name 3\nAcceptance: 4 (Fin(0)|Inf(1))&Inf(2)\n"));
        // A stored name that is not HOA syntax would corrupt the header: it is left out.
        a.acc_name = Some("Rabin(2)".into());
        assert!(!to_hoa(&a, EpsilonMode::Fold).contains("acc-name"));
    }

    #[test]
    fn reserved_name_avoids_collisions() {
        assert_eq!(reserved_name(&["a".into()]), "epsilon");
        assert_eq!(
            reserved_name(&["epsilon".into(), "epsilon_".into()]),
            "epsilon__"
        );
        let a = Automaton::new(vec!["epsilon".into()], 0);
        assert!(to_hoa(&a, EpsilonMode::Keep).contains("AP: 2 \"epsilon\" \"epsilon_\"\n"));
    }
}
