//! Tokens of the LTL syntax (docs/translator.md) with byte spans into the original text.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use std::collections::VecDeque;

use super::parser::ParseError;

/// Prefix operators; all bind tighter than any binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Unary {
    Not,
    Next,
    Finally,
    Globally,
}

/// Binary operators; precedence and associativity live here so that the parser
/// and the printer cannot disagree.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Binary {
    Iff,
    Xor,
    Implies,
    Or,
    And,
    Until,
    WeakUntil,
    Release,
    StrongRelease,
}

/// Precedence of atoms and unary operators, above every binary operator.
pub(super) const UNARY_PREC: u8 = 6;

impl Binary {
    /// Higher binds tighter.
    pub(super) fn prec(self) -> u8 {
        match self {
            Binary::Iff | Binary::Xor => 1,
            Binary::Implies => 2,
            Binary::Or => 3,
            Binary::And => 4,
            Binary::Until | Binary::WeakUntil | Binary::Release | Binary::StrongRelease => 5,
        }
    }

    /// Whether `a op b op c` groups as `a op (b op c)`.
    pub(super) fn right_assoc(self) -> bool {
        self.prec() == 2 || self.prec() == 5
    }

    /// And/Or are n-ary in the arena, so a chain is built in one call.
    pub(super) fn is_junction(self) -> bool {
        matches!(self, Binary::And | Binary::Or)
    }

    /// The spelling the printer uses.
    pub(super) fn symbol(self) -> &'static str {
        match self {
            Binary::Iff => "<->",
            Binary::Xor => "xor",
            Binary::Implies => "->",
            Binary::Or => "|",
            Binary::And => "&",
            Binary::Until => "U",
            Binary::WeakUntil => "W",
            Binary::Release => "R",
            Binary::StrongRelease => "M",
        }
    }
}

/// What a token stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Tok {
    Const(bool),
    Ap(String),
    Unary(Unary),
    Binary(Binary),
    Open,
    Close,
    End,
}

/// A token and the bytes `start..end` of the original text it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Token {
    pub(super) tok: Tok,
    pub(super) start: usize,
    pub(super) end: usize,
}

/// Words that are never atomic propositions. `F`, `G`, `X` are handled with the
/// compact forms because `GF` splits like `GFa` does.
pub(super) fn keyword(w: &str) -> Option<Tok> {
    Some(match w {
        "true" | "tt" | "1" => Tok::Const(true),
        "false" | "ff" | "0" => Tok::Const(false),
        "xor" => Tok::Binary(Binary::Xor),
        "U" => Tok::Binary(Binary::Until),
        "W" => Tok::Binary(Binary::WeakUntil),
        "R" | "V" => Tok::Binary(Binary::Release),
        "M" => Tok::Binary(Binary::StrongRelease),
        _ => return None,
    })
}

fn unary_letter(b: u8) -> Option<Unary> {
    match b {
        b'F' => Some(Unary::Finally),
        b'G' => Some(Unary::Globally),
        b'X' => Some(Unary::Next),
        _ => None,
    }
}

fn is_word_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Produces tokens on demand so that the first error in reading order is the one reported.
pub(super) struct Lexer<'a> {
    text: &'a str,
    pos: usize,
    // A compact word such as `GFa` yields several tokens at once.
    pending: VecDeque<Token>,
}

impl<'a> Lexer<'a> {
    /// A lexer at the start of `text`.
    pub(super) fn new(text: &'a str) -> Self {
        Lexer {
            text,
            pos: 0,
            pending: VecDeque::new(),
        }
    }

    fn byte(&self, i: usize) -> Option<u8> {
        self.text.as_bytes().get(i).copied()
    }

    fn err(&self, message: String, offset: usize) -> ParseError {
        ParseError::new(message, offset, self.text)
    }

