//! The asymmetric LDGBA construction of Sickert, Esparza, Jaax and Křetínský (CAV 2016), in
//! the master-theorem form of Esparza, Křetínský and Sickert (J. ACM 2020).
//!
//! The initial part is the symmetric one. A jump from a state `q` guesses only the set Y of
//! ν-subformulas (G, W, R) that hold almost always. Then
//!
//!   w ⊨ q  iff  for some Y and some later position i:
//!              w_i ⊨ af(q, w_{<i})[Y]_μ  and  w_i ⊨ G(ψ[Y]_μ) for every ψ ∈ Y,
//!
//! where ψ[Y]_μ rewrites the children of ψ (top operator kept). Soundness: by induction on
//! formulas, once every ψ ∈ Y holds from i on, χ[Y]_μ implies χ at every position ≥ i.
//! Completeness: with Y the exact set, a ν-formula outside Y fails infinitely often, so
//! where it holds its strengthening (ff, U, M) holds too, and every χ implies χ[Y]_μ; pick
//! i after the last failure of any ψ ∈ Y. Every rewritten formula is co-safety.
//!
//! Using `G(a W b) ≡ G(a ∨ b)` and `G(a R b) ≡ G b`, each obligation is `G c` with c
//! co-safety; its conjuncts are checked by a safety monitor (c has no μ-operator), a
//! GF-monitor (`G F d`) or a breakpoint, each breakpoint and GF-monitor with its own
//! acceptance set. The co-safety remainder `af(q)[Y]_μ` rides in the first monitor, which
//! therefore marks only once it is met.
//!
//! Two savings keep the accepting part small without changing its language: a monitor's
//! pending formula is simplified under what other parts check on their own (the safety
//! part, and for a breakpoint's next batch also its current one), and, as in Owl, states
//! that still need a top-level co-safety conjunct do not jump yet.

use super::bdd::{Ref, FALSE, TRUE};
use super::common::{self, gf_body, pick, GfMonitors, Skeleton, MAX_GUESS_ATOMS};
use super::ctx::{fix_of, Ctx, Fix};
use super::raw::Raw;
use super::TranslateError;
use crate::ltl::{FId, Node};
use rustc_hash::{FxHashMap, FxHashSet};

/// Key of an accepting-part state.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
struct AccKey {
    /// Conjunction of the safety obligations, tracked by af; it must never become ff.
    safety: Ref,
    /// Breakpoints `(current, next, c)` for `G c` (c unfolded): `current` is the batch of
    /// c-instances to be met before the next mark, `next` gathers the instances started since.
    breakpoints: Vec<(Ref, Ref, Ref)>,
    /// GF-monitors `(current, reset)`.
    monitors: Vec<(Ref, Ref)>,
    /// With round-robin monitors: which multi-state monitor is active.
    turn: u32,
}

impl common::AccKey for AccKey {
    fn safety(q: Ref) -> Self {
        AccKey {
            safety: q,
            breakpoints: vec![],
            monitors: vec![],
            turn: 0,
        }
    }

    fn own_sets(&self) -> u32 {
        (self.breakpoints.len() + self.monitors.len()) as u32
    }
}

/// The conjuncts of a guess's obligations `G c`, by the monitor that checks them.
#[derive(Default)]
struct Obligations {
    safety: Vec<FId>,
    gf: Vec<FId>,
    breakpoint: Vec<FId>,
}

struct Builder<'c, 'a> {
    c: &'c mut Ctx<'a>,
    sk: Skeleton<AccKey>,
    gf: GfMonitors,
    merged: bool,
}

/// Build the LDGBA of an NNF formula; marks are final (`num_sets` sets, at least one).
///
/// With `merged`, all breakpoint obligations share one breakpoint (one set) and multi-state
/// GF-monitors run round-robin; otherwise every obligation runs in parallel with its own set.
pub fn build(c: &mut Ctx, f: FId, max_states: usize, merged: bool) -> Result<Raw, TranslateError> {
    let mut b = Builder {
        c,
        sk: Skeleton::new(max_states),
        gf: GfMonitors::new(merged),
        merged,
    };
    b.sk.explore_initial(b.c, f)?;
    let blocking = blocking_atoms(b.c, f);
    for (q, i) in b.sk.jump_sources(b.c) {
        if b.blocked(q, &blocking) {
            continue;
        }
        let targets = b.jumps(q)?;
        b.sk.set_jumps(i, targets);
    }
    b.explore_accepting()?;
    b.sk.resolve_marks()?;
    Ok(b.sk.raw)
}

