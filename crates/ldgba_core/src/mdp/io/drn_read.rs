//! A streaming reader of Storm's explicit DRN format (`@type: MDP` or `DTMC`).
//!
//! ```text
//! @type: MDP
//! @parameters
//!
//! @reward_models
//! cost
//! @nr_states
//! 2
//! @nr_choices
//! 2
//! @model
//! state 0 [0] init start
//! //[x=0]
//!     action go [1]
//!         1 : 0.5
//!         0 : 1/2
//! state 1 [0] goal
//!     action __NOLABEL__ [0]
//!         1 : 1
//! ```
//!
//! Rules, besides the naming rules of [`super::build`]: `//` lines are comments, except that
//! a `//[...]` line right after a state line (Storm's state valuation) names the state when
//! every state has a distinct one. Reward values (`[...]` after a state or an action) are
//! read past and dropped: ldgba-rl's rewards come from the task. `@parameters` must be empty
//! and `@placeholders` is refused (export with placeholders off). A DTMC state has one
//! choice, with or without an `action` line. `@nr_states` is required; `@nr_choices`, when
//! given, must match. One pass over the lines, no step more than linear.

use std::io::BufRead;

use super::build::{
    num_states, offset_in, parse_index, parse_prob, tokens, Builder, Lines, Pos, ReadOptions,
};
use crate::mdp::error::MdpError;
use crate::mdp::model::Mdp;

const FORMAT: &str = "DRN";

impl Mdp {
    /// Read an MDP from Storm's DRN text (see [`read_drn`]).
    pub fn from_drn(text: &str) -> Result<Mdp, MdpError> {
        read_drn(text.as_bytes(), &ReadOptions::default())
    }
}

/// The header fields before `@model`.
#[derive(Default)]
struct Header {
    dtmc: bool,
    nr_states: Option<usize>,
    nr_choices: Option<u64>,
}

/// Read a DRN model from `reader`, line by line.
pub fn read_drn<R: BufRead>(reader: R, opts: &ReadOptions) -> Result<Mdp, MdpError> {
    let mut lines = Lines::new(reader, FORMAT);
    let header = read_header(&mut lines)?;
    let n = header
        .nr_states
        .ok_or_else(|| lines.pos().err(0, "@model before @nr_states"))?;
    let mut b = Builder::new(opts, n)?;
    let mut body = Body {
        n,
        dtmc: header.dtmc,
        choice: None,
        after_state: false,
        num_choices: 0,
    };
    while let Some((pos, line)) = lines.next()? {
        body.line(&mut b, &pos, line)?;
    }
    let pos = lines.pos();
    if b.len() != n {
        return Err(pos.err(
            0,
            format!("@nr_states is {n}, but the model has {} states", b.len()),
        ));
    }
    if let Some(c) = header.nr_choices {
        if c != body.num_choices {
            return Err(pos.err(
                0,
                format!(
                    "@nr_choices is {c}, but the model has {} choices",
                    body.num_choices
                ),
            ));
        }
    }
    b.finish(FORMAT)
}

fn read_header<R: BufRead>(lines: &mut Lines<R>) -> Result<Header, MdpError> {
    let mut h = Header::default();
    let mut typed = false;
    loop {
        let Some((pos, line)) = lines.next()? else {
            return Err(lines.pos().err(0, "the file ends before @model"));
        };
        let line = line.trim_end().to_string();
        let line = line.as_str();
        if line.is_empty() || line.starts_with("//") {
            continue;
        }
        if let Some(ty) = line.strip_prefix("@type:") {
            h.dtmc = match ty.trim() {
                "MDP" => false,
                "DTMC" => true,
                other => {
                    return Err(pos.unsupported(format!(
                        "@type {other}: ldgba-rl reads MDPs and DTMCs (a CTMC or MA has no \
                         discrete-time meaning for LTL here; a POMDP or game needs a different \
                         solver)"
                    )))
                }
            };
            typed = true;
            continue;
        }
        if let Some(vt) = line.strip_prefix("@value_type:") {
            if !matches!(vt.trim(), "double" | "Rational" | "rational" | "exact") {
                return Err(pos.unsupported(format!(
                    "@value_type {}: only numbers (double or rational) are supported",
                    vt.trim()
                )));
            }
            continue;
        }
        match line {
            "@parameters" => {
                let next = lines
                    .next()?
                    .map(|(_, l)| l.trim().to_string())
                    .unwrap_or_default();
                if !next.is_empty() {
                    return Err(lines.pos().unsupported(format!(
                        "a parametric model (@parameters {next}); instantiate the parameters \
                         first (e.g. Storm's --constants) and export again"
                    )));
                }
            }
            "@placeholders" => {
                return Err(pos.unsupported(
                    "@placeholders; export the DRN with placeholders off \
                     (Storm: DirectEncodingExporterOptions.allow_placeholders = False)",
                ))
            }
            "@reward_models" => {
                lines.next()?; // the names; the values are dropped
            }
            "@nr_states" => {
                let (o, t) = count_line(lines)?;
                let pos = lines.pos();
                h.nr_states = Some(num_states(
                    &pos,
                    o,
                    parse_index(&pos, o, &t, "@nr_states")?,
                )?);
            }
            "@nr_choices" => {
                let (o, t) = count_line(lines)?;
                h.nr_choices = Some(parse_index(&lines.pos(), o, &t, "@nr_choices")?);
            }
            "@model" => {
                if !typed {
                    return Err(pos.err(0, "@model before @type"));
                }
                return Ok(h);
            }
            _ => return Err(pos.err(0, format!("unknown header line '{line}'"))),
        }
    }
}

