//! Reference LTL semantics on ultimately periodic words, independent of any translator.
//!
//! A lasso `u · v^ω` has positions `0..|u|+|v|`; the successor of the last position is `|u|`.
//! Every subformula gets one truth value per position, computed bottom-up. The temporal
//! operators are fixpoints of their one-step unfoldings on this finite successor graph:
//! `U`, `M`, `F` least (iteration from all-false), `W`, `R`, `G` greatest (from all-true).

use ldgba_core::{Arena, FId, Node};
use std::collections::HashMap;
use std::fmt;

/// An ultimately periodic word `prefix · cycle^ω`; letters are bitmasks over some AP list.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Lasso {
    /// The finite prefix `u`.
    pub prefix: Vec<u64>,
    /// The repeated loop `v` (never empty).
    pub cycle: Vec<u64>,
}

impl Lasso {
    /// A lasso from its parts; panics on an empty loop.
    pub fn new(prefix: Vec<u64>, cycle: Vec<u64>) -> Lasso {
        assert!(!cycle.is_empty(), "the loop of a lasso must not be empty");
        Lasso { prefix, cycle }
    }

    /// Number of distinct positions `|u| + |v|`.
    pub fn len(&self) -> usize {
        self.prefix.len() + self.cycle.len()
    }

    /// Always false: a lasso has at least one position.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The position after `p`: `p + 1`, or `|u|` after the last position.
    pub fn succ(&self, p: usize) -> usize {
        if p + 1 < self.len() {
            p + 1
        } else {
            self.prefix.len()
        }
    }

    /// The letter at position `p < len()`.
    pub fn letter(&self, p: usize) -> u64 {
        if p < self.prefix.len() {
            self.prefix[p]
        } else {
            self.cycle[p - self.prefix.len()]
        }
    }

    /// The same word with the loop unrolled once into the prefix: `(u v) · v^ω`.
    pub fn unroll_into_prefix(&self) -> Lasso {
        let mut prefix = self.prefix.clone();
        prefix.extend_from_slice(&self.cycle);
        Lasso::new(prefix, self.cycle.clone())
    }

    /// The same word with a doubled loop: `u · (v v)^ω`.
    pub fn double_cycle(&self) -> Lasso {
        let mut cycle = self.cycle.clone();
        cycle.extend_from_slice(&self.cycle);
        Lasso::new(self.prefix.clone(), cycle)
    }

    /// The same lasso with every letter mapped.
    pub fn map(&self, f: impl Fn(u64) -> u64) -> Lasso {
        Lasso::new(
            self.prefix.iter().map(|&l| f(l)).collect(),
            self.cycle.iter().map(|&l| f(l)).collect(),
        )
    }

    /// Readable form over AP names, e.g. `{a} {} ({a,b})^ω`.
    pub fn show(&self, aps: &[String]) -> String {
        let letter = |l: u64| {
            let names: Vec<&str> = (0..aps.len().min(64))
                .filter(|&i| l >> i & 1 == 1)
                .map(|i| aps[i].as_str())
                .collect();
            format!("{{{}}}", names.join(","))
        };
        let u: Vec<String> = self.prefix.iter().map(|&l| letter(l)).collect();
        let v: Vec<String> = self.cycle.iter().map(|&l| letter(l)).collect();
        format!("{} ({})^ω", u.join(" "), v.join(" "))
            .trim_start()
            .to_string()
    }
}

impl fmt::Display for Lasso {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "prefix {:?} loop {:?}", self.prefix, self.cycle)
    }
}

/// A formula prepared for evaluation on many lassos: its subformulas in bottom-up order.
pub struct Evaluator<'a> {
    arena: &'a Arena,
    /// Distinct subformulas, children before parents; the root is last.
    order: Vec<FId>,
    /// Slots (indices into `order`) of each subformula's children.
    kids: Vec<Vec<usize>>,
    /// Letter bit of each arena AP.
    ap_bits: Vec<u32>,
}

