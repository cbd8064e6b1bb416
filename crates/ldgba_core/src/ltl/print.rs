//! LTL printer: the inverse of the parser, with as few parentheses as the precedences allow.
//!
//! Style: `!a`, `G F a`, `G(a -> F b)`, `a & b & c`, `a U b U c` (right-nested), `xor` for
//! exclusive or. APs are quoted whenever the lexer would read them as something else.

use super::formula::{Arena, FId, Node};
use super::lexer::{keyword, Binary, UNARY_PREC};
use std::collections::HashMap;

/// Output still to be produced; kept on an explicit stack so tall formulas cannot
/// overflow the call stack.
enum Piece {
    Text(&'static str),
    Op(Binary),
    Formula(FId),
}

/// Texts of the operands of `&` and `|` already printed (they are sorted by their text).
type Printed = HashMap<FId, String>;

/// Print a formula so that parsing the text gives the same formula back.
pub fn to_string(arena: &Arena, f: FId) -> String {
    print_cached(arena, f, &mut Printed::new())
}

/// [`to_string`] remembering every junction operand's text: without that, sorting the
/// operands of nested junctions by their text prints each level again, exponentially often.
fn print_cached(arena: &Arena, f: FId, printed: &mut Printed) -> String {
    if let Some(s) = printed.get(&f) {
        return s.clone();
    }
    let mut out = String::new();
    let mut todo = vec![Piece::Formula(f)];
    while let Some(piece) = todo.pop() {
        match piece {
            Piece::Text(s) => out.push_str(s),
            Piece::Op(op) => {
                out.push(' ');
                out.push_str(op.symbol());
                out.push(' ');
            }
            Piece::Formula(g) => match printed.get(&g) {
                Some(s) => out.push_str(s),
                None => {
                    let seq = expand(arena, g, &mut out, printed);
                    todo.extend(seq.into_iter().rev());
                }
            },
        }
    }
    out
}

/// Writes what can be written now and returns the rest, in reading order.
fn expand(arena: &Arena, f: FId, out: &mut String, printed: &mut Printed) -> Vec<Piece> {
    let mut seq = Vec::new();
    match arena.node(f) {
        Node::True => out.push_str("true"),
        Node::False => out.push_str("false"),
        Node::Ap(i) => match arena.ap_names().get(*i as usize) {
            Some(name) => write_ap(out, name),
            // Only an id from another arena gets here; printing beats panicking in a message.
            None => write_ap(out, &format!("#{i}")),
        },
        // `!` is a symbol, so `!a` is unambiguous; letters need a space (`G a`, not `Ga`).
        Node::Not(g) => unary(arena, &mut seq, "!", "!", *g),
        Node::Next(g) => unary(arena, &mut seq, "X", "X ", *g),
        Node::Finally(g) => unary(arena, &mut seq, "F", "F ", *g),
        Node::Globally(g) => unary(arena, &mut seq, "G", "G ", *g),
        Node::And(cs) | Node::Or(cs) => {
            let op = if matches!(arena.node(f), Node::And(_)) {
                Binary::And
            } else {
                Binary::Or
            };
            // Children are stored in arena order; printing them in text order makes the
            // output independent of the arena, so equal formulas print alike everywhere.
            let mut cs = cs.to_vec();
            for &c in &cs {
                if !printed.contains_key(&c) {
                    let text = print_cached(arena, c, printed);
                    printed.insert(c, text);
                }
            }
            cs.sort_by(|a, b| printed.get(a).cmp(&printed.get(b)));
            for (k, &c) in cs.iter().enumerate() {
                if k > 0 {
                    seq.push(Piece::Op(op));
                }
                operand(&mut seq, c, prec(arena, c) <= op.prec());
            }
        }
        n => {
            if let Some((op, l, r)) = binary(n) {
                let (pl, pr, p) = (prec(arena, l), prec(arena, r), op.prec());
                operand(&mut seq, l, pl < p || (pl == p && op.right_assoc()));
                seq.push(Piece::Op(op));
                operand(&mut seq, r, pr < p || (pr == p && !op.right_assoc()));
            }
        }
    }
    seq
}

/// `tight` precedes a parenthesised operand, `spaced` an atomic or unary one.
fn unary(arena: &Arena, seq: &mut Vec<Piece>, tight: &'static str, spaced: &'static str, g: FId) {
    if prec(arena, g) < UNARY_PREC {
        seq.push(Piece::Text(tight));
        parenthesised(seq, g);
    } else {
        seq.push(Piece::Text(spaced));
        seq.push(Piece::Formula(g));
    }
}

fn parenthesised(seq: &mut Vec<Piece>, g: FId) {
    seq.push(Piece::Text("("));
    seq.push(Piece::Formula(g));
    seq.push(Piece::Text(")"));
}

fn operand(seq: &mut Vec<Piece>, g: FId, parens: bool) {
    if parens {
        parenthesised(seq, g);
    } else {
        seq.push(Piece::Formula(g));
    }
}

/// The two-child operators, with the parser's view of their precedence.
fn binary(n: &Node) -> Option<(Binary, FId, FId)> {
    let (op, l, r) = match *n {
        Node::Implies(l, r) => (Binary::Implies, l, r),
        Node::Iff(l, r) => (Binary::Iff, l, r),
        Node::Xor(l, r) => (Binary::Xor, l, r),
        Node::Until(l, r) => (Binary::Until, l, r),
        Node::WeakUntil(l, r) => (Binary::WeakUntil, l, r),
        Node::Release(l, r) => (Binary::Release, l, r),
        Node::StrongRelease(l, r) => (Binary::StrongRelease, l, r),
        _ => return None,
    };
    Some((op, l, r))
}

fn prec(arena: &Arena, f: FId) -> u8 {
    match arena.node(f) {
        Node::And(_) => Binary::And.prec(),
        Node::Or(_) => Binary::Or.prec(),
        n => binary(n).map_or(UNARY_PREC, |(op, ..)| op.prec()),
    }
}

/// Names the lexer reads back as one AP: identifiers that are not keywords and do not
/// start with F, G or X (those split into operators, as in `GFa`).
fn is_plain(name: &str) -> bool {
    let mut bytes = name.bytes();
    let head_ok = bytes.next().is_some_and(|b| {
        (b.is_ascii_alphabetic() || b == b'_') && !matches!(b, b'F' | b'G' | b'X')
    });
    head_ok && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_') && keyword(name).is_none()
}

fn write_ap(out: &mut String, name: &str) {
    if is_plain(name) {
        out.push_str(name);
        return;
    }
    out.push('"');
    for c in name.chars() {
        if c == '"' || c == '\\' {
            out.push('\\');
        }
        out.push(c);
    }
    out.push('"');
}

#[cfg(test)]
mod tests {
    use super::super::parser::parse;
    use super::*;
    use proptest::prelude::*;