/// The number on the line after `@nr_states`/`@nr_choices`, with its offset.
fn count_line<R: BufRead>(lines: &mut Lines<R>) -> Result<(usize, String), MdpError> {
    let fallback = lines.pos();
    let (pos, line) = lines.next()?.unwrap_or((fallback, ""));
    let mut it = tokens(line);
    let first = it.next().map(|(o, t)| (o, t.to_string()));
    let extra = it.next().map(|(o, _)| o);
    match (first, extra) {
        (Some(ot), None) => Ok(ot),
        (_, Some(o)) => Err(pos.err(o, "expected one number")),
        (None, None) => Err(pos.err(0, "expected a number")),
    }
}

/// The state of the reader in the `@model` part.
struct Body {
    n: usize,
    dtmc: bool,
    /// The open choice: (state, index in the state).
    choice: Option<(usize, usize)>,
    /// The previous line was a state line (a `//[...]` valuation may follow).
    after_state: bool,
    num_choices: u64,
}

impl Body {
    fn line(&mut self, b: &mut Builder, pos: &Pos, line: &str) -> Result<(), MdpError> {
        let trimmed = line.trim_start();
        let after_state = std::mem::take(&mut self.after_state);
        if let Some(comment) = trimmed.strip_prefix("//") {
            if let (true, Some(v)) = (after_state, comment.strip_prefix('[')) {
                let v = v.strip_suffix(']').unwrap_or(v);
                // Storm separates variables with `\t& ` and leaves a true Boolean blank.
                let mut name = String::with_capacity(v.len());
                for part in v.split('&').map(str::trim).filter(|p| !p.is_empty()) {
                    if !name.is_empty() {
                        name.push_str(" & ");
                    }
                    name.push_str(part);
                }
                b.name_state(b.len().saturating_sub(1), name);
            }
            return Ok(());
        }
        if trimmed.is_empty() {
            return Ok(());
        }
        if let Some(rest) = trimmed.strip_prefix("state ") {
            self.after_state = true;
            return self.state_line(b, pos, line, rest);
        }
        if let Some(rest) = trimmed.strip_prefix("action ") {
            return self.action_line(b, pos, line, rest);
        }
        self.transition_line(b, pos, line, trimmed)
    }

    fn state_line(
        &mut self,
        b: &mut Builder,
        pos: &Pos,
        line: &str,
        rest: &str,
    ) -> Result<(), MdpError> {
        let mut it = rest.splitn(2, |c: char| c.is_ascii_whitespace());
        let id = it.next().unwrap_or_default();
        let o = offset_in(line, id);
        let s = parse_index(pos, o, id, "a state number")?;
        if usize::try_from(s).ok() != Some(b.len()) {
            return Err(pos.err(
                o,
                format!(
                    "expected state {}, found state {s} (states must come in order)",
                    b.len()
                ),
            ));
        }
        if b.len() >= self.n {
            return Err(pos.err(o, format!("state {s} is beyond @nr_states {}", self.n)));
        }
        let state = b.len();
        b.add_state();
        self.choice = None;
        let mut rest = it.next().unwrap_or_default().trim_start();
        if rest.starts_with('!') {
            return Err(pos.err(
                offset_in(line, rest),
                "an exit rate in a discrete-time model",
            ));
        }
        rest = skip_rewards(pos, line, rest)?;
        labels(pos, line, rest, |o, label| {
            b.label(pos, state, label)
                .map_err(|e| super::build::at_column(e, o))
        })
    }

