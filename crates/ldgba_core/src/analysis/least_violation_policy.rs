//! The memoryless policy of the least-violation optimum (docs/objective.md): which optimal
//! quotient actions a memoryless policy can take (stop only where a MEC's gain-optimal
//! choices hold an accepting end component), and the policy itself.

use super::explicit::ExplicitModel;
use super::least_violation::{Components, Quotient, NONE};
use super::mec::{mec_decomposition_where, steer_toward_sets, Mec};
use crate::learn::Policy;
use crate::product::Product;
use std::collections::VecDeque;
use std::sync::Arc;

/// What a quotient node does: stop (stay in its MEC for good) or leave by a choice.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Act {
    Stop,
    Leave(u32),
}

/// Per accepting MEC, an accepting end component of its gain-optimal choices (none if it
/// has none): one decomposition over all of them at once.
fn optimal_accepting(m: &ExplicitModel, comp: &Components) -> Vec<Option<Mec>> {
    let mut within = vec![false; m.num_states()];
    for (e, _) in comp.mecs.iter().zip(&comp.accepting).filter(|(_, &a)| a) {
        for &x in &e.states {
            within[x as usize] = true;
        }
    }
    let inf = m.accept.first().map_or(0, |a| a.1);
    let mut out = vec![None; comp.mecs.len()];
    for e in mec_decomposition_where(m, Some(&within), |c| comp.optimal[c]) {
        let k = comp.of[e.states[0] as usize] as usize;
        if e.is_accepting(inf) && out[k].is_none() {
            out[k] = Some(e);
        }
    }
    out
}

/// The optimal actions of every node, and the nodes from which a memoryless policy attains
/// the optimum (the greatest set W whose nodes have an optimal action that stops where the
/// MEC's gain-optimal choices accept, or leaves only into W): `(action, in W)`.
fn choose(
    m: &ExplicitModel,
    q: &Quotient,
    (lo, hi): (&[f64], &[f64]),
    good_stop: &[bool],
    tol: f64,
) -> (Vec<Option<Act>>, Vec<bool>) {
    let nodes = q.stop.len();
    let slack = tol.max(1e-12);
    let optimal = |b: usize, a: Act| match a {
        Act::Stop => q.stop[b].0 <= hi[b] + slack,
        Act::Leave(c) => q.eval(m, c, lo) <= hi[b] + slack,
    };
    let acts = |b: usize| {
        let stop = q.stop[b].0.is_finite().then_some(Act::Stop);
        stop.into_iter()
            .chain(q.exits_of(b).iter().map(|&c| Act::Leave(c)))
            .filter(move |&a| optimal(b, a))
    };
    let mut in_w = vec![true; nodes];
    let winning = |b: usize, a: Act, w: &[bool]| match a {
        Act::Stop => good_stop[b],
        Act::Leave(c) => m
            .targets(c as usize)
            .iter()
            .all(|&t| w[q.node[t as usize] as usize]),
    };
    let mut changed = true;
    while changed {
        changed = false;
        for b in 0..nodes {
            if in_w[b] && !acts(b).any(|a| winning(b, a, &in_w)) {
                in_w[b] = false;
                changed = true;
            }
        }
    }
    let chosen = (0..nodes)
        .map(|b| {
            let w = acts(b).find(|&a| in_w[b] && winning(b, a, &in_w));
            w.or_else(|| acts(b).next())
        })
        .collect();
    (chosen, in_w)
}

/// A memoryless policy from the quotient's choices: outside MECs the chosen choice; in a MEC
/// that is left, a walk to the leaving choice's state; in one that is stopped in, the
/// gain-optimal choices (steering through every set of an accepting component of them, or
/// of the whole MEC where they have none). Also returns the nodes of W (see [`choose`]).
pub(super) fn build_policy(
    product: &Arc<Product>,
    m: &ExplicitModel,
    comp: &Components,
    q: &Quotient,
    bounds: (&[f64], &[f64]),
    tol: f64,
) -> (Policy, Vec<bool>) {
    let n = m.num_states();
    let k = comp.mecs.len();
    let opt_acc = optimal_accepting(m, comp);
    let good_stop: Vec<bool> = (0..q.stop.len())
        .map(|b| b >= k || !comp.accepting[b] || opt_acc[b].is_some())
        .collect();
    let (chosen, in_w) = choose(m, q, bounds, &good_stop, tol);
    let mut choice = vec![NONE; n];
    let mut steer: Vec<Mec> = Vec::new();
    for (x, &b) in q.node.iter().enumerate() {
        if let (true, Some(Act::Leave(c))) = (b as usize >= k, chosen[b as usize]) {
            choice[x] = c;
        }
    }
    let owner = m.choice_states();
    for (b, e) in comp.mecs.iter().enumerate() {
        match chosen[b] {
            Some(Act::Leave(c)) => choice[owner[c as usize] as usize] = c,
            _ if comp.accepting[b] => steer.push(opt_acc[b].clone().unwrap_or_else(|| e.clone())),
            _ => {
                for &x in &e.states {
                    let best = m.choices(x).find(|&c| comp.optimal[c]);
                    choice[x as usize] = best.map_or(NONE, |c| c as u32);
                }
            }
        }
    }
    let sets = (product.automaton.num_sets as usize).max(1);
    let toward = steer_toward_sets(m, &steer, sets);
    for e in &steer {
        for &x in &e.states {
            let f = product.decode(m.ids[x as usize]).frontier & m.all_sets;
            let set = if f == 0 {
                0
            } else {
                f.trailing_zeros() as usize
            };
            choice[x as usize] = toward[set.min(sets - 1)][x as usize];
        }
    }
    attract_within_mecs(m, comp, &owner, &mut choice);
    let mut actions = vec![0u32; product.num_states() as usize];
    for x in 0..n {
        if choice[x] != NONE {
            actions[m.ids[x] as usize] = m.action[choice[x] as usize];
        }
    }
    let policy = Policy {
        product: product.clone(),
        actions,
    };
    (policy, in_w)
}

/// Give every MEC state without a choice one that walks, inside its MEC, to the states that
/// have one (a backward breadth-first search over the internal choices: each step has a
/// successor closer, so the walk arrives almost surely).
fn attract_within_mecs(m: &ExplicitModel, comp: &Components, owner: &[u32], choice: &mut [u32]) {
    let n = m.num_states();
    let mut count = vec![0u32; n + 1];
    for c in (0..m.num_choices()).filter(|&c| comp.internal[c]) {
        for &t in m.targets(c) {
            count[t as usize + 1] += 1;
        }
    }
    for y in 0..n {
        count[y + 1] += count[y];
    }
    let mut fill = count.clone();
    let mut pred = vec![0u32; count[n] as usize];
    for c in (0..m.num_choices()).filter(|&c| comp.internal[c]) {
        for &t in m.targets(c) {
            pred[fill[t as usize] as usize] = c as u32;
            fill[t as usize] += 1;
        }
    }
    let mut queue: VecDeque<u32> = (0..n as u32)
        .filter(|&x| comp.of[x as usize] != NONE && choice[x as usize] != NONE)
        .collect();
    while let Some(t) = queue.pop_front() {
        for &c in &pred[count[t as usize] as usize..count[t as usize + 1] as usize] {
            let y = owner[c as usize] as usize;
            if choice[y] == NONE {
                choice[y] = c;
                queue.push_back(y as u32);
            }
        }
    }
}
