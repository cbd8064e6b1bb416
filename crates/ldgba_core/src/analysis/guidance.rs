//! Parameter guidance from the paper's Theorem 1 (docs/learning.md): the r_acc/β ratio and the
//! discount γ its proof (Appendix A) needs for the optimum of the discounted objective to
//! satisfy the relaxed acceptance whenever some policy does.
//!
//! The proof leaves its constants implicit: a lower bound P̲ on reaching an accepting state
//! inside a recurrent class, the class sizes N_j and Ñ, the transient visits Δ·r, the return
//! time n̄ with probability p̄, the smallest violation entry V̲ = −w. We instantiate them in
//! two ways:
//!
//! * **worst case** over every policy of the product, from its size N, smallest transition
//!   probability p_min and largest cost w_max (N_j, Ñ, n̄ ≤ N; P̲, p̄ ≥ p_min^N; transient
//!   time ≤ N / p_min^N) — sound but astronomically conservative, hence given as log10;
//! * **witness**: from the induced chain of one given accepting policy π̄ (its recurrent
//!   classes, costs, hit probabilities and expected transient time), which is what the proof
//!   actually uses.
//!
//! The conditions are (15) r_acc·P̲ ≥ β·N_j²·w_rec, (18) r_acc > β·Ñ·w_rec, and (17)
//! m̄/(1 − γ^n̄) ≥ β·w_tr·E[transient time], with m̄ = p̄·(r_acc − β·Ñ·w_rec).

use super::chain::{expected_visits, stationary};
use super::error::AnalysisError;
use super::evaluate::induce;
use super::explicit::{explicit_product, product_start, DEFAULT_MAX_STATES};
use crate::learn::Policy;
use crate::product::{Product, RewardMode};
use std::fmt::Write;

/// Which condition decides a parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Binding {
    /// Eq. (15): the accepting reward must outweigh violations inside the recurrent class.
    RecurrentHit,
    /// Eq. (18): the accepting reward must outweigh the violation of every recurrent state.
    RecurrentMass,
    /// Nothing binds (no violation to outweigh).
    None,
}

/// Bounds for one instantiation of the proof's constants, in log10 where they overflow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// log10 of the r_acc/β that eq. (15) needs (−∞ when no violation is possible).
    pub ratio_hit_log10: f64,
    /// log10 of the r_acc/β that eq. (18) needs (strictly more is needed).
    pub ratio_mass_log10: f64,
    /// Which of the two is larger.
    pub binding: Binding,
    /// log10 of the largest 1 − γ eq. (17) allows at the current r_acc/β (+∞: any γ;
    /// −∞: no γ, the ratio is too small).
    pub gamma_gap_log10: f64,
}

impl Bounds {
    /// log10 of the r_acc/β needed (the larger of (15) and (18)).
    pub fn ratio_log10(&self) -> f64 {
        self.ratio_hit_log10.max(self.ratio_mass_log10)
    }

    /// Whether the current parameters meet these bounds.
    pub fn satisfied(&self, ratio: f64, gamma: f64) -> bool {
        let need = self.ratio_log10();
        let ratio_ok = need == f64::NEG_INFINITY || ratio.log10() > need;
        ratio_ok && (1.0 - gamma).log10() <= self.gamma_gap_log10
    }
}

/// Figures of a witness policy's induced chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    /// Probability that the witness satisfies the relaxed acceptance.
    pub p_accept: f64,
    /// Ñ: states in its accepting recurrent classes.
    pub recurrent_states: usize,
    /// Largest accepting recurrent class (N_j).
    pub largest_class: usize,
    /// P̲: smallest probability, over recurrent states, of an earning move within N_j steps.
    pub hit_probability: f64,
    /// Largest violation cost inside accepting recurrent classes (w_rec).
    pub recurrent_cost: u32,
    /// Largest violation cost on transient states (w_tr).
    pub transient_cost: u32,
    /// Expected number of steps before the chain settles in a recurrent class.
    pub transient_time: f64,
    /// Mean number of steps between earning moves in the worst accepting class.
    pub steps_between_rewards: f64,
    /// The bounds with these figures.
    pub bounds: Bounds,
}

