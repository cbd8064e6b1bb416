//! The state-action pairs of a product in compressed sparse rows, built once per analysis
//! and read by every value iteration on it (the optimum, both stages of the lexicographic
//! optimum, policy evaluation): Q(x, u) = `base` + `stay` · V(x) + Σ `weight` · V(`next`).
//!
//! The successors are stored once, the rewards per objective ([`Weights`]), so the two
//! stages of the lexicographic optimum share one enumeration of the product. Each row's
//! self-loop is kept apart (`stay`) so that a sweep solves it exactly ([`settle`]): an
//! accepting sink that loops with discount γ would otherwise take log(tol)/log(γ) sweeps.

use super::prob01::Reverse;
use crate::product::{Product, ProductMode, Step};

/// [`Rows::reachable`]'s marks of a product state not yet numbered.
const UNSEEN: u32 = u32::MAX;
const SEEN: u32 = u32::MAX - 1;

/// Full sweeps [`Rows::iterate`] runs before it follows the changes alone.
const PLAIN_SWEEPS: usize = 2;

/// The rows of the pairs, grouped by state, and their successors other than the state itself.
#[derive(Default)]
pub(crate) struct Rows {
    /// The state of each row (in the numbering of the rows' builder).
    pub state: Vec<u32>,
    /// The Q-table index of each row.
    pub q_index: Vec<usize>,
    /// Row `i`'s successors are `next[start[i]..start[i + 1]]`.
    pub start: Vec<usize>,
    /// Successors (a state's own index never: that is `stay`).
    pub next: Vec<u32>,
    /// The rows of group `g` (one state) are `group[g]..group[g + 1]`.
    pub group: Vec<usize>,
}

/// One objective on [`Rows`]: its expected reward, self-loop weight and successor weights.
#[derive(Default)]
pub(crate) struct Weights {
    /// Σ p · r per row.
    pub base: Vec<f64>,
    /// Σ p · γ of the outcomes that stay in the row's state.
    pub stay: Vec<f64>,
    /// p · γ per successor, aligned with [`Rows::next`].
    pub weight: Vec<f64>,
}

impl Rows {
    /// The rows of every pair of the states reachable from `starts` by allowed moves (a
    /// standard product: only the allowed pairs), with `K` objectives: `rd(step)[k]` is an
    /// outcome's reward and discount for objective `k`; and the product state of each of the
    /// rows' states.
    ///
    /// The rows number their states 0, 1, … in the order a depth-first search takes them
    /// (then the successors only a disallowed pair reaches), so that a sweep reads the
    /// per-state arrays in order and a state's successors sit near it, and Gauss–Seidel
    /// sees a successor's new value sooner than in the product's order (durable-1m: 15
    /// sweeps instead of 35, docs/performance.md). One enumeration of the product finds the
    /// states and builds their rows.
    pub fn reachable<const K: usize>(
        p: &Product,
        starts: &[u32],
        rd: impl Fn(&Step) -> [(f64, f64); K],
    ) -> (Rows, [Weights; K], Vec<u32>) {
        let standard = p.mode == ProductMode::Standard;
        let mut rows = Rows::default();
        let mut w: [Weights; K] = std::array::from_fn(|_| Weights::default());
        // Room for every pair at once, so no array is copied while it grows; the pages of
        // pairs never reached are never touched.
        rows.reserve(p.num_pairs(), &mut w);
        // Per product state: UNSEEN, SEEN (on the stack), or its number once taken.
        let mut local = vec![UNSEEN; p.num_states() as usize];
        let mut ids: Vec<u32> = Vec::new();
        let mut stack: Vec<u32> = Vec::new();
        for &x in starts {
            if std::mem::replace(&mut local[x as usize], SEEN) == UNSEEN {
                stack.push(x);
            }
        }
        while let Some(x) = stack.pop() {
            let me = ids.len() as u32;
            local[x as usize] = me;
            ids.push(x);
            let (off, len) = p.row(x);
            for u in 0..len as u32 {
                let allowed = p.allowed(x, u);
                if standard && !allowed {
                    continue;
                }
                let from = rows.next.len();
                rows.push(p, (x, u), (off + u as usize, me), &mut w, &rd);
                if allowed {
                    for &y in &rows.next[from..] {
                        if local[y as usize] == UNSEEN {
                            local[y as usize] = SEEN;
                            stack.push(y);
                        }
                    }
                }
            }
        }
        for y in rows.next.iter_mut() {
            if local[*y as usize] >= SEEN {
                local[*y as usize] = ids.len() as u32;
                ids.push(*y);
            }
            *y = local[*y as usize];
        }
        (rows, w, ids)
    }

