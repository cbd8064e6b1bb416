//! Negation normal form: negations only on APs; `->`, `<->`, `^` expanded.

use super::formula::{Arena, FId, Node};
use std::collections::HashMap;

/// The negation normal form of `f` (same language).
pub fn nnf(arena: &mut Arena, f: FId) -> FId {
    let mut memo = HashMap::new();
    go(arena, f, false, &mut memo)
}

fn go(a: &mut Arena, f: FId, neg: bool, memo: &mut HashMap<(FId, bool), FId>) -> FId {
    if let Some(&r) = memo.get(&(f, neg)) {
        return r;
    }
    let n = a.node(f).clone();
    let r = match n {
        Node::True | Node::False => a.constant((n == Node::True) != neg),
        Node::Ap(_) => {
            if neg {
                a.not(f)
            } else {
                f
            }
        }
        Node::Not(g) => go(a, g, !neg, memo),
        Node::And(cs) | Node::Or(cs) => {
            let is_and = matches!(a.node(f), Node::And(_)) != neg;
            let ch: Vec<FId> = cs.iter().map(|&c| go(a, c, neg, memo)).collect();
            if is_and {
                a.and(ch)
            } else {
                a.or(ch)
            }
        }
        Node::Implies(x, y) => {
            let nx = go(a, x, !neg, memo);
            let ny = go(a, y, neg, memo);
            if neg {
                a.and2(nx, ny)
            } else {
                a.or2(nx, ny)
            }
        }
        Node::Iff(x, y) | Node::Xor(x, y) => {
            let equal = matches!(n, Node::Iff(..)) != neg;
            let px = go(a, x, false, memo);
            let py = go(a, y, false, memo);
            let nx = go(a, x, true, memo);
            let ny = go(a, y, true, memo);
            let (l, r) = if equal {
                (a.and2(px, py), a.and2(nx, ny))
            } else {
                (a.and2(px, ny), a.and2(nx, py))
            };
            a.or2(l, r)
        }
        Node::Next(g) => {
            let h = go(a, g, neg, memo);
            a.next(h)
        }
        Node::Finally(g) | Node::Globally(g) => {
            let h = go(a, g, neg, memo);
            if matches!(n, Node::Finally(_)) != neg {
                a.finally(h)
            } else {
                a.globally(h)
            }
        }
        Node::Until(x, y)
        | Node::WeakUntil(x, y)
        | Node::Release(x, y)
        | Node::StrongRelease(x, y) => {
            let hx = go(a, x, neg, memo);
            let hy = go(a, y, neg, memo);
            match (n, neg) {
                (Node::Until(..), false) | (Node::Release(..), true) => a.until(hx, hy),
                (Node::Until(..), true) | (Node::Release(..), false) => a.release(hx, hy),
                (Node::WeakUntil(..), false) | (Node::StrongRelease(..), true) => {
                    a.weak_until(hx, hy)
                }
                _ => a.strong_release(hx, hy),
            }
        }
    };
    memo.insert((f, neg), r);
    r
}

/// Whether `f` is in negation normal form.
pub fn is_nnf(arena: &Arena, f: FId) -> bool {
    match arena.node(f) {
        Node::Not(g) => matches!(arena.node(*g), Node::Ap(_)),
        Node::Implies(..) | Node::Iff(..) | Node::Xor(..) => false,
        _ => arena.children(f).iter().all(|&c| is_nnf(arena, c)),
    }
}