/// Theorem 1 guidance for a product.
#[derive(Clone, Debug, PartialEq)]
pub struct Guidance {
    /// Reward scheme of the product.
    pub mode: RewardMode,
    /// N: reachable states of the product from the start.
    pub states: usize,
    /// Smallest positive transition probability.
    pub min_prob: f64,
    /// Largest violation cost of any reachable move.
    pub max_cost: u32,
    /// Number of acceptance sets.
    pub sets: u32,
    /// Accepting reward as the theorem sees it (r_acc; 1 − γ_B in multi-discount mode).
    pub r_acc: f64,
    /// Violation weight as the theorem sees it (β; β·(1 − γ_B) in multi-discount mode).
    pub beta: f64,
    /// The discount γ.
    pub gamma: f64,
    /// Worst-case bounds.
    pub worst_case: Bounds,
    /// Bounds from the witness policy, if one was given.
    pub witness: Option<Witness>,
}

/// Guidance for `product`; `witness`, an accepting policy of it, gives instance bounds.
pub fn guidance(product: &Product, witness: Option<&Policy>) -> Result<Guidance, AnalysisError> {
    let r = &product.reward;
    let (r_acc, beta) = match r.mode {
        RewardMode::Paper => (r.r_acc, r.beta),
        RewardMode::MultiDiscount | RewardMode::Lexicographic => {
            (1.0 - r.gamma_b, r.beta * (1.0 - r.gamma_b))
        }
    };
    let ratio = r_acc / beta;
    let m = explicit_product(product, &product_start(product), DEFAULT_MAX_STATES)?;
    let n = m.num_states() as f64;
    let min_prob = m
        .prob
        .iter()
        .copied()
        .filter(|&p| p > 0.0)
        .fold(1.0, f64::min);
    let max_cost = m.cost.iter().copied().max().unwrap_or(0);
    let lp = min_prob.log10();
    let lw = (max_cost as f64).log10();
    // Worst case: P̲ = p̄ ≥ p_min^N, N_j = Ñ = n̄ = N, transient time ≤ N / p_min^N.
    let worst_case = bounds(
        ratio,
        beta,
        BoundInputs {
            hit_log10: n * lp,
            class_log10: n.log10(),
            mass_log10: n.log10(),
            cost_rec_log10: lw,
            cost_tr_log10: lw,
            transient_log10: n.log10() - n * lp,
            return_steps: n,
        },
    );
    let witness = match witness {
        Some(w) => Some(witness_figures(product, w, ratio, beta)?),
        None => None,
    };
    Ok(Guidance {
        mode: r.mode,
        states: m.num_states(),
        min_prob,
        max_cost,
        sets: product.automaton.num_sets,
        r_acc,
        beta,
        gamma: r.gamma,
        worst_case,
        witness,
    })
}

/// The proof's constants, in log10 (−∞ for zero).
struct BoundInputs {
    hit_log10: f64,
    class_log10: f64,
    mass_log10: f64,
    cost_rec_log10: f64,
    cost_tr_log10: f64,
    transient_log10: f64,
    return_steps: f64,
}

fn bounds(ratio: f64, beta: f64, b: BoundInputs) -> Bounds {
    let hit = 2.0 * b.class_log10 + b.cost_rec_log10 - b.hit_log10;
    let mass = b.mass_log10 + b.cost_rec_log10;
    let binding = if hit == f64::NEG_INFINITY && mass == f64::NEG_INFINITY {
        Binding::None
    } else if hit >= mass {
        Binding::RecurrentHit
    } else {
        Binding::RecurrentMass
    };
    // (17): 1 − γ^n̄ ≤ m̄ / (β w_tr T); with 1 − γ^n̄ ≤ n̄ (1 − γ) it suffices that
    // 1 − γ ≤ p̄ (r_acc/β − Ñ w_rec) / (n̄ w_tr T), in units where β = 1.
    let excess = ratio - 10f64.powf(mass);
    let gamma_gap_log10 = if beta == 0.0 || b.cost_tr_log10 == f64::NEG_INFINITY {
        f64::INFINITY
    } else if excess <= 0.0 {
        f64::NEG_INFINITY
    } else {
        b.hit_log10 + excess.log10() - b.return_steps.log10() - b.cost_tr_log10 - b.transient_log10
    };
    Bounds {
        ratio_hit_log10: hit,
        ratio_mass_log10: mass,
        binding,
        gamma_gap_log10,
    }
}

