//! Formulas as BDDs over APs and temporal atoms: encoding, unfolding, the after-function, and
//! the master-theorem rewritings φ[X]_ν and φ[Y]_μ.
//!
//! A translator state is the *unfolded* form of a formula, taken up to propositional
//! equivalence: a BDD whose first variables are the APs (the current letter) and whose other
//! variables are temporal atoms (`X`, `F`, `G`, `U`, `W`, `R`, `M` subformulas).

use super::bdd::{Bdd, Ref, FALSE, TRUE};
use crate::ltl::{Arena, FId, Node};
use rustc_hash::{FxHashMap, FxHashSet};

/// Translation context: the arena, the BDD manager and the atom tables.
pub struct Ctx<'a> {
    /// Formulas (NNF) being translated.
    pub arena: &'a mut Arena,
    /// BDD manager.
    pub bdd: Bdd,
    /// Number of APs; BDD variables below this are APs.
    pub n_ap: u32,
    /// Map from the arena's AP index to the automaton's AP bit.
    pub ap_bit: FxHashMap<u32, u32>,
    atom_of_var: Vec<FId>,
    var_of_atom: FxHashMap<FId, u32>,
    unfold_memo: FxHashMap<FId, Ref>,
    succ_memo: FxHashMap<Ref, Ref>,
    has_mu_memo: FxHashMap<FId, bool>,
    has_nu_memo: FxHashMap<FId, bool>,
}

/// Fixpoint kind of a temporal formula: μ = F, U, M; ν = G, W, R.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Fix {
    /// Least fixpoint.
    Mu,
    /// Greatest fixpoint.
    Nu,
    /// `X` or propositional.
    None,
}

/// Fixpoint kind of a node.
pub fn fix_of(n: &Node) -> Fix {
    match n {
        Node::Finally(_) | Node::Until(..) | Node::StrongRelease(..) => Fix::Mu,
        Node::Globally(_) | Node::WeakUntil(..) | Node::Release(..) => Fix::Nu,
        _ => Fix::None,
    }
}

