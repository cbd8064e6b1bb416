//! Streaming readers of PRISM's explicit model files (PRISM manual, "Explicit model files"):
//!
//! - `.tra`: a header `states choices transitions` (MDP) or `states transitions` (DTMC),
//!   then one transition per line, `s c s' p [action]` (MDP) or `s s' p [action]` (DTMC);
//! - `.lab`: a header `0="init" 1="deadlock" 2="goal" ...`, then `s: i j ...` per state
//!   with labels;
//! - `.sta` (optional): a header `(x,y)`, then `s:(1,2)`; state `s` is named `x=1,y=2`.
//!
//! Lines starting with `#` are PRISM's optional section headers (`# Transitions (MDP)`) and are
//! skipped; one naming a CTMC or POMDP is refused.
//!
//! Source states come in ascending order, as PRISM writes them, each with at least one
//! transition (a gap is an error, so memory stays proportional to the input); a later line
//! may still add to an earlier state. The choices of a state are numbered from 0 in the order
//! they first appear. Naming follows [`super::build`]; every declared label is an
//! AP, whether a state carries it or not. The header counts must match the lines.

use std::io::BufRead;

use super::build::{num_states, parse_index, parse_prob, tokens, Builder, Lines, Pos, ReadOptions};
use crate::mdp::error::MdpError;
use crate::mdp::model::Mdp;

const TRA: &str = "PRISM .tra";
const LAB: &str = "PRISM .lab";
const STA: &str = "PRISM .sta";

impl Mdp {
    /// Read an MDP from the texts of PRISM's `.tra`, `.lab` and optional `.sta` files.
    pub fn from_explicit(tra: &str, lab: &str, sta: Option<&str>) -> Result<Mdp, MdpError> {
        read_explicit(
            tra.as_bytes(),
            lab.as_bytes(),
            sta.map(str::as_bytes),
            &ReadOptions::default(),
        )
    }
}

/// Read an MDP from PRISM's explicit files, line by line.
pub fn read_explicit<T: BufRead, L: BufRead, S: BufRead>(
    tra: T,
    lab: L,
    sta: Option<S>,
    opts: &ReadOptions,
) -> Result<Mdp, MdpError> {
    let mut b = read_tra(Lines::new(tra, TRA), opts)?;
    read_lab(Lines::new(lab, LAB), &mut b)?;
    if let Some(sta) = sta {
        read_sta(Lines::new(sta, STA), &mut b)?;
    }
    b.finish(TRA)
}

/// Whether a line is blank or one of PRISM's optional `#` headers (`# Transitions (MDP)`);
/// a header naming a model type ldgba-rl cannot take is an error.
fn skip(pos: &Pos, line: &str) -> Result<bool, MdpError> {
    let line = line.trim_start();
    if let Some(comment) = line.strip_prefix('#') {
        let kind = comment.split_once('(').and_then(|(_, k)| k.split_once(')'));
        if let Some((kind @ ("CTMC" | "POMDP" | "MA" | "SMG" | "CSG" | "PTA" | "LTS"), _)) = kind {
            return Err(pos.unsupported(format!("a {kind}: ldgba-rl reads MDPs and DTMCs")));
        }
        return Ok(true);
    }
    Ok(line.is_empty())
}

/// Most fields a `.tra` line has (`s c s' p action`), plus one to see that there are more.
const MAX_FIELDS: usize = 6;

