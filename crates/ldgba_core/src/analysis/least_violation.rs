//! The exact least-violation optimum of the paper's Problem 2 (docs/objective.md): on the
//! relaxed product, first the maximal probability of relaxed acceptance, then, among the
//! policies attaining it, the least expected long-run average violation cost — the infimum
//! over all (history-dependent) policies — and a memoryless policy that attains it where one
//! does.
//!
//! The standard construction: the maximal end components (MECs) of the product; in each, its
//! minimal gain g(M) of the violation cost ([`min_gain`]: a MEC is communicating, so g(M) is
//! one number, and a run may stay in an accepting MEC seeing every set ever more rarely at
//! no extra cost); the maximal probability v of reaching the accepting MECs
//! ([`max_reachability`]); then the MEC quotient (each MEC one node, with its leaving
//! choices and a "stop" that stays for good at cost g(M), allowed where M accepts or v = 0),
//! restricted to the choices that keep v. The quotient has no end component, so every
//! policy stops almost surely, keeping v keeps the acceptance probability, and the least
//! expected stop cost (interval iteration, bounds from both sides) is the least violation.

use super::error::AnalysisError;
use super::evaluate::evaluate;
use super::explicit::{explicit_product, product_start, ExplicitModel, DEFAULT_MAX_STATES};
use super::least_violation_policy::build_policy;
use super::mean_payoff::{min_gain, Gain};
use super::mec::{mec_decomposition, Mec};
use super::reach::{max_reachability, Reachability, DEFAULT_EPSILON};
use crate::learn::Policy;
use crate::product::{Product, ProductMode};
use std::sync::Arc;

/// Parameters of the least-violation analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeastViolationOptions {
    /// Precision of the acceptance probability: its bounds are at most 2ε apart.
    pub epsilon: f64,
    /// Precision of each MEC's gain and of the least violation: bounds at most this apart.
    pub tolerance: f64,
    /// Cap on the sweeps of each iteration; hitting it is an error.
    pub max_sweeps: usize,
    /// Cap on the number of product states.
    pub max_states: usize,
}

impl Default for LeastViolationOptions {
    fn default() -> Self {
        LeastViolationOptions {
            epsilon: DEFAULT_EPSILON,
            tolerance: 1e-10,
            max_sweeps: 1_000_000,
            max_states: DEFAULT_MAX_STATES,
        }
    }
}

/// The least-violation optimum from the product's start distribution.
#[derive(Clone, Debug)]
pub struct LeastViolation {
    /// Maximal probability of relaxed acceptance (midpoint of the bounds).
    pub p_accept: f64,
    /// Its lower and upper bounds.
    pub p_accept_bounds: (f64, f64),
    /// Least expected long-run average violation cost per step among the policies that
    /// attain `p_accept` (midpoint of the bounds).
    pub violation_rate: f64,
    /// Its lower and upper bounds.
    pub violation_bounds: (f64, f64),
    /// Largest gap between bounds of any stage (the MEC gains, the least violation).
    pub residual: f64,
    /// Whether a memoryless policy of the product attains both figures, as shown by
    /// `policy` (decided with reduced costs to 1e-7 and confirmed by its exact evaluation
    /// within 1e-6; `false` means none was found, see docs/objective.md).
    pub memoryless: bool,
    /// A memoryless policy that attains `p_accept`, and `violation_rate` where
    /// `memoryless`; elsewhere it sees every set of its accepting MECs at a higher rate.
    pub policy: Policy,
    /// Exact acceptance probability of `policy` ([`evaluate`]).
    pub policy_p_accept: f64,
    /// Exact violation rate of `policy`.
    pub policy_violation_rate: f64,
    /// Reachable product states.
    pub product_states: usize,
    /// MECs of the reachable product.
    pub mecs: usize,
    /// Accepting MECs among them.
    pub accepting_mecs: usize,
    /// Sweeps of all iterations.
    pub sweeps: usize,
}

/// No MEC, no choice.
pub(super) const NONE: u32 = u32::MAX;

/// The MECs with their acceptance, gains and the gain-optimal choices.
pub(super) struct Components {
    pub mecs: Vec<Mec>,
    pub of: Vec<u32>,
    pub accepting: Vec<bool>,
    gains: Vec<Gain>,
    /// Per model choice: internal to its MEC.
    pub internal: Vec<bool>,
    /// Per model choice: internal and gain-optimal.
    pub optimal: Vec<bool>,
}

