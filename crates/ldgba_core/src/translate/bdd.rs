//! A small reduced ordered BDD package, used to decide propositional equivalence of
//! translator states and to manipulate edge guards.
//!
//! Variables are ordered by index; the translator puts the APs first so that walking the top
//! of a state's BDD splits the alphabet and leaves residual formulas below.

use rustc_hash::FxHashMap;

/// A BDD node handle; `FALSE` and `TRUE` are the terminals.
pub type Ref = u32;
/// The constant false.
pub const FALSE: Ref = 0;
/// The constant true.
pub const TRUE: Ref = 1;
const TERMINAL_VAR: u32 = u32::MAX;

#[derive(Clone, Copy)]
struct Node {
    var: u32,
    lo: Ref,
    hi: Ref,
}

/// Memo of the ISOP recursion: cover function and its cubes per (lower, upper) bound.
type IsopMemo = FxHashMap<(Ref, Ref), (Ref, Vec<(u64, u64)>)>;

/// The node store with its unique table and operation caches.
pub struct Bdd {
    nodes: Vec<Node>,
    unique: FxHashMap<(u32, Ref, Ref), Ref>,
    and_cache: FxHashMap<(Ref, Ref), Ref>,
    or_cache: FxHashMap<(Ref, Ref), Ref>,
    not_cache: FxHashMap<Ref, Ref>,
    ite_cache: FxHashMap<(Ref, Ref, Ref), Ref>,
    /// Operation calls and nodes walked so far, and the budget on them: the translator's
    /// measure of work, since its time goes into these (most calls are cache hits). A
    /// `Cell` so that read-only walks such as `support` count too.
    ops: std::cell::Cell<u64>,
    budget: u64,
}

impl Default for Bdd {
    fn default() -> Self {
        Self::new()
    }
}

impl Bdd {
    /// An empty manager holding only the terminals.
    pub fn new() -> Bdd {
        let t = Node {
            var: TERMINAL_VAR,
            lo: 0,
            hi: 0,
        };
        Bdd {
            nodes: vec![t, t],
            unique: FxHashMap::default(),
            and_cache: FxHashMap::default(),
            or_cache: FxHashMap::default(),
            not_cache: FxHashMap::default(),
            ite_cache: FxHashMap::default(),
            ops: std::cell::Cell::new(0),
            budget: u64::MAX,
        }
    }

    /// Limit the number of operation calls; [`Bdd::exhausted`] reports when it is spent.
    /// Operations still complete after that, so callers decide where to stop.
    pub fn set_budget(&mut self, budget: u64) {
        self.budget = budget;
    }

    #[inline]
    fn charge(&self, n: u64) {
        self.ops.set(self.ops.get().saturating_add(n));
    }

    /// Whether the operation budget is spent.
    #[inline]
    pub fn exhausted(&self) -> bool {
        self.ops.get() > self.budget
    }

    /// Top variable of a non-terminal node (`u32::MAX` for terminals).
    #[inline]
    pub fn var(&self, f: Ref) -> u32 {
        self.nodes[f as usize].var
    }

    /// Low (variable false) child.
    #[inline]
    pub fn lo(&self, f: Ref) -> Ref {
        self.nodes[f as usize].lo
    }

    /// High (variable true) child.
    #[inline]
    pub fn hi(&self, f: Ref) -> Ref {
        self.nodes[f as usize].hi
    }

    fn mk(&mut self, var: u32, lo: Ref, hi: Ref) -> Ref {
        if lo == hi {
            return lo;
        }
        if let Some(&r) = self.unique.get(&(var, lo, hi)) {
            return r;
        }
        let r = self.nodes.len() as Ref;
        self.nodes.push(Node { var, lo, hi });
        self.unique.insert((var, lo, hi), r);
        r
    }

    /// The function of one variable.
    pub fn ithvar(&mut self, v: u32) -> Ref {
        self.mk(v, FALSE, TRUE)
    }

    /// The negation of one variable.
    pub fn nithvar(&mut self, v: u32) -> Ref {
        self.mk(v, TRUE, FALSE)
    }

    fn top2(&self, a: Ref, b: Ref) -> u32 {
        self.var(a).min(self.var(b))
    }