impl<'a> Evaluator<'a> {
    /// Prepare `f`; `ap_bits[i]` is the letter bit of the arena's AP `i` (must cover `f`'s APs).
    pub fn new(arena: &'a Arena, f: FId, ap_bits: &[u32]) -> Evaluator<'a> {
        let mut slot: HashMap<FId, usize> = HashMap::new();
        let mut order = Vec::new();
        let mut kids = Vec::new();
        // Iterative post-order so deep formulas do not exhaust the stack.
        let mut stack = vec![(f, false)];
        while let Some((g, children_done)) = stack.pop() {
            if slot.contains_key(&g) {
                continue;
            }
            let cs = arena.children(g);
            if children_done {
                kids.push(cs.iter().map(|c| slot[c]).collect());
                slot.insert(g, order.len());
                order.push(g);
            } else {
                stack.push((g, true));
                stack.extend(
                    cs.into_iter()
                        .filter(|c| !slot.contains_key(c))
                        .map(|c| (c, false)),
                );
            }
        }
        Evaluator {
            arena,
            order,
            kids,
            ap_bits: ap_bits.to_vec(),
        }
    }

    /// Truth values of every subformula (in `order`) at every lasso position.
    fn table(&self, w: &Lasso) -> Vec<Vec<bool>> {
        let mut vals: Vec<Vec<bool>> = Vec::with_capacity(self.order.len());
        for (s, &g) in self.order.iter().enumerate() {
            let v = eval_node(self.arena, g, &self.kids[s], &self.ap_bits, w, &vals);
            vals.push(v);
        }
        vals
    }

    /// Whether the word satisfies the formula (its value at position 0).
    pub fn holds(&self, w: &Lasso) -> bool {
        self.table(w).last().expect("root evaluated")[0]
    }
}

/// Truth values of `f` and all its subformulas at every lasso position, keyed by subformula.
///
/// `ap_bits[i]` is the letter bit of the arena's AP `i`; it must cover every AP of `f`.
pub fn eval_all(arena: &Arena, f: FId, ap_bits: &[u32], w: &Lasso) -> HashMap<FId, Vec<bool>> {
    let ev = Evaluator::new(arena, f, ap_bits);
    ev.order.iter().copied().zip(ev.table(w)).collect()
}

/// Truth values of `f` at every lasso position.
pub fn eval_positions(arena: &Arena, f: FId, ap_bits: &[u32], w: &Lasso) -> Vec<bool> {
    Evaluator::new(arena, f, ap_bits)
        .table(w)
        .pop()
        .expect("root evaluated")
}

/// Whether the word `w` satisfies `f` (its value at position 0).
pub fn eval(arena: &Arena, f: FId, ap_bits: &[u32], w: &Lasso) -> bool {
    Evaluator::new(arena, f, ap_bits).holds(w)
}

/// `ap_bits` for letters whose bit `i` is the arena's AP `i`.
pub fn identity_bits(arena: &Arena) -> Vec<u32> {
    (0..arena.ap_names().len() as u32).collect()
}

/// Values of node `g` from those of its children (`kids` are slots into `vals`).
fn eval_node(
    arena: &Arena,
    g: FId,
    kids: &[usize],
    ap_bits: &[u32],
    w: &Lasso,
    vals: &[Vec<bool>],
) -> Vec<bool> {
    let n = w.len();
    let k = |i: usize| vals[kids[i]].as_slice();
    let zip = |op: fn(bool, bool) -> bool| -> Vec<bool> {
        (0..n).map(|p| op(k(0)[p], k(1)[p])).collect()
    };
    match arena.node(g) {
        Node::True => vec![true; n],
        Node::False => vec![false; n],
        Node::Ap(i) => {
            let bit = *ap_bits
                .get(*i as usize)
                .unwrap_or_else(|| panic!("no letter bit for AP index {i}"));
            (0..n).map(|p| w.letter(p) >> bit & 1 == 1).collect()
        }
        Node::Not(_) => k(0).iter().map(|&x| !x).collect(),
        Node::And(_) => (0..n).map(|p| (0..kids.len()).all(|i| k(i)[p])).collect(),
        Node::Or(_) => (0..n).map(|p| (0..kids.len()).any(|i| k(i)[p])).collect(),
        Node::Implies(..) => zip(|x, y| !x || y),
        Node::Iff(..) => zip(|x, y| x == y),
        Node::Xor(..) => zip(|x, y| x != y),
        Node::Next(_) => (0..n).map(|p| k(0)[w.succ(p)]).collect(),
        Node::Finally(_) => fixpoint(w, false, |p, next| k(0)[p] || next),
        Node::Globally(_) => fixpoint(w, true, |p, next| k(0)[p] && next),
        Node::Until(..) => fixpoint(w, false, |p, next| k(1)[p] || (k(0)[p] && next)),
        Node::WeakUntil(..) => fixpoint(w, true, |p, next| k(1)[p] || (k(0)[p] && next)),
        Node::Release(..) => fixpoint(w, true, |p, next| k(1)[p] && (k(0)[p] || next)),
        Node::StrongRelease(..) => fixpoint(w, false, |p, next| k(1)[p] && (k(0)[p] || next)),
    }
}

/// The fixpoint of `v[p] = step(p, v[succ p])` reached from the constant `start`
/// (false: least fixpoint, true: greatest). `step` is monotone in its second argument, so
/// the values change in one direction only and at most `len` sweeps change anything.
fn fixpoint(w: &Lasso, start: bool, step: impl Fn(usize, bool) -> bool) -> Vec<bool> {
    let n = w.len();
    let mut v = vec![start; n];
    for _sweep in 0..=n + 1 {
        let mut changed = false;
        for p in (0..n).rev() {
            let new = step(p, v[w.succ(p)]);
            if new != v[p] {
                assert_eq!(v[p], start, "fixpoint iteration must be monotone");
                v[p] = new;
                changed = true;
            }
        }
        if !changed {
            return v;
        }
    }
    panic!(
        "fixpoint iteration did not stabilise within {} sweeps",
        n + 2
    );
}