    /// Room for `pairs` more rows (and as many successors) without reallocating.
    fn reserve<const K: usize>(&mut self, pairs: usize, w: &mut [Weights; K]) {
        self.state.reserve(pairs);
        self.q_index.reserve(pairs);
        self.start.reserve(pairs + 1);
        self.next.reserve(pairs);
        for wk in w.iter_mut() {
            wk.base.reserve(pairs);
            wk.stay.reserve(pairs);
            wk.weight.reserve(pairs);
        }
    }

    /// Append the row of pair (x, u) with Q-table index `qi`, for the rows' state `me`
    /// (x itself, or its number in the builder's numbering).
    pub fn push<const K: usize>(
        &mut self,
        p: &Product,
        (x, u): (u32, u32),
        (qi, me): (usize, u32),
        w: &mut [Weights; K],
        rd: &impl Fn(&Step) -> [(f64, f64); K],
    ) {
        if self.start.is_empty() {
            self.start.push(0);
            self.group.push(0);
        }
        if self.state.last().is_some_and(|&last| last != me) {
            self.group.push(self.state.len());
        }
        let (mut base, mut stay) = ([0.0; K], [0.0; K]);
        let next = &mut self.next;
        p.for_each_outcome(x, u, |pr, st| {
            let r = rd(&st);
            let own = st.next == x;
            if !own {
                next.push(st.next);
            }
            for k in 0..K {
                base[k] += pr * r[k].0;
                if own {
                    stay[k] += pr * r[k].1;
                } else {
                    w[k].weight.push(pr * r[k].1);
                }
            }
        });
        for k in 0..K {
            w[k].base.push(base[k]);
            w[k].stay.push(stay[k]);
        }
        self.state.push(me);
        self.q_index.push(qi);
        self.start.push(self.next.len());
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.state.len()
    }

    /// Number of groups (states with a row).
    fn groups(&self) -> usize {
        if self.state.is_empty() {
            0
        } else {
            self.group.len()
        }
    }

    /// The rows of group `g`.
    fn group_rows(&self, g: usize) -> std::ops::Range<usize> {
        let end = self.group.get(g + 1).copied().unwrap_or(self.state.len());
        self.group[g]..end
    }

    /// Q of row `i` under `w` without its self-loop term.
    #[inline]
    pub fn c(&self, w: &Weights, i: usize, values: &[f64]) -> f64 {
        let (a, b) = (self.start[i], self.start[i + 1]);
        let mut v = w.base[i];
        for (wk, nx) in w.weight[a..b].iter().zip(&self.next[a..b]) {
            v += wk * values[*nx as usize];
        }
        v
    }

    /// Gauss–Seidel sweeps of V(x) = max over the rows of x that `keep` admits (all without
    /// it) until a sweep changes no value by more than `tol` or `max_sweeps` ran; states
    /// `known` marks, and states without an admitted row, keep their value. Returns the sweeps
    /// and the last sweep's largest change.
    ///
    /// After [`PLAIN_SWEEPS`] full sweeps a sweep visits only the states a change can reach:
    /// those with a successor whose value changed since the state was last computed (through
    /// the reverse edges), and those with a row that keeps its own old value (`stay` ≈ 1,
    /// see [`settle`]). Any other state would compute exactly the value it holds, so the
    /// values, the sweeps and the residuals are those of full sweeps.
    pub fn iterate(
        &self,
        w: &Weights,
        values: &mut [f64],
        filters: (Option<&[bool]>, Option<&[bool]>),
        tol: f64,
        max_sweeps: usize,
    ) -> (usize, f64) {
        self.iterate_with(w, values, filters, (tol, max_sweeps), None)
    }

