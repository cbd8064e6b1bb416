//! Hash-consed LTL formulas: every distinct formula is stored once in an [`Arena`].

use std::collections::HashMap;

/// Index of a formula inside its [`Arena`]; equal ids mean structurally equal formulas.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FId(pub u32);

/// One formula node; children are ids in the same arena.
///
/// `And`/`Or` are n-ary with sorted, de-duplicated, flattened children so that
/// commutativity, associativity and idempotence never produce distinct ids.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// The constant true.
    True,
    /// The constant false.
    False,
    /// Atomic proposition, index into the arena's AP names.
    Ap(u32),
    /// Negation.
    Not(FId),
    /// Conjunction of at least two children.
    And(Box<[FId]>),
    /// Disjunction of at least two children.
    Or(Box<[FId]>),
    /// Implication `l -> r`.
    Implies(FId, FId),
    /// Equivalence `l <-> r`.
    Iff(FId, FId),
    /// Exclusive or `l ^ r`.
    Xor(FId, FId),
    /// Next `X f`.
    Next(FId),
    /// Eventually `F f`.
    Finally(FId),
    /// Always `G f`.
    Globally(FId),
    /// Strong until `l U r`.
    Until(FId, FId),
    /// Weak until `l W r`.
    WeakUntil(FId, FId),
    /// Release `l R r` (weak).
    Release(FId, FId),
    /// Strong release `l M r`.
    StrongRelease(FId, FId),
}

/// Store of hash-consed formulas and AP names.
#[derive(Clone, Debug, Default)]
pub struct Arena {
    nodes: Vec<Node>,
    index: HashMap<Node, FId>,
    ap_names: Vec<String>,
    ap_index: HashMap<String, u32>,
}

impl Arena {
    /// An arena holding only the constants.
    pub fn new() -> Self {
        let mut a = Arena::default();
        a.intern(Node::False);
        a.intern(Node::True);
        a
    }

    /// The node behind an id.
    #[inline]
    pub fn node(&self, f: FId) -> &Node {
        &self.nodes[f.0 as usize]
    }

    /// Number of distinct formulas stored.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when only the constants are stored.
    pub fn is_empty(&self) -> bool {
        self.nodes.len() <= 2
    }

    /// Names of the atomic propositions, indexed by `Node::Ap`.
    pub fn ap_names(&self) -> &[String] {
        &self.ap_names
    }

    /// Index of an AP name, registering it when new.
    pub fn ap_id(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.ap_index.get(name) {
            return i;
        }
        let i = self.ap_names.len() as u32;
        self.ap_names.push(name.to_string());
        self.ap_index.insert(name.to_string(), i);
        i
    }

    /// Index of an AP name if it is known.
    pub fn find_ap(&self, name: &str) -> Option<u32> {
        self.ap_index.get(name).copied()
    }

    fn intern(&mut self, n: Node) -> FId {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = FId(self.nodes.len() as u32);
        self.nodes.push(n.clone());
        self.index.insert(n, id);
        id
    }

    /// The constant true.
    pub fn tt(&self) -> FId {
        FId(1)
    }

    /// The constant false.
    pub fn ff(&self) -> FId {
        FId(0)
    }

    /// A Boolean constant.
    pub fn constant(&self, b: bool) -> FId {
        if b {
            self.tt()
        } else {
            self.ff()
        }
    }

    /// The atomic proposition with this name.
    pub fn ap(&mut self, name: &str) -> FId {
        let i = self.ap_id(name);
        self.intern(Node::Ap(i))
    }

    /// The atomic proposition with this index (must be registered).
    pub fn ap_index_node(&mut self, i: u32) -> FId {
        self.intern(Node::Ap(i))
    }

    /// Negation; folds constants and double negation only, so `!` survives printing.
    pub fn not(&mut self, f: FId) -> FId {
        match *self.node(f) {
            Node::True => self.ff(),
            Node::False => self.tt(),
            Node::Not(g) => g,
            _ => self.intern(Node::Not(f)),
        }
    }