    fn show(text: &str) -> String {
        let mut a = Arena::new();
        let f = parse(&mut a, text).unwrap_or_else(|e| panic!("{e}"));
        to_string(&a, f)
    }

    #[test]
    fn nested_junctions_print_in_polynomial_time() {
        // Found by fuzzing: sorting operands by their text printed every nesting level
        // again (2^depth); 300 alternating levels would never finish that way.
        let mut text = String::from("z");
        for i in 0..300 {
            let op = if i % 2 == 0 { "&" } else { "|" };
            text = format!("(a{i} {op} X({text}) {op} b{i})");
        }
        let mut a = Arena::new();
        let f = parse(&mut a, &text).unwrap_or_else(|e| panic!("{e}"));
        let printed = to_string(&a, f);
        assert_eq!(parse(&mut a, &printed).ok(), Some(f));
    }

    #[test]
    fn minimal_parentheses() {
        let cases = [
            ("GFa", "G F a"),
            ("!a", "!a"),
            ("G(a -> F b)", "G(a -> F b)"),
            ("a && b && c", "a & b & c"),
            ("(a | b) & c", "(a | b) & c"),
            ("a | b & c", "a | b & c"),
            ("a U b U c", "a U b U c"),
            ("(a U b) U c", "(a U b) U c"),
            ("a -> b -> c", "a -> b -> c"),
            ("(a -> b) -> c", "(a -> b) -> c"),
            ("a <-> b ^ c", "a <-> b xor c"),
            ("a <-> (b ^ c)", "a <-> (b xor c)"),
            ("(F a) U b", "F a U b"),
            ("X ~a", "X !a"),
            ("!(G a)", "!G a"),
            ("!(a & b)", "!(a & b)"),
            ("a V b", "a R b"),
            ("a M (b W c)", "a M b W c"),
            ("(a & b) U (c | d)", "(a & b) U (c | d)"),
            ("a & b U c", "a & b U c"),
            ("<>[]1", "true"),
            ("F G 0", "false"),
        ];
        for (input, want) in cases {
            assert_eq!(show(input), want, "{input}");
        }
    }

    #[test]
    fn names_are_quoted_when_needed() {
        let mut a = Arena::new();
        let names = [
            ("door", "door"),
            ("_x1", "_x1"),
            ("Ua", "Ua"),
            ("Fa", "\"Fa\""),
            ("X", "\"X\""),
            ("U", "\"U\""),
            ("V", "\"V\""),
            ("xor", "\"xor\""),
            ("true", "\"true\""),
            ("tt", "\"tt\""),
            ("1", "\"1\""),
            ("2x", "\"2x\""),
            ("a b", "\"a b\""),
            ("", "\"\""),
            ("q\"\\", "\"q\\\"\\\\\""),
            ("é", "\"é\""),
        ];
        for (name, want) in names {
            let f = a.ap(name);
            let s = to_string(&a, f);
            assert_eq!(s, want);
            assert_eq!(parse(&mut a, &s), Ok(f), "{s}");
        }
    }