    /// [`Rows::iterate`] with the reverse edges of `w` where the caller has them already
    /// (`Reverse::new(rows, w, n)`), so that it need not build its own.
    pub fn iterate_with(
        &self,
        w: &Weights,
        values: &mut [f64],
        (known, keep): (Option<&[bool]>, Option<&[bool]>),
        (tol, max_sweeps): (f64, usize),
        shared: Option<&Reverse>,
    ) -> (usize, f64) {
        let admit = |i: usize| keep.is_none_or(|k| k[i]);
        let skip = |x: usize| known.is_some_and(|k| k[x]);
        let (mut sweeps, mut residual) = (0, f64::INFINITY);
        // The states that changed in the last full sweep, in sweep order.
        let mut changed: Vec<u32> = Vec::new();
        while sweeps < max_sweeps.min(PLAIN_SWEEPS) && residual > tol {
            changed.clear();
            residual = 0.0;
            for g in 0..self.groups() {
                let x = self.state[self.group[g]] as usize;
                if skip(x) {
                    continue;
                }
                if let Some(d) = self.update(w, values, g, &admit) {
                    residual = residual.max(d);
                    if d != 0.0 {
                        changed.push(x as u32);
                    }
                }
            }
            sweeps += 1;
        }
        if sweeps >= max_sweeps || residual <= tol {
            return (sweeps, residual);
        }
        let n = values.len();
        let own;
        let rev = match shared {
            Some(r) => r,
            None => {
                own = Reverse::new(self, w, n);
                &own
            }
        };
        // Sweep position of each state with rows; u32::MAX for the others.
        let mut pos = vec![u32::MAX; n];
        let mut sticky = vec![false; n];
        for g in 0..self.groups() {
            let rows = self.group_rows(g);
            let x = self.state[rows.start] as usize;
            pos[x] = g as u32;
            sticky[x] = rows.filter(|&i| admit(i)).any(|i| w.stay[i] >= 1.0 - 1e-12);
        }
        let (mut now, mut next) = (vec![false; n], vec![false; n]);
        // A predecessor computed before a change in the last full sweep has not seen it.
        for &y in &changed {
            for (_, x) in rev.rows_into(y).filter(|&(i, _)| admit(i)) {
                if pos[x] < pos[y as usize] {
                    now[x] = true;
                }
            }
        }
        for (x, &s) in sticky.iter().enumerate() {
            now[x] |= s;
        }
        while sweeps < max_sweeps && residual > tol {
            residual = 0.0;
            for g in 0..self.groups() {
                let x = self.state[self.group[g]] as usize;
                if !now[x] || skip(x) {
                    continue;
                }
                now[x] = false;
                let Some(d) = self.update(w, values, g, &admit) else {
                    continue;
                };
                residual = residual.max(d);
                if d != 0.0 {
                    for (_, y) in rev.rows_into(x as u32).filter(|&(i, _)| admit(i)) {
                        // Later in this sweep, or in the next one.
                        if pos[y] > g as u32 {
                            now[y] = true;
                        } else {
                            next[y] = true;
                        }
                    }
                }
                next[x] |= sticky[x];
            }
            std::mem::swap(&mut now, &mut next);
            next.iter_mut().for_each(|b| *b = false);
            sweeps += 1;
        }
        (sweeps, residual)
    }

    /// One Gauss–Seidel update of group `g`'s state over its admitted rows: the size of the
    /// change, or None when no row is admitted (the value stays).
    #[inline]
    fn update(
        &self,
        w: &Weights,
        values: &mut [f64],
        g: usize,
        admit: &impl Fn(usize) -> bool,
    ) -> Option<f64> {
        let rows = self.group_rows(g);
        let x = self.state[rows.start] as usize;
        let old = values[x];
        let best = rows
            .filter(|&i| admit(i))
            .map(|i| settle(self.c(w, i, values), w.stay[i], old))
            .fold(f64::NEG_INFINITY, f64::max);
        if best > f64::NEG_INFINITY {
            values[x] = best;
            Some((best - old).abs())
        } else {
            None
        }
    }

    /// Q of every row under `values`, in row order.
    pub fn row_q(&self, w: &Weights, values: &[f64]) -> Vec<f64> {
        (0..self.len())
            .map(|i| self.c(w, i, values) + w.stay[i] * values[self.state[i] as usize])
            .collect()
    }

    /// A Q-table (`pairs` entries) holding `row_q` of every row `keep` admits (all without
    /// it), `fill` elsewhere.
    pub fn q_table(
        &self,
        row_q: &[f64],
        keep: Option<&[bool]>,
        (pairs, fill): (usize, f64),
    ) -> Vec<f64> {
        let mut q = vec![fill; pairs];
        for i in (0..self.len()).filter(|&i| keep.is_none_or(|k| k[i])) {
            q[self.q_index[i]] = row_q[i];
        }
        q
    }
}

