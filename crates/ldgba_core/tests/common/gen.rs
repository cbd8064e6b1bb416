//! Random formulas, lassos and automata, plus a tiny prefix notation for hand-written cases.

use super::eval::Lasso;
use ldgba_core::{Arena, Automaton, Cube, Edge, FId, Guard, Node, State};
use rand::Rng;

/// AP names used by the random generators, in bit order.
pub const AP_NAMES: [&str; 4] = ["a", "b", "c", "d"];

/// An arena with the first `n` of `a, b, c, d` registered (AP index = letter bit), and their ids.
pub fn arena_with_aps(n: usize) -> (Arena, Vec<FId>) {
    let mut arena = Arena::new();
    let aps = AP_NAMES[..n].iter().map(|s| arena.ap(s)).collect();
    (arena, aps)
}

/// A random formula with at most `size` nodes over `aps`, using every LTL operator.
///
/// The arena constructors fold constants and trivial cases, so the result can be smaller.
pub fn random_formula<R: Rng>(arena: &mut Arena, rng: &mut R, size: usize, aps: &[FId]) -> FId {
    assert!(!aps.is_empty(), "random formulas need at least one AP");
    if size <= 1 {
        return match rng.random_range(0..20) {
            0 => arena.tt(),
            1 => arena.ff(),
            _ => aps[rng.random_range(0..aps.len())],
        };
    }
    if size == 2 || rng.random_bool(0.3) {
        let a = random_formula(arena, rng, size - 1, aps);
        return match rng.random_range(0..4) {
            0 => arena.not(a),
            1 => arena.next(a),
            2 => arena.finally(a),
            _ => arena.globally(a),
        };
    }
    let op = rng.random_range(0..9);
    if op < 2 && size >= 4 && rng.random_bool(0.3) {
        // A ternary junction: split size - 1 into three non-empty parts.
        let s1 = rng.random_range(1..=size - 3);
        let s2 = rng.random_range(1..=size - 2 - s1);
        let s3 = size - 1 - s1 - s2;
        let cs = vec![
            random_formula(arena, rng, s1, aps),
            random_formula(arena, rng, s2, aps),
            random_formula(arena, rng, s3, aps),
        ];
        return if op == 0 { arena.and(cs) } else { arena.or(cs) };
    }
    let left = rng.random_range(1..size - 1);
    let a = random_formula(arena, rng, left, aps);
    let b = random_formula(arena, rng, size - 1 - left, aps);
    match op {
        0 => arena.and2(a, b),
        1 => arena.or2(a, b),
        2 => arena.implies(a, b),
        3 => arena.iff(a, b),
        4 => arena.xor(a, b),
        5 => arena.until(a, b),
        6 => arena.weak_until(a, b),
        7 => arena.release(a, b),
        _ => arena.strong_release(a, b),
    }
}

/// A random lasso: prefix length 0–4, loop length 1–4, letters with bits only in `mask`.
pub fn random_lasso<R: Rng>(rng: &mut R, mask: u64) -> Lasso {
    let u = rng.random_range(0..=4);
    let v = rng.random_range(1..=4);
    let mut letter = || rng.random::<u64>() & mask;
    let prefix = (0..u).map(|_| letter()).collect();
    let cycle = (0..v).map(|_| letter()).collect();
    Lasso::new(prefix, cycle)
}

/// All lassos with `|u| ≤ 1`, `|v| ≤ 2` over `letters`, skipping obvious duplicates of the
/// same word (`v = x x`, and `u = x` when `v` ends with `x`).
pub fn small_lassos(letters: &[u64]) -> Vec<Lasso> {
    let mut cycles: Vec<Vec<u64>> = letters.iter().map(|&x| vec![x]).collect();
    for &x in letters {
        for &y in letters {
            if x != y {
                cycles.push(vec![x, y]);
            }
        }
    }
    let mut out: Vec<Lasso> = cycles
        .iter()
        .map(|v| Lasso::new(vec![], v.clone()))
        .collect();
    for &x in letters {
        for v in &cycles {
            if *v.last().expect("non-empty loop") != x {
                out.push(Lasso::new(vec![x], v.clone()));
            }
        }
    }
    out
}

/// Every letter over the given bits (2^bits.len() of them).
pub fn letters_over(bits: &[u32]) -> Vec<u64> {
    (0..1u64 << bits.len())
        .map(|m| {
            bits.iter()
                .enumerate()
                .filter(|(i, _)| m >> i & 1 == 1)
                .fold(0, |l, (_, &b)| l | 1 << b)
        })
        .collect()
}

/// Parse a formula in prefix notation, e.g. `U a G b`, `-> a X b`, `& a b`.
///
/// Tokens are separated by spaces: `true false ! & | -> <-> ^ X F G U W R M` and AP names.
/// Meant for hand-written test cases only; panics on malformed input.
pub fn prefix_formula(arena: &mut Arena, text: &str) -> FId {
    fn go<'t>(arena: &mut Arena, toks: &mut impl Iterator<Item = &'t str>) -> FId {
        let t = toks.next().expect("prefix formula ended early");
        match t {
            "true" => arena.tt(),
            "false" => arena.ff(),
            "!" | "X" | "F" | "G" => {
                let a = go(arena, toks);
                match t {
                    "!" => arena.not(a),
                    "X" => arena.next(a),
                    "F" => arena.finally(a),
                    _ => arena.globally(a),
                }
            }
            "&" | "|" | "->" | "<->" | "^" | "U" | "W" | "R" | "M" => {
                let a = go(arena, toks);
                let b = go(arena, toks);
                match t {
                    "&" => arena.and2(a, b),
                    "|" => arena.or2(a, b),
                    "->" => arena.implies(a, b),
                    "<->" => arena.iff(a, b),
                    "^" => arena.xor(a, b),
                    "U" => arena.until(a, b),
                    "W" => arena.weak_until(a, b),
                    "R" => arena.release(a, b),
                    _ => arena.strong_release(a, b),
                }
            }
            name => arena.ap(name),
        }
    }
    let mut toks = text.split_whitespace();
    let f = go(arena, &mut toks);
    assert!(
        toks.next().is_none(),
        "trailing tokens in prefix formula {text:?}"
    );
    f
}