impl<'a> Ctx<'a> {
    /// A context for formulas over the given APs (arena AP indices, in automaton order).
    pub fn new(arena: &'a mut Arena, aps: &[u32]) -> Ctx<'a> {
        let ap_bit = aps
            .iter()
            .enumerate()
            .map(|(i, &a)| (a, i as u32))
            .collect();
        Ctx {
            arena,
            bdd: Bdd::new(),
            n_ap: aps.len() as u32,
            ap_bit,
            atom_of_var: Vec::new(),
            var_of_atom: FxHashMap::default(),
            unfold_memo: FxHashMap::default(),
            succ_memo: FxHashMap::default(),
            has_mu_memo: FxHashMap::default(),
            has_nu_memo: FxHashMap::default(),
        }
    }

    /// The formula behind an atom variable.
    pub fn atom(&self, var: u32) -> FId {
        self.atom_of_var[(var - self.n_ap) as usize]
    }

    /// The BDD variable standing for a temporal formula.
    pub fn atom_var(&mut self, f: FId) -> Ref {
        let v = match self.var_of_atom.get(&f) {
            Some(&v) => v,
            None => {
                let v = self.n_ap + self.atom_of_var.len() as u32;
                self.atom_of_var.push(f);
                self.var_of_atom.insert(f, v);
                v
            }
        };
        self.bdd.ithvar(v)
    }

    fn literal(&mut self, ap: u32, positive: bool) -> Ref {
        let bit = self.ap_bit[&ap];
        if positive {
            self.bdd.ithvar(bit)
        } else {
            self.bdd.nithvar(bit)
        }
    }

    /// `unfold(f)` as a BDD (f in NNF).
    pub fn unfold(&mut self, f: FId) -> Ref {
        if let Some(&r) = self.unfold_memo.get(&f) {
            return r;
        }
        let n = self.arena.node(f).clone();
        let r = match n {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::Ap(a) => self.literal(a, true),
            Node::Not(g) => match *self.arena.node(g) {
                Node::Ap(a) => self.literal(a, false),
                _ => panic!("translator input must be in negation normal form"),
            },
            Node::And(cs) => {
                let mut r = TRUE;
                for &c in cs.iter() {
                    let u = self.unfold(c);
                    r = self.bdd.and(r, u);
                }
                r
            }
            Node::Or(cs) => {
                let mut r = FALSE;
                for &c in cs.iter() {
                    let u = self.unfold(c);
                    r = self.bdd.or(r, u);
                }
                r
            }
            Node::Next(_) => self.atom_var(f),
            Node::Finally(g) => {
                let u = self.unfold(g);
                let s = self.atom_var(f);
                self.bdd.or(u, s)
            }
            Node::Globally(g) => {
                let u = self.unfold(g);
                let s = self.atom_var(f);
                self.bdd.and(u, s)
            }
            Node::Until(g, h) | Node::WeakUntil(g, h) => {
                let uh = self.unfold(h);
                let ug = self.unfold(g);
                let s = self.atom_var(f);
                let t = self.bdd.and(ug, s);
                self.bdd.or(uh, t)
            }
            Node::Release(g, h) | Node::StrongRelease(g, h) => {
                let uh = self.unfold(h);
                let ug = self.unfold(g);
                let s = self.atom_var(f);
                let t = self.bdd.or(ug, s);
                self.bdd.and(uh, t)
            }
            Node::Implies(..) | Node::Iff(..) | Node::Xor(..) => {
                panic!("translator input must be in negation normal form")
            }
        };
        self.unfold_memo.insert(f, r);
        r
    }

    /// The next state for a residual (a BDD over atoms only): `X g ↦ unfold(g)`, every other
    /// atom `T ↦ unfold(T)`.
    pub fn successor(&mut self, residual: Ref) -> Ref {
        if residual <= TRUE {
            return residual;
        }
        if let Some(&r) = self.succ_memo.get(&residual) {
            return r;
        }
        let mut memo = FxHashMap::default();
        let n_ap = self.n_ap;
        let mut map = |c: &mut Ctx, v: u32| -> Option<Ref> {
            if v < n_ap {
                return None;
            }
            let f = c.atom(v);
            Some(match *c.arena.node(f) {
                Node::Next(g) => c.unfold(g),
                _ => c.unfold(f),
            })
        };
        let r = self.compose_ctx(residual, &mut map, &mut memo);
        self.succ_memo.insert(residual, r);
        r
    }

    /// BDD composition whose substitution may use the whole context.
    pub fn compose_ctx<F>(&mut self, f: Ref, map: &mut F, memo: &mut FxHashMap<Ref, Ref>) -> Ref
    where
        F: FnMut(&mut Ctx, u32) -> Option<Ref>,
    {
        if f <= TRUE {
            return f;
        }
        if let Some(&r) = memo.get(&f) {
            return r;
        }
        let (var, lo, hi) = (self.bdd.var(f), self.bdd.lo(f), self.bdd.hi(f));
        let lo = self.compose_ctx(lo, map, memo);
        let hi = self.compose_ctx(hi, map, memo);
        let c = match map(self, var) {
            Some(g) => g,
            None => self.bdd.ithvar(var),
        };
        let r = self.bdd.ite(c, hi, lo);
        memo.insert(f, r);
        r
    }

    /// Split a state by the letter: `(guard over APs, residual over atoms)` pairs whose guards
    /// partition the letters on which the residual is not false.
    pub fn split(&mut self, f: Ref) -> Vec<(Ref, Ref)> {
        let mut out = Vec::new();
        self.split_rec(f, TRUE, &mut out);
        out
    }

    fn split_rec(&mut self, f: Ref, guard: Ref, out: &mut Vec<(Ref, Ref)>) {
        if f == FALSE {
            return;
        }
        let v = self.bdd.var(f);
        if f == TRUE || v >= self.n_ap {
            out.push((guard, f));
            return;
        }
        let (lo, hi) = (self.bdd.lo(f), self.bdd.hi(f));
        let nv = self.bdd.nithvar(v);
        let pv = self.bdd.ithvar(v);
        let g0 = self.bdd.and(guard, nv);
        let g1 = self.bdd.and(guard, pv);
        self.split_rec(lo, g0, out);
        self.split_rec(hi, g1, out);
    }

    /// Jointly split several states by the letter (one residual per state and leaf).
    pub fn split_many(&mut self, fs: &[Ref]) -> Vec<(Ref, Vec<Ref>)> {
        let mut out = Vec::new();
        let mut cur = fs.to_vec();
        self.split_many_rec(&mut cur, TRUE, &mut out);
        out
    }

    fn split_many_rec(&mut self, fs: &mut Vec<Ref>, guard: Ref, out: &mut Vec<(Ref, Vec<Ref>)>) {
        let v = fs
            .iter()
            .map(|&f| self.bdd.var(f))
            .min()
            .unwrap_or(u32::MAX);
        if v >= self.n_ap {
            out.push((guard, fs.clone()));
            return;
        }
        let saved = fs.clone();
        for (val, g) in [(false, self.bdd.nithvar(v)), (true, self.bdd.ithvar(v))] {
            for (i, &f) in saved.iter().enumerate() {
                fs[i] = if self.bdd.var(f) == v {
                    if val {
                        self.bdd.hi(f)
                    } else {
                        self.bdd.lo(f)
                    }
                } else {
                    f
                };
            }
            let g2 = self.bdd.and(guard, g);
            self.split_many_rec(fs, g2, out);
        }
        fs.copy_from_slice(&saved);
    }

    /// Atoms (formulas) a state depends on.
    pub fn atoms_of(&self, f: Ref) -> Vec<FId> {
        self.bdd
            .support(f)
            .into_iter()
            .filter(|&v| v >= self.n_ap)
            .map(|v| self.atom(v))
            .collect()
    }

    fn has_kind(&mut self, f: FId, kind: Fix) -> bool {
        let memo = if kind == Fix::Mu {
            &self.has_mu_memo
        } else {
            &self.has_nu_memo
        };
        if let Some(&b) = memo.get(&f) {
            return b;
        }
        let r = fix_of(self.arena.node(f)) == kind
            || self
                .arena
                .children(f)
                .into_iter()
                .any(|c| self.has_kind(c, kind));
        let memo = if kind == Fix::Mu {
            &mut self.has_mu_memo
        } else {
            &mut self.has_nu_memo
        };
        memo.insert(f, r);
        r
    }

    /// Whether a state mentions a least-fixpoint operator anywhere (else it is a safety state).
    pub fn state_has_mu(&mut self, f: Ref) -> bool {
        self.atoms_of(f)
            .into_iter()
            .any(|a| self.has_kind(a, Fix::Mu))
    }

    /// Whether a state mentions a greatest-fixpoint operator anywhere (else co-safety).
    pub fn state_has_nu(&mut self, f: Ref) -> bool {
        self.atoms_of(f)
            .into_iter()
            .any(|a| self.has_kind(a, Fix::Nu))
    }

    /// Guess candidates of a state: μ-subformulas inside some ν-operator (for X) and
    /// ν-subformulas inside some μ-operator (for Y). Others never need guessing.
    pub fn candidates(&self, f: Ref) -> (Vec<FId>, Vec<FId>) {
        let mut xs = FxHashSet::default();
        let mut ys = FxHashSet::default();
        let mut seen = FxHashSet::default();
        let mut stack: Vec<(FId, bool, bool)> = self
            .atoms_of(f)
            .into_iter()
            .map(|a| (a, false, false))
            .collect();
        while let Some((g, under_nu, under_mu)) = stack.pop() {
            if !seen.insert((g, under_nu, under_mu)) {
                continue;
            }
            let k = fix_of(self.arena.node(g));
            if k == Fix::Mu && under_nu {
                xs.insert(g);
            }
            if k == Fix::Nu && under_mu {
                ys.insert(g);
            }
            let (nn, nm) = (under_nu || k == Fix::Nu, under_mu || k == Fix::Mu);
            for c in self.arena.children(g) {
                stack.push((c, nn, nm));
            }
        }
        let mut xs: Vec<FId> = xs.into_iter().collect();
        let mut ys: Vec<FId> = ys.into_iter().collect();
        xs.sort_unstable();
        ys.sort_unstable();
        (xs, ys)
    }

    /// φ[X]_ν (EKS20): μ-operators outside X become false, those in X weaken; the result is
    /// a safety formula. `G` formulas in `gfalse` (guessed not to hold almost always, so they
    /// hold nowhere) become false too.
    pub fn rewrite_nu(
        &mut self,
        f: FId,
        xs: &[FId],
        gfalse: &[FId],
        memo: &mut FxHashMap<FId, FId>,
    ) -> FId {
        if let Some(&r) = memo.get(&f) {
            return r;
        }
        let n = self.arena.node(f).clone();
        let inx = xs.binary_search(&f).is_ok();
        let r = match n {
            Node::Finally(_) => self.arena.constant(inx),
            Node::Globally(_) if gfalse.binary_search(&f).is_ok() => self.arena.ff(),
            Node::Until(g, h) | Node::StrongRelease(g, h) if !inx => {
                let _ = (g, h);
                self.arena.ff()
            }
            Node::Until(g, h) => {
                let (g, h) = (
                    self.rewrite_nu(g, xs, gfalse, memo),
                    self.rewrite_nu(h, xs, gfalse, memo),
                );
                self.arena.weak_until(g, h)
            }
            Node::StrongRelease(g, h) => {
                let (g, h) = (
                    self.rewrite_nu(g, xs, gfalse, memo),
                    self.rewrite_nu(h, xs, gfalse, memo),
                );
                self.arena.release(g, h)
            }
            _ => {
                let ch: Vec<FId> = self
                    .arena
                    .children(f)
                    .into_iter()
                    .map(|c| self.rewrite_nu(c, xs, gfalse, memo))
                    .collect();
                self.arena.rebuild(&n, &ch)
            }
        };
        memo.insert(f, r);
        r
    }

    /// φ[Y]_μ (EKS20): ν-operators in Y become true, the others strengthen; the result is a
    /// co-safety formula.
    pub fn rewrite_mu(&mut self, f: FId, ys: &[FId], memo: &mut FxHashMap<FId, FId>) -> FId {
        if let Some(&r) = memo.get(&f) {
            return r;
        }
        let n = self.arena.node(f).clone();
        let iny = ys.binary_search(&f).is_ok();
        let r = match n {
            Node::Globally(_) => self.arena.constant(iny),
            Node::WeakUntil(..) | Node::Release(..) if iny => self.arena.tt(),
            Node::WeakUntil(g, h) => {
                let (g, h) = (self.rewrite_mu(g, ys, memo), self.rewrite_mu(h, ys, memo));
                self.arena.until(g, h)
            }
            Node::Release(g, h) => {
                let (g, h) = (self.rewrite_mu(g, ys, memo), self.rewrite_mu(h, ys, memo));
                self.arena.strong_release(g, h)
            }
            _ => {
                let ch: Vec<FId> = self
                    .arena
                    .children(f)
                    .into_iter()
                    .map(|c| self.rewrite_mu(c, ys, memo))
                    .collect();
                self.arena.rebuild(&n, &ch)
            }
        };
        memo.insert(f, r);
        r
    }

    /// Substitute every atom of a state by the unfolding of its image (the image of an
    /// unfolded state stays unfolded).
    pub fn map_atoms<F>(&mut self, state: Ref, mut image: F) -> Ref
    where
        F: FnMut(&mut Ctx, FId) -> FId,
    {
        let n_ap = self.n_ap;
        let mut memo = FxHashMap::default();
        let mut map = |c: &mut Ctx, v: u32| -> Option<Ref> {
            if v < n_ap {
                return None;
            }
            let f = c.atom(v);
            let g = image(c, f);
            Some(c.unfold(g))
        };
        self.compose_ctx(state, &mut map, &mut memo)
    }
}