    /// The next token; `Tok::End` (repeatedly) once the input is exhausted.
    pub(super) fn next_token(&mut self) -> Result<Token, ParseError> {
        if let Some(t) = self.pending.pop_front() {
            return Ok(t);
        }
        while let Some(c) = self.text.get(self.pos..).and_then(|s| s.chars().next()) {
            if !c.is_whitespace() {
                break;
            }
            self.pos += c.len_utf8();
        }
        let start = self.pos;
        let Some(c) = self.text.get(start..).and_then(|s| s.chars().next()) else {
            return Ok(Token {
                tok: Tok::End,
                start,
                end: start,
            });
        };
        let next = self.byte(start + 1);
        let next2 = self.byte(start + 2);
        let (tok, len) = match (c, next, next2) {
            ('!' | '~', ..) => (Tok::Unary(Unary::Not), 1),
            ('(', ..) => (Tok::Open, 1),
            (')', ..) => (Tok::Close, 1),
            ('^', ..) => (Tok::Binary(Binary::Xor), 1),
            ('&', Some(b'&'), _) | ('/', Some(b'\\'), _) => (Tok::Binary(Binary::And), 2),
            ('&', ..) => (Tok::Binary(Binary::And), 1),
            ('|', Some(b'|'), _) | ('\\', Some(b'/'), _) => (Tok::Binary(Binary::Or), 2),
            ('|', ..) => (Tok::Binary(Binary::Or), 1),
            ('-' | '=', Some(b'>'), _) => (Tok::Binary(Binary::Implies), 2),
            ('<', Some(b'-' | b'='), Some(b'>')) => (Tok::Binary(Binary::Iff), 3),
            ('<', Some(b'>'), _) => (Tok::Unary(Unary::Finally), 2),
            ('[', Some(b']'), _) => (Tok::Unary(Unary::Globally), 2),
            ('"', ..) => return self.quoted(start),
            (c, ..) if c.is_ascii_alphanumeric() || c == '_' => return self.word(start),
            ('-' | '=' | '/' | '\\' | '[', ..) => {
                return Err(self.err(format!("unknown operator {c:?}"), start))
            }
            ('<', Some(b'-' | b'='), _) => {
                let op = self.text.get(start..start + 2).unwrap_or("<");
                return Err(self.err(format!("unknown operator '{op}'"), start));
            }
            ('<', ..) => return Err(self.err("unknown operator '<'".into(), start)),
            (c, ..) => return Err(self.err(format!("unexpected character {c:?}"), start)),
        };
        self.pos = start + len;
        Ok(Token {
            tok,
            start,
            end: self.pos,
        })
    }

    /// A double-quoted name; `\"` and `\\` are the only escapes, so every name prints back.
    fn quoted(&mut self, start: usize) -> Result<Token, ParseError> {
        let mut name = String::new();
        let mut chars = self.text.get(start + 1..).unwrap_or("").char_indices();
        while let Some((i, c)) = chars.next() {
            match c {
                '"' => {
                    self.pos = start + 1 + i + 1;
                    return Ok(Token {
                        tok: Tok::Ap(name),
                        start,
                        end: self.pos,
                    });
                }
                '\\' => match chars.next() {
                    Some((_, e @ ('"' | '\\'))) => name.push(e),
                    Some((_, e)) => {
                        let msg =
                            format!("unknown escape '\\{e}' in quoted name (use \\\" or \\\\)");
                        return Err(self.err(msg, start + 1 + i));
                    }
                    None => break,
                },
                c => name.push(c),
            }
        }
        Err(self.err("unterminated quoted name".into(), start))
    }

    /// An identifier, keyword, constant or compact form such as `GFa`.
    fn word(&mut self, start: usize) -> Result<Token, ParseError> {
        let mut end = start;
        while self.byte(end).is_some_and(is_word_byte) {
            end += 1;
        }
        self.pos = end;
        let w = self.text.get(start..end).unwrap_or("");
        let ops = w.bytes().map_while(unary_letter).count();
        if ops == 0 {
            return self.simple_word(w, start);
        }
        for (i, op) in w.bytes().map_while(unary_letter).enumerate() {
            let at = start + i;
            self.pending.push_back(Token {
                tok: Tok::Unary(op),
                start: at,
                end: at + 1,
            });
        }
        if let Some(rest) = w.get(ops..).filter(|r| !r.is_empty()) {
            let t = self.simple_word(rest, start + ops)?;
            self.pending.push_back(t);
        }
        self.pending
            .pop_front()
            .ok_or_else(|| self.err("internal lexer error".into(), start))
    }