    fn junction(&mut self, items: Vec<FId>, is_and: bool) -> FId {
        let (unit, zero) = if is_and {
            (self.tt(), self.ff())
        } else {
            (self.ff(), self.tt())
        };
        let mut flat = Vec::with_capacity(items.len());
        let mut stack = items;
        stack.reverse();
        while let Some(f) = stack.pop() {
            if f == unit {
                continue;
            }
            if f == zero {
                return zero;
            }
            match self.node(f) {
                Node::And(cs) if is_and => stack.extend(cs.iter().rev()),
                Node::Or(cs) if !is_and => stack.extend(cs.iter().rev()),
                _ => flat.push(f),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        // x and !x together: a contradiction (and) or a tautology (or).
        for &f in &flat {
            if let Node::Not(g) = *self.node(f) {
                if flat.binary_search(&g).is_ok() {
                    return zero;
                }
            }
        }
        match flat.len() {
            0 => unit,
            1 => flat[0],
            _ => {
                let cs = flat.into_boxed_slice();
                self.intern(if is_and { Node::And(cs) } else { Node::Or(cs) })
            }
        }
    }

    /// Conjunction, flattened and sorted.
    pub fn and(&mut self, items: Vec<FId>) -> FId {
        self.junction(items, true)
    }

    /// Disjunction, flattened and sorted.
    pub fn or(&mut self, items: Vec<FId>) -> FId {
        self.junction(items, false)
    }

    /// Binary conjunction.
    pub fn and2(&mut self, a: FId, b: FId) -> FId {
        self.and(vec![a, b])
    }

    /// Binary disjunction.
    pub fn or2(&mut self, a: FId, b: FId) -> FId {
        self.or(vec![a, b])
    }

    /// Implication (kept as written).
    pub fn implies(&mut self, a: FId, b: FId) -> FId {
        self.intern(Node::Implies(a, b))
    }

    /// Equivalence (kept as written).
    pub fn iff(&mut self, a: FId, b: FId) -> FId {
        self.intern(Node::Iff(a, b))
    }

    /// Exclusive or (kept as written).
    pub fn xor(&mut self, a: FId, b: FId) -> FId {
        self.intern(Node::Xor(a, b))
    }

    /// Next; `X tt = tt` and `X ff = ff`.
    pub fn next(&mut self, f: FId) -> FId {
        if f == self.tt() || f == self.ff() {
            return f;
        }
        self.intern(Node::Next(f))
    }

    /// Eventually; constants and `F F f` fold.
    pub fn finally(&mut self, f: FId) -> FId {
        match self.node(f) {
            Node::True | Node::False | Node::Finally(_) => f,
            _ => self.intern(Node::Finally(f)),
        }
    }

    /// Always; constants and `G G f` fold.
    pub fn globally(&mut self, f: FId) -> FId {
        match self.node(f) {
            Node::True | Node::False | Node::Globally(_) => f,
            _ => self.intern(Node::Globally(f)),
        }
    }

    /// Strong until with the constant cases folded.
    pub fn until(&mut self, a: FId, b: FId) -> FId {
        if b == self.tt() || b == self.ff() || a == self.ff() || a == b {
            return b;
        }
        if a == self.tt() {
            return self.finally(b);
        }
        self.intern(Node::Until(a, b))
    }

    /// Weak until with the constant cases folded.
    pub fn weak_until(&mut self, a: FId, b: FId) -> FId {
        if b == self.tt() || a == self.tt() {
            return self.tt();
        }
        if a == self.ff() || a == b {
            return b;
        }
        if b == self.ff() {
            return self.globally(a);
        }
        self.intern(Node::WeakUntil(a, b))
    }

    /// Release with the constant cases folded.
    pub fn release(&mut self, a: FId, b: FId) -> FId {
        if b == self.tt() || b == self.ff() || a == self.tt() || a == b {
            return b;
        }
        if a == self.ff() {
            return self.globally(b);
        }
        self.intern(Node::Release(a, b))
    }

    /// Strong release with the constant cases folded.
    pub fn strong_release(&mut self, a: FId, b: FId) -> FId {
        if b == self.ff() || a == self.ff() {
            return self.ff();
        }
        if b == self.tt() {
            return self.finally(a);
        }
        if a == self.tt() || a == b {
            return b;
        }
        self.intern(Node::StrongRelease(a, b))
    }

    /// Rebuild a node from new children through the folding constructors.
    pub fn rebuild(&mut self, n: &Node, ch: &[FId]) -> FId {
        match n {
            Node::True => self.tt(),
            Node::False => self.ff(),
            Node::Ap(i) => self.intern(Node::Ap(*i)),
            Node::Not(_) => self.not(ch[0]),
            Node::And(_) => self.and(ch.to_vec()),
            Node::Or(_) => self.or(ch.to_vec()),
            Node::Implies(..) => self.implies(ch[0], ch[1]),
            Node::Iff(..) => self.iff(ch[0], ch[1]),
            Node::Xor(..) => self.xor(ch[0], ch[1]),
            Node::Next(_) => self.next(ch[0]),
            Node::Finally(_) => self.finally(ch[0]),
            Node::Globally(_) => self.globally(ch[0]),
            Node::Until(..) => self.until(ch[0], ch[1]),
            Node::WeakUntil(..) => self.weak_until(ch[0], ch[1]),
            Node::Release(..) => self.release(ch[0], ch[1]),
            Node::StrongRelease(..) => self.strong_release(ch[0], ch[1]),
        }
    }

    /// Children of a formula in order.
    pub fn children(&self, f: FId) -> Vec<FId> {
        match self.node(f) {
            Node::True | Node::False | Node::Ap(_) => vec![],
            Node::Not(a) | Node::Next(a) | Node::Finally(a) | Node::Globally(a) => vec![*a],
            Node::And(cs) | Node::Or(cs) => cs.to_vec(),
            Node::Implies(a, b)
            | Node::Iff(a, b)
            | Node::Xor(a, b)
            | Node::Until(a, b)
            | Node::WeakUntil(a, b)
            | Node::Release(a, b)
            | Node::StrongRelease(a, b) => vec![*a, *b],
        }
    }

    /// Number of nodes of the formula as a tree (shared subformulas counted each time).
    pub fn size(&self, f: FId) -> usize {
        1 + self
            .children(f)
            .iter()
            .map(|&c| self.size(c))
            .sum::<usize>()
    }

    /// APs occurring in a formula, in order of first occurrence (left to right).
    pub fn aps_of(&self, f: FId) -> Vec<u32> {
        let mut out = Vec::new();
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![f];
        while let Some(g) = stack.pop() {
            if let Node::Ap(i) = self.node(g) {
                if seen.insert(*i) {
                    out.push(*i);
                }
            }
            let mut ch = self.children(g);
            ch.reverse();
            stack.extend(ch);
        }
        out
    }

    /// Copy a formula from another arena into this one.
    pub fn import(&mut self, other: &Arena, f: FId) -> FId {
        let mut memo = HashMap::new();
        self.import_memo(other, f, &mut memo)
    }

    fn import_memo(&mut self, other: &Arena, f: FId, memo: &mut HashMap<FId, FId>) -> FId {
        if let Some(&g) = memo.get(&f) {
            return g;
        }
        let n = other.node(f).clone();
        let g = if let Node::Ap(i) = n {
            let name = other.ap_names[i as usize].clone();
            self.ap(&name)
        } else {
            let ch: Vec<FId> = other
                .children(f)
                .into_iter()
                .map(|c| self.import_memo(other, c, memo))
                .collect();
            self.rebuild(&n, &ch)
        };
        memo.insert(f, g);
        g
    }
}
