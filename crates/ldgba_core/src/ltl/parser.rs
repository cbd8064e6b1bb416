//! LTL parser (docs/translator.md): an operator-precedence parser over explicit stacks.
//!
//! Nothing recurses on the input, so adversarial nesting cannot overflow the stack;
//! the height of the result is capped because the rest of the crate walks formulas
//! recursively.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::HashMap;

use super::formula::{Arena, FId};
use super::lexer::{Binary, Lexer, Tok, Token, Unary};

/// Formulas taller than this are rejected so that recursive passes stay within the stack.
pub(crate) const MAX_DEPTH: usize = 1000;

/// Inputs longer than this many characters are shown as a window around the offset.
const MAX_SHOWN: usize = 80;
/// Characters kept before the offset in a shortened input.
const SHOWN_BEFORE: usize = 37;

/// A syntax error with its byte offset in the input.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message} at {offset}: \"{input}\"")]
pub struct ParseError {
    /// What went wrong, e.g. "expected ')'".
    pub message: String,
    /// Byte offset of the problem in the original input.
    pub offset: usize,
    /// The input (possibly shortened around the offset).
    pub input: String,
    // Character column of the offset inside `input`, which cannot be recovered
    // from `offset` once `input` has been shortened.
    caret: usize,
}

impl ParseError {
    /// Builds the error, shortening long inputs so messages stay on one screen line.
    pub(super) fn new(message: String, offset: usize, text: &str) -> Self {
        let starts: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
        let at = starts.partition_point(|&i| i < offset);
        if starts.len() <= MAX_SHOWN {
            return ParseError {
                message,
                offset,
                input: text.to_string(),
                caret: at,
            };
        }
        let width = MAX_SHOWN - 6;
        let end = (at.saturating_sub(SHOWN_BEFORE) + width).min(starts.len());
        let first = end.saturating_sub(width);
        let byte = |c: usize| starts.get(c).copied().unwrap_or(text.len());
        let mut input = String::new();
        if first > 0 {
            input.push_str("...");
        }
        input.push_str(text.get(byte(first)..byte(end)).unwrap_or(""));
        if end < starts.len() {
            input.push_str("...");
        }
        let caret = at.saturating_sub(first) + if first > 0 { 3 } else { 0 };
        ParseError {
            message,
            offset,
            input,
            caret,
        }
    }

    /// Two lines: the input and a caret under the offending byte.
    pub fn excerpt(&self) -> String {
        // Control characters (newlines, tabs) would break the two-line layout.
        let line: String = self
            .input
            .chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect();
        format!("{line}\n{}^", " ".repeat(self.caret))
    }
}

/// Parse an LTL formula into the arena.
pub fn parse(arena: &mut Arena, text: &str) -> Result<FId, ParseError> {
    Parser {
        arena,
        text,
        lexer: Lexer::new(text),
        operands: Vec::new(),
        ops: Vec::new(),
        open: 0,
        heights: HashMap::new(),
    }
    .run()
}

/// An operator waiting for its operands.
enum Pending {
    Unary(Unary, usize),
    Binary(Binary, usize),
    Open,
}

struct Parser<'a> {
    arena: &'a mut Arena,
    text: &'a str,
    lexer: Lexer<'a>,
    operands: Vec<FId>,
    ops: Vec<Pending>,
    open: usize,
    heights: HashMap<FId, usize>,
}