/// Co-safety temporal subformulas that occur at the Boolean top of `f` and nowhere else,
/// as `(BDD variable, unfolding)`. Such an atom can only be required once: a state that
/// needs it now need not jump before it is met, after which it never comes back (only
/// its own unfolding could bring the atom back).
fn blocking_atoms(c: &mut Ctx, f: FId) -> Vec<(u32, Ref)> {
    let mut top = Vec::new();
    let mut stack = vec![f];
    while let Some(g) = stack.pop() {
        match c.arena.node(g) {
            Node::And(cs) | Node::Or(cs) => stack.extend(cs.iter()),
            Node::True | Node::False | Node::Ap(_) | Node::Not(_) => {}
            _ => top.push(g),
        }
    }
    let mut inner = FxHashSet::default();
    let mut stack: Vec<FId> = top.iter().flat_map(|&t| c.arena.children(t)).collect();
    while let Some(g) = stack.pop() {
        if inner.insert(g) {
            stack.extend(c.arena.children(g));
        }
    }
    top.sort_unstable();
    top.dedup();
    let mut out = Vec::new();
    for t in top {
        if inner.contains(&t) {
            continue;
        }
        let u = c.unfold(t);
        if !c.state_has_nu(u) {
            let v = c.atom_var(t);
            out.push((c.bdd.var(v), u));
        }
    }
    out
}

impl Builder<'_, '_> {
    /// Whether `q` still needs a blocking atom, so that its jumps can wait.
    fn blocked(&mut self, q: Ref, blocking: &[(u32, Ref)]) -> bool {
        blocking.iter().any(|&(v, u)| {
            let bdd = &mut self.c.bdd;
            bdd.assign(q, v, true) != bdd.assign(q, v, false) && bdd.implies(q, u)
        })
    }

    /// All ν-subformulas of a state's atoms, at any depth (the guess candidates).
    fn nu_subformulas(&self, q: Ref) -> Vec<FId> {
        let mut seen = FxHashSet::default();
        let mut out = Vec::new();
        let mut stack = self.c.atoms_of(q);
        while let Some(g) = stack.pop() {
            if !seen.insert(g) {
                continue;
            }
            if fix_of(self.c.arena.node(g)) == Fix::Nu {
                out.push(g);
            }
            stack.extend(self.c.arena.children(g));
        }
        out.sort_unstable();
        out
    }

    /// One accepting-part state per consistent guess Y at state `q`.
    fn jumps(&mut self, q: Ref) -> Result<Vec<u32>, TranslateError> {
        let cands = self.nu_subformulas(q);
        if cands.len() > MAX_GUESS_ATOMS {
            return Err(self.sk.limit());
        }
        let mut out = Vec::new();
        for mask in 0u32..(1 << cands.len()) {
            self.sk.check_work(self.c)?;
            let ys = pick(&cands, mask);
            if let Some(key) = self.guess(q, &ys)? {
                out.push(self.sk.acc_state(key)?);
            }
        }
        Ok(out)
    }

