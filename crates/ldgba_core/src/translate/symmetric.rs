//! The symmetric LDGBA construction of Esparza, Křetínský and Sickert (J. ACM 2020).
//!
//! Initial part: states are unfolded formulas up to propositional equivalence, stepped by the
//! after-function. From states of non-transient SCCs the automaton may jump, for each guess
//! (X, Y) of μ-subformulas true infinitely often and ν-subformulas true almost always, into a
//! deterministic accepting part that checks the master theorem's three conditions: a safety
//! monitor for `q[X]_ν ∧ ⋀_{ψ∈Y} G(ψ[X]_ν)` and one GF-monitor per `ψ ∈ X` for
//! `GF(ψ[Y]_μ)`, each monitor with its own acceptance set.

use super::bdd::{Ref, FALSE};
use super::common::{self, gf_body, pick, GfMonitors, Skeleton, MAX_GUESS_ATOMS};
use super::ctx::Ctx;
use super::raw::Raw;
use super::TranslateError;
use crate::ltl::{FId, Node};
use rustc_hash::FxHashMap;

/// Key of an accepting-part state: the safety monitor and the GF monitors `(current, reset)`.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
struct AccKey {
    safety: Ref,
    monitors: Vec<(Ref, Ref)>,
    /// With round-robin monitors: which multi-state monitor is active.
    turn: u32,
}

impl common::AccKey for AccKey {
    fn safety(q: Ref) -> Self {
        AccKey {
            safety: q,
            monitors: vec![],
            turn: 0,
        }
    }

    fn own_sets(&self) -> u32 {
        self.monitors.len() as u32
    }
}

struct Builder<'c, 'a> {
    c: &'c mut Ctx<'a>,
    sk: Skeleton<AccKey>,
    gf: GfMonitors,
}

/// Build the LDGBA of an NNF formula; marks are final (`num_sets` sets, at least one).
///
/// With `round_robin`, GF-monitors that need more than one state run one at a time (each
/// still marks its own set), which keeps the accepting part linear instead of a product.
pub fn build(
    c: &mut Ctx,
    f: FId,
    max_states: usize,
    round_robin: bool,
) -> Result<Raw, TranslateError> {
    let mut b = Builder {
        c,
        sk: Skeleton::new(max_states),
        gf: GfMonitors::new(round_robin),
    };
    b.sk.explore_initial(b.c, f)?;
    for (q, i) in b.sk.jump_sources(b.c) {
        let targets = b.jumps(q)?;
        b.sk.set_jumps(i, targets);
    }
    b.explore_accepting()?;
    b.sk.resolve_marks()?;
    Ok(b.sk.raw)
}

impl Builder<'_, '_> {
    /// One accepting-part state per useful guess (X, Y) at state `q`.
    fn jumps(&mut self, q: Ref) -> Result<Vec<u32>, TranslateError> {
        let (xc, yc) = self.c.candidates(q);
        if xc.len() + yc.len() > MAX_GUESS_ATOMS {
            return Err(self.sk.limit());
        }
        let ycg: Vec<FId> = yc
            .iter()
            .copied()
            .filter(|&g| matches!(self.c.arena.node(g), Node::Globally(_)))
            .collect();
        let mut out = Vec::new();
        for xmask in 0u32..(1 << xc.len()) {
            let xs: Vec<FId> = pick(&xc, xmask);
            'guess: for ymask in 0u32..(1 << yc.len()) {
                self.sk.check_work(self.c)?;
                let ys: Vec<FId> = pick(&yc, ymask);
                let gfalse: Vec<FId> = ycg
                    .iter()
                    .copied()
                    .filter(|g| ys.binary_search(g).is_err())
                    .collect();
                let mut nu_memo = FxHashMap::default();
                let mut safety = self
                    .c
                    .map_atoms(q, |c, a| c.rewrite_nu(a, &xs, &gfalse, &mut nu_memo));
                if safety == FALSE {
                    continue 'guess;
                }
                for &psi in &ys {
                    let body = self.c.rewrite_nu(psi, &xs, &gfalse, &mut nu_memo);
                    let g = self.c.arena.globally(body);
                    let u = self.c.unfold(g);
                    safety = self.c.bdd.and(safety, u);
                    if safety == FALSE {
                        continue 'guess;
                    }
                }
                let mut mu_memo = FxHashMap::default();
                let mut monitors = Vec::new();
                for &psi in &xs {
                    let c = self.c.rewrite_mu(psi, &ys, &mut mu_memo);
                    let c = gf_body(self.c.arena, c);
                    if c == self.c.arena.ff() {
                        continue 'guess;
                    }
                    if c == self.c.arena.tt() {
                        continue;
                    }
                    let fc = self.c.arena.finally(c);
                    let reset = self.c.unfold(fc);
                    monitors.push((reset, reset));
                }
                monitors.sort_unstable();
                monitors.dedup();
                let t = self.sk.acc_state(AccKey {
                    safety,
                    monitors,
                    turn: 0,
                })?;
                out.push(t);
            }
        }
        Ok(out)
    }

    fn explore_accepting(&mut self) -> Result<(), TranslateError> {
        let mut i = 0usize;
        while i < self.sk.raw.states.len() {
            let Some(key) = self.sk.keys[i].clone() else {
                i += 1;
                continue;
            };
            self.sk.check_work(self.c)?;
            let mut fs = vec![key.safety];
            fs.extend(key.monitors.iter().map(|m| m.0));
            let mut edges = Vec::new();
            for (guard, res) in self.c.split_many(&fs) {
                let safety = self.c.successor(res[0]);
                if safety == FALSE {
                    continue;
                }
                let Some((monitors, marks, turn)) =
                    self.gf.step(self.c, &key.monitors, &res[1..], key.turn, 0)
                else {
                    continue;
                };
                let t = self.sk.acc_state(AccKey {
                    safety,
                    monitors,
                    turn,
                })?;
                Raw::add_edge(&mut self.c.bdd, &mut edges, guard, t, marks);
            }
            self.sk.raw.states[i].edges = edges;
            i += 1;
        }
        Ok(())
    }
}