fn components(
    p: &Product,
    m: &ExplicitModel,
    opts: &LeastViolationOptions,
) -> Result<Components, AnalysisError> {
    let n = m.num_states();
    let mecs = mec_decomposition(m, None);
    let inf = m.accept.first().map_or(0, |a| a.1);
    let mut of = vec![NONE; n];
    let mut internal = vec![false; m.num_choices()];
    let mut optimal = vec![false; m.num_choices()];
    let mut accepting = Vec::with_capacity(mecs.len());
    let mut gains = Vec::with_capacity(mecs.len());
    let mut local = vec![0u32; n];
    for (k, e) in mecs.iter().enumerate() {
        for &x in &e.states {
            of[x as usize] = k as u32;
        }
        // A hard-task violation ends the run unaccepted (as `evaluate` reads it).
        let terminal = e.states.iter().any(|&x| p.is_terminal(m.ids[x as usize]));
        accepting.push(!terminal && e.is_accepting(inf));
        let g = min_gain(m, e, &mut local, opts.tolerance, opts.max_sweeps)?;
        for (&c, &o) in e.choices.iter().zip(&g.optimal) {
            internal[c as usize] = true;
            optimal[c as usize] = o;
        }
        gains.push(g);
    }
    Ok(Components {
        mecs,
        of,
        accepting,
        gains,
        internal,
        optimal,
    })
}

/// The MEC quotient restricted to the choices that keep the acceptance probability.
pub(super) struct Quotient {
    pub node: Vec<u32>,
    /// Per node: bounds of the stop cost (+∞ where stopping is not allowed).
    pub stop: Vec<(f64, f64)>,
    start: Vec<u32>,
    exits: Vec<u32>,
}

/// Whether choice `c` of state `x` keeps the maximal acceptance probability (exactly where
/// graph analysis decides it, else its upper bound reaches the state's lower bound).
fn keeps(m: &ExplicitModel, r: &Reachability, x: usize, c: usize) -> bool {
    if r.prob0[x] {
        return true;
    }
    if r.prob1[x] {
        return m.targets(c).iter().all(|&t| r.prob1[t as usize]);
    }
    let up: f64 = m.successors(c).map(|(t, p)| p * r.upper[t as usize]).sum();
    up + 1e-12 >= r.lower[x]
}

impl Quotient {
    fn of(m: &ExplicitModel, comp: &Components, r: &Reachability) -> Quotient {
        let k = comp.mecs.len();
        let mut node = comp.of.clone();
        let mut next = k as u32;
        for v in node.iter_mut().filter(|v| **v == NONE) {
            *v = next;
            next += 1;
        }
        let nodes = next as usize;
        let mut stop = vec![(f64::INFINITY, f64::INFINITY); nodes];
        for (i, g) in comp.gains.iter().enumerate() {
            if comp.accepting[i] || r.prob0[comp.mecs[i].states[0] as usize] {
                stop[i] = (g.lower, g.upper);
            }
        }
        let mut per: Vec<Vec<u32>> = vec![Vec::new(); nodes];
        for (x, &b) in node.iter().enumerate() {
            let b = b as usize;
            if b >= k && m.choices(x as u32).is_empty() {
                stop[b] = (0.0, 0.0); // a deadlock: the run stops, unaccepted, at no cost
            }
            let leaving = m.choices(x as u32).filter(|&c| !comp.internal[c]);
            per[b].extend(leaving.filter(|&c| keeps(m, r, x, c)).map(|c| c as u32));
        }
        // Rounding could leave a node without an action: then its leaving choices all stay.
        for (x, &b) in node.iter().enumerate() {
            let b = b as usize;
            if per[b].is_empty() && stop[b].0.is_infinite() {
                let leaving = m.choices(x as u32).filter(|&c| !comp.internal[c]);
                per[b].extend(leaving.map(|c| c as u32));
            }
        }
        let mut start = vec![0u32];
        let mut exits = Vec::new();
        for list in per {
            exits.extend(list);
            start.push(exits.len() as u32);
        }
        Quotient {
            node,
            stop,
            start,
            exits,
        }
    }

