//! Graph precomputation of maximal reachability on [`Rows`] (as Storm's prob0E / prob1E):
//! the states from which some policy reaches the target with probability 1, and those from
//! which none reaches it at all, so value iteration sweeps only the states in between.

use super::rows::{Rows, Weights};

/// The rows with an edge into each state, and their states: `row[start[y]..start[y + 1]]`
/// for state y, over the successors of positive weight of every row (self-loops are not
/// rows' successors, see [`Rows`]); a search that admits only some rows filters them. The
/// row's state is stored beside it because a backward search reads it for every edge, and a
/// lookup in the rows would miss the cache on a large model.
pub(crate) struct Reverse {
    start: Vec<u32>,
    row: Vec<u32>,
    state: Vec<u32>,
}

impl Reverse {
    /// The reverse edges of the rows over `n` states.
    pub fn new(rows: &Rows, w: &Weights, n: usize) -> Reverse {
        let edges = |i: usize| (rows.start[i]..rows.start[i + 1]).filter(|&k| w.weight[k] > 0.0);
        let mut start = vec![0u32; n + 1];
        for i in 0..rows.len() {
            for k in edges(i) {
                start[rows.next[k] as usize + 1] += 1;
            }
        }
        for y in 0..n {
            start[y + 1] += start[y];
        }
        let mut fill = start.clone();
        let mut row = vec![0u32; start[n] as usize];
        let mut state = vec![0u32; start[n] as usize];
        for i in 0..rows.len() {
            for k in edges(i) {
                let y = rows.next[k] as usize;
                row[fill[y] as usize] = i as u32;
                state[fill[y] as usize] = rows.state[i];
                fill[y] += 1;
            }
        }
        Reverse { start, row, state }
    }

    /// The rows with an edge into `y`, each with its state.
    pub fn rows_into(&self, y: u32) -> impl Iterator<Item = (usize, usize)> + '_ {
        let (a, b) = (
            self.start[y as usize] as usize,
            self.start[y as usize + 1] as usize,
        );
        let states = self.state[a..b].iter().map(|&x| x as usize);
        self.row[a..b].iter().map(|&i| i as usize).zip(states)
    }
}

/// `(one, zero)`: the states of `rows` whose maximal probability of reaching `target` is 1,
/// and those where it is 0, when a row's outcomes of weight 0 in `w` are lost (the run
/// leaves the objective) and a row without any weight is a loss as a whole (the first stage
/// of the lexicographic optimum, `SatValue::Probability`).
///
/// prob0: the states with no path of positive weight to the target. prob1E: the greatest
/// fixed point U of "the states that reach the target, with positive probability, by rows
/// every successor of which is in U" (Baier & Katoen, Alg. 46; Storm's `performProb1E`).
///
/// `rev` is `Reverse::new(rows, w, n)`. A row with an outcome of weight 0 loses the
/// objective there with positive probability unless that outcome has probability 0; with
/// SatValue::Probability a pair is lost in full or not at all, and a row without any weight
/// has no edge in `rev`, so the search never takes it.
pub(crate) fn prob01(
    rows: &Rows,
    w: &Weights,
    target: &[bool],
    rev: &Reverse,
) -> (Vec<bool>, Vec<bool>) {
    let n = target.len();
    let back = |inside: &dyn Fn(usize) -> bool| -> Vec<bool> {
        let mut seen: Vec<bool> = target.to_vec();
        let mut stack: Vec<u32> = (0..n as u32).filter(|&x| target[x as usize]).collect();
        while let Some(y) = stack.pop() {
            for (i, x) in rev.rows_into(y) {
                if !seen[x] && inside(i) {
                    seen[x] = true;
                    stack.push(x as u32);
                }
            }
        }
        seen
    };
    let can = back(&|_| true);
    let zero: Vec<bool> = can.iter().map(|&c| !c).collect();
    let mut u = can;
    loop {
        // Per row, once a round: whether every successor it can reach is in U (a row is met
        // once per successor in the backward search).
        let stays: Vec<bool> = (0..rows.len())
            .map(|i| {
                (rows.start[i]..rows.start[i + 1])
                    .all(|k| w.weight[k] <= 0.0 || u[rows.next[k] as usize])
            })
            .collect();
        let v = back(&|i| stays[i]);
        if v == u {
            return (u, zero);
        }
        u = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row: its state, its self-loop weight and its other successors with their weights.
    type Row<'a> = (u32, f64, &'a [(u32, f64)]);

    /// Rows from their specification, states ascending.
    fn rows_of(spec: &[Row]) -> (Rows, Weights) {
        let (mut rows, mut w) = (Rows::default(), Weights::default());
        rows.start.push(0);
        for (i, &(x, stay, succ)) in spec.iter().enumerate() {
            if rows.state.last() != Some(&x) {
                rows.group.push(i);
            }
            rows.state.push(x);
            rows.q_index.push(i);
            for &(y, p) in succ {
                rows.next.push(y);
                w.weight.push(p);
            }
            rows.start.push(rows.next.len());
            w.base.push(0.0);
            w.stay.push(stay);
        }
        (rows, w)
    }

    #[test]
    fn one_zero_and_in_between() {
        // 0 retries through 1 until it reaches 3; 2 loses everything; 4 is a coin between 2
        // and 3; 5 reaches nothing but itself.
        let (rows, w) = rows_of(&[
            (0, 0.0, &[(1, 0.5), (3, 0.5)]),
            (0, 1.0, &[]),
            (1, 0.0, &[(2, 1.0)]),
            (1, 0.0, &[(0, 1.0)]),
            (2, 0.0, &[(3, 0.0)]),
            (3, 1.0, &[]),
            (4, 0.0, &[(2, 0.5), (3, 0.5)]),
            (5, 1.0, &[]),
        ]);
        let target = [false, false, false, true, false, false];
        let rev = Reverse::new(&rows, &w, target.len());
        let (one, zero) = prob01(&rows, &w, &target, &rev);
        assert_eq!(one, [true, true, false, true, false, false]);
        assert_eq!(zero, [false, false, true, false, false, true]);
    }
}