/// The first [`MAX_FIELDS`] tokens of a line with their offsets, and the number of tokens;
/// no allocation per line.
struct Fields<'a> {
    f: [(usize, &'a str); MAX_FIELDS],
    len: usize,
}

impl<'a> Fields<'a> {
    fn of(line: &'a str) -> Fields<'a> {
        let mut f = [(0, ""); MAX_FIELDS];
        let mut len = 0;
        for t in tokens(line) {
            if let Some(slot) = f.get_mut(len) {
                *slot = t;
            }
            len += 1;
        }
        Fields { f, len }
    }

    fn get(&self, i: usize) -> Option<(usize, &'a str)> {
        if i < self.len {
            self.f.get(i).copied()
        } else {
            None
        }
    }

    fn field(&self, i: usize) -> (usize, &'a str) {
        self.get(i).unwrap_or((0, ""))
    }
}

/// The `.tra` header: states, choices (MDP only), transitions.
fn tra_header(pos: &Pos, line: &str) -> Result<(usize, Option<u64>, u64), MdpError> {
    let counts = tokens(line)
        .map(|(o, t)| parse_index(pos, o, t, "a count"))
        .collect::<Result<Vec<u64>, MdpError>>()?;
    let (n, choices, transitions) = match counts.as_slice() {
        [n, c, t] => (*n, Some(*c), *t),
        [n, t] => (*n, None, *t),
        [_, _, _, _] => {
            return Err(
                pos.unsupported("a POMDP (four header counts): ldgba-rl reads MDPs and DTMCs")
            )
        }
        _ => return Err(pos.err(
            0,
            "expected the header 'states choices transitions' (MDP) or 'states transitions' (DTMC)",
        )),
    };
    Ok((num_states(pos, 0, n)?, choices, transitions))
}

fn read_tra<T: BufRead>(mut lines: Lines<T>, opts: &ReadOptions) -> Result<Builder, MdpError> {
    let mut header = None;
    let mut b = Builder::new(opts, 0)?;
    let (mut seen_t, mut seen_c) = (0u64, 0u64);
    while let Some((pos, line)) = lines.next()? {
        if skip(&pos, line)? {
            continue;
        }
        let Some((n, choices, _)) = header else {
            let h = tra_header(&pos, line)?;
            b = Builder::new(opts, h.0)?;
            header = Some(h);
            continue;
        };
        let f = Fields::of(line);
        tra_line(&mut b, &pos, &f, n, choices.is_some(), &mut seen_c)?;
        seen_t += 1;
    }
    let pos = lines.pos();
    let Some((n, choices, transitions)) = header else {
        return Err(pos.err(
            0,
            "empty file: expected the header 'states choices transitions'",
        ));
    };
    if seen_t != transitions {
        return Err(pos.err(
            0,
            format!("the header says {transitions} transitions, the file has {seen_t}"),
        ));
    }
    if let Some(c) = choices.filter(|&c| c != seen_c) {
        return Err(pos.err(
            0,
            format!("the header says {c} choices, the file has {seen_c}"),
        ));
    }
    if b.len() < n {
        // States without a transition line: refused before allocating them, so that a
        // header announcing 10^7 states costs nothing.
        return Err(MdpError::NoActions {
            state: format!("s{}", b.len()),
        });
    }
    Ok(b)
}

/// One transition line `s c s' p [action]` (MDP) or `s s' p [action]` (DTMC).
fn tra_line(
    b: &mut Builder,
    pos: &Pos,
    f: &Fields<'_>,
    n: usize,
    mdp: bool,
    seen_c: &mut u64,
) -> Result<(), MdpError> {
    let want = if mdp { 4 } else { 3 };
    if let Some((o, _)) = f.f.iter().take(f.len).find(|t| t.1.contains(':')) {
        return Err(pos.err(*o, "the row form of .tra files (p:s' pairs) is not supported; export with one transition per line"));
    }
    if f.len != want && f.len != want + 1 {
        let o = f.field(want.min(f.len.saturating_sub(1))).0;
        let shape = if mdp {
            "s c s' p [action]"
        } else {
            "s s' p [action]"
        };
        return Err(pos.err(o, format!("expected '{shape}', found {} fields", f.len)));
    }
    let state = |i: usize| -> Result<usize, MdpError> {
        let (o, t) = f.field(i);
        let s = parse_index(pos, o, t, "a state")?;
        match usize::try_from(s) {
            Ok(s) if s < n => Ok(s),
            _ => Err(pos.err(
                o,
                format!("state {s} is out of range: the header says {n} states"),
            )),
        }
    };
    let s = state(0)?;
    let (c, rest) = if mdp {
        (Some(f.field(1)), 2)
    } else {
        (None, 1)
    };
    let next = state(rest)?;
    let (po, pt) = f.field(rest + 1);
    let p = parse_prob(pos, po, pt)?;
    let action = f.get(rest + 2);
    if s > b.len() {
        // A gap: state `b.len()` has no transition. Refused here, so memory stays
        // proportional to the input (a line `9999999 0 0 1` allocates nothing).
        let o = f.field(0).0;
        return Err(pos.err(o, format!("state {} has no transition line before state {s} (source states come in ascending order)", b.len())));
    }
    if s + 1 < b.len() {
        let o = f.field(0).0;
        return Err(pos.err(
            o,
            format!(
                "state {s} comes after state {} (source states come in ascending order)",
                b.len() - 1
            ),
        ));
    }
    b.grow_to(s + 1);
    let have = b.num_choices(s);
    let k = match c {
        Some((o, t)) => {
            usize::try_from(parse_index(pos, o, t, "a choice index")?).unwrap_or(usize::MAX)
        }
        None => 0,
    };
    if k == have {
        b.add_choice(pos, action.map_or(0, |a| a.0), s, action.map(|a| a.1))?;
        *seen_c += 1;
    } else if k > have {
        let o = c.map_or(0, |c| c.0);
        return Err(pos.err(
            o,
            format!("choice {k} of state {s} comes before its choice {have}"),
        ));
    }
    b.add_transition(s, k, u32::try_from(next).unwrap_or(u32::MAX), p);
    Ok(())
}

/// The `.lab` header `0="init" 1="deadlock" ...`: label names by index, declared in order.
fn lab_header(b: &mut Builder, pos: &Pos, line: &str) -> Result<Vec<Option<String>>, MdpError> {
    let mut names: Vec<Option<String>> = Vec::new();
    for (o, t) in tokens(line) {
        let parsed = t.split_once('=').and_then(|(i, name)| {
            let name = name.strip_prefix('"')?.strip_suffix('"')?;
            Some((i.parse::<usize>().ok()?, name))
        });
        let Some((i, name)) = parsed.filter(|(i, name)| !name.is_empty() && *i < 1 << 16) else {
            return Err(pos.err(o, format!("expected i=\"name\", found '{t}'")));
        };
        if names.len() <= i {
            names.resize(i + 1, None);
        }
        if let Some(slot) = names.get_mut(i) {
            if slot.is_some() {
                return Err(pos.err(o, format!("label index {i} declared twice")));
            }
            *slot = Some(name.to_string());
        }
        b.declare_label(pos, name)
            .map_err(|e| super::build::at_column(e, o))?;
    }
    Ok(names)
}

fn read_lab<L: BufRead>(mut lines: Lines<L>, b: &mut Builder) -> Result<(), MdpError> {
    let mut names = None;
    while let Some((pos, line)) = lines.next()? {
        if skip(&pos, line)? {
            continue;
        }
        let Some(names) = &names else {
            names = Some(lab_header(b, &pos, line)?);
            continue;
        };
        let mut it = tokens(line);
        let Some((o, first)) = it.next() else {
            continue;
        };
        let Some(s) = first.strip_suffix(':') else {
            return Err(pos.err(o, format!("expected 'state:', found '{first}'")));
        };
        let s = parse_index(&pos, o, s, "a state")?;
        let s = match usize::try_from(s) {
            Ok(s) if s < b.len() => s,
            _ => {
                return Err(pos.err(
                    o,
                    format!(
                        "state {s} is out of range: the model has {} states",
                        b.len()
                    ),
                ))
            }
        };
        for (o, t) in it {
            let i = parse_index(&pos, o, t, "a label index")?;
            let Some(Some(name)) = usize::try_from(i).ok().and_then(|i| names.get(i)) else {
                return Err(pos.err(o, format!("label index {i} is not declared in the header")));
            };
            b.label(&pos, s, name)?;
        }
    }
    if names.is_none() {
        return Err(lines.pos().err(
            0,
            "empty file: expected the header 0=\"init\" 1=\"deadlock\" ...",
        ));
    }
    Ok(())
}

fn read_sta<S: BufRead>(mut lines: Lines<S>, b: &mut Builder) -> Result<(), MdpError> {
    let mut vars: Option<Vec<String>> = None;
    while let Some((pos, line)) = lines.next()? {
        if skip(&pos, line)? {
            continue;
        }
        let joined: String = line.split_ascii_whitespace().collect();
        let Some(vars) = &vars else {
            let Some(v) = joined.strip_prefix('(').and_then(|v| v.strip_suffix(')')) else {
                return Err(pos.err(0, "expected the header (x,y,...)"));
            };
            vars = Some(v.split(',').map(str::to_string).collect());
            continue;
        };
        let parsed = joined.split_once(':').and_then(|(s, v)| {
            Some((
                s.parse::<usize>().ok()?,
                v.strip_prefix('(')?.strip_suffix(')')?,
            ))
        });
        let Some((s, values)) = parsed else {
            return Err(pos.err(0, "expected 'state:(v1,v2,...)'"));
        };
        if s >= b.len() {
            return Err(pos.err(
                0,
                format!(
                    "state {s} is out of range: the model has {} states",
                    b.len()
                ),
            ));
        }
        let values: Vec<&str> = values.split(',').collect();
        if values.len() != vars.len() {
            return Err(pos.err(
                0,
                format!("{} values for {} variables", values.len(), vars.len()),
            ));
        }
        let name: Vec<String> = vars
            .iter()
            .zip(values)
            .map(|(x, v)| format!("{x}={v}"))
            .collect();
        b.name_state(s, name.join(","));
    }
    if vars.is_none() {
        return Err(lines
            .pos()
            .err(0, "empty file: expected the header (x,y,...)"));
    }
    Ok(())
}
