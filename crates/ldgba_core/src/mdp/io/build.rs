//! What the explicit readers (DRN, PRISM `.tra`/`.lab`) share: the [`ReadOptions`], the
//! position of a token in a line, number parsing, and an incremental [`Builder`] of the MDP
//! that names labels and actions by one rule:
//!
//! - every label becomes an AP of the same name (`init` and `deadlock` too), unless
//!   [`ReadOptions::labels`] keeps only some; `init` also marks the start state;
//! - a choice takes its action label as the action name; an unlabeled choice (`__NOLABEL__`
//!   in DRN, no action column in `.tra`) is named `c<k>`, `k` its index in the state;
//! - a name already used by an earlier choice of the same state becomes `<name>#<k>`.

use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use std::io::BufRead;

use crate::mdp::error::{MdpError, MAX_APS, MAX_STATES};
use crate::mdp::model::{offset, Flat, Mdp, Transition};

/// Options of the explicit-model readers.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// Keep only these labels as APs (`None`: every label). `init` still marks the start
    /// state when it is not kept. Use it for models with more than 64 labels.
    pub labels: Option<Vec<String>>,
    /// Labels that become APs even when no state carries them (a DRN file lists only the
    /// labels some state carries; Storm's model knows the others). Declared first, in order.
    pub declared: Vec<String>,
}

/// Where a reader is: file kind and 1-based line, for error messages.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pos {
    /// File kind, e.g. `DRN`.
    pub format: &'static str,
    /// 1-based line.
    pub line: usize,
}

impl Pos {
    /// A syntax error at byte offset `offset` of the current line.
    pub fn err(&self, offset: usize, message: impl Into<String>) -> MdpError {
        MdpError::Syntax {
            format: self.format,
            message: message.into(),
            line: self.line,
            column: offset.saturating_add(1),
        }
    }

    /// An unsupported-model error.
    pub fn unsupported(&self, message: impl Into<String>) -> MdpError {
        MdpError::Unsupported {
            format: self.format,
            message: message.into(),
        }
    }
}

/// Lines of a reader with their 1-based numbers; I/O and UTF-8 errors name the line.
pub(crate) struct Lines<R> {
    reader: R,
    buf: String,
    /// Bytes of the reader's buffer that the line last returned occupies (consumed at the
    /// next call: a line inside the buffer is lent, not copied).
    lent: usize,
    /// File kind, e.g. `DRN`.
    pub format: &'static str,
    /// Number of the line last returned.
    pub line: usize,
}

impl<R: BufRead> Lines<R> {
    /// Lines of `reader`, a file of kind `format`.
    pub fn new(reader: R, format: &'static str) -> Lines<R> {
        Lines {
            reader,
            buf: String::new(),
            lent: 0,
            format,
            line: 0,
        }
    }

    /// The next line without its line break and its position, or `None` at the end.
    pub fn next(&mut self) -> Result<Option<(Pos, &str)>, MdpError> {
        self.reader.consume(std::mem::take(&mut self.lent));
        self.line += 1;
        let pos = self.pos();
        let cannot = |e: &dyn std::fmt::Display| pos.err(0, format!("cannot read the line: {e}"));
        // A model file has millions of short lines: one found in the reader's buffer is
        // returned from there; only a line that crosses the buffer's end is copied.
        let found = memchr::memchr(b'\n', self.reader.fill_buf().map_err(|e| cannot(&e))?);
        if let Some(end) = found {
            // A second `fill_buf` returns the same buffer (it holds data): no read.
            let buf = self.reader.fill_buf().map_err(|e| cannot(&e))?;
            let text = buf.get(..end).unwrap_or_default();
            let text = std::str::from_utf8(text).map_err(|e| cannot(&e))?;
            self.lent = end + 1;
            return Ok(Some((pos, text.trim_end_matches('\r'))));
        }
        self.buf.clear();
        match self.reader.read_line(&mut self.buf) {
            Ok(0) => Ok(None),
            Ok(_) => Ok(Some((pos, self.buf.trim_end_matches(['\n', '\r'])))),
            Err(e) => Err(cannot(&e)),
        }
    }

    /// The current position.
    pub fn pos(&self) -> Pos {
        Pos {
            format: self.format,
            line: self.line,
        }
    }
}