    fn cof(&self, f: Ref, v: u32) -> (Ref, Ref) {
        if self.var(f) == v {
            (self.lo(f), self.hi(f))
        } else {
            (f, f)
        }
    }

    /// Conjunction.
    pub fn and(&mut self, a: Ref, b: Ref) -> Ref {
        self.charge(1);
        if a == FALSE || b == FALSE {
            return FALSE;
        }
        if a == TRUE || a == b {
            return b;
        }
        if b == TRUE {
            return a;
        }
        let key = if a < b { (a, b) } else { (b, a) };
        if let Some(&r) = self.and_cache.get(&key) {
            return r;
        }
        let v = self.top2(a, b);
        let (a0, a1) = self.cof(a, v);
        let (b0, b1) = self.cof(b, v);
        let lo = self.and(a0, b0);
        let hi = self.and(a1, b1);
        let r = self.mk(v, lo, hi);
        self.and_cache.insert(key, r);
        r
    }

    /// Disjunction.
    pub fn or(&mut self, a: Ref, b: Ref) -> Ref {
        self.charge(1);
        if a == TRUE || b == TRUE {
            return TRUE;
        }
        if a == FALSE || a == b {
            return b;
        }
        if b == FALSE {
            return a;
        }
        let key = if a < b { (a, b) } else { (b, a) };
        if let Some(&r) = self.or_cache.get(&key) {
            return r;
        }
        let v = self.top2(a, b);
        let (a0, a1) = self.cof(a, v);
        let (b0, b1) = self.cof(b, v);
        let lo = self.or(a0, b0);
        let hi = self.or(a1, b1);
        let r = self.mk(v, lo, hi);
        self.or_cache.insert(key, r);
        r
    }

    /// Negation.
    pub fn not(&mut self, a: Ref) -> Ref {
        self.charge(1);
        if a <= TRUE {
            return 1 - a;
        }
        if let Some(&r) = self.not_cache.get(&a) {
            return r;
        }
        let n = self.nodes[a as usize];
        let lo = self.not(n.lo);
        let hi = self.not(n.hi);
        let r = self.mk(n.var, lo, hi);
        self.not_cache.insert(a, r);
        r
    }

    /// If-then-else `(c & t) | (!c & e)`.
    pub fn ite(&mut self, c: Ref, t: Ref, e: Ref) -> Ref {
        self.charge(1);
        if c == TRUE || t == e {
            return t;
        }
        if c == FALSE {
            return e;
        }
        if t == TRUE && e == FALSE {
            return c;
        }
        if let Some(&r) = self.ite_cache.get(&(c, t, e)) {
            return r;
        }
        let v = self.var(c).min(self.var(t)).min(self.var(e));
        let (c0, c1) = self.cof(c, v);
        let (t0, t1) = self.cof(t, v);
        let (e0, e1) = self.cof(e, v);
        let lo = self.ite(c0, t0, e0);
        let hi = self.ite(c1, t1, e1);
        let r = self.mk(v, lo, hi);
        self.ite_cache.insert((c, t, e), r);
        r
    }

    /// Whether `a` implies `b`.
    pub fn implies(&mut self, a: Ref, b: Ref) -> bool {
        let nb = self.not(b);
        self.and(a, nb) == FALSE
    }

    /// `f` with variable `v` fixed to `value`.
    pub fn assign(&mut self, f: Ref, v: u32, value: bool) -> Ref {
        let mut memo = FxHashMap::default();
        self.assign_rec(f, v, value, &mut memo)
    }

    fn assign_rec(&mut self, f: Ref, v: u32, value: bool, memo: &mut FxHashMap<Ref, Ref>) -> Ref {
        let n = self.nodes[f as usize];
        // Variables grow towards the terminals, whose variable is the largest.
        if n.var > v {
            return f;
        }
        if n.var == v {
            return if value { n.hi } else { n.lo };
        }
        if let Some(&r) = memo.get(&f) {
            return r;
        }
        let lo = self.assign_rec(n.lo, v, value, memo);
        let hi = self.assign_rec(n.hi, v, value, memo);
        let r = self.mk(n.var, lo, hi);
        memo.insert(f, r);
        r
    }