/// Parse a lasso such as `a . ab | b` (prefix letters, `|`, loop letters) over `a, b, c, d`;
/// each letter lists its true APs as single characters, `.` is the empty letter.
pub fn lasso(text: &str) -> Lasso {
    let (u, v) = text
        .split_once('|')
        .expect("lasso needs '|' between prefix and loop");
    let letters = |s: &str| -> Vec<u64> {
        s.split_whitespace()
            .map(|tok| {
                tok.chars().filter(|&c| c != '.').fold(0u64, |l, c| {
                    let i = AP_NAMES.iter().position(|n| n.starts_with(c));
                    l | 1 << i.unwrap_or_else(|| panic!("unknown AP {c:?} in lasso {text:?}"))
                })
            })
            .collect()
    };
    Lasso::new(letters(u), letters(v))
}

/// A fully parenthesised rendering that does not depend on the library's printer.
pub fn render(arena: &Arena, f: FId) -> String {
    let r = |g: &FId| render(arena, *g);
    let bin = |op: &str, a: &FId, b: &FId| format!("({} {op} {})", r(a), r(b));
    match arena.node(f) {
        Node::True => "true".into(),
        Node::False => "false".into(),
        Node::Ap(i) => format!("{:?}", arena.ap_names()[*i as usize]),
        Node::Not(a) => format!("!{}", r(a)),
        Node::And(cs) | Node::Or(cs) => {
            let op = if matches!(arena.node(f), Node::And(_)) {
                " & "
            } else {
                " | "
            };
            format!("({})", cs.iter().map(r).collect::<Vec<_>>().join(op))
        }
        Node::Implies(a, b) => bin("->", a, b),
        Node::Iff(a, b) => bin("<->", a, b),
        Node::Xor(a, b) => bin("xor", a, b),
        Node::Next(a) => format!("X{}", r(a)),
        Node::Finally(a) => format!("F{}", r(a)),
        Node::Globally(a) => format!("G{}", r(a)),
        Node::Until(a, b) => bin("U", a, b),
        Node::WeakUntil(a, b) => bin("W", a, b),
        Node::Release(a, b) => bin("R", a, b),
        Node::StrongRelease(a, b) => bin("M", a, b),
    }
}

/// A random guard: `true` sometimes, else one or two random cubes over `num_aps` APs.
fn random_guard<R: Rng>(rng: &mut R, num_aps: usize) -> Guard {
    let full = (1u64 << num_aps) - 1;
    if rng.random_bool(0.15) {
        return Guard::tt();
    }
    let cubes = (0..rng.random_range(1..=2))
        .map(|_| {
            let care = rng.random::<u64>() & full;
            Cube {
                care,
                value: rng.random::<u64>() & care,
            }
        })
        .collect();
    Guard { cubes }
}

/// A random automaton shaped like an LDGBA over `num_aps` (≤ 6) APs: a nondeterministic
/// unmarked initial part with ε-jumps into a deterministic, closed, marked accepting part.
pub fn random_ldgba<R: Rng>(rng: &mut R, num_aps: usize) -> Automaton {
    assert!(num_aps <= 6, "random_ldgba enumerates letters");
    let n_init = rng.random_range(0..=3usize);
    let n_acc = rng.random_range(1..=4usize);
    let num_sets = rng.random_range(0..=3u32);
    let aps = AP_NAMES.iter().chain(["e", "g"].iter()).take(num_aps);
    let mut aut = Automaton::new(aps.map(|s| s.to_string()).collect(), num_sets);
    for _ in 0..n_init {
        let edges = (0..rng.random_range(0..=3))
            .map(|_| Edge {
                target: rng.random_range(0..n_init) as u32,
                guard: random_guard(rng, num_aps),
                marks: 0,
            })
            .collect();
        let epsilon = (0..rng.random_range(0..=2))
            .map(|_| (n_init + rng.random_range(0..n_acc)) as u32)
            .collect();
        aut.states.push(State {
            name: None,
            edges,
            epsilon,
        });
    }
    for _ in 0..n_acc {
        // Deterministic: each letter picks at most one (target, marks); group equal choices.
        let mut edges: Vec<Edge> = Vec::new();
        for letter in 0..1u64 << num_aps {
            if rng.random_bool(0.1) {
                continue;
            }
            let target = (n_init + rng.random_range(0..n_acc)) as u32;
            let marks = rng.random::<u64>() & aut.all_sets();
            let cube = Cube {
                care: (1u64 << num_aps) - 1,
                value: letter,
            };
            match edges
                .iter_mut()
                .find(|e| e.target == target && e.marks == marks)
            {
                Some(e) => e.guard.cubes.push(cube),
                None => edges.push(Edge {
                    target,
                    guard: Guard { cubes: vec![cube] },
                    marks,
                }),
            }
        }
        aut.states.push(State {
            name: None,
            edges,
            epsilon: vec![],
        });
    }
    aut.initial.push(0);
    if n_init + n_acc > 1 && rng.random_bool(0.15) {
        aut.initial.push(rng.random_range(1..n_init + n_acc) as u32);
    }
    aut
}