/// The whitespace-separated tokens of `line` with their byte offsets.
pub(crate) fn tokens(line: &str) -> impl Iterator<Item = (usize, &str)> {
    line.split_ascii_whitespace().map(move |t| {
        // `t` is a sub-slice of `line`, so the pointer difference is its offset.
        let offset = (t.as_ptr() as usize).saturating_sub(line.as_ptr() as usize);
        (offset, t)
    })
}

/// Byte offset of the sub-slice `part` in `line`.
pub(crate) fn offset_in(line: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(line.as_ptr() as usize)
}

/// A non-negative integer token.
pub(crate) fn parse_index(pos: &Pos, offset: usize, t: &str, what: &str) -> Result<u64, MdpError> {
    t.parse::<u64>().map_err(|_| {
        pos.err(
            offset,
            format!("expected {what} (a non-negative integer), found '{t}'"),
        )
    })
}

/// A probability: a decimal number or a fraction `p/q` (Storm's exact exports).
pub(crate) fn parse_prob(pos: &Pos, offset: usize, t: &str) -> Result<f64, MdpError> {
    let bad = || pos.err(offset, format!("expected a probability, found '{t}'"));
    let value = match t.split_once('/') {
        Some((p, q)) => {
            let p: f64 = p.parse().map_err(|_| bad())?;
            let q: f64 = q.parse().map_err(|_| bad())?;
            p / q
        }
        None => t.parse::<f64>().map_err(|_| bad())?,
    };
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(pos.err(offset, format!("probability {t} is not a number in [0, 1]")))
    }
}

/// A checked number of states.
pub(crate) fn num_states(pos: &Pos, offset: usize, n: u64) -> Result<usize, MdpError> {
    match usize::try_from(n) {
        Ok(n) if n <= MAX_STATES => Ok(n),
        _ => Err(pos.err(
            offset,
            format!("{n} states is more than the limit of {MAX_STATES}"),
        )),
    }
}

/// The MDP under construction.
pub(crate) struct Builder {
    keep: Option<HashSet<String>>,
    /// Label name → AP bit (`None`: the label is not kept).
    label_bit: HashMap<String, Option<u32>>,
    aps: Vec<String>,
    actions: Vec<String>,
    action_index: HashMap<String, u32>,
    /// Per action, 1 + the last state that used it (duplicate detection in O(1)).
    last_used: Vec<usize>,
    /// The action of the unlabeled `k`-th choice of a state, `c<k>`, per `k` seen so far (a
    /// name formatted and hashed per choice took a third of reading a model from arrays).
    unlabeled: Vec<u32>,
    /// The choices of every state before the last one, stored flat.
    flat: Flat,
    /// The last state's choices (actions and successors), flushed into `flat` when the next
    /// state is added; a reader may add successors to any choice of the state it is reading.
    open: Vec<(u32, Vec<Transition>)>,
    /// Number of `open`'s entries in use (the others keep their buffers for reuse).
    open_len: usize,
    /// More successors than offsets can count (2³²).
    overflow: bool,
    /// Per state: its label bits and name (`None`: `s<i>`).
    labels: Vec<u64>,
    names: Vec<Option<String>>,
    initial: Vec<u32>,
}

impl Builder {
    /// An empty builder; `expected` states are announced (capacity is capped, not trusted).
    pub fn new(opts: &ReadOptions, expected: usize) -> Result<Builder, MdpError> {
        let cap = expected.min(1 << 16);
        let mut b = Builder {
            keep: opts.labels.as_ref().map(|l| l.iter().cloned().collect()),
            label_bit: HashMap::default(),
            aps: Vec::new(),
            actions: Vec::new(),
            action_index: HashMap::default(),
            last_used: Vec::new(),
            unlabeled: Vec::new(),
            flat: Flat {
                state_choice: Vec::with_capacity(cap),
                ..Flat::default()
            },
            open: Vec::new(),
            open_len: 0,
            overflow: false,
            labels: Vec::with_capacity(cap),
            names: Vec::with_capacity(cap),
            initial: Vec::new(),
        };
        let pos = Pos {
            format: "label list",
            line: 0,
        };
        for name in &opts.declared {
            b.declare_label(&pos, name)?;
        }
        b.flat.choice_trans.push(0);
        Ok(b)
    }