    /// Variables the function depends on, sorted.
    pub fn support(&self, f: Ref) -> Vec<u32> {
        let mut seen = rustc_hash::FxHashSet::default();
        let mut vars = rustc_hash::FxHashSet::default();
        let mut stack = vec![f];
        while let Some(g) = stack.pop() {
            if g <= TRUE || !seen.insert(g) {
                continue;
            }
            let n = self.nodes[g as usize];
            self.charge(1);
            vars.insert(n.var);
            stack.push(n.lo);
            stack.push(n.hi);
        }
        let mut v: Vec<u32> = vars.into_iter().collect();
        v.sort_unstable();
        v
    }

    /// Irredundant sum of products of `f` (Minato–Morreale), as `(care, value)` bitmasks over
    /// variables `0..64`.
    pub fn isop(&mut self, f: Ref) -> Vec<(u64, u64)> {
        let mut memo = FxHashMap::default();
        self.isop_rec(f, f, &mut memo).1
    }

    fn isop_rec(&mut self, l: Ref, u: Ref, memo: &mut IsopMemo) -> (Ref, Vec<(u64, u64)>) {
        if l == FALSE {
            return (FALSE, vec![]);
        }
        if u == TRUE {
            return (TRUE, vec![(0, 0)]);
        }
        if let Some(r) = memo.get(&(l, u)) {
            return r.clone();
        }
        let v = self.top2(l, u);
        let (l0, l1) = self.cof(l, v);
        let (u0, u1) = self.cof(u, v);
        let nu1 = self.not(u1);
        let nu0 = self.not(u0);
        let l0_only = self.and(l0, nu1);
        let l1_only = self.and(l1, nu0);
        let (c0, s0) = self.isop_rec(l0_only, u0, memo);
        let (c1, s1) = self.isop_rec(l1_only, u1, memo);
        let nc0 = self.not(c0);
        let nc1 = self.not(c1);
        let a = self.and(l0, nc0);
        let b = self.and(l1, nc1);
        let lstar = self.or(a, b);
        let ustar = self.and(u0, u1);
        let (cs, ss) = self.isop_rec(lstar, ustar, memo);
        let bit = 1u64 << v;
        let mut cover = Vec::with_capacity(s0.len() + s1.len() + ss.len());
        cover.extend(s0.iter().map(|&(c, val)| (c | bit, val)));
        cover.extend(s1.iter().map(|&(c, val)| (c | bit, val | bit)));
        cover.extend(ss);
        let nv = self.nithvar(v);
        let pv = self.ithvar(v);
        let t0 = self.and(nv, c0);
        let t1 = self.and(pv, c1);
        let t = self.or(t0, t1);
        let res = self.or(t, cs);
        memo.insert((l, u), (res, cover.clone()));
        (res, cover)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_laws() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(1);
        let nx = b.not(x);
        assert_eq!(b.and(x, nx), FALSE);
        assert_eq!(b.or(x, nx), TRUE);
        let xy = b.and(x, y);
        let yx = b.and(y, x);
        assert_eq!(xy, yx);
        let nxy = b.not(xy);
        let nny = b.not(y);
        let dm = b.or(nx, nny);
        assert_eq!(nxy, dm);
        assert_eq!(b.ite(x, y, FALSE), xy);
        assert!(b.implies(xy, x) && !b.implies(x, xy));
        assert_eq!(b.assign(xy, 0, true), y);
        assert_eq!(b.assign(xy, 1, false), FALSE);
    }

    #[test]
    fn isop_covers_exactly() {
        let mut b = Bdd::new();
        let x = b.ithvar(0);
        let y = b.ithvar(1);
        let z = b.ithvar(2);
        let ny = b.not(y);
        let xz = b.and(x, z);
        let g = b.or(xz, ny);
        let cover = b.isop(g);
        assert_eq!(cover.len(), 2);
        for letter in 0..8u64 {
            let in_cover = cover.iter().any(|&(c, v)| (letter ^ v) & c == 0);
            let truth = (letter & 1 == 1 && letter & 4 == 4) || letter & 2 == 0;
            assert_eq!(in_cover, truth);
        }
    }
}
