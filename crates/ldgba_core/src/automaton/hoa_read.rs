//! HOA v1 and v1.1 reader (spec: adl/hoaf): the parser, the header (items in any order,
//! aliases, any Fin/Inf acceptance, complemented sets `Inf(!x)`, negated properties
//! `!deterministic`, dotted names) and label expressions; `hoa_body` reads the `State:`
//! blocks. Streams of several automata are read one at a time ([`from_hoa_index`]).
//! Alternation is rejected with an error, and nothing in the reader may panic or recurse
//! without bound on any input.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::{HashMap, HashSet};

use super::hoa_label::{self as label, Dnf};
use super::hoa_lex::{Lexer, Pos, Tok, Token};
use super::hoa_write::EPSILON_AP;
pub(super) use super::hoa_write::EPSILON_HEADER;
use super::model::{AccCond, Automaton};

/// A malformed or unsupported HOA input, with its position.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message} at line {line}, column {column}")]
pub struct HoaError {
    /// What went wrong.
    pub message: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

/// Deepest nesting of `(` and `!`: the parser recurses once per level.
const MAX_NESTING: usize = 100;
/// Most `Fin`/`Inf` atoms: `AccCond` is a recursive tree that is dropped recursively.
const MAX_ACC_ATOMS: usize = 4096;
/// Letters are `u64` bitmasks, acceptance marks too.
pub(super) const MAX_APS: usize = 64;
const MAX_SETS: u32 = 64;

/// Header items seen so far.
#[derive(Default)]
pub(super) struct Header {
    pub(super) states: Option<u32>,
    pub(super) starts: Vec<(u32, Pos)>,
    pub(super) aps: Option<Vec<String>>,
    pub(super) aliases: HashMap<String, Dnf>,
    /// AP indices used by aliases before `AP:` was read, checked once the header is complete.
    pub(super) pending_aps: Vec<(u32, Pos)>,
    pub(super) acceptance: Option<(u32, AccCond)>,
    pub(super) acc_name: Option<String>,
    pub(super) name: Option<String>,
    pub(super) seen: HashSet<String>,
    /// `ldgba-epsilon:` — `Some(None)` for `none`, `Some(Some(name))` for the ε AP's name.
    pub(super) epsilon: Option<Option<(String, Pos)>>,
    /// Complemented sets `(i, c)`: set `c` is added to every letter edge outside set `i`.
    pub(super) complements: Vec<(u32, u32)>,
    /// Where `AP:` was read, for the AP count check once the ε AP is known.
    pub(super) ap_pos: Option<Pos>,
}

/// Recursive-descent parser with one token of lookahead.
pub(super) struct Parser<'a> {
    lex: Lexer<'a>,
    peeked: Option<Token>,
    pub(super) h: Header,
}

/// Read the automaton of a HOA v1 or v1.1 text holding exactly one.
///
/// A text whose `--END--` is followed by another `HOA:` automaton is an error naming how many
/// automata it holds: choose one with [`from_hoa_index`]. Other text after `--END--` is
/// ignored, and so is an automaton its producer voided with `--ABORT--`.
///
/// ε-jumps: the AP named by a header item `ldgba-epsilon: "NAME"` is the ε marker of
/// [`super::to_hoa`] in [`super::EpsilonMode::Keep`]; edges whose every cube needs it become
/// ε-jumps, other edges keep their letters with that AP false, and the AP is removed from
/// `aps`. `ldgba-epsilon: none` says no AP is ε. Without the item an AP named `epsilon` is
/// the marker (the convention of Mungojerrie's files).
pub fn from_hoa(text: &str) -> Result<Automaton, HoaError> {
    from_hoa_guessing(text, None).map(|(a, _)| a)
}

/// Read the `index`-th automaton (0-based) of a stream of HOA automata.
pub fn from_hoa_index(text: &str, index: usize) -> Result<Automaton, HoaError> {
    from_hoa_guessing(text, Some(index)).map(|(a, _)| a)
}