/// Of one accepting recurrent class: the least probability, over its states, of an earning
/// move within |class| steps, and the mean number of steps between earning moves.
fn class_figures(g: &super::evaluate::Induced, group: &[u32]) -> (f64, f64) {
    // h_k(x): probability of an earning move within k steps, for k up to N_j.
    let local: rustc_hash::FxHashMap<usize, usize> = group
        .iter()
        .enumerate()
        .map(|(i, &x)| (x as usize, i))
        .collect();
    let mut h = vec![0.0f64; group.len()];
    let mut next = h.clone();
    for _ in 0..group.len() {
        for (i, &x) in group.iter().enumerate() {
            let x = x as usize;
            next[i] = if g.earned[x] {
                1.0
            } else {
                g.chain.succ(x).map(|(t, p)| p * h[local[&t]]).sum()
            };
        }
        std::mem::swap(&mut h, &mut next);
    }
    let (pi, _) = stationary(&g.chain, group, 1e-12, 1_000_000);
    let rate: f64 = group
        .iter()
        .zip(&pi)
        .filter(|(&x, _)| g.earned[x as usize])
        .map(|(_, &w)| w)
        .sum();
    let between = if rate > 0.0 {
        1.0 / rate
    } else {
        f64::INFINITY
    };
    (h.iter().copied().fold(1.0, f64::min), between)
}

fn witness_figures(
    product: &Product,
    policy: &Policy,
    ratio: f64,
    beta: f64,
) -> Result<Witness, AnalysisError> {
    if !policy.product.same_task(product) {
        return Err(AnalysisError::Mismatch(
            "the witness policy belongs to another product".into(),
        ));
    }
    let g = induce(policy, DEFAULT_MAX_STATES)?;
    let n = g.ids.len();
    let (comp, members) = g.chain.components();
    let all = product.all_sets();
    let mut recurrent = vec![false; n];
    let mut accepting_mass = 0usize;
    let mut largest = 0usize;
    let mut p_hit = 1.0f64;
    let mut w_rec = 0u32;
    let mut between = 0.0f64;
    for group in &members {
        let c = comp[group[0] as usize];
        let closed = group
            .iter()
            .all(|&x| g.chain.succ(x as usize).all(|(t, _)| comp[t] == c));
        let has_move = g.chain.succ(group[0] as usize).next().is_some();
        if !closed || !has_move {
            continue;
        }
        for &x in group {
            recurrent[x as usize] = true;
        }
        let marks = group.iter().fold(0, |m, &x| m | g.marks[x as usize]);
        if marks & all != all {
            continue;
        }
        accepting_mass += group.len();
        largest = largest.max(group.len());
        w_rec = w_rec.max(group.iter().map(|&x| g.cost[x as usize]).max().unwrap_or(0));
        let (hit, gap) = class_figures(&g, group);
        p_hit = p_hit.min(hit);
        between = between.max(gap);
    }
    let transient: Vec<bool> = recurrent.iter().map(|&r| !r).collect();
    let (visits, _) = expected_visits(
        &g.chain.reversed(),
        &members,
        &transient,
        &g.mu,
        1e-12,
        1_000_000,
    );
    let transient_time: f64 = (0..n)
        .filter(|&x| transient[x])
        .map(|x| visits[x])
        .sum::<f64>()
        .max(0.0)
        + 0.0;
    let w_tr = (0..n)
        .filter(|&x| transient[x])
        .map(|x| g.cost[x])
        .max()
        .unwrap_or(0);
    let p_accept = super::evaluate::evaluate(policy)?.p_accept;
    let lg = |x: f64| x.log10();
    let bounds = bounds(
        ratio,
        beta,
        BoundInputs {
            hit_log10: lg(p_hit),
            class_log10: lg(largest as f64),
            mass_log10: lg(accepting_mass as f64),
            cost_rec_log10: lg(w_rec as f64),
            cost_tr_log10: lg(w_tr as f64),
            transient_log10: lg(transient_time.max(1.0)),
            return_steps: largest.max(1) as f64,
        },
    );
    Ok(Witness {
        p_accept,
        recurrent_states: accepting_mass,
        largest_class: largest,
        hit_probability: p_hit,
        recurrent_cost: w_rec,
        transient_cost: w_tr,
        transient_time,
        steps_between_rewards: between,
        bounds,
    })
}

/// `10^x` for display, or the exponent when it would overflow.
fn show_pow(x: f64) -> String {
    if x == f64::NEG_INFINITY {
        "0".into()
    } else if x == f64::INFINITY {
        "∞".into()
    } else if x.abs() < 12.0 {
        format!("{:.4}", 10f64.powf(x))
    } else {
        format!("10^{x:.1}")
    }
}

fn show_gamma(gap: f64) -> String {
    if gap == f64::INFINITY {
        "any γ".into()
    } else if gap == f64::NEG_INFINITY {
        "no γ (raise r_acc/β first)".into()
    } else if gap > -12.0 {
        format!("γ ≥ {:.12}", 1.0 - 10f64.powf(gap))
    } else {
        format!("1 − γ ≤ 10^{gap:.1}")
    }
}