    fn action_line(
        &mut self,
        b: &mut Builder,
        pos: &Pos,
        line: &str,
        rest: &str,
    ) -> Result<(), MdpError> {
        let state = b
            .len()
            .checked_sub(1)
            .ok_or_else(|| pos.err(0, "an action before the first state"))?;
        let mut it = rest.splitn(2, |c: char| c.is_ascii_whitespace());
        let name = it.next().unwrap_or_default();
        if self.dtmc && b.num_choices(state) > 0 {
            return Err(pos.err(offset_in(line, name), "a DTMC state has one choice"));
        }
        let label = (name != "__NOLABEL__").then_some(name);
        self.open_choice(b, pos, line, state, label)?;
        skip_rewards(pos, line, it.next().unwrap_or_default().trim_start())?;
        Ok(())
    }

    fn open_choice(
        &mut self,
        b: &mut Builder,
        pos: &Pos,
        line: &str,
        state: usize,
        label: Option<&str>,
    ) -> Result<(), MdpError> {
        let o = label.map_or(0, |l| offset_in(line, l));
        let k = b.add_choice(pos, o, state, label)?;
        self.choice = Some((state, k));
        self.num_choices += 1;
        Ok(())
    }

    fn transition_line(
        &mut self,
        b: &mut Builder,
        pos: &Pos,
        line: &str,
        trimmed: &str,
    ) -> Result<(), MdpError> {
        if self.choice.is_none() && self.dtmc {
            // A DTMC state may list its transitions without an `action` line.
            if let Some(state) = b.len().checked_sub(1) {
                self.open_choice(b, pos, line, state, None)?;
            }
        }
        let Some((state, k)) = self.choice else {
            return Err(pos.err(offset_in(line, trimmed), "a transition outside an action"));
        };
        let Some((target, prob)) = trimmed.split_once(':') else {
            return Err(pos.err(
                offset_in(line, trimmed),
                "expected 'state', 'action' or 'target : probability'",
            ));
        };
        let (target, prob) = (target.trim(), prob.trim());
        let to = offset_in(line, target);
        let t = parse_index(pos, to, target, "a target state")?;
        let next = match u32::try_from(t) {
            Ok(v) if usize::try_from(v).is_ok_and(|v| v < self.n) => v,
            _ => {
                return Err(pos.err(
                    to,
                    format!(
                        "target state {t} is out of range: the model has {} states",
                        self.n
                    ),
                ))
            }
        };
        let p = parse_prob(pos, offset_in(line, prob), prob)?;
        b.add_transition(state, k, next, p);
        Ok(())
    }
}

/// `rest` after an optional `[r1, r2, ...]` reward list (the values are checked to be
/// numbers, then dropped).
fn skip_rewards<'a>(pos: &Pos, line: &str, rest: &'a str) -> Result<&'a str, MdpError> {
    let Some(inner) = rest.strip_prefix('[') else {
        return Ok(rest);
    };
    let Some((list, after)) = inner.split_once(']') else {
        return Err(pos.err(offset_in(line, rest), "']' missing after the rewards"));
    };
    for r in list.split(',') {
        let r = r.trim();
        if r.parse::<f64>().is_err() && !r.contains('/') {
            return Err(pos.err(
                offset_in(line, r),
                format!("expected a reward value, found '{r}'"),
            ));
        }
    }
    Ok(after.trim_start())
}

/// The labels of a state line, bare words or `"quoted names"`, each with its offset passed to
/// `each` (no list per state: a model has millions of state lines).
fn labels(
    pos: &Pos,
    line: &str,
    mut rest: &str,
    mut each: impl FnMut(usize, &str) -> Result<(), MdpError>,
) -> Result<(), MdpError> {
    loop {
        rest = rest.trim_start();
        if rest.is_empty() {
            return Ok(());
        }
        let o = offset_in(line, rest);
        if let Some(q) = rest.strip_prefix('"') {
            let Some((name, after)) = q.split_once('"') else {
                return Err(pos.err(o, "unterminated quoted label"));
            };
            if name.is_empty() {
                return Err(pos.err(o, "empty label"));
            }
            each(o, name)?;
            rest = after;
        } else {
            let end = rest
                .find(|c: char| c.is_ascii_whitespace())
                .unwrap_or(rest.len());
            let (name, after) = rest.split_at_checked(end).unwrap_or((rest, ""));
            each(o, name)?;
            rest = after;
        }
    }
}
