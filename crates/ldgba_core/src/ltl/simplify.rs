//! Language-preserving simplification of NNF formulas.
//!
//! The rules keep the translator's inputs small: constants fold in the arena constructors;
//! here X is pulled out of F and G, prefix-independent ("suspendable") parts are lifted out
//! of temporal operators, and like operators merge where the language allows
//! (`Xa & Xb = X(a & b)`, `Ga & Gb = G(a & b)`, `Fa | Fb = F(a | b)`, `FGa & FGb = FG(a & b)`,
//! `GFa | GFb = GF(a | b)`).

use super::formula::{Arena, FId, Node};
use super::nnf::nnf;
use std::collections::HashMap;

/// A simplified negation normal form of `f` with the same language.
pub fn simplify(arena: &mut Arena, f: FId) -> FId {
    let g = nnf(arena, f);
    let mut memo = HashMap::new();
    Simplifier {
        a: arena,
        memo: &mut memo,
    }
    .go(g)
}

struct Simplifier<'a> {
    a: &'a mut Arena,
    memo: &'a mut HashMap<FId, FId>,
}

/// Whether `f` is prefix-independent in the syntactic sense: `X s`, `F s`, `G s` all equal `s`.
pub fn is_suspendable(a: &Arena, f: FId) -> bool {
    match a.node(f) {
        Node::Globally(g) => matches!(a.node(*g), Node::Finally(_)) || is_suspendable(a, *g),
        Node::Finally(g) => matches!(a.node(*g), Node::Globally(_)) || is_suspendable(a, *g),
        Node::Next(g) => is_suspendable(a, *g),
        Node::And(cs) | Node::Or(cs) => cs.iter().all(|&c| is_suspendable(a, c)),
        _ => false,
    }
}

impl Simplifier<'_> {
    fn go(&mut self, f: FId) -> FId {
        if let Some(&r) = self.memo.get(&f) {
            return r;
        }
        let n = self.a.node(f).clone();
        let ch: Vec<FId> = self.a.children(f).into_iter().map(|c| self.go(c)).collect();
        let r = self.step(&n, ch);
        let r = if r != f && !self.memo.contains_key(&r) && self.a.children(r) != self.a.children(f)
        {
            // The rewritten node may enable further rules; its children are already simplified.
            let n2 = self.a.node(r).clone();
            let ch2 = self.a.children(r);
            let r2 = self.step(&n2, ch2);
            if r2 == r {
                r
            } else {
                self.go(r2)
            }
        } else {
            r
        };
        self.memo.insert(f, r);
        self.memo.insert(r, r);
        r
    }

    fn susp(&self, f: FId) -> bool {
        is_suspendable(self.a, f)
    }

    fn step(&mut self, n: &Node, ch: Vec<FId>) -> FId {
        match n {
            Node::Next(_) => {
                if self.susp(ch[0]) {
                    ch[0]
                } else {
                    self.a.next(ch[0])
                }
            }
            Node::Finally(_) => self.finally(ch[0]),
            Node::Globally(_) => self.globally(ch[0]),
            Node::Until(..) | Node::Release(..) if self.susp(ch[1]) => ch[1],
            Node::And(_) => self.junction(ch, true),
            Node::Or(_) => self.junction(ch, false),
            _ => self.a.rebuild(n, &ch),
        }
    }

    fn finally(&mut self, g: FId) -> FId {
        if self.susp(g) {
            return g;
        }
        match self.a.node(g).clone() {
            Node::Next(h) => {
                let fh = self.finally(h);
                self.a.next(fh)
            }
            Node::And(cs) => {
                // F(y & s) = F(y) & s for prefix-independent s.
                let (s, y): (Vec<FId>, Vec<FId>) = cs.iter().partition(|&&c| self.susp(c));
                if s.is_empty() {
                    return self.a.finally(g);
                }
                let rest = self.a.and(y);
                let frest = self.finally(rest);
                let mut all = s;
                all.push(frest);
                self.a.and(all)
            }
            _ => self.a.finally(g),
        }
    }

    fn globally(&mut self, g: FId) -> FId {
        if self.susp(g) {
            return g;
        }
        match self.a.node(g).clone() {
            Node::Next(h) => {
                let gh = self.globally(h);
                self.a.next(gh)
            }
            Node::Or(cs) => {
                // G(y | s) = G(y) | s for prefix-independent s.
                let (s, y): (Vec<FId>, Vec<FId>) = cs.iter().partition(|&&c| self.susp(c));
                if s.is_empty() {
                    return self.a.globally(g);
                }
                let rest = self.a.or(y);
                let grest = self.globally(rest);
                let mut all = s;
                all.push(grest);
                self.a.or(all)
            }
            _ => self.a.globally(g),
        }
    }

    /// Merge like operators among the children of a conjunction or disjunction.
    fn junction(&mut self, ch: Vec<FId>, is_and: bool) -> FId {
        let flat = if is_and {
            self.a.and(ch)
        } else {
            self.a.or(ch)
        };
        let cs: Vec<FId> = match self.a.node(flat) {
            Node::And(cs) if is_and => cs.to_vec(),
            Node::Or(cs) if !is_and => cs.to_vec(),
            _ => return flat,
        };
        let mut nexts = Vec::new();
        let mut same = Vec::new(); // G under &, F under |
        let mut nested = Vec::new(); // FG under &, GF under |
        let mut others = Vec::new();
        for c in cs {
            match *self.a.node(c) {
                Node::Next(x) => nexts.push(x),
                Node::Finally(x) if !is_and => {
                    if let Node::Globally(y) = *self.a.node(x) {
                        let _ = y;
                        others.push(c);
                    } else {
                        same.push(x)
                    }
                }
                Node::Globally(x) if is_and => {
                    if let Node::Finally(_) = *self.a.node(x) {
                        others.push(c);
                    } else {
                        same.push(x)
                    }
                }
                Node::Finally(x) if is_and => match *self.a.node(x) {
                    Node::Globally(y) => nested.push(y),
                    _ => others.push(c),
                },
                Node::Globally(x) if !is_and => match *self.a.node(x) {
                    Node::Finally(y) => nested.push(y),
                    _ => others.push(c),
                },
                _ => others.push(c),
            }
        }
        if nexts.len() < 2 && same.len() < 2 && nested.len() < 2 {
            return flat;
        }
        let mut out = others;
        let join = |s: &mut Self, v: Vec<FId>| {
            let j = if is_and { s.a.and(v) } else { s.a.or(v) };
            s.go(j)
        };
        if !nexts.is_empty() {
            let j = join(self, nexts);
            let x = self.a.next(j);
            out.push(self.go(x));
        }
        if !same.is_empty() {
            let j = join(self, same);
            let x = if is_and {
                self.globally(j)
            } else {
                self.finally(j)
            };
            out.push(x);
        }
        if !nested.is_empty() {
            let j = join(self, nested);
            let x = if is_and {
                let g = self.a.globally(j);
                self.finally(g)
            } else {
                let f = self.a.finally(j);
                self.globally(f)
            };
            out.push(x);
        }
        if is_and {
            self.a.and(out)
        } else {
            self.a.or(out)
        }
    }
}
