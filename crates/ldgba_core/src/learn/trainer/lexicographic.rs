//! The lexicographic reward's learner (docs/objective.md): a satisfaction table on the real
//! moves and the multi-discount table, updated from the same step; the action taken greedily
//! is the best of the second among the near-best of the first (Gábor et al., ICML 1998).
//!
//! Both tables share the visit count and learning rate. Per state the trainer caches the
//! satisfaction max (`vsat`, `asat`) and the lexicographic best (`vmax`, `amax`), and
//! rescans a row only when an update can change which actions are near-best.

use super::{Trainer, Update};
use crate::product::{Moved, Product};
use rand::Rng;

impl Trainer {
    /// Target of the satisfaction table for a move into product state `x2` (row `off2`,
    /// `len2` actions).
    ///
    /// It backs up the satisfaction value of the action the policy takes in `x2` (the
    /// lexicographic best), not the row's max (Gábor et al.): a max backup makes a
    /// self-loop's estimate the running maximum of its neighbours' noise, which then outranks
    /// every real way out by more than the tolerance (docs/objective.md, "Learning it").
    #[inline]
    pub(super) fn sat_target(
        &self,
        p: &Product,
        mv: &Moved,
        (x2, off2, len2): (u32, usize, u32),
    ) -> f64 {
        let (r, d) = p.reward.satisfaction(mv.round, mv.cost, mv.terminal);
        if d == 0.0 || len2 == 0 {
            // Dead ends are never updated: their value stays 0.
            r
        } else {
            r + d * self.q_sat[off2 + self.amax[x2 as usize] as usize]
        }
    }

    /// One update of both tables and of the row's cached best actions.
    #[inline]
    pub(super) fn update_lex<R: Rng>(
        &mut self,
        p: &Product,
        up: Update,
        standard: bool,
        rng: &mut R,
    ) {
        let Update {
            x,
            off,
            len,
            u,
            target,
            sat_target,
        } = up;
        let i = off + u as usize;
        let a = self.visit(i);
        let v = self.q[i] + a * (target - self.q[i]);
        let s = self.q_sat[i] + a * (sat_target - self.q_sat[i]);
        self.q[i] = v;
        self.q_sat[i] = s;
        let xi = x as usize;
        let tol = self.cfg.sat_tolerance;
        let old = self.vsat[xi];
        if s > old || (s == old && self.asat[xi] == u) {
            self.vsat[xi] = s;
            self.asat[xi] = u;
            let best = self.amax[xi];
            if u == best {
                if v >= self.vmax[xi] {
                    self.vmax[xi] = v;
                    return;
                }
            } else if self.q_sat[off + best as usize] >= s - tol {
                // The threshold rose but the best stays near-best: only `u` can overtake it.
                if v > self.vmax[xi] {
                    self.vmax[xi] = v;
                    self.amax[xi] = u;
                }
                return;
            }
        } else if self.asat[xi] != u {
            let near = s >= old - tol;
            if u == self.amax[xi] {
                if near && v >= self.vmax[xi] {
                    self.vmax[xi] = v;
                    return;
                }
            } else {
                if near && v > self.vmax[xi] {
                    self.vmax[xi] = v;
                    self.amax[xi] = u;
                }
                return;
            }
        }
        self.rescan_lex(p, x, off, len, standard, rng);
    }

    /// Recompute the satisfaction max and the lexicographic best of row `x`.
    fn rescan_lex<R: Rng>(
        &mut self,
        p: &Product,
        x: u32,
        off: usize,
        len: u32,
        standard: bool,
        rng: &mut R,
    ) {
        let end = off + len as usize;
        let (row_sat, row_q) = (&self.q_sat[off..end], &self.q[off..end]);
        let tol = self.cfg.sat_tolerance;
        let (b, sat_best) = lex_argmax(p, x, row_sat, row_q, tol, standard, rng);
        let xi = x as usize;
        self.amax[xi] = b;
        self.vmax[xi] = row_q[b as usize];
        self.asat[xi] = sat_best;
        self.vsat[xi] = row_sat[sat_best as usize];
    }
}

/// The lexicographic greedy action of a row: among the allowed actions whose satisfaction
/// value is within `tol` of the row's best, one with the largest second value (ties
/// uniformly at random); also returns an action with the best satisfaction value.
pub(crate) fn lex_argmax<R: Rng>(
    p: &Product,
    x: u32,
    row_sat: &[f64],
    row_q: &[f64],
    tol: f64,
    standard: bool,
    rng: &mut R,
) -> (u32, u32) {
    let rows = (row_sat, row_q);
    if standard {
        lex_argmax_over(rows, || p.free_actions(x), tol, rng)
    } else {
        lex_argmax_over(rows, || 0..row_q.len() as u32, tol, rng)
    }
}

/// [`lex_argmax`] over the actions `actions` yields (increasing, the same each call).
fn lex_argmax_over<I, R>(
    (row_sat, row_q): (&[f64], &[f64]),
    actions: impl Fn() -> I,
    tol: f64,
    rng: &mut R,
) -> (u32, u32)
where
    I: Iterator<Item = u32>,
    R: Rng,
{
    let (mut top, mut sat_arg) = (f64::NEG_INFINITY, 0u32);
    for u in actions() {
        if row_sat[u as usize] > top {
            (top, sat_arg) = (row_sat[u as usize], u);
        }
    }
    // The best second value among the near-best actions: the single-table rule on them.
    let near = |u: u32| row_sat[u as usize] >= top - tol;
    let arg = super::argmax_over(row_q, || actions().filter(|&u| near(u)), rng);
    (arg, sat_arg)
}
