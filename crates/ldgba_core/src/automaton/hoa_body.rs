//! The body of a HOA automaton: `State:` blocks with explicit, implicit or state labels,
//! state- or transition-based marks, complemented sets, and ε-jumps through the ε AP
//! (`ldgba-epsilon:` or the AP named `epsilon`); ε-edges with marks are made exact in
//! [`super::hoa_eps`].
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::HashMap;

use super::hoa_eps::{self, MarkedEpsilon};
use super::hoa_label::{self as label, Dnf, EpsilonUse, Lowered};
use super::hoa_lex::{Pos, Tok, Token};
use super::hoa_read::{found, HoaError, Parser};
use super::model::{AccCond, Automaton, Edge, State};

/// Most states left without a `State:` block (kept as dead ends, as some tools omit sinks);
/// bounds memory when `States:` is absurd.
const MAX_UNDEFINED_STATES: usize = 1 << 16;

/// An edge as read, kept until the ε AP is settled ([`settle_epsilon`]).
struct RawEdge {
    source: u32,
    target: u32,
    marks: u64,
    label: Dnf,
    /// Labelled on the edge itself (`[...] target`), not by its state or implicitly.
    explicit: bool,
}

/// What the body needs from the header.
struct BodyCtx {
    /// APs in the file, `epsilon` included.
    file_aps: u32,
    /// Sets declared by `Acceptance:` (marks in the file are below this).
    file_sets: u32,
    /// Complemented sets `(i, c)`: `c` marks every letter edge outside `i`.
    complements: Vec<(u32, u32)>,
    declared: Option<u32>,
}

impl BodyCtx {
    /// A letter edge's marks plus the complemented sets it belongs to.
    fn with_complements(&self, marks: u64) -> u64 {
        self.complements
            .iter()
            .filter(|&&(i, _)| marks >> i & 1 == 0)
            .fold(marks, |m, &(_, c)| m | 1u64 << (c & 63))
    }
}

impl Parser<'_> {
    fn acc_sig(&mut self, sets: u32) -> Result<u64, HoaError> {
        self.expect(Tok::LBrace)?;
        let mut marks = 0u64;
        loop {
            let t = self.bump()?;
            match t.tok {
                Tok::RBrace => return Ok(marks),
                Tok::Int(i) if i < sets => marks |= 1u64 << (i & 63),
                Tok::Int(i) => {
                    let msg = format!("acceptance set {i} out of range ({sets} sets declared)");
                    return Err(t.pos.error(msg));
                }
                _ => return Err(found(&t, "an acceptance set number or '}'")),
            }
        }
    }

    /// The body after `--BODY--`, and the finished automaton.
    pub(super) fn body(&mut self) -> Result<Automaton, HoaError> {
        let file_aps = self.h.aps.clone().unwrap_or_default();
        let (num_sets, acceptance) = self.h.acceptance.take().unwrap_or((0, AccCond::True));
        let eps = self.epsilon_ap()?;
        let named = self.h.epsilon.is_some();
        let complements = std::mem::take(&mut self.h.complements);
        let ctx = BodyCtx {
            file_aps: file_aps.len() as u32,
            file_sets: num_sets.saturating_sub(complements.len() as u32),
            complements,
            declared: self.h.states,
        };
        let mut defs: HashMap<u32, State> = HashMap::new();
        let mut max_id: Option<u32> = self.h.starts.iter().map(|p| p.0).max();
        let mut raw: Vec<RawEdge> = Vec::new();
        let end = loop {
            let t = self.bump()?;
            match t.tok {
                Tok::End => break t.pos,
                Tok::HeaderName(ref n) if n == "State" => {
                    self.state(&ctx, &mut defs, &mut max_id, &mut raw)?
                }
                _ => return Err(found(&t, "'State:' or '--END--'")),
            }
        };
        let eps = if named {
            eps
        } else {
            settle_epsilon(eps, &raw)
        };
        if eps.is_none() && file_aps.len() > super::hoa_read::MAX_APS {
            return Err(self.too_many_aps(end));
        }
        let marked = lower_edges(&ctx, eps, raw, &mut defs);
        let n = match ctx.declared {
            Some(n) => n as usize,
            None => max_id.map_or(0, |m| m as usize + 1),
        };
        if n.saturating_sub(defs.len()) > MAX_UNDEFINED_STATES {
            let msg = format!("{n} states but only {} defined by 'State:'", defs.len());
            return Err(end.error(msg));
        }
        let mut states: Vec<State> = (0..n as u32)
            .map(|q| defs.remove(&q).unwrap_or_default())
            .collect();
        hoa_eps::resolve(&mut states, &marked);
        Ok(Automaton {
            aps: file_aps
                .into_iter()
                .enumerate()
                .filter(|&(i, _)| Some(i as u32) != eps)
                .map(|(_, a)| a)
                .collect(),
            states,
            initial: self.h.starts.iter().map(|p| p.0).collect(),
            num_sets,
            acceptance,
            acc_name: self.h.acc_name.take(),
            name: self.h.name.take(),
        })
    }

    fn check_state(
        ctx: &BodyCtx,
        q: u32,
        pos: Pos,
        max_id: &mut Option<u32>,
    ) -> Result<(), HoaError> {
        if let Some(n) = ctx.declared {
            if q >= n {
                return Err(pos.error(format!("unknown state {q} (States: {n})")));
            }
        }
        *max_id = Some(max_id.map_or(q, |m| m.max(q)));
        Ok(())
    }

    /// One `State:` block, the `State:` token already read; its edges go to `raw`, lowered
    /// by [`lower_edges`] once every state is read and the ε AP settled.
    fn state(
        &mut self,
        ctx: &BodyCtx,
        defs: &mut HashMap<u32, State>,
        max_id: &mut Option<u32>,
        raw: &mut Vec<RawEdge>,
    ) -> Result<(), HoaError> {
        let state_label = if *self.peek()? == Tok::LBracket {
            self.bump()?;
            let d = self.label_or(0)?;
            self.expect(Tok::RBracket)?;
            Some(d)
        } else {
            None
        };
        let (id, idpos) = self.expect_int("a state number")?;
        Self::check_state(ctx, id, idpos, max_id)?;
        if defs.contains_key(&id) {
            return Err(idpos.error(format!("state {id} is defined twice")));
        }
        let mut st = State::default();
        if let Tok::Str(_) = self.peek()? {
            if let Tok::Str(s) = self.bump()?.tok {
                st.name = Some(s);
            }
        }
        let state_marks = if *self.peek()? == Tok::LBrace {
            self.acc_sig(ctx.file_sets)?
        } else {
            0
        };
        let letters = 1u128.checked_shl(ctx.file_aps).unwrap_or(u128::MAX);
        let (mut explicit, mut implicit) = (0usize, 0u128);
        loop {
            let (pos, labelled) = match self.peek_token()? {
                Token {
                    tok: Tok::LBracket,
                    pos,
                } => (*pos, true),
                Token {
                    tok: Tok::Int(_),
                    pos,
                } => (*pos, false),
                _ => break,
            };
            let dnf = if labelled {
                if state_label.is_some() {
                    return Err(pos.error("edge label in a state that has a label"));
                }
                if implicit > 0 {
                    return Err(pos.error("labelled edge after implicitly labelled ones"));
                }
                self.bump()?;
                let d = self.label_or(0)?;
                self.expect(Tok::RBracket)?;
                explicit += 1;
                d
            } else if let Some(l) = &state_label {
                l.clone()
            } else {
                if explicit > 0 {
                    return Err(pos.error("unlabelled edge in a state with labelled edges"));
                }
                if implicit >= letters {
                    let msg = format!("more implicitly labelled edges than the {letters} letters");
                    return Err(pos.error(msg));
                }
                implicit += 1;
                label::letter(ctx.file_aps, implicit - 1)
            };
            let (target, tpos) = self.expect_int("a destination state")?;
            Self::check_state(ctx, target, tpos, max_id)?;
            if *self.peek()? == Tok::And {
                let t = self.bump()?;
                return Err(t.pos.error(
                    "alternating automata are not supported (conjunction of destinations)",
                ));
            }
            let marks = if *self.peek()? == Tok::LBrace {
                self.acc_sig(ctx.file_sets)?
            } else {
                0
            };
            raw.push(RawEdge {
                source: id,
                target,
                marks: marks | state_marks,
                label: dnf,
                explicit: labelled,
            });
        }
        if implicit > 0 && implicit != letters {
            let msg =
                format!("state {id} has {implicit} implicitly labelled edges, expected {letters}");
            return Err(idpos.error(msg));
        }
        defs.insert(id, st);
        Ok(())
    }
}