/// [`from_hoa`] (`index` `None`) or [`from_hoa_index`], and whether the automaton read took an
/// AP named `epsilon` as the marker of ε-jumps by its name alone (no `ldgba-epsilon:` item):
/// a reading a caller may want to confirm against its model (docs/formats.md, "ε-jumps").
pub fn from_hoa_guessing(text: &str, index: Option<usize>) -> Result<(Automaton, bool), HoaError> {
    let mut lex = Lexer::new(text);
    let starts = automaton_starts(&mut lex);
    let (offset, pos) = match index {
        None => {
            if let [_, (_, pos), ..] = starts[..] {
                let n = starts.len();
                return Err(pos.error(format!(
                    "the input holds {n} automata; choose one by its 0-based index \
                     (from_hoa_index, index=K, --index K)"
                )));
            }
            // No complete automaton: parse from the start, for the error there.
            starts
                .first()
                .copied()
                .unwrap_or((0, Pos { line: 1, column: 1 }))
        }
        Some(index) => match starts.get(index) {
            Some(&start) => start,
            None => {
                let end = lex.next_start().map_or(Pos { line: 1, column: 1 }, |p| p.1);
                return Err(end.error(format!(
                    "automaton index {index} out of range: the input holds {} automata",
                    starts.len()
                )));
            }
        },
    };
    let mut p = Parser::new(text, offset, pos);
    p.header()?;
    let aut = p.body()?;
    let declared = p.h.aps.as_deref().unwrap_or_default();
    let guessed = p.h.epsilon.is_none()
        && declared.iter().any(|a| a == EPSILON_AP)
        && !aut.aps.iter().any(|a| a == EPSILON_AP);
    Ok((aut, guessed))
}

/// Number of automata in a HOA stream (each from `HOA:` to `--END--`; those voided by
/// `--ABORT--` are skipped; counting stops at the first text that is not one).
pub fn hoa_count(text: &str) -> usize {
    automaton_starts(&mut Lexer::new(text)).len()
}

/// Byte offsets and positions of the automata that follow in the lexer's input: each starts
/// with `HOA:` and ends with `--END--`. Text that is not such an automaton (does not start
/// with `HOA:`, has a lexical error or no `--END--`) ends the list: it is trailing text, as
/// HOA readers of a single automaton have always ignored it.
fn automaton_starts(lex: &mut Lexer<'_>) -> Vec<(usize, Pos)> {
    let mut out = Vec::new();
    loop {
        lex.resume();
        let Ok(start) = lex.next_start() else {
            return out;
        };
        match lex.next_token() {
            Ok(Token {
                tok: Tok::HeaderName(h),
                ..
            }) if h == "HOA" => {}
            _ => return out,
        }
        let complete = loop {
            match lex.next_token() {
                Ok(Token { tok: Tok::End, .. }) => break true,
                // A voided automaton is skipped; the stream goes on after `--ABORT--`.
                Err(_) if lex.take_aborted() => break false,
                Ok(Token { tok: Tok::Eof, .. }) | Err(_) => return out,
                Ok(_) => {}
            }
        };
        if complete {
            out.push(start);
        }
    }
}