    #[test]
    fn tall_formulas_print_without_recursion() {
        let mut a = Arena::new();
        let mut f = a.ap("a");
        for _ in 0..100_000 {
            f = a.next(f);
        }
        let s = to_string(&a, f);
        assert_eq!(s.len(), 2 * 100_000 + 1);
        assert!(parse(&mut a, &s).is_err_and(|e| e.message.contains("too deeply")));
    }

    /// A formula description, built through the folding constructors.
    #[derive(Clone, Debug)]
    enum Recipe {
        Const(bool),
        Ap(String),
        Unary(u8, Box<Recipe>),
        Binary(u8, Box<Recipe>, Box<Recipe>),
        Junction(bool, Vec<Recipe>),
    }

    fn build(a: &mut Arena, r: &Recipe) -> FId {
        match r {
            Recipe::Const(b) => a.constant(*b),
            Recipe::Ap(name) => a.ap(name),
            Recipe::Unary(k, g) => {
                let g = build(a, g);
                match k {
                    0 => a.not(g),
                    1 => a.next(g),
                    2 => a.finally(g),
                    _ => a.globally(g),
                }
            }
            Recipe::Binary(k, l, r) => {
                let (l, r) = (build(a, l), build(a, r));
                match k {
                    0 => a.implies(l, r),
                    1 => a.iff(l, r),
                    2 => a.xor(l, r),
                    3 => a.until(l, r),
                    4 => a.weak_until(l, r),
                    5 => a.release(l, r),
                    _ => a.strong_release(l, r),
                }
            }
            Recipe::Junction(is_and, items) => {
                let items = items.iter().map(|r| build(a, r)).collect();
                if *is_and {
                    a.and(items)
                } else {
                    a.or(items)
                }
            }
        }
    }

    fn ap_name() -> impl Strategy<Value = String> {
        let tricky = [
            "F", "G", "X", "U", "W", "R", "V", "M", "xor", "true", "false", "tt", "ff", "1", "0",
            "Fa", "GFa", "Xb", "a b", "", "\"", "\\", "é", "p_1", "_x", "2x", "a\"b\\c",
        ];
        prop_oneof![
            4 => "[a-e]",
            2 => prop::sample::select(tricky.to_vec()).prop_map(String::from),
            1 => "[FGXUWRVMa-z_0-9]{1,4}",
            1 => prop::collection::vec(any::<char>(), 0..5).prop_map(|v| v.into_iter().collect()),
        ]
    }

    fn recipe() -> impl Strategy<Value = Recipe> {
        let leaf = prop_oneof![
            1 => any::<bool>().prop_map(Recipe::Const),
            6 => ap_name().prop_map(Recipe::Ap),
        ];
        leaf.prop_recursive(7, 80, 4, |inner| {
            prop_oneof![
                (0..4u8, inner.clone()).prop_map(|(k, g)| Recipe::Unary(k, Box::new(g))),
                (0..7u8, inner.clone(), inner.clone()).prop_map(|(k, l, r)| Recipe::Binary(
                    k,
                    Box::new(l),
                    Box::new(r)
                )),
                (any::<bool>(), prop::collection::vec(inner, 2..5))
                    .prop_map(|(b, items)| Recipe::Junction(b, items)),
            ]
        })
    }

    /// Fragments that reach deep parser states more often than uniform characters do.
    fn noisy_text() -> impl Strategy<Value = String> {
        let pieces = [
            "a", "b", "F", "G", "X", "GFa", "U", "W", "R", "V", "M", "xor", "true", "0", "1", "!",
            "~", "&", "&&", "|", "||", "/\\", "\\/", "->", "=>", "<->", "<=>", "^", "<>", "[]",
            "(", ")", " ", "\"", "\\", "%", "é", "-", "<", "=", "[", "/", "\n", "\"x y\"", "12",
        ];
        prop_oneof![
            prop::collection::vec(prop::sample::select(pieces.to_vec()), 0..30)
                .prop_map(|v| v.concat()),
            any::<String>(),
            prop::collection::vec(any::<u8>(), 0..64)
                .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn print_then_parse_is_identity(r in recipe()) {
            let mut a = Arena::new();
            let f = build(&mut a, &r);
            let text = to_string(&a, f);
            prop_assert_eq!(parse(&mut a, &text), Ok(f), "text: {}", text);
            // The text does not depend on the arena it is parsed into.
            let mut fresh = Arena::new();
            let g = parse(&mut fresh, &text).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(fresh.import(&a, f), g);
        }

        #[test]
        fn parse_never_panics(text in noisy_text()) {
            let mut a = Arena::new();
            match parse(&mut a, &text) {
                Ok(f) => {
                    let printed = to_string(&a, f);
                    prop_assert_eq!(parse(&mut a, &printed), Ok(f), "printed: {}", printed);
                }
                Err(e) => {
                    prop_assert!(e.offset <= text.len() && text.is_char_boundary(e.offset));
                    prop_assert!(e.input.chars().count() <= 80);
                    prop_assert_eq!(e.excerpt().lines().count(), 2);
                    prop_assert!(!e.to_string().is_empty());
                }
            }
        }
    }
}
