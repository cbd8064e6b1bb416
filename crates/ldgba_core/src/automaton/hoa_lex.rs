//! HOA v1 tokens with 1-based positions. The reader pulls tokens one at a time, so text after
//! `--END--` (the next automaton of a stream) is never tokenized.
//!
//! Handles user input, so nothing here may panic on it: the lints below are denied, tests
//! excepted.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)]

use super::hoa_read::HoaError;

/// One HOA token.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Tok {
    /// `name:` with no space before the colon.
    HeaderName(String),
    /// `[a-zA-Z_][0-9a-zA-Z_-]*` other than `t` and `f`.
    Ident(String),
    /// A non-negative integer below 2^31.
    Int(u32),
    /// A double-quoted string, escapes resolved.
    Str(String),
    /// `@name`, without the `@`.
    AName(String),
    /// `t` or `f`.
    Bool(bool),
    LBracket,
    RBracket,
    LBrace,
    RBrace,
    LParen,
    RParen,
    Not,
    And,
    Or,
    /// `--BODY--`.
    Body,
    /// `--END--`.
    End,
    /// End of the input.
    Eof,
}

impl Tok {
    /// How the token reads in an error message.
    pub(crate) fn describe(&self) -> String {
        match self {
            Tok::HeaderName(n) => format!("'{n}:'"),
            Tok::Ident(n) => format!("'{n}'"),
            Tok::Int(i) => format!("'{i}'"),
            Tok::Str(_) => "a string".into(),
            Tok::AName(n) => format!("'@{n}'"),
            Tok::Bool(b) => (if *b { "'t'" } else { "'f'" }).into(),
            Tok::LBracket => "'['".into(),
            Tok::RBracket => "']'".into(),
            Tok::LBrace => "'{'".into(),
            Tok::RBrace => "'}'".into(),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::Not => "'!'".into(),
            Tok::And => "'&'".into(),
            Tok::Or => "'|'".into(),
            Tok::Body => "'--BODY--'".into(),
            Tok::End => "'--END--'".into(),
            Tok::Eof => "end of input".into(),
        }
    }
}

/// A 1-based line and column (columns count characters, not bytes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Pos {
    pub line: usize,
    pub column: usize,
}

impl Pos {
    /// An error located here.
    pub(crate) fn error(self, message: impl Into<String>) -> HoaError {
        HoaError {
            message: message.into(),
            line: self.line,
            column: self.column,
        }
    }
}

/// A token and where it starts.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Token {
    pub tok: Tok,
    pub pos: Pos,
}

/// Pull lexer over the input text.
pub(crate) struct Lexer<'a> {
    text: &'a str,
    i: usize,
    pos: Pos,
    /// Set once `--END--` is returned: the rest belongs to another automaton.
    done: bool,
    /// Set when `--ABORT--` was read: the automaton so far is void and another may follow.
    aborted: bool,
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

fn is_ident_rest(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'-'
}

/// Identifiers, header names and alias names may also hold dots: HOA v1.1 writes the version
/// `v1.1`, tool-specific items such as `spot.highlight.states:`, and aliases such as `@a.b`.
fn is_name_rest(b: u8) -> bool {
    is_ident_rest(b) || b == b'.'
}