/// "expected X, found Y" at the token.
pub(super) fn found(t: &Token, expected: &str) -> HoaError {
    t.pos
        .error(format!("expected {expected}, found {}", t.tok.describe()))
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, offset: usize, pos: Pos) -> Parser<'a> {
        Parser {
            lex: Lexer::at(text, offset, pos),
            peeked: None,
            h: Header::default(),
        }
    }

    pub(super) fn bump(&mut self) -> Result<Token, HoaError> {
        match self.peeked.take() {
            Some(t) => Ok(t),
            None => self.lex.next_token(),
        }
    }

    pub(super) fn peek_token(&mut self) -> Result<&Token, HoaError> {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.lex.next_token()?,
        };
        Ok(self.peeked.insert(t))
    }

    pub(super) fn peek(&mut self) -> Result<&Tok, HoaError> {
        Ok(&self.peek_token()?.tok)
    }

    pub(super) fn expect(&mut self, want: Tok) -> Result<Pos, HoaError> {
        let t = self.bump()?;
        if t.tok == want {
            Ok(t.pos)
        } else {
            Err(found(&t, &want.describe()))
        }
    }

    pub(super) fn expect_int(&mut self, what: &str) -> Result<(u32, Pos), HoaError> {
        let t = self.bump()?;
        match t.tok {
            Tok::Int(i) => Ok((i, t.pos)),
            _ => Err(found(&t, what)),
        }
    }

    fn expect_string(&mut self, what: &str) -> Result<String, HoaError> {
        let t = self.bump()?;
        match t.tok {
            Tok::Str(s) => Ok(s),
            _ => Err(found(&t, what)),
        }
    }

    fn header(&mut self) -> Result<(), HoaError> {
        let t = self.bump()?;
        if t.tok != Tok::HeaderName("HOA".into()) {
            return Err(found(&t, "'HOA:' at the start of the automaton"));
        }
        let v = self.bump()?;
        match &v.tok {
            Tok::Ident(s) if s == "v1" || s == "v1.1" => {}
            Tok::Ident(s) => {
                return Err(v.pos.error(format!(
                    "unsupported HOA version '{s}' (v1 and v1.1 are read)"
                )))
            }
            _ => return Err(found(&v, "a format version")),
        }
        self.h.seen.insert("HOA".into());
        let body = loop {
            let t = self.bump()?;
            match t.tok {
                Tok::Body => break t.pos,
                Tok::HeaderName(name) => self.header_item(&name, t.pos)?,
                _ => return Err(found(&t, "a header item or '--BODY--'")),
            }
        };
        if self.h.acceptance.is_none() {
            return Err(body.error("missing 'Acceptance:' header"));
        }
        // No `AP:` header means no APs; recording that makes labels in the body check their
        // AP indices against it (they were only queued for a check at the end of the header).
        let n_aps = self.h.aps.get_or_insert_with(Vec::new).len();
        let ordinary = n_aps - usize::from(self.epsilon_ap()?.is_some());
        if ordinary > MAX_APS {
            return Err(self.too_many_aps(body));
        }
        if let Some(&(i, pos)) = self.h.pending_aps.iter().find(|p| p.0 as usize >= n_aps) {
            return Err(pos.error(format!("AP index {i} out of range ({n_aps} APs declared)")));
        }
        if let Some(n) = self.h.states {
            if let Some(&(s, pos)) = self.h.starts.iter().find(|p| p.0 >= n) {
                return Err(pos.error(format!("unknown start state {s} (States: {n})")));
            }
        }
        Ok(())
    }

    /// The error of more than [`MAX_APS`] ordinary APs, at `AP:` (else at `fallback`).
    pub(super) fn too_many_aps(&self, fallback: Pos) -> HoaError {
        let pos = self.h.ap_pos.unwrap_or(fallback);
        pos.error(format!("more than {MAX_APS} APs are not supported"))
    }

    fn header_item(&mut self, name: &str, pos: Pos) -> Result<(), HoaError> {
        const ONCE: [&str; 8] = [
            "HOA",
            "States",
            "AP",
            "Acceptance",
            "acc-name",
            "name",
            "tool",
            EPSILON_HEADER,
        ];
        if ONCE.contains(&name) && !self.h.seen.insert(name.to_string()) {
            return Err(pos.error(format!("duplicate '{name}:' header")));
        }
        match name {
            "States" => self.h.states = Some(self.expect_int("a number of states")?.0),
            "Start" => {
                let (s, spos) = self.expect_int("a start state")?;
                if *self.peek()? == Tok::And {
                    let t = self.bump()?;
                    return Err(t.pos.error(
                        "alternating automata are not supported (conjunction of start states)",
                    ));
                }
                if !self.h.starts.iter().any(|p| p.0 == s) {
                    self.h.starts.push((s, spos));
                }
            }
            "AP" => self.ap_header()?,
            "Alias" => {
                let t = self.bump()?;
                let Tok::AName(a) = t.tok else {
                    return Err(found(&t, "an alias name '@...'"));
                };
                if self.h.aliases.contains_key(&a) {
                    return Err(t.pos.error(format!("alias '@{a}' is already defined")));
                }
                let d = self.label_or(0)?;
                self.h.aliases.insert(a, d);
            }
            "Acceptance" => {
                let (k, kpos) = self.expect_int("a number of acceptance sets")?;
                if k > MAX_SETS {
                    return Err(kpos.error(format!("more than {MAX_SETS} acceptance sets")));
                }
                let c = self.acc_or(k, 0, &mut 0)?;
                let total = k + self.h.complements.len() as u32;
                self.h.acceptance = Some((total, c));
            }
            "acc-name" => {
                let t = self.bump()?;
                let Tok::Ident(first) = t.tok else {
                    return Err(found(&t, "an acceptance name"));
                };
                let mut words = vec![first];
                while let Tok::Ident(_) | Tok::Int(_) | Tok::Bool(_) = self.peek()? {
                    words.push(match self.bump()?.tok {
                        Tok::Ident(s) => s,
                        Tok::Int(i) => i.to_string(),
                        Tok::Bool(b) => (if b { "t" } else { "f" }).to_string(),
                        _ => String::new(),
                    });
                }
                self.h.acc_name = Some(words.join(" "));
            }
            "name" => self.h.name = Some(self.expect_string("a name string")?),
            EPSILON_HEADER => {
                let t = self.bump()?;
                self.h.epsilon = Some(match t.tok {
                    Tok::Str(s) => Some((s, t.pos)),
                    Tok::Ident(ref s) if s == "none" => None,
                    _ => return Err(found(&t, "an AP name string or 'none'")),
                });
            }
            "tool" => {
                self.expect_string("a tool name string")?;
                if let Tok::Str(_) = self.peek()? {
                    self.bump()?;
                }
            }
            // HOA gives an item that starts with an upper-case letter a meaning a reader
            // must know (`Alphabet:` of a v1.1 draft replaces `AP:`): ignoring it could
            // change the automaton read.
            _ if name.starts_with(|c: char| c.is_ascii_uppercase()) => {
                return Err(pos.error(format!(
                    "unknown header item '{name}:': HOA items starting with an upper-case \
                     letter may change the automaton's meaning, and this reader does not know \
                     it; remove it if the automaton means the same without it"
                )));
            }
            // properties:, controllable-AP: and unknown lower-case items: HOA says properties
            // are redundant, and lower-case items may be ignored. v1.1 negates properties
            // with `!` (`!deterministic`).
            _ => {
                while let Tok::Bool(_) | Tok::Int(_) | Tok::Str(_) | Tok::Ident(_) | Tok::Not =
                    self.peek()?
                {
                    self.bump()?;
                }
            }
        }
        Ok(())
    }

    fn ap_header(&mut self) -> Result<(), HoaError> {
        let (n, npos) = self.expect_int("a number of APs")?;
        let mut names: Vec<String> = Vec::new();
        let mut seen: HashSet<String> = HashSet::new();
        while let Tok::Str(_) = self.peek()? {
            let t = self.bump()?;
            let Tok::Str(s) = t.tok else { break };
            if names.len() >= n as usize {
                return Err(t
                    .pos
                    .error(format!("'AP:' declares {n} APs but lists more names")));
            }
            if !seen.insert(s.clone()) {
                return Err(t.pos.error(format!("duplicate AP name \"{s}\"")));
            }
            names.push(s);
        }
        if names.len() < n as usize {
            let t = self.peek_token()?;
            let msg = format!("'AP:' declares {n} APs but lists {} names", names.len());
            return Err(t.pos.error(msg));
        }
        // Without any ε AP the count is already too large; with one it is checked once the
        // header is complete.
        if names.len() > MAX_APS + 1 {
            return Err(npos.error(format!("more than {MAX_APS} APs are not supported")));
        }
        self.h.aps = Some(names);
        self.h.ap_pos = Some(npos);
        Ok(())
    }

    /// Index of the AP that marks ε-edges, once `AP:` is known: the one `ldgba-epsilon:`
    /// names, else (no such item) the one named `epsilon`.
    pub(super) fn epsilon_ap(&self) -> Result<Option<u32>, HoaError> {
        let aps = self.h.aps.as_deref().unwrap_or_default();
        let index = |name: &str| aps.iter().position(|a| a == name).map(|i| i as u32);
        match &self.h.epsilon {
            None => Ok(index(EPSILON_AP)),
            Some(None) => Ok(None),
            Some(Some((name, pos))) => index(name).map(Some).ok_or_else(|| {
                pos.error(format!(
                    "'{EPSILON_HEADER}:' names \"{name}\", which is not an AP"
                ))
            }),
        }
    }

    fn nest(depth: usize, pos: Pos) -> Result<usize, HoaError> {
        if depth >= MAX_NESTING {
            Err(pos.error(format!(
                "expression nested more than {MAX_NESTING} levels deep"
            )))
        } else {
            Ok(depth + 1)
        }
    }

    pub(super) fn label_or(&mut self, depth: usize) -> Result<Dnf, HoaError> {
        let mut acc = self.label_and(depth)?;
        while *self.peek()? == Tok::Or {
            let op = self.bump()?.pos;
            let rhs = self.label_and(depth)?;
            acc = label::or(acc, rhs).map_err(|m| op.error(m))?;
        }
        Ok(acc)
    }

    fn label_and(&mut self, depth: usize) -> Result<Dnf, HoaError> {
        let mut acc = self.label_atom(depth)?;
        while *self.peek()? == Tok::And {
            let op = self.bump()?.pos;
            let rhs = self.label_atom(depth)?;
            acc = label::and(&acc, &rhs).map_err(|m| op.error(m))?;
        }
        Ok(acc)
    }

    fn label_atom(&mut self, depth: usize) -> Result<Dnf, HoaError> {
        let t = self.bump()?;
        match t.tok {
            Tok::Not => {
                let x = self.label_atom(Self::nest(depth, t.pos)?)?;
                label::not(&x).map_err(|m| t.pos.error(m))
            }
            Tok::LParen => {
                let x = self.label_or(Self::nest(depth, t.pos)?)?;
                self.expect(Tok::RParen)?;
                Ok(x)
            }
            Tok::Bool(b) => Ok(if b { label::tt() } else { Vec::new() }),
            Tok::Int(i) => {
                self.check_ap(i, t.pos)?;
                Ok(label::literal(i, true))
            }
            Tok::AName(ref a) => match self.h.aliases.get(a) {
                Some(d) => Ok(d.clone()),
                None => Err(t.pos.error(format!("undefined alias '@{a}'"))),
            },
            _ => Err(found(&t, "a label expression")),
        }
    }

    fn check_ap(&mut self, i: u32, pos: Pos) -> Result<(), HoaError> {
        match &self.h.aps {
            Some(names) if i as usize >= names.len() => Err(pos.error(format!(
                "AP index {i} out of range ({} APs declared)",
                names.len()
            ))),
            Some(_) => Ok(()),
            // Alias before AP: the label is built now, the range is checked after the header.
            None if i as usize > MAX_APS => Err(pos.error(format!("AP index {i} out of range"))),
            None => {
                self.h.pending_aps.push((i, pos));
                Ok(())
            }
        }
    }

    /// The set standing for the complement of set `i`: a fresh set after the `sets` declared
    /// ones, which the body adds to every letter edge outside set `i`. `Inf(!i)` then reads
    /// `Inf(c)` and `Fin(!i)` reads `Fin(c)`, exactly (HOA takes complements with respect to
    /// all transitions, the state marks moved onto the edges).
    fn complement_set(&mut self, i: u32, sets: u32, pos: Pos) -> Result<u32, HoaError> {
        if let Some(&(_, c)) = self.h.complements.iter().find(|p| p.0 == i) {
            return Ok(c);
        }
        let c = sets + self.h.complements.len() as u32;
        if c >= MAX_SETS {
            let msg = format!("more than {MAX_SETS} acceptance sets with the complemented ones");
            return Err(pos.error(msg));
        }
        self.h.complements.push((i, c));
        Ok(c)
    }

    fn acc_or(&mut self, sets: u32, depth: usize, atoms: &mut usize) -> Result<AccCond, HoaError> {
        let mut acc = self.acc_and(sets, depth, atoms)?;
        while *self.peek()? == Tok::Or {
            self.bump()?;
            let rhs = self.acc_and(sets, depth, atoms)?;
            acc = AccCond::Or(Box::new(acc), Box::new(rhs));
        }
        Ok(acc)
    }

    fn acc_and(&mut self, sets: u32, depth: usize, atoms: &mut usize) -> Result<AccCond, HoaError> {
        let mut acc = self.acc_atom(sets, depth, atoms)?;
        while *self.peek()? == Tok::And {
            self.bump()?;
            let rhs = self.acc_atom(sets, depth, atoms)?;
            acc = AccCond::And(Box::new(acc), Box::new(rhs));
        }
        Ok(acc)
    }

    fn acc_atom(
        &mut self,
        sets: u32,
        depth: usize,
        atoms: &mut usize,
    ) -> Result<AccCond, HoaError> {
        let t = self.bump()?;
        *atoms += 1;
        if *atoms > MAX_ACC_ATOMS {
            return Err(t.pos.error(format!(
                "acceptance condition larger than {MAX_ACC_ATOMS} atoms"
            )));
        }
        match t.tok {
            Tok::Bool(b) => Ok(if b { AccCond::True } else { AccCond::False }),
            Tok::LParen => {
                let c = self.acc_or(sets, Self::nest(depth, t.pos)?, atoms)?;
                self.expect(Tok::RParen)?;
                Ok(c)
            }
            Tok::Ident(ref f) if f == "Inf" || f == "Fin" => {
                self.expect(Tok::LParen)?;
                let negated = *self.peek()? == Tok::Not;
                if negated {
                    self.bump()?;
                }
                let (mut i, ipos) = self.expect_int("an acceptance set number")?;
                if i >= sets {
                    let msg = format!("acceptance set {i} out of range ({sets} sets declared)");
                    return Err(ipos.error(msg));
                }
                if negated {
                    i = self.complement_set(i, sets, ipos)?;
                }
                self.expect(Tok::RParen)?;
                Ok(if f == "Inf" {
                    AccCond::Inf(i)
                } else {
                    AccCond::Fin(i)
                })
            }
            Tok::Ident(ref f) => Err(t.pos.error(format!("unknown acceptance primitive '{f}'"))),
            _ => Err(found(&t, "an acceptance condition")),
        }
    }
}