    pub fn exits_of(&self, b: usize) -> &[u32] {
        &self.exits[self.start[b] as usize..self.start[b + 1] as usize]
    }

    /// Σ p J(node of successor) of choice `c`.
    pub fn eval(&self, m: &ExplicitModel, c: u32, j: &[f64]) -> f64 {
        m.successors(c as usize)
            .map(|(t, p)| p * j[self.node[t as usize] as usize])
            .sum()
    }

    /// Interval iteration of the least expected stop cost: `(lower, upper, sweeps)`.
    fn iterate(
        &self,
        m: &ExplicitModel,
        tol: f64,
        max_sweeps: usize,
    ) -> Result<(Vec<f64>, Vec<f64>, usize), AnalysisError> {
        let nodes = self.stop.len();
        let top = self
            .stop
            .iter()
            .map(|s| s.1)
            .filter(|s| s.is_finite())
            .fold(0.0, f64::max);
        let (mut lo, mut hi) = (vec![0.0; nodes], vec![top; nodes]);
        for sweeps in 1..=max_sweeps {
            let mut gap = 0.0f64;
            for b in 0..nodes {
                let (mut bl, mut bh) = self.stop[b];
                for &c in self.exits_of(b) {
                    bl = bl.min(self.eval(m, c, &lo));
                    bh = bh.min(self.eval(m, c, &hi));
                }
                // Bounds only ever tighten: keeps them sound under rounding.
                lo[b] = lo[b].max(bl.min(top));
                hi[b] = hi[b].min(bh).max(lo[b]);
                gap = gap.max(hi[b] - lo[b]);
            }
            if gap <= tol {
                return Ok((lo, hi, sweeps));
            }
        }
        Err(AnalysisError::NotConverged(format!(
            "the least violation over {nodes} quotient nodes after {max_sweeps} sweeps"
        )))
    }
}