fn describe(s: &mut String, b: &Bounds, ratio: f64, gamma: f64) {
    let _ = writeln!(
        s,
        "  r_acc/β ≥ {} by eq. (15), > {} by eq. (18): {} binds; {}",
        show_pow(b.ratio_hit_log10),
        show_pow(b.ratio_mass_log10),
        match b.binding {
            Binding::RecurrentHit => "(15) reaching an accepting state inside the class",
            Binding::RecurrentMass => "(18) the violation summed over recurrent states",
            Binding::None => "nothing",
        },
        show_gamma(b.gamma_gap_log10),
    );
    let _ = writeln!(
        s,
        "  current r_acc/β = {ratio:.4}, γ = {gamma}: {}",
        if b.satisfied(ratio, gamma) {
            "meets these bounds"
        } else {
            "does not meet these bounds"
        }
    );
}

impl Guidance {
    /// The current r_acc/β.
    pub fn ratio(&self) -> f64 {
        self.r_acc / self.beta
    }

    /// A human-readable account of the bounds and which one binds.
    pub fn explain(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Theorem 1 guidance: {} reachable product states, smallest transition probability \
             {}, largest violation cost {}, {} acceptance sets.",
            self.states, self.min_prob, self.max_cost, self.sets
        );
        if self.mode != RewardMode::Paper {
            let _ = writeln!(
                s,
                "Reward mode multi-discount: read as r_acc = 1 − γ_B = {}, β = β·(1 − γ_B) = {}, \
                 so r_acc/β = 1/β; the proof covers one discount γ, not the γ_B of earning moves.",
                self.r_acc, self.beta
            );
        }
        let _ = writeln!(
            s,
            "Worst case over all policies (N_j, Ñ, n̄ ≤ N; P̲, p̄ ≥ p_min^N):"
        );
        describe(&mut s, &self.worst_case, self.ratio(), self.gamma);
        match &self.witness {
            Some(w) => {
                let _ = writeln!(
                    s,
                    "Witness policy (relaxed acceptance with probability {:.6}): {} recurrent \
                     accepting states, largest class {}, P̲ = {:.3e}, cost inside {} and on the \
                     way {}, {:.1} transient steps, an earning move every {:.1} steps:",
                    w.p_accept,
                    w.recurrent_states,
                    w.largest_class,
                    w.hit_probability,
                    w.recurrent_cost,
                    w.transient_cost,
                    w.transient_time,
                    w.steps_between_rewards
                );
                describe(&mut s, &w.bounds, self.ratio(), self.gamma);
                if w.recurrent_cost == 0 && w.transient_cost == 0 {
                    let _ = writeln!(
                        s,
                        "  The witness never violates: the theorem holds for every r_acc > 0, \
                         β ≥ 0 and γ."
                    );
                }
            }
            None => {
                let _ = writeln!(
                    s,
                    "Give a witness policy (one that meets the relaxed acceptance, e.g. the \
                     feasibility scheduler) for bounds of this instance."
                );
            }
        }
        let _ = writeln!(
            s,
            "A larger β lowers violations but needs a larger r_acc/β ratio (the paper: \
             \"a great value of β is preferred\" within these bounds)."
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_case_bounds_grow_with_size_and_rarity() {
        let small = bounds(
            10.0,
            1.0,
            BoundInputs {
                hit_log10: 2.0 * 0.5f64.log10(),
                class_log10: 2f64.log10(),
                mass_log10: 2f64.log10(),
                cost_rec_log10: 0.0,
                cost_tr_log10: 0.0,
                transient_log10: 1.0,
                return_steps: 2.0,
            },
        );
        // (15): N_j² w / P̲ = 4 / 0.25 = 16 > (18): Ñ w = 2.
        assert!((small.ratio_hit_log10 - 16f64.log10()).abs() < 1e-12);
        assert!((small.ratio_mass_log10 - 2f64.log10()).abs() < 1e-12);
        assert_eq!(small.binding, Binding::RecurrentHit);
        assert!(!small.satisfied(10.0, 0.99));
        assert!(small.satisfied(20.0, 1.0 - 1e-9));
        // Ratio below (18): no γ helps.
        let low = bounds(
            1.0,
            1.0,
            BoundInputs {
                hit_log10: 0.0,
                class_log10: 0.0,
                mass_log10: 2f64.log10(),
                cost_rec_log10: 0.0,
                cost_tr_log10: 0.0,
                transient_log10: 0.0,
                return_steps: 1.0,
            },
        );
        assert_eq!(low.gamma_gap_log10, f64::NEG_INFINITY);
    }
}
