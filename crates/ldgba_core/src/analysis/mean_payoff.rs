//! The minimal long-run average cost (gain) inside one end component, by relative value
//! iteration (docs/objective.md, "The exact least violation").
//!
//! An end component is communicating, so its optimal gain g* is one number. Relative value
//! iteration on the aperiodic transform P' = τI + (1 − τ)P (same stationary distributions,
//! same gains for every stationary policy, so the same g*) converges, and for any h the
//! bounds min_x (T'h − h)(x) ≤ g* ≤ max_x (T'h − h)(x) hold: it stops when they meet.

use super::error::AnalysisError;
use super::explicit::ExplicitModel;
use super::mec::Mec;

/// The aperiodicity weight τ of the transform.
const TAU: f64 = 0.5;

/// A choice counts as gain-optimal (zero reduced cost) within this.
pub(crate) const REDUCED_COST_TOLERANCE: f64 = 1e-7;

/// The minimal gain of one end component.
pub(crate) struct Gain {
    /// Lower bound of g*.
    pub lower: f64,
    /// Upper bound of g*.
    pub upper: f64,
    /// Sweeps done.
    pub sweeps: usize,
    /// Per kept choice of the component (aligned with `Mec::choices`), whether its reduced
    /// cost c + P h − h − g* is zero (within [`REDUCED_COST_TOLERANCE`]): the pairs every
    /// gain-optimal stationary behaviour lives on (complementary slackness), and any
    /// behaviour on them alone is gain-optimal.
    pub optimal: Vec<bool>,
}

#[cfg(test)]
impl Gain {
    /// Midpoint of the bounds.
    pub fn value(&self) -> f64 {
        0.5 * (self.lower + self.upper)
    }
}

/// The component's kept choices as local arrays (one allocation per component).
struct Local {
    owner: Vec<u32>,
    cost: Vec<f64>,
    start: Vec<u32>,
    next: Vec<u32>,
    prob: Vec<f64>,
}

impl Local {
    /// `local` maps model states to component indices (entries of other states are unread).
    fn of(m: &ExplicitModel, mec: &Mec, local: &mut [u32]) -> Local {
        for (i, &x) in mec.states.iter().enumerate() {
            local[x as usize] = i as u32;
        }
        let k = mec.choices.len();
        let mut l = Local {
            owner: Vec::with_capacity(k),
            cost: Vec::with_capacity(k),
            start: Vec::with_capacity(k + 1),
            next: Vec::new(),
            prob: Vec::new(),
        };
        l.start.push(0);
        // Choices are numbered by state, and both lists ascend: one walk pairs them.
        let mut i = 0usize;
        for &c in &mec.choices {
            while m.state_start[mec.states[i] as usize + 1] <= c {
                i += 1;
            }
            l.owner.push(i as u32);
            l.cost.push(f64::from(m.cost[c as usize]));
            for (t, p) in m.successors(c as usize) {
                l.next.push(local[t as usize]);
                l.prob.push(p);
            }
            l.start.push(l.next.len() as u32);
        }
        l
    }

    /// c(j) + (1 − τ) Σ p h(y) of choice `j`.
    #[inline]
    fn backup(&self, j: usize, h: &[f64]) -> f64 {
        let (a, b) = (self.start[j] as usize, self.start[j + 1] as usize);
        let mut v = 0.0;
        for (y, p) in self.next[a..b].iter().zip(&self.prob[a..b]) {
            v += p * h[*y as usize];
        }
        self.cost[j] + (1.0 - TAU) * v
    }
}

/// g* of the end component `mec` to within `tol` (upper − lower ≤ tol); `local` is scratch
/// of one entry per model state. More than `max_sweeps` sweeps is an error.
pub(crate) fn min_gain(
    m: &ExplicitModel,
    mec: &Mec,
    local: &mut [u32],
    tol: f64,
    max_sweeps: usize,
) -> Result<Gain, AnalysisError> {
    let l = Local::of(m, mec, local);
    let n = mec.states.len();
    let mut h = vec![0.0f64; n];
    let mut t = vec![f64::INFINITY; n];
    let mut sweeps = 0usize;
    loop {
        t.fill(f64::INFINITY);
        for j in 0..l.owner.len() {
            let i = l.owner[j] as usize;
            t[i] = t[i].min(l.backup(j, &h));
        }
        sweeps += 1;
        // (T'h − h)(x) = t(x) − (1 − τ) h(x).
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let d = t[i] - (1.0 - TAU) * h[i];
            lo = lo.min(d);
            hi = hi.max(d);
        }
        if hi - lo <= tol {
            let g = 0.5 * (lo + hi);
            let optimal = (0..l.owner.len())
                .map(|j| {
                    let x = l.owner[j] as usize;
                    l.backup(j, &h) - (1.0 - TAU) * h[x] - g <= REDUCED_COST_TOLERANCE
                })
                .collect();
            return Ok(Gain {
                lower: lo,
                upper: hi,
                sweeps,
                optimal,
            });
        }
        if sweeps >= max_sweeps {
            return Err(AnalysisError::NotConverged(format!(
                "the minimal violation rate of an end component of {n} states: \
                 bounds {lo} and {hi} after {sweeps} sweeps"
            )));
        }
        // h ← T'h − T'h(first state), which keeps h bounded.
        let base = TAU * h[0] + t[0];
        for i in 0..n {
            h[i] = TAU * h[i] + t[i] - base;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::mec::mec_decomposition;
    use crate::analysis::mec::tests::model;

    #[test]
    fn cheapest_cycle_of_a_component() {
        // 0 -> 1 costs 2 or 0 (the latter w.p. 0.5 stays), 1 -> 0 costs 1; 1 also loops at 3.
        let mut m = model(
            &[
                vec![(0, vec![(1, 1.0)]), (0, vec![(1, 0.5), (0, 0.5)])],
                vec![(0, vec![(0, 1.0)]), (0, vec![(1, 1.0)])],
            ],
            0,
        );
        m.cost = vec![2, 0, 1, 3];
        let mecs = mec_decomposition(&m, None);
        assert_eq!(mecs.len(), 1);
        let mut local = vec![0u32; 2];
        let g = min_gain(&m, &mecs[0], &mut local, 1e-12, 100_000).unwrap();
        // The cycle 0 -(0, twice on average)-> 1 -(1)-> 0: cost 1 per 3 steps.
        assert!((g.value() - 1.0 / 3.0).abs() < 1e-10, "{}", g.value());
        assert_eq!(g.optimal, vec![false, true, true, false]);
    }
}