/// Row `i`'s part of the value of its state when the row is worth `c` without its self-loop
/// of weight `stay`, the other states' values fixed. The fixed point of V = max_i (c_i +
/// stay_i · V) is max_i c_i / (1 − stay_i) when every stay_i < 1 (each line crosses the
/// diagonal once, and the maximum of increasing lines with slopes below 1 crosses it at the
/// largest crossing). A row that stays with weight 1 (no discount, no exit) keeps the plain
/// Gauss–Seidel update from the current value `old`.
#[inline]
pub(crate) fn settle(c: f64, stay: f64, old: f64) -> f64 {
    if stay == 0.0 {
        c
    } else if stay < 1.0 - 1e-12 {
        c / (1.0 - stay)
    } else {
        c + stay * old
    }
}

#[cfg(test)]
mod tests {
    use super::{settle, Rows, Weights};

    /// Solving a state's self-loops at once gives the fixed point the plain Gauss–Seidel
    /// update V ← max_i (c_i + stay_i · V) converges to.
    #[test]
    fn settle_is_the_fixed_point_of_the_plain_update() {
        let cases: [(&[f64], &[f64]); 4] = [
            (&[0.3, 0.1], &[0.9, 0.99]),
            (&[0.0, 0.5], &[0.0, 0.5]),
            (&[1.0, 0.2, 0.7], &[0.5, 0.95, 0.0]),
            (&[-0.5, -0.1], &[0.8, 0.3]),
        ];
        for (c, stay) in cases {
            let solved = c
                .iter()
                .zip(stay)
                .map(|(&ci, &s)| settle(ci, s, 0.0))
                .fold(f64::NEG_INFINITY, f64::max);
            let mut v = 0.0f64;
            for _ in 0..100_000 {
                v = c
                    .iter()
                    .zip(stay)
                    .map(|(ci, s)| ci + s * v)
                    .fold(f64::NEG_INFINITY, f64::max);
            }
            assert!((solved - v).abs() < 1e-9, "{c:?} {stay:?}: {solved} vs {v}");
        }
        // A row with weight 1 on itself keeps the plain update.
        assert_eq!(settle(0.0, 1.0, 0.25), 0.25);
    }

    /// Plain Gauss–Seidel sweeps over every state, the reference of [`Rows::iterate`].
    fn full_sweeps(rows: &Rows, w: &Weights, values: &mut [f64], tol: f64) -> (usize, f64) {
        let (mut sweeps, mut residual) = (0, f64::INFINITY);
        while sweeps < 10_000 && residual > tol {
            residual = 0.0;
            for g in 0..rows.groups() {
                if let Some(d) = rows.update(w, values, g, &|_| true) {
                    residual = residual.max(d);
                }
            }
            sweeps += 1;
        }
        (sweeps, residual)
    }

    proptest::proptest! {
        /// Following the changes alone gives exactly the values, sweeps and residual of
        /// full sweeps, on random discounted rows in any state order.
        #[test]
        fn change_driven_sweeps_equal_full_sweeps(
            spec in proptest::collection::vec(
                (0u32..10, -1.0f64..1.0, 0.0f64..0.95,
                 proptest::collection::vec((0u32..10, 0.0f64..0.95), 0..3)),
                1..30)
        ) {
            let mut spec = spec;
            // Rows grouped by state (in the order states first appear).
            let order: Vec<u32> = spec.iter().fold(Vec::new(), |mut o, r| {
                if !o.contains(&r.0) {
                    o.push(r.0);
                }
                o
            });
            spec.sort_by_key(|r| order.iter().position(|&x| x == r.0));
            let (mut rows, mut w) = (Rows::default(), Weights::default());
            rows.start.push(0);
            for (i, (x, base, stay, succ)) in spec.iter().enumerate() {
                if rows.state.last() != Some(x) {
                    rows.group.push(i);
                }
                rows.state.push(*x);
                rows.q_index.push(i);
                // Weights of a row sum below 1 (discounted).
                let scale = 1.0 / (1.0 + succ.len() as f64);
                for &(y, p) in succ.iter().filter(|s| s.0 != *x) {
                    rows.next.push(y);
                    w.weight.push(p * scale);
                }
                rows.start.push(rows.next.len());
                w.base.push(*base);
                w.stay.push(stay * scale);
            }
            let (mut a, mut b) = (vec![0.0; 10], vec![0.0; 10]);
            let fast = rows.iterate(&w, &mut a, (None, None), 1e-12, 10_000);
            let slow = full_sweeps(&rows, &w, &mut b, 1e-12);
            proptest::prop_assert_eq!(fast, slow);
            proptest::prop_assert_eq!(a, b);
        }
    }
}