/// The exact least-violation optimum of a product, from its start distribution.
///
/// Needs a generalized Büchi reading of the acceptance with a frontier (modes `relaxed`
/// and `standard`, or `plain` with at most one set), so that a memoryless policy can see
/// every set.
pub fn least_violation(
    product: &Arc<Product>,
    opts: &LeastViolationOptions,
) -> Result<LeastViolation, AnalysisError> {
    let p = &**product;
    if p.mode == ProductMode::Rabin || (p.mode == ProductMode::PlainLdgba && p.all_sets() > 1) {
        return Err(AnalysisError::Mismatch(
            "the least violation needs a generalized Büchi product with a frontier \
             (mode relaxed or standard)"
                .into(),
        ));
    }
    let start = product_start(p);
    let m = explicit_product(p, &start, opts.max_states)?;
    let comp = components(p, &m, opts)?;
    let target: Vec<bool> = (0..m.num_states())
        .map(|x| comp.of[x] != NONE && comp.accepting[comp.of[x] as usize])
        .collect();
    let r = max_reachability(&m, &target, opts.epsilon, opts.max_sweeps);
    if !r.converged {
        return Err(AnalysisError::NotConverged(format!(
            "the maximal acceptance probability after {} sweeps",
            r.sweeps
        )));
    }
    let q = Quotient::of(&m, &comp, &r);
    let (lo, hi, q_sweeps) = q.iterate(&m, opts.tolerance, opts.max_sweeps)?;
    let at_start =
        |f: &dyn Fn(u32) -> f64| -> f64 { m.initial.iter().map(|&(x, w)| w * f(x)).sum() };
    let p_lo = at_start(&|x| r.lower[x as usize]);
    let p_hi = at_start(&|x| r.upper[x as usize]);
    let v_lo = at_start(&|x| lo[q.node[x as usize] as usize]);
    let v_hi = at_start(&|x| hi[q.node[x as usize] as usize]);
    let (policy, in_w) = build_policy(product, &m, &comp, &q, (&lo, &hi), opts.tolerance);
    let ev = evaluate(&policy)?;
    let violation_rate = 0.5 * (v_lo + v_hi);
    let p_accept = 0.5 * (p_lo + p_hi);
    let memoryless = m
        .initial
        .iter()
        .all(|&(x, _)| in_w[q.node[x as usize] as usize])
        && (ev.violation_rate - violation_rate).abs() <= 1e-6
        && ev.p_accept >= p_accept - 1e-6;
    let gain_gap = comp
        .gains
        .iter()
        .map(|g| g.upper - g.lower)
        .fold(0.0, f64::max);
    Ok(LeastViolation {
        p_accept,
        p_accept_bounds: (p_lo, p_hi),
        violation_rate,
        violation_bounds: (v_lo, v_hi),
        residual: gain_gap.max(v_hi - v_lo),
        memoryless,
        policy,
        policy_p_accept: ev.p_accept,
        policy_violation_rate: ev.violation_rate,
        product_states: m.num_states(),
        mecs: comp.mecs.len(),
        accepting_mecs: comp.accepting.iter().filter(|&&a| a).count(),
        sweeps: r.sweeps + q_sweeps + comp.gains.iter().map(|g| g.sweeps).sum::<usize>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mdp::{Choice, Mdp, Transition};
    use crate::product::{RewardConfig, DEFAULT_MAX_PAIRS};
    use crate::{translate, TranslateOptions};

    /// `a` (labelled a) moves to `o` with 0.5 or stays; `o` (no label) goes back; with
    /// `free`, `o` may also stay.
    fn bounce(free: bool) -> Mdp {
        let to = |t: &[(u32, f64)], action| Choice {
            action,
            transitions: t
                .iter()
                .map(|&(next, prob)| Transition { next, prob })
                .collect(),
        };
        let mut o = vec![to(&[(0, 1.0)], 0)];
        if free {
            o.push(to(&[(1, 1.0)], 1));
        }
        Mdp::new(
            vec!["a".into()],
            vec!["a".into(), "o".into()],
            vec!["go".into(), "stay".into()],
            vec![vec![to(&[(0, 0.5), (1, 0.5)], 0)], o],
            vec![vec![(1, 1.0)], vec![(0, 1.0)]],
            0,
        )
    }

    fn product(mdp: &Mdp, f: &str) -> Arc<Product> {
        let aut = translate(f, &TranslateOptions::default()).unwrap();
        let p = Product::new(
            mdp,
            &aut,
            ProductMode::Relaxed,
            RewardConfig::default(),
            DEFAULT_MAX_PAIRS,
        );
        Arc::new(p.unwrap())
    }

    #[test]
    fn forced_violations_a_third_of_the_time() {
        // `G a`: every step from `o` fakes `a`; o is a third of the stationary mass.
        let p = product(&bounce(false), "G a");
        let lv = least_violation(&p, &LeastViolationOptions::default()).unwrap();
        // The cost of faking `a` from `o` is the cheapest cost of `o`'s actions.
        let o = (0..p.num_states())
            .find(|&x| p.decode(x).s == 1)
            .expect("o is reachable");
        let w = (0..p.row(o).1 as u32)
            .map(|u| p.action_cost(o, u))
            .min()
            .unwrap();
        assert!(w > 0);
        assert!((lv.p_accept - 1.0).abs() < 1e-9, "{lv:?}");
        assert!(
            (lv.violation_rate - f64::from(w) / 3.0).abs() < 1e-9,
            "{lv:?}"
        );
        assert!(lv.memoryless, "{lv:?}");
        assert!((lv.policy_violation_rate - lv.violation_rate).abs() < 1e-9);
    }

    #[test]
    fn rare_fakes_are_an_infimum_no_memoryless_policy_attains() {
        // `GF a` where nothing is labelled a, and `o` is free to stay. Staying is free but never
        // accepts; faking `a` ever more rarely accepts at a rate tending to 0.
        let mut mdp = bounce(true);
        mdp.set_labels(vec![vec![(0, 1.0)], vec![(0, 1.0)]]);
        let p = product(&mdp, "GF a");
        let lv = least_violation(&p, &LeastViolationOptions::default()).unwrap();
        assert!((lv.p_accept - 1.0).abs() < 1e-9, "{lv:?}");
        assert!(lv.violation_rate.abs() < 1e-9, "{lv:?}");
        assert!(!lv.memoryless);
        // The policy returned still accepts, faking at a positive rate.
        assert!((lv.policy_p_accept - 1.0).abs() < 1e-9);
        assert!(lv.policy_violation_rate > 0.0);
    }
}