    /// The jump target for guess `ys` at `q`, or `None` if the guess cannot hold.
    fn guess(&mut self, q: Ref, ys: &[FId]) -> Result<Option<AccKey>, TranslateError> {
        let mut memo = FxHashMap::default();
        let mut rho = self.c.map_atoms(q, |c, a| c.rewrite_mu(a, ys, &mut memo));
        if rho == FALSE {
            return Ok(None);
        }
        let mut ob = Obligations::default();
        for &psi in ys {
            let body = match *self.c.arena.node(psi) {
                Node::Globally(a) => self.c.rewrite_mu(a, ys, &mut memo),
                Node::WeakUntil(a, b) => {
                    let a = self.c.rewrite_mu(a, ys, &mut memo);
                    let b = self.c.rewrite_mu(b, ys, &mut memo);
                    self.c.arena.or2(a, b)
                }
                Node::Release(_, b) => self.c.rewrite_mu(b, ys, &mut memo),
                _ => unreachable!("guess candidates are ν-formulas"),
            };
            if !self.classify(body, &mut ob) {
                return Ok(None);
            }
        }
        // `lang` is the obligations' own language, to drop a remainder they imply.
        let mut safety = TRUE;
        for &s in &ob.safety {
            let g = self.c.arena.globally(s);
            let u = self.c.unfold(g);
            safety = self.c.bdd.and(safety, u);
        }
        let mut lang = safety;
        let mut monitors = Vec::with_capacity(ob.gf.len());
        for &d in &ob.gf {
            let fd = self.c.arena.finally(d);
            let gfd = self.c.arena.globally(fd);
            let u = self.c.unfold(gfd);
            lang = self.c.bdd.and(lang, u);
            let reset = self.c.unfold(fd);
            monitors.push((reset, reset));
        }
        let mut cs = Vec::with_capacity(ob.breakpoint.len());
        for &b in &ob.breakpoint {
            let g = self.c.arena.globally(b);
            let u = self.c.unfold(g);
            lang = self.c.bdd.and(lang, u);
            cs.push(self.c.unfold(b));
        }
        if lang == FALSE {
            return Ok(None);
        }
        let not_rho = self.c.bdd.not(rho);
        if self.c.bdd.and(lang, not_rho) == FALSE {
            rho = TRUE;
        } else if !self.c.state_has_mu(rho) {
            // A remainder without μ-operators is a safety condition.
            safety = self.c.bdd.and(safety, rho);
            rho = TRUE;
            if safety == FALSE {
                return Ok(None);
            }
        }
        monitors.sort_unstable();
        monitors.dedup();
        cs.sort_unstable();
        cs.dedup();
        if self.merged && cs.len() > 1 {
            let all = cs.iter().fold(TRUE, |acc, &c| self.c.bdd.and(acc, c));
            cs = vec![all];
        }
        if cs.len() + monitors.len() > 64 {
            return Err(TranslateError::TooManySets {
                count: cs.len() + monitors.len(),
            });
        }
        let mut breakpoints: Vec<(Ref, Ref, Ref)> = Vec::with_capacity(cs.len());
        for (j, &c) in cs.iter().enumerate() {
            let cur = if j == 0 { self.c.bdd.and(c, rho) } else { c };
            let cur = self.simplify_under(cur, safety);
            if cur == FALSE {
                return Ok(None);
            }
            breakpoints.push((cur, TRUE, c));
        }
        if breakpoints.is_empty() {
            if let Some(first) = monitors.first_mut() {
                let cur = self.c.bdd.and(first.0, rho);
                first.0 = if cur == first.1 {
                    cur
                } else {
                    self.simplify_under(cur, safety)
                };
            } else if rho != TRUE {
                // A monitor that marks once, when the remainder is met, then on every step.
                monitors.push((rho, TRUE));
            }
        }
        Ok(Some(AccKey {
            safety,
            breakpoints,
            monitors,
            turn: 0,
        }))
    }

    /// Sort the conjuncts of an obligation `G c` by monitor; false if `G c` is unsatisfiable.
    fn classify(&mut self, c: FId, ob: &mut Obligations) -> bool {
        let node = self.c.arena.node(c).clone();
        match node {
            Node::True => return true,
            Node::False => return false,
            Node::And(cs) => return cs.iter().all(|&d| self.classify(d, ob)),
            _ => {}
        }
        let u = self.c.unfold(c);
        if u == FALSE {
            return false;
        }
        if u == TRUE {
            return true;
        }
        if !self.c.state_has_mu(u) {
            ob.safety.push(c);
            return true;
        }
        let mut d = c;
        while let Node::Next(e) = *self.c.arena.node(d) {
            d = e;
        }
        if let Node::Finally(e) = *self.c.arena.node(d) {
            // G X..X F e ≡ G F e.
            return self.add_gf(e, ob);
        }
        ob.breakpoint.push(c);
        true
    }

    /// A formula equivalent to `f` wherever `care` holds: variables that `care` decides
    /// become constants. Unlike a generalised cofactor this keeps `f` monotone in its
    /// atoms, so a co-safety batch still reaches `tt` exactly when it is met.
    fn simplify_under(&mut self, mut f: Ref, care: Ref) -> Ref {
        if f <= TRUE || care == TRUE {
            return f;
        }
        if self.c.bdd.implies(care, f) {
            return TRUE;
        }
        for v in self.c.bdd.support(f) {
            let x = self.c.bdd.ithvar(v);
            let nx = self.c.bdd.nithvar(v);
            if self.c.bdd.implies(care, x) {
                f = self.c.bdd.assign(f, v, true);
            } else if self.c.bdd.implies(care, nx) {
                f = self.c.bdd.assign(f, v, false);
            }
        }
        f
    }

    fn add_gf(&mut self, d: FId, ob: &mut Obligations) -> bool {
        let d = gf_body(self.c.arena, d);
        if d == self.c.arena.ff() {
            return false;
        }
        if d != self.c.arena.tt() {
            ob.gf.push(d);
        }
        true
    }