    /// A word that does not start with F, G or X.
    fn simple_word(&self, w: &str, start: usize) -> Result<Token, ParseError> {
        let end = start + w.len();
        if let Some(tok) = keyword(w) {
            return Ok(Token { tok, start, end });
        }
        if w.starts_with(|c: char| c.is_ascii_digit()) {
            let msg =
                format!("invalid name '{w}': only 0 and 1 may start with a digit (quote names)");
            return Err(self.err(msg, start));
        }
        Ok(Token {
            tok: Tok::Ap(w.to_string()),
            start,
            end,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn toks(text: &str) -> Vec<(Tok, usize, usize)> {
        let mut lx = Lexer::new(text);
        let mut out = Vec::new();
        loop {
            let t = lx.next_token().expect("lexes");
            if t.tok == Tok::End {
                return out;
            }
            out.push((t.tok, t.start, t.end));
        }
    }

    fn ap(s: &str) -> Tok {
        Tok::Ap(s.to_string())
    }

    #[test]
    fn operators_and_spans() {
        use Binary::*;
        let t = toks("a&&b /\\ c||d\\/e -> => <-> <=> ^ xor U W R V M");
        let kinds: Vec<Tok> = t.iter().map(|x| x.0.clone()).collect();
        let b = Tok::Binary;
        assert_eq!(
            kinds,
            vec![
                ap("a"),
                b(And),
                ap("b"),
                b(And),
                ap("c"),
                b(Or),
                ap("d"),
                b(Or),
                ap("e"),
                b(Implies),
                b(Implies),
                b(Iff),
                b(Iff),
                b(Xor),
                b(Xor),
                b(Until),
                b(WeakUntil),
                b(Release),
                b(Release),
                b(StrongRelease),
            ]
        );
        assert_eq!((t[1].1, t[1].2), (1, 3));
        assert_eq!((t[3].1, t[3].2), (5, 7));
    }

    #[test]
    fn unary_and_constants() {
        let t: Vec<Tok> = toks("! ~ X F G <> [] ( ) true false 1 0 tt ff")
            .into_iter()
            .map(|x| x.0)
            .collect();
        use Unary::*;
        assert_eq!(
            t,
            vec![
                Tok::Unary(Not),
                Tok::Unary(Not),
                Tok::Unary(Next),
                Tok::Unary(Finally),
                Tok::Unary(Globally),
                Tok::Unary(Finally),
                Tok::Unary(Globally),
                Tok::Open,
                Tok::Close,
                Tok::Const(true),
                Tok::Const(false),
                Tok::Const(true),
                Tok::Const(false),
                Tok::Const(true),
                Tok::Const(false),
            ]
        );
    }

    #[test]
    fn compact_words_split_with_spans() {
        use Unary::*;
        assert_eq!(
            toks("GFa_1"),
            vec![
                (Tok::Unary(Globally), 0, 1),
                (Tok::Unary(Finally), 1, 2),
                (ap("a_1"), 2, 5),
            ]
        );
        assert_eq!(toks("XXb").len(), 3);
        assert_eq!(toks("Ftrue")[1].0, Tok::Const(true));
        assert_eq!(toks("X1")[1].0, Tok::Const(true));
        assert_eq!(toks("FU")[1].0, Tok::Binary(Binary::Until));
        assert_eq!(toks("Foo")[1].0, ap("oo"));
        assert_eq!(toks("GF").len(), 2);
        assert_eq!(toks("Ua")[0].0, ap("Ua"));
        assert_eq!(toks("_F")[0].0, ap("_F"));
    }

    #[test]
    fn quoted_names() {
        assert_eq!(toks(r#""door open""#), vec![(ap("door open"), 0, 11)]);
        assert_eq!(toks(r#""a\"b\\c""#)[0].0, ap("a\"b\\c"));
        assert_eq!(toks(r#""""#)[0].0, ap(""));
        assert_eq!(toks("\"é\" x"), vec![(ap("é"), 0, 4), (ap("x"), 5, 6)]);
    }

    #[test]
    fn errors_point_at_the_problem() {
        let err = |s: &str| {
            let mut lx = Lexer::new(s);
            loop {
                match lx.next_token() {
                    Err(e) => return (e.message, e.offset),
                    Ok(t) if t.tok == Tok::End => panic!("no error in {s:?}"),
                    Ok(_) => {}
                }
            }
        };
        assert_eq!(err("a % b"), ("unexpected character '%'".into(), 2));
        assert_eq!(err("a - b").1, 2);
        assert_eq!(err("a <- b"), ("unknown operator '<-'".into(), 2));
        assert_eq!(err("a [ b").1, 2);
        assert_eq!(err("x \"abc").1, 2);
        assert_eq!(err(r#""a\nb""#).1, 2);
        assert_eq!(err("é & 12").1, 0);
        assert_eq!(err("a & 12").1, 4);
        assert_eq!(err("F2").1, 1);
    }
}