/// The ε AP of a file without `ldgba-epsilon:`: the AP named `epsilon` marks ε-edges
/// (Mungojerrie's convention) only where the file uses it as such: some edges are labelled
/// `[epsilon]` alone and lead to another state, some edges are letters, every label that
/// names it is an edge's own, and no cube needs it with another literal or beside letter
/// cubes. Otherwise it is an ordinary AP (docs/formats.md, "ε-jumps").
fn settle_epsilon(eps: Option<u32>, raw: &[RawEdge]) -> Option<u32> {
    let e = eps?;
    let bit = 1u128 << (e & 127);
    let (mut jumps, mut letters) = (false, false);
    for r in raw.iter().filter(|r| !r.label.is_empty()) {
        if !r.explicit && r.label.iter().any(|c| c.care & bit != 0) {
            // A state label or an implicit label naming it: an ordinary AP's letters.
            return None;
        }
        match label::epsilon_use(&r.label, e) {
            EpsilonUse::Other => return None,
            // A jump to itself reads nothing and does nothing: not a marker's edge.
            EpsilonUse::Jump if r.source == r.target => return None,
            EpsilonUse::Jump => jumps = true,
            EpsilonUse::Letters => letters = true,
        }
    }
    (jumps && letters).then_some(e)
}

/// Lower the edges read into their states (ε-jumps through `eps`); the ε-edges with marks
/// are returned for [`hoa_eps::resolve`].
fn lower_edges(
    ctx: &BodyCtx,
    eps: Option<u32>,
    raw: Vec<RawEdge>,
    defs: &mut HashMap<u32, State>,
) -> Vec<MarkedEpsilon> {
    let mut marked = Vec::new();
    for r in raw {
        let Some(st) = defs.get_mut(&r.source) else {
            continue;
        };
        match label::lower(&r.label, eps) {
            Lowered::Epsilon if r.marks != 0 => marked.push((r.source, r.target, r.marks)),
            Lowered::Epsilon => {
                if !st.epsilon.contains(&r.target) {
                    st.epsilon.push(r.target);
                }
            }
            Lowered::Letters(guard) if guard.is_false() => {}
            Lowered::Letters(guard) => st.edges.push(Edge {
                target: r.target,
                guard,
                marks: ctx.with_complements(r.marks),
            }),
        }
    }
    marked
}