impl<'a> Lexer<'a> {
    pub(crate) fn new(text: &'a str) -> Lexer<'a> {
        Lexer::at(text, 0, Pos { line: 1, column: 1 })
    }

    /// A lexer starting at byte `offset` of `text`, which lies at `pos`.
    pub(crate) fn at(text: &'a str, offset: usize, pos: Pos) -> Lexer<'a> {
        Lexer {
            text,
            i: offset,
            pos,
            done: false,
            aborted: false,
        }
    }

    /// Byte offset and position of the next token (blanks and comments skipped).
    pub(crate) fn next_start(&mut self) -> Result<(usize, Pos), HoaError> {
        self.skip_blanks()?;
        Ok((self.i, self.pos))
    }

    /// Go on after an `--END--`: the next automaton of a stream.
    pub(crate) fn resume(&mut self) {
        self.done = false;
    }

    /// Whether the last error was `--ABORT--` (then cleared): the HOA format lets a producer
    /// void the automaton it was writing and go on with the next.
    pub(crate) fn take_aborted(&mut self) -> bool {
        std::mem::take(&mut self.aborted)
    }

    fn peek_byte(&self, ahead: usize) -> Option<u8> {
        self.text.as_bytes().get(self.i + ahead).copied()
    }

    fn bump(&mut self) -> Option<u8> {
        let b = self.peek_byte(0)?;
        self.i += 1;
        if b == b'\n' {
            self.pos.line += 1;
            self.pos.column = 1;
        } else if b & 0xC0 != 0x80 {
            // UTF-8 continuation bytes belong to the character already counted.
            self.pos.column += 1;
        }
        Some(b)
    }

    fn skip_blanks(&mut self) -> Result<(), HoaError> {
        loop {
            match self.peek_byte(0) {
                Some(b' ' | b'\t' | b'\n' | b'\r') => {
                    self.bump();
                }
                Some(b'/') if self.peek_byte(1) == Some(b'*') => self.skip_comment()?,
                _ => return Ok(()),
            }
        }
    }

    /// HOA comments nest: `/*a/*b*/c*/` is one comment.
    fn skip_comment(&mut self) -> Result<(), HoaError> {
        let start = self.pos;
        let mut depth = 0usize;
        loop {
            match (self.peek_byte(0), self.peek_byte(1)) {
                (Some(b'/'), Some(b'*')) => {
                    self.bump();
                    self.bump();
                    depth += 1;
                }
                (Some(b'*'), Some(b'/')) => {
                    self.bump();
                    self.bump();
                    depth -= 1;
                    if depth == 0 {
                        return Ok(());
                    }
                }
                (Some(_), _) => {
                    self.bump();
                }
                (None, _) => return Err(start.error("unterminated comment")),
            }
        }
    }

    fn take_while(&mut self, pred: fn(u8) -> bool) -> &'a str {
        let from = self.i;
        while self.peek_byte(0).is_some_and(pred) {
            self.bump();
        }
        self.text.get(from..self.i).unwrap_or("")
    }

    fn string(&mut self, start: Pos) -> Result<Tok, HoaError> {
        self.bump();
        let mut out: Vec<u8> = Vec::new();
        loop {
            match self.bump() {
                None => return Err(start.error("unterminated string")),
                Some(b'"') => break,
                Some(b'\\') => match self.bump() {
                    None => return Err(start.error("unterminated string")),
                    Some(b'n') => out.push(b'\n'),
                    Some(b't') => out.push(b'\t'),
                    Some(b'r') => out.push(b'\r'),
                    Some(c) => out.push(c),
                },
                Some(c) => out.push(c),
            }
        }
        // Only ASCII bytes are ever dropped, so the bytes stay valid UTF-8.
        Ok(Tok::Str(String::from_utf8_lossy(&out).into_owned()))
    }

    fn int(&mut self, start: Pos) -> Result<Tok, HoaError> {
        let digits = self.take_while(|b| b.is_ascii_digit());
        let mut v: u32 = 0;
        for d in digits.bytes() {
            v = v
                .checked_mul(10)
                .and_then(|v| v.checked_add(u32::from(d - b'0')))
                .filter(|&v| v <= i32::MAX as u32)
                .ok_or_else(|| start.error("integer too large (HOA integers are below 2^31)"))?;
        }
        Ok(Tok::Int(v))
    }

    fn marker(&mut self, start: Pos) -> Result<Tok, HoaError> {
        let bad = |lx: &Self| {
            let c = lx.text.get(lx.i..).and_then(|s| s.chars().next());
            match c {
                Some(c) => start.error(format!("unexpected character '{c}'")),
                None => start.error("unexpected end of input"),
            }
        };
        if self.peek_byte(1) != Some(b'-') {
            return Err(bad(self));
        }
        self.bump();
        self.bump();
        let word = self.take_while(|b| b.is_ascii_uppercase());
        if self.peek_byte(0) != Some(b'-') || self.peek_byte(1) != Some(b'-') {
            return Err(start.error(format!("malformed marker '--{word}'")));
        }
        self.bump();
        self.bump();
        match word {
            "BODY" => Ok(Tok::Body),
            "END" => Ok(Tok::End),
            "ABORT" => {
                self.aborted = true;
                Err(start.error("the automaton was aborted by its producer (--ABORT--)"))
            }
            _ => Err(start.error(format!("unknown marker '--{word}--'"))),
        }
    }

    /// The next token; `Eof` forever once input or the automaton has ended.
    pub(crate) fn next_token(&mut self) -> Result<Token, HoaError> {
        if self.done {
            return Ok(Token {
                tok: Tok::Eof,
                pos: self.pos,
            });
        }
        self.skip_blanks()?;
        let pos = self.pos;
        let Some(b) = self.peek_byte(0) else {
            return Ok(Token { tok: Tok::Eof, pos });
        };
        let single = match b {
            b'[' => Some(Tok::LBracket),
            b']' => Some(Tok::RBracket),
            b'{' => Some(Tok::LBrace),
            b'}' => Some(Tok::RBrace),
            b'(' => Some(Tok::LParen),
            b')' => Some(Tok::RParen),
            b'!' => Some(Tok::Not),
            b'&' => Some(Tok::And),
            b'|' => Some(Tok::Or),
            _ => None,
        };
        let tok = if let Some(t) = single {
            self.bump();
            t
        } else if b == b'"' {
            self.string(pos)?
        } else if b.is_ascii_digit() {
            self.int(pos)?
        } else if b == b'@' {
            self.bump();
            let name = self.take_while(is_name_rest);
            if name.is_empty() {
                return Err(pos.error("empty alias name after '@'"));
            }
            Tok::AName(name.to_string())
        } else if b == b'-' {
            self.marker(pos)?
        } else if is_ident_start(b) {
            let name = self.take_while(is_name_rest);
            if self.peek_byte(0) == Some(b':') {
                self.bump();
                Tok::HeaderName(name.to_string())
            } else if name == "t" || name == "f" {
                Tok::Bool(name == "t")
            } else {
                Tok::Ident(name.to_string())
            }
        } else {
            let c = self
                .text
                .get(self.i..)
                .and_then(|s| s.chars().next())
                .unwrap_or('?');
            return Err(pos.error(format!("unexpected character '{c}'")));
        };
        if tok == Tok::End {
            self.done = true;
        }
        Ok(Token { tok, pos })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn lex(text: &str) -> Result<Vec<(Tok, usize, usize)>, HoaError> {
        let mut lx = Lexer::new(text);
        let mut out = Vec::new();
        loop {
            let t = lx.next_token()?;
            if t.tok == Tok::Eof {
                return Ok(out);
            }
            out.push((t.tok, t.pos.line, t.pos.column));
        }
    }

    #[test]
    fn tokens_and_positions() {
        let toks =
            lex("HOA: v1\n  Acceptance: 2 Inf(0)&t /* c /* nested */ */ @a-b \"x\\\"y\"").unwrap();
        let kinds: Vec<Tok> = toks.iter().map(|t| t.0.clone()).collect();
        assert_eq!(
            kinds,
            vec![
                Tok::HeaderName("HOA".into()),
                Tok::Ident("v1".into()),
                Tok::HeaderName("Acceptance".into()),
                Tok::Int(2),
                Tok::Ident("Inf".into()),
                Tok::LParen,
                Tok::Int(0),
                Tok::RParen,
                Tok::And,
                Tok::Bool(true),
                Tok::AName("a-b".into()),
                Tok::Str("x\"y".into()),
            ]
        );
        assert_eq!((toks[2].1, toks[2].2), (2, 3));
        assert_eq!((toks[3].1, toks[3].2), (2, 15));
    }

    #[test]
    fn markers_and_identifiers_with_dashes() {
        let toks = lex("--BODY-- foo--ABORT-- --END-- ignored $").unwrap();
        let kinds: Vec<Tok> = toks.into_iter().map(|t| t.0).collect();
        assert_eq!(
            kinds,
            vec![Tok::Body, Tok::Ident("foo--ABORT--".into()), Tok::End]
        );
        assert!(lex("--ABORT--").is_err());
        assert!(lex("--FOO--").is_err());
        assert!(lex("-").is_err());
    }

    #[test]
    fn lexical_errors_have_positions() {
        let e = lex("a\n  /* open").unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        let e = lex("\"é\" $").unwrap_err();
        assert_eq!((e.line, e.column), (1, 5));
        let e = lex("2147483648").unwrap_err();
        assert!(e.message.contains("too large"));
        assert_eq!(lex("2147483647").unwrap()[0].0, Tok::Int(2147483647));
    }
}