    /// Number of states so far.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Append a state (the previous one is complete).
    pub fn add_state(&mut self) {
        self.flush();
        self.labels.push(0);
        self.names.push(None);
    }

    /// Move the open state's choices into the flat arrays.
    fn flush(&mut self) {
        if !self.labels.is_empty() {
            let f = &mut self.flat;
            f.state_choice.push(offset(f.choice_action.len()));
            for (action, trans) in self.open.iter().take(self.open_len) {
                f.choice_action.push(*action);
                f.trans.extend_from_slice(trans);
                self.overflow |= u32::try_from(f.trans.len()).is_err();
                f.choice_trans.push(offset(f.trans.len()));
            }
        }
        self.open_len = 0;
    }

    /// Number of choices of `state` so far (only the last state can still gain some).
    pub fn num_choices(&self, state: usize) -> usize {
        if state + 1 == self.len() {
            self.open_len
        } else {
            let f = &self.flat;
            let at = |i: usize| {
                f.state_choice
                    .get(i)
                    .map_or(f.choice_action.len(), |&v| v as usize)
            };
            at(state + 1).saturating_sub(at(state))
        }
    }

    /// Make sure states `0..n` exist.
    pub fn grow_to(&mut self, n: usize) {
        while self.len() < n {
            self.add_state();
        }
    }

    /// Declare a label (so it becomes an AP even if no state carries it).
    pub fn declare_label(&mut self, pos: &Pos, name: &str) -> Result<Option<u32>, MdpError> {
        if let Some(&bit) = self.label_bit.get(name) {
            return Ok(bit);
        }
        let kept = self.keep.as_ref().is_none_or(|k| k.contains(name));
        let bit = if kept {
            if self.aps.len() >= MAX_APS {
                return Err(MdpError::TooManyLabels {
                    format: pos.format,
                    label: name.to_string(),
                    line: pos.line,
                    limit: MAX_APS,
                });
            }
            self.aps.push(name.to_string());
            u32::try_from(self.aps.len() - 1).ok()
        } else {
            None
        };
        self.label_bit.insert(name.to_string(), bit);
        Ok(bit)
    }

    /// Put label `name` on `state` (which must exist).
    pub fn label(&mut self, pos: &Pos, state: usize, name: &str) -> Result<(), MdpError> {
        if name == "init" {
            if let Ok(s) = u32::try_from(state) {
                self.initial.push(s);
            }
        }
        if let (Some(bit), Some(l)) = (self.declare_label(pos, name)?, self.labels.get_mut(state)) {
            *l |= 1u64 << bit;
        }
        Ok(())
    }

    /// Name state `state`.
    pub fn name_state(&mut self, state: usize, name: String) {
        if let Some(slot) = self.names.get_mut(state) {
            *slot = Some(name);
        }
    }

    /// Open a new choice of `state` with action label `label` (`None`: unlabeled), named by
    /// the rule of the module doc; returns its index in the state.
    pub fn add_choice(
        &mut self,
        pos: &Pos,
        offset: usize,
        state: usize,
        label: Option<&str>,
    ) -> Result<usize, MdpError> {
        if state + 1 != self.len() {
            return Err(pos.err(offset, format!("state {state} is not the state being read")));
        }
        let k = self.open_len;
        let mut action = match label {
            Some(l) => self.action_id(l),
            None => self.unlabeled_id(k),
        };
        if self.used_in(action, state) {
            let base = label.map_or_else(|| format!("c{k}"), str::to_string);
            action = self.action_id(&format!("{base}#{k}"));
            if self.used_in(action, state) {
                return Err(pos.err(
                    offset,
                    format!("action '{base}#{k}' occurs twice in state {state}"),
                ));
            }
        }
        if let Some(slot) = usize::try_from(action)
            .ok()
            .and_then(|a| self.last_used.get_mut(a))
        {
            *slot = state.saturating_add(1);
        }
        match self.open.get_mut(k) {
            Some(slot) => {
                slot.0 = action;
                slot.1.clear();
            }
            None => self.open.push((action, Vec::new())),
        }
        self.open_len = k + 1;
        Ok(k)
    }

    fn used_in(&self, action: u32, state: usize) -> bool {
        usize::try_from(action)
            .ok()
            .and_then(|a| self.last_used.get(a))
            .is_some_and(|&s| s == state.saturating_add(1))
    }