    fn explore_accepting(&mut self) -> Result<(), TranslateError> {
        let mut i = 0usize;
        while i < self.sk.raw.states.len() {
            let Some(key) = self.sk.keys[i].clone() else {
                i += 1;
                continue;
            };
            self.sk.check_work(self.c)?;
            let nb = key.breakpoints.len();
            let mut fs = vec![key.safety];
            for &(cur, next, _) in &key.breakpoints {
                fs.push(cur);
                fs.push(next);
            }
            fs.extend(key.monitors.iter().map(|m| m.0));
            let mut edges = Vec::new();
            'letter: for (guard, res) in self.c.split_many(&fs) {
                let safety = self.c.successor(res[0]);
                if safety == FALSE {
                    continue;
                }
                let mut marks = 0u64;
                let mut breakpoints = Vec::with_capacity(nb);
                for (j, &(_, _, c)) in key.breakpoints.iter().enumerate() {
                    let (rc, rn) = (res[1 + 2 * j], res[2 + 2 * j]);
                    if rc == FALSE || rn == FALSE {
                        continue 'letter;
                    }
                    let next = self.c.successor(rn);
                    let (cur, next) = if rc == TRUE {
                        // Breakpoint: the batch is met; the next one starts with this step.
                        marks |= 1 << j;
                        (self.c.bdd.and(next, c), TRUE)
                    } else {
                        let cur = self.c.successor(rc);
                        // The new instance of c joins the current batch when that batch
                        // already implies it, and the next batch otherwise.
                        if self.c.bdd.implies(cur, c) {
                            (cur, next)
                        } else {
                            (cur, self.c.bdd.and(next, c))
                        }
                    };
                    // Each part may assume what is checked independently of it: the
                    // safety part, and for the next batch also the current one.
                    let cur = self.simplify_under(cur, safety);
                    let care = self.c.bdd.and(cur, safety);
                    let next = self.simplify_under(next, care);
                    if cur == FALSE || next == FALSE {
                        continue 'letter;
                    }
                    breakpoints.push((cur, next, c));
                }
                let Some((mut monitors, gf_marks, turn)) = self.gf.step(
                    self.c,
                    &key.monitors,
                    &res[1 + 2 * nb..],
                    key.turn,
                    nb as u32,
                ) else {
                    continue;
                };
                for m in monitors.iter_mut().filter(|m| m.0 != m.1) {
                    m.0 = self.simplify_under(m.0, safety);
                }
                let t = self.sk.acc_state(AccKey {
                    safety,
                    breakpoints,
                    monitors,
                    turn,
                })?;
                Raw::add_edge(&mut self.c.bdd, &mut edges, guard, t, marks | gf_marks);
            }
            self.sk.raw.states[i].edges = edges;
            i += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::bdd::Bdd;
    use super::*;
    use crate::ltl::{parse, Arena};

    /// Build without reductions, so the construction's own output is checked.
    fn raw_of(text: &str, merged: bool) -> (Raw, Bdd) {
        let mut arena = Arena::new();
        let f = parse(&mut arena, text).unwrap();
        let g = crate::ltl::nnf(&mut arena, f);
        let aps = arena.aps_of(g);
        let mut c = Ctx::new(&mut arena, &aps);
        let raw = build(&mut c, g, 10_000, merged).unwrap();
        (raw, std::mem::take(&mut c.bdd))
    }

    #[test]
    fn shape_is_limit_deterministic() {
        for text in [
            "G(a | Fb) & G(c | F d)",
            "F G a | G F b",
            "(a W b) R (G F c & F G (d U e))",
            "G(a -> X(b U c)) & F G !d",
            "Fa & Fb & GF c & (X d R e)",
        ] {
            for merged in [false, true] {
                let (raw, mut bdd) = raw_of(text, merged);
                assert!(raw.num_sets >= 1, "{text}");
                for st in &raw.states {
                    if st.det {
                        assert!(st.eps.is_empty(), "{text}: jump out of Q_D");
                        for (i, e) in st.edges.iter().enumerate() {
                            assert!(raw.states[e.target as usize].det, "{text}: Q_D leaks");
                            for f in &st.edges[i + 1..] {
                                assert_eq!(bdd.and(e.guard, f.guard), FALSE, "{text}");
                            }
                        }
                    } else {
                        assert!(st.edges.iter().all(|e| e.marks == 0), "{text}: mark in Q_N");
                        assert!(st.eps.iter().all(|&t| raw.states[t as usize].det), "{text}");
                    }
                }
            }
        }
    }

    #[test]
    fn obligations_get_their_own_sets_unless_merged() {
        let (raw, _) = raw_of("G(a | F b) & G(c | F d) & G F e", false);
        assert_eq!(raw.num_sets, 3);
        let (raw, _) = raw_of("G(a | F b) & G(c | F d) & G F e", true);
        assert_eq!(raw.num_sets, 2);
    }
}