impl Parser<'_> {
    fn err(&self, message: impl Into<String>, offset: usize) -> ParseError {
        ParseError::new(message.into(), offset, self.text)
    }

    fn found(&self, t: &Token) -> String {
        match t.tok {
            Tok::End => "end of input".into(),
            _ => format!("'{}'", self.text.get(t.start..t.end).unwrap_or("?")),
        }
    }

    fn run(mut self) -> Result<FId, ParseError> {
        let mut want_operand = true;
        let mut first = true;
        loop {
            let t = self.lexer.next_token()?;
            if first && t.tok == Tok::End {
                return Err(self.err("empty formula", t.start));
            }
            first = false;
            if want_operand {
                let f = match t.tok {
                    Tok::Const(b) => self.arena.constant(b),
                    Tok::Ap(ref name) => self.arena.ap(name),
                    Tok::Unary(op) => {
                        self.ops.push(Pending::Unary(op, t.start));
                        continue;
                    }
                    Tok::Open => {
                        self.ops.push(Pending::Open);
                        self.open += 1;
                        continue;
                    }
                    _ => {
                        let msg = format!("expected a formula, found {}", self.found(&t));
                        return Err(self.err(msg, t.start));
                    }
                };
                self.operands.push(f);
                self.apply_unary()?;
                want_operand = false;
                continue;
            }
            match t.tok {
                Tok::Binary(op) => {
                    while let Some(Pending::Binary(top, _)) = self.ops.last() {
                        let (top, p) = (*top, op.prec());
                        let groups_left = top.prec() > p
                            || (top.prec() == p
                                && !op.right_assoc()
                                && !(op.is_junction() && top == op));
                        if !groups_left {
                            break;
                        }
                        self.reduce()?;
                    }
                    self.ops.push(Pending::Binary(op, t.start));
                    want_operand = true;
                }
                Tok::Close => {
                    self.reduce_binaries()?;
                    if !matches!(self.ops.pop(), Some(Pending::Open)) {
                        return Err(self.err("unmatched ')'", t.start));
                    }
                    self.open -= 1;
                    self.apply_unary()?;
                }
                Tok::End => {
                    self.reduce_binaries()?;
                    if self.open > 0 {
                        return Err(self.err("expected ')'", t.start));
                    }
                    return match (self.operands.as_slice(), self.ops.is_empty()) {
                        ([f], true) => Ok(*f),
                        _ => Err(self.err("internal parser error", t.start)),
                    };
                }
                _ => {
                    let expected = if self.open > 0 { "')'" } else { "end of input" };
                    let msg = format!(
                        "expected an operator or {expected}, found {}",
                        self.found(&t)
                    );
                    return Err(self.err(msg, t.start));
                }
            }
        }
    }

    /// Unary operators bind tightest, so they apply as soon as their operand is complete.
    fn apply_unary(&mut self) -> Result<(), ParseError> {
        while let Some(&Pending::Unary(op, at)) = self.ops.last() {
            self.ops.pop();
            let Some(g) = self.operands.pop() else {
                return Err(self.err("internal parser error", at));
            };
            let f = match op {
                Unary::Not => self.arena.not(g),
                Unary::Next => self.arena.next(g),
                Unary::Finally => self.arena.finally(g),
                Unary::Globally => self.arena.globally(g),
            };
            self.push_checked(f, at)?;
        }
        Ok(())
    }

    fn reduce_binaries(&mut self) -> Result<(), ParseError> {
        while let Some(Pending::Binary(..)) = self.ops.last() {
            self.reduce()?;
        }
        Ok(())
    }

    /// Builds the binary operator on top of the stack; a run of the same junction
    /// becomes one n-ary node, which avoids quadratic re-flattening of long chains.
    fn reduce(&mut self) -> Result<(), ParseError> {
        let Some(Pending::Binary(op, at)) = self.ops.pop() else {
            return Err(self.err("internal parser error", self.text.len()));
        };
        let mut count = 1;
        if op.is_junction() {
            while matches!(self.ops.last(), Some(Pending::Binary(o, _)) if *o == op) {
                self.ops.pop();
                count += 1;
            }
        }
        let items = self.pop_operands(count + 1, at)?;
        let a = &mut *self.arena;
        let f = match (op, items.as_slice()) {
            (Binary::And, _) => a.and(items),
            (Binary::Or, _) => a.or(items),
            (Binary::Iff, &[l, r]) => a.iff(l, r),
            (Binary::Xor, &[l, r]) => a.xor(l, r),
            (Binary::Implies, &[l, r]) => a.implies(l, r),
            (Binary::Until, &[l, r]) => a.until(l, r),
            (Binary::WeakUntil, &[l, r]) => a.weak_until(l, r),
            (Binary::Release, &[l, r]) => a.release(l, r),
            (Binary::StrongRelease, &[l, r]) => a.strong_release(l, r),
            _ => return Err(self.err("internal parser error", at)),
        };
        self.push_checked(f, at)
    }

    fn pop_operands(&mut self, n: usize, at: usize) -> Result<Vec<FId>, ParseError> {
        match self.operands.len().checked_sub(n) {
            Some(k) => Ok(self.operands.split_off(k)),
            None => Err(self.err("internal parser error", at)),
        }
    }

    fn push_checked(&mut self, f: FId, at: usize) -> Result<(), ParseError> {
        if self.height(f) > MAX_DEPTH {
            let msg = format!("formula nested too deeply (more than {MAX_DEPTH} levels)");
            return Err(self.err(msg, at));
        }
        self.operands.push(f);
        Ok(())
    }

    /// Height of `f` as a tree, memoised; iterative because folding constructors may
    /// return nodes the parser has not seen yet.
    fn height(&mut self, f: FId) -> usize {
        let mut stack = vec![(f, false)];
        while let Some((g, children_done)) = stack.pop() {
            if self.heights.contains_key(&g) {
                continue;
            }
            let children = self.arena.children(g);
            if children_done {
                let h = children.iter().filter_map(|c| self.heights.get(c)).max();
                self.heights.insert(g, 1 + h.copied().unwrap_or(0));
            } else {
                stack.push((g, true));
                stack.extend(children.into_iter().map(|c| (c, false)));
            }
        }
        self.heights.get(&f).copied().unwrap_or(0)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn p(a: &mut Arena, s: &str) -> FId {
        parse(a, s).unwrap_or_else(|e| panic!("{s:?}: {e}"))
    }

    fn err(s: &str) -> (String, usize) {
        let e = parse(&mut Arena::new(), s).expect_err(s);
        (e.message, e.offset)
    }

    #[test]
    fn constants_and_aliases() {
        let mut a = Arena::new();
        for s in ["true", "1", "tt", "(true)", " tt "] {
            assert_eq!(p(&mut a, s), a.tt(), "{s}");
        }
        for s in ["false", "0", "ff"] {
            assert_eq!(p(&mut a, s), a.ff(), "{s}");
        }
        let (x, y) = (a.ap("a"), a.ap("b"));
        let not = a.not(x);
        let cases: Vec<(&[&str], FId)> = vec![
            (&["!a", "~a", "! a"], not),
            (&["a & b", "a && b", "a /\\ b", "b&a"], a.and2(x, y)),
            (&["a | b", "a || b", "a \\/ b"], a.or2(x, y)),
            (&["a -> b", "a => b"], a.implies(x, y)),
            (&["a <-> b", "a <=> b"], a.iff(x, y)),
            (&["a ^ b", "a xor b"], a.xor(x, y)),
            (&["X a"], a.next(x)),
            (&["F a", "<> a", "<>a"], a.finally(x)),
            (&["G a", "[] a", "[]a"], a.globally(x)),
            (&["a U b"], a.until(x, y)),
            (&["a W b"], a.weak_until(x, y)),
            (&["a R b", "a V b"], a.release(x, y)),
            (&["a M b"], a.strong_release(x, y)),
        ];
        for (texts, want) in cases {
            for s in texts {
                assert_eq!(p(&mut a, s), want, "{s}");
            }
        }
    }

    #[test]
    fn precedence_and_associativity() {
        let mut a = Arena::new();
        let (x, y, z) = (a.ap("a"), a.ap("b"), a.ap("c"));
        let fx = a.finally(x);
        let nx = a.not(x);
        let cases = vec![
            ("F a U b", a.until(fx, y)),
            ("!a & b", a.and2(nx, y)),
            ("a | b & c", {
                let bc = a.and2(y, z);
                a.or2(x, bc)
            }),
            ("a & b U c", {
                let bc = a.until(y, z);
                a.and2(x, bc)
            }),
            ("a -> b -> c", {
                let bc = a.implies(y, z);
                a.implies(x, bc)
            }),
            ("a <-> b xor c", {
                let ab = a.iff(x, y);
                a.xor(ab, z)
            }),
            ("a <-> b -> c", {
                let bc = a.implies(y, z);
                a.iff(x, bc)
            }),
            ("a -> b | c", {
                let bc = a.or2(y, z);
                a.implies(x, bc)
            }),
            ("a U b W c", {
                let bc = a.weak_until(y, z);
                a.until(x, bc)
            }),
            ("a R b M c", {
                let bc = a.strong_release(y, z);
                a.release(x, bc)
            }),
            ("(a U b) U c", {
                let ab = a.until(x, y);
                a.until(ab, z)
            }),
            ("!(a & b)", {
                let ab = a.and2(x, y);
                a.not(ab)
            }),
            ("a & b & c | a", {
                let abc = a.and(vec![x, y, z]);
                a.or2(abc, x)
            }),
            ("X F G a", {
                let g = a.globally(x);
                let f = a.finally(g);
                a.next(f)
            }),
        ];
        for (s, want) in cases {
            assert_eq!(p(&mut a, s), want, "{s}");
        }
    }

    #[test]
    fn compact_forms() {
        let mut a = Arena::new();
        let x = a.ap("a");
        let gfa = {
            let f = a.finally(x);
            a.globally(f)
        };
        assert_eq!(p(&mut a, "GFa"), gfa);
        assert_eq!(p(&mut a, "GF a"), gfa);
        assert_eq!(p(&mut a, "G F a"), gfa);
        let b = a.ap("b");
        let xxb = {
            let n = a.next(b);
            a.next(n)
        };
        assert_eq!(p(&mut a, "XXb"), xxb);
        let a1 = a.ap("a_1");
        let fga1 = {
            let g = a.globally(a1);
            a.finally(g)
        };
        assert_eq!(p(&mut a, "FGa_1"), fga1);
        assert_eq!(p(&mut a, "Ftrue"), a.tt());
        assert_eq!(p(&mut a, "Gff"), a.ff());
        let oo = a.ap("oo");
        let foo = a.finally(oo);
        assert_eq!(p(&mut a, "Foo"), foo);
        let fa = a.finally(x);
        assert_eq!(p(&mut a, "Fa U b"), a.until(fa, b));
        let u = a.ap("Ua");
        assert_eq!(p(&mut a, "Ua"), u);
    }

    #[test]
    fn quoted_aps() {
        let mut a = Arena::new();
        let door = a.ap("door open");
        assert_eq!(p(&mut a, "\"door open\""), door);
        let f = a.ap("Fa");
        assert_eq!(p(&mut a, "\"Fa\""), f);
        let q = a.ap("say \"hi\" \\o/");
        assert_eq!(p(&mut a, r#""say \"hi\" \\o/""#), q);
        let t = a.ap("true");
        assert_eq!(p(&mut a, "\"true\""), t);
        assert_ne!(t, a.tt());
    }

    #[test]
    fn error_messages_and_offsets() {
        assert_eq!(err(""), ("empty formula".into(), 0));
        assert_eq!(err("   "), ("empty formula".into(), 3));
        assert_eq!(err("G (a & b"), ("expected ')'".into(), 8));
        assert_eq!(err("a & )"), ("expected a formula, found ')'".into(), 4));
        assert_eq!(
            err("a &"),
            ("expected a formula, found end of input".into(), 3)
        );
        assert_eq!(err("& a"), ("expected a formula, found '&'".into(), 0));
        assert_eq!(err("()"), ("expected a formula, found ')'".into(), 1));
        assert_eq!(
            err("a b"),
            ("expected an operator or end of input, found 'b'".into(), 2)
        );
        assert_eq!(
            err("(a b)"),
            ("expected an operator or ')', found 'b'".into(), 3)
        );
        assert_eq!(err("a)"), ("unmatched ')'".into(), 1));
        assert_eq!(err("a % b"), ("unexpected character '%'".into(), 2));
        assert_eq!(err("\"ab"), ("unterminated quoted name".into(), 0));
        assert_eq!(
            err("G F"),
            ("expected a formula, found end of input".into(), 3)
        );
        assert_eq!(err("FU b").1, 1);
        assert_eq!(err("é | a").1, 0);
        assert_eq!(err("\"é\" | %").1, 7);
        assert_eq!(
            err("a xor"),
            ("expected a formula, found end of input".into(), 5)
        );
    }

    #[test]
    fn display_and_excerpt() {
        let e = parse(&mut Arena::new(), "G (a & b").expect_err("unclosed");
        assert_eq!(e.to_string(), "expected ')' at 8: \"G (a & b\"");
        assert_eq!(e.excerpt(), "G (a & b\n        ^");
        // The caret counts characters, not bytes: 'é' is two bytes.
        let e = parse(&mut Arena::new(), "\"é\" & %").expect_err("bad char");
        assert_eq!(e.offset, 7);
        assert_eq!(e.excerpt(), "\"é\" & %\n      ^");
        let e = parse(&mut Arena::new(), "a &\n%").expect_err("bad char");
        assert_eq!(e.excerpt(), "a & %\n    ^");
    }

    #[test]
    fn long_inputs_are_shortened_around_the_offset() {
        let long = format!("{}% & {}", "a & ".repeat(50), "b & ".repeat(50));
        let e = parse(&mut Arena::new(), &long).expect_err("bad char");
        assert_eq!(e.offset, 200);
        assert!(
            e.input.starts_with("...") && e.input.ends_with("..."),
            "{}",
            e.input
        );
        assert!(e.input.chars().count() <= MAX_SHOWN);
        let ex = e.excerpt();
        let (l0, l1) = ex.split_once('\n').expect("two lines");
        assert_eq!(l0.chars().nth(l1.chars().count() - 1), Some('%'));
        // Near the end there is no trailing ellipsis and the caret may sit past the last char.
        let tail = format!("{}(", "a & ".repeat(40));
        let e = parse(&mut Arena::new(), &tail).expect_err("unclosed");
        assert_eq!(e.offset, tail.len());
        assert!(e.input.starts_with("...") && !e.input.ends_with("..."));
        let ex = e.excerpt();
        let (l0, l1) = ex.split_once('\n').expect("two lines");
        assert_eq!(l1.chars().count(), l0.chars().count() + 1);
        // Multi-byte characters before the offset in a long input.
        let wide = format!("\"{}\" & %", "é".repeat(100));
        let e = parse(&mut Arena::new(), &wide).expect_err("bad char");
        assert_eq!(e.offset, wide.len() - 1);
        let ex = e.excerpt();
        let (l0, l1) = ex.split_once('\n').expect("two lines");
        assert_eq!(l0.chars().nth(l1.chars().count() - 1), Some('%'));
    }

    #[test]
    fn deep_inputs_do_not_overflow() {
        let mut a = Arena::new();
        let x = a.ap("a");
        let parens = format!("{}a{}", "(".repeat(100_000), ")".repeat(100_000));
        assert_eq!(p(&mut a, &parens), x);
        // Double negation folds, so the result stays shallow however long the prefix.
        let nested_nots = format!("{}a{}", "!(".repeat(50_001), ")".repeat(50_001));
        assert_eq!(p(&mut a, &nested_nots), a.not(x));
        let nots = format!("{}a", "!".repeat(100_001));
        assert_eq!(p(&mut a, &nots), a.not(x));
        let deep = format!("{}a", "X".repeat(MAX_DEPTH + 5));
        assert_eq!(
            err(&deep).0,
            format!("formula nested too deeply (more than {MAX_DEPTH} levels)")
        );
        let ok = format!("{}a", "X ".repeat(MAX_DEPTH - 1));
        assert!(parse(&mut a, &ok).is_ok());
        let chain = format!("{}b", "a U b U ".repeat(5_000));
        assert!(err(&chain).0.contains("too deeply"));
        let wide = (0..20_000)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" & ");
        assert!(parse(&mut a, &wide).is_ok());
        assert!(err(&format!("{}a", "(".repeat(10_000))).0.contains("')'"));
    }
}