    /// The action named `c<k>` (numbered where first used, as any other name).
    fn unlabeled_id(&mut self, k: usize) -> u32 {
        if let Some(&a) = self.unlabeled.get(k).filter(|&&a| a != u32::MAX) {
            return a;
        }
        let a = self.action_id(&format!("c{k}"));
        if self.unlabeled.len() <= k {
            self.unlabeled.resize(k + 1, u32::MAX);
        }
        if let Some(slot) = self.unlabeled.get_mut(k) {
            *slot = a;
        }
        a
    }

    fn action_id(&mut self, name: &str) -> u32 {
        if let Some(&a) = self.action_index.get(name) {
            return a;
        }
        let a = u32::try_from(self.actions.len()).unwrap_or(u32::MAX);
        self.actions.push(name.to_string());
        self.action_index.insert(name.to_string(), a);
        self.last_used.push(0);
        a
    }

    /// The open choice `k` of `state`, if `state` is the one being read.
    fn open_choice(&mut self, state: usize, k: usize) -> Option<&mut Vec<Transition>> {
        if state + 1 != self.len() || k >= self.open_len {
            return None;
        }
        self.open.get_mut(k).map(|c| &mut c.1)
    }

    /// Add the transitions of `branches` to choice `k` of `state`.
    pub fn add_transitions(
        &mut self,
        state: usize,
        k: usize,
        branches: impl ExactSizeIterator<Item = Transition>,
    ) {
        if let Some(t) = self.open_choice(state, k) {
            t.extend(branches);
        }
    }

    /// Add a transition to choice `k` of `state`.
    pub fn add_transition(&mut self, state: usize, k: usize, next: u32, prob: f64) {
        if let Some(t) = self.open_choice(state, k) {
            t.push(Transition { next, prob });
        }
    }

    /// The normalized, validated MDP; `format` names the file kind in errors.
    pub fn finish(mut self, format: &'static str) -> Result<Mdp, MdpError> {
        self.flush();
        self.flat
            .state_choice
            .push(offset(self.flat.choice_action.len()));
        let unsupported = |message: String| MdpError::Unsupported { format, message };
        let initial = match self.initial.as_slice() {
            [s] => *s,
            [] => {
                return Err(unsupported(
                    "no state has the label 'init'; mark the start state with it".into(),
                ))
            }
            many => {
                let shown: Vec<String> = many.iter().take(5).map(u32::to_string).collect();
                return Err(unsupported(format!(
                    "{} initial states ({}{}); ldgba-rl needs one: add a start state with one \
                     action that moves to them with the probabilities you want",
                    many.len(),
                    shown.join(", "),
                    if many.len() > 5 { ", ..." } else { "" }
                )));
            }
        };
        if self.overflow {
            return Err(MdpError::too_large(
                "number of transitions",
                super::super::validate::len_u64(self.flat.trans.len()),
                u32::MAX as usize,
            ));
        }
        let state_names = unique_names(self.names);
        let mut flat = self.flat;
        flat.label = self.labels.into_iter().map(|l| (l, 1.0)).collect();
        flat.state_label = (0..=flat.label.len()).map(offset).collect();
        Mdp {
            aps: self.aps,
            state_names,
            action_names: self.actions,
            initial,
            flat,
        }
        .normalized_distinct_states()
    }
}

/// The given names if every state has one and they are distinct, else `s0`, `s1`, ...
fn unique_names(names: Vec<Option<String>>) -> Vec<String> {
    if names.iter().any(Option::is_none) {
        return (0..names.len()).map(|i| format!("s{i}")).collect();
    }
    let mut seen = HashSet::default();
    seen.reserve(names.len());
    let all_unique = names
        .iter()
        .all(|n| n.as_deref().is_some_and(|n| seen.insert(n)));
    if all_unique {
        names.into_iter().flatten().collect()
    } else {
        (0..names.len()).map(|i| format!("s{i}")).collect()
    }
}

/// A builder error (which knows only the line) moved to the column of its token.
pub(super) fn at_column(e: MdpError, offset: usize) -> MdpError {
    match e {
        MdpError::Syntax {
            format,
            message,
            line,
            ..
        } => MdpError::Syntax {
            format,
            message,
            line,
            column: offset + 1,
        },
        other => other,
    }
}
