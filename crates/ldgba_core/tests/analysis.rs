//! Exact analysis: hand-made MDPs with known answers, random MDPs against the analysis'
//! own invariants, and the paper's case 1.

use ldgba_core::analysis::{
    evaluate, feasibility, feasibility_of, feasibility_shared, guidance, mec_decomposition,
    policy_value, product_start, ExplicitModel, FeasibilityOptions, ModelKind,
};
use ldgba_core::automaton::sccs;
use ldgba_core::learn::Policy;
use ldgba_core::mdp::{unicycle, Choice, GridMap, Mdp, Transition};
use ldgba_core::product::{
    ActionKind, Product, ProductMode, RewardConfig, StateParts, DEFAULT_MAX_PAIRS,
};
use ldgba_core::{translate, Automaton, TranslateOptions};
use proptest::prelude::*;
use std::sync::Arc;

fn aut(f: &str) -> Automaton {
    translate(f, &TranslateOptions::default()).unwrap()
}

fn t(next: u32, prob: f64) -> Transition {
    Transition { next, prob }
}

/// An MDP from per-state `(action, successors)` lists and per-state labels.
fn mdp(aps: &[&str], rows: Vec<Vec<(u32, Vec<Transition>)>>, labels: Vec<Vec<(u64, f64)>>) -> Mdp {
    let n_actions = rows
        .iter()
        .flatten()
        .map(|(a, _)| *a + 1)
        .max()
        .unwrap_or(1);
    let n = rows.len();
    Mdp::new(
        aps.iter().map(|s| s.to_string()).collect(),
        (0..n).map(|i| format!("s{i}")).collect(),
        (0..n_actions).map(|i| format!("a{i}")).collect(),
        rows.into_iter()
            .map(|r| {
                r.into_iter()
                    .map(|(action, transitions)| Choice {
                        action,
                        transitions,
                    })
                    .collect()
            })
            .collect(),
        // An empty distribution stands for the empty label.
        labels
            .into_iter()
            .map(|l| if l.is_empty() { vec![(0, 1.0)] } else { l })
            .collect(),
        0,
    )
}

fn product(m: &Mdp, a: &Automaton, mode: ProductMode, reward: RewardConfig) -> Arc<Product> {
    Arc::new(Product::new(m, a, mode, reward, DEFAULT_MAX_PAIRS).unwrap())
}

/// A policy choosing, per product state, the MDP action `pick(parts)` (an index into A(s))
/// and, among that action's moves, the cheapest one, or one whose marks include `fake` when
/// `pick` asks for it.
fn policy_by(p: &Arc<Product>, pick: impl Fn(StateParts) -> (u32, Option<u64>)) -> Policy {
    let actions = (0..p.num_states())
        .map(|x| {
            let (a, fake) = pick(p.decode(x));
            let (_, len) = p.row(x);
            let q = p.decode(x).q as usize;
            let mut best: Option<(u32, u32)> = None;
            for u in 0..len as u32 {
                let ActionKind::Move { action, edge } = p.action_kind(x, u) else {
                    continue;
                };
                if action != a {
                    continue;
                }
                let marks = p.automaton.states[q].edges[edge as usize].marks;
                let w = p.action_cost(x, u);
                let key = match fake {
                    Some(f) if marks & f == f => 0,
                    Some(_) => 1000 + w,
                    None => w,
                };
                if best.is_none_or(|(k, _)| key < k) {
                    best = Some((key, u));
                }
            }
            best.map_or(0, |(_, u)| u)
        })
        .collect();
    Policy {
        product: p.clone(),
        actions,
    }
}

#[test]
fn two_risky_steps_give_point_nine_squared() {
    // s0 -> s1 -> s2 (goal, absorbing), each step succeeds with 0.9, else s3 (absorbing).
    let m = mdp(
        &["goal"],
        vec![
            vec![(0, vec![t(1, 0.9), t(3, 0.1)])],
            vec![(0, vec![t(2, 0.9), t(3, 0.1)])],
            vec![(0, vec![t(2, 1.0)])],
            vec![(0, vec![t(3, 1.0)])],
        ],
        vec![vec![], vec![], vec![(1, 1.0)], vec![]],
    );
    let f = feasibility(&m, &aut("GF goal")).unwrap();
    assert!((f.max_p_phi - 0.81).abs() < 1e-9, "{}", f.max_p_phi);
    assert!(f.lower <= f.upper && f.upper - f.lower <= 2e-9);
    assert!(f.feasible);
    assert_eq!(f.accepting_mecs, 1);
}

#[test]
fn infeasible_task_has_probability_zero() {
    // a only ever holds together with b: GF a & G !b cannot hold.
    let m = mdp(
        &["a", "b"],
        vec![
            vec![(0, vec![t(1, 1.0)]), (1, vec![t(0, 1.0)])],
            vec![(0, vec![t(0, 1.0)])],
        ],
        vec![vec![], vec![(0b11, 1.0)]],
    );
    let f = feasibility(&m, &aut("GF a & G !b")).unwrap();
    assert_eq!(f.max_p_phi, 0.0);
    assert!(!f.feasible);
}

#[test]
fn end_component_seeing_one_set_is_not_accepting() {
    // s0 (a) can stay forever; reaching s1 (b) risks the trap s2 each time.
    let m = mdp(
        &["a", "b"],
        vec![
            vec![(0, vec![t(0, 1.0)]), (1, vec![t(1, 0.5), t(2, 0.5)])],
            vec![(0, vec![t(0, 1.0)])],
            vec![(0, vec![t(2, 1.0)])],
        ],
        vec![vec![(0b01, 1.0)], vec![(0b10, 1.0)], vec![]],
    );
    let f = feasibility(&m, &aut("GF a & GF b")).unwrap();
    assert_eq!(f.accepting_mecs, 0);
    assert_eq!(f.max_p_phi, 0.0);
    // Either base alone is reachable forever.
    assert_eq!(feasibility(&m, &aut("GF a")).unwrap().max_p_phi, 1.0);
}

/// A corridor of `n` cells with b1 at the left end and b2 at the right end; actions left (0),
/// right (1), stay (2) succeed with probability 0.9, else stay.
fn corridor(n: u32) -> Mdp {
    let rows = (0..n)
        .map(|s| {
            [(0u32, s.saturating_sub(1)), (1, (s + 1).min(n - 1)), (2, s)]
                .into_iter()
                .map(|(a, to)| {
                    let tr = if to == s {
                        vec![t(s, 1.0)]
                    } else {
                        vec![t(to, 0.9), t(s, 0.1)]
                    };
                    (a, tr)
                })
                .collect()
        })
        .collect();
    let labels = (0..n)
        .map(|s| match s {
            0 => vec![(0b01, 1.0)],
            s if s == n - 1 => vec![(0b10, 1.0)],
            _ => vec![],
        })
        .collect();
    mdp(&["b1", "b2"], rows, labels)
}

#[test]
fn cycling_between_bases_satisfies_exactly() {
    let m = corridor(4);
    let a = aut("GF b1 & GF b2");
    let p = product(&m, &a, ProductMode::Relaxed, RewardConfig::default());
    let b2 = a.aps.iter().position(|x| x == "b2").unwrap();
    // Head right while b2 is still missing from the round, else left.
    let pol = policy_by(&p, |x| {
        (if x.frontier >> b2 & 1 == 1 { 1 } else { 0 }, None)
    });
    let e = evaluate(&pol).unwrap();
    assert!((e.p_accept - 1.0).abs() < 1e-9, "{e:?}");
    assert!((e.p_exact - 1.0).abs() < 1e-9);
    assert_eq!(e.discounted_violation, 0.0);
    assert_eq!(e.violation_rate, 0.0);
    assert_eq!(e.bsccs.len(), 1);
    let f = feasibility(&m, &a).unwrap();
    assert_eq!(f.max_p_phi, 1.0);
}

#[test]
fn faking_a_label_accepts_but_is_not_exact() {
    let m = corridor(4);
    let a = aut("GF b1 & GF b2");
    let p = product(&m, &a, ProductMode::Relaxed, RewardConfig::default());
    // Stay at b1 and claim b1 and b2 at once (cost 1 every step).
    let pol = policy_by(&p, |_| (2, Some(a.all_sets())));
    let e = evaluate(&pol).unwrap();
    assert!((e.p_accept - 1.0).abs() < 1e-9);
    assert_eq!(e.p_exact, 0.0);
    assert!((e.violation_rate - 1.0).abs() < 1e-9);
    let g = p.reward.gamma;
    assert!((e.discounted_violation - 1.0 / (1.0 - g)).abs() < 1e-6);
}

#[test]
fn two_state_chain_by_hand() {
    // s0 (obs) -> s1 (b) -> s0 deterministically; task GF b & G !obs.
    let m = mdp(
        &["b", "obs"],
        vec![vec![(0, vec![t(1, 1.0)])], vec![(0, vec![t(0, 1.0)])]],
        vec![vec![(0b10, 1.0)], vec![(0b01, 1.0)]],
    );
    let a = aut("GF b & G !obs");
    let reward = RewardConfig::default();
    let p = product(&m, &a, ProductMode::Relaxed, reward);
    let pol = policy_by(&p, |_| (0, None));
    let e = evaluate(&pol).unwrap();
    let (g, gb, beta) = (reward.gamma, reward.gamma_b, reward.beta);
    // Cost 1 on every even step from s0.
    assert!((e.discounted_violation - 1.0 / (1.0 - g * g)).abs() < 1e-8);
    assert!((e.violation_rate - 0.5).abs() < 1e-12);
    assert!((e.p_accept - 1.0).abs() < 1e-12);
    assert_eq!(e.p_exact, 0.0);
    // V0 = -β(1-γB) + γ V1, V1 = (1-γB) + γB V0.
    let v0 = (-beta * (1.0 - gb) + g * (1.0 - gb)) / (1.0 - g * gb);
    assert!((e.value - v0).abs() < 1e-9, "{} vs {v0}", e.value);
    let starts: Vec<u32> = product_start(&p).iter().map(|s| s.0).collect();
    let v = policy_value(&p, &pol.actions, &starts, 1e-13, 1_000_000);
    assert!((v[starts[0] as usize] - v0).abs() < 1e-9);
    // The standard product has no move at s0: the run is rejected at once.
    let sp = product(&m, &a, ProductMode::Standard, reward);
    let e = evaluate(&policy_by(&sp, |_| (0, None))).unwrap();
    assert_eq!((e.p_accept, e.p_exact), (0.0, 0.0));
    assert!(e.bsccs.iter().all(|b| b.deadlock));
}

#[test]
fn label_distribution_of_the_start_state_is_averaged() {
    // s0 is labelled bad with 0.3; from s0 everything is fine forever.
    let m = mdp(
        &["bad"],
        vec![vec![(0, vec![t(0, 1.0)])]],
        vec![vec![(0, 0.7), (1, 0.3)]],
    );
    let f = feasibility(&m, &aut("X G !bad")).unwrap();
    // The label is resampled at every visit: G !bad after the first step fails a.s.
    assert_eq!(f.max_p_phi, 0.0);
    let f = feasibility(&m, &aut("!bad")).unwrap();
    assert!((f.max_p_phi - 0.7).abs() < 1e-9);
}

#[test]
fn paper_case_1_is_feasible_and_the_optimal_scheduler_satisfies_exactly() {
    let map = ". . . . B3\n. O . . .\n. . S . .\n. . . o .\nB1 . . . B2";
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("b1".into(), 1.0)]),
        ("B2".into(), vec![("b2".into(), 1.0)]),
        ("B3".into(), vec![("b3".into(), 1.0)]),
        ("S".into(), vec![("sply".into(), 0.8)]),
        ("O".into(), vec![("obs".into(), 1.0)]),
        ("o".into(), vec![("obs".into(), 0.1)]),
    ];
    let grid = GridMap::parse(map, &legend).unwrap();
    let m = unicycle(&grid, (0, 0, 0)).unwrap();
    let a = aut("GF b1 & GF b2 & GF b3 & G !obs");
    let f = feasibility(&m, &a).unwrap();
    assert!(f.feasible && f.converged);
    assert!((f.max_p_phi - 1.0).abs() < 1e-9, "{}", f.max_p_phi);
    assert!(f.accepting_mecs >= 1);
    for mode in [ProductMode::Relaxed, ProductMode::Standard] {
        let p = product(&m, &a, mode, RewardConfig::default());
        let pol = f.scheduler.to_policy(p).unwrap();
        let e = evaluate(&pol).unwrap();
        assert!((e.p_exact - 1.0).abs() < 1e-9, "{mode:?}: {e:?}");
        assert!((e.p_accept - 1.0).abs() < 1e-9);
        assert_eq!(e.discounted_violation, 0.0);
    }
    let one_table = RewardConfig {
        mode: ldgba_core::product::RewardMode::MultiDiscount,
        ..RewardConfig::default()
    };
    let plain = product(&m, &a, ProductMode::PlainLdgba, one_table);
    assert!(f.scheduler.to_policy(plain).is_err());
}

/// A random MDP over APs a, b: 2–5 states, 1–2 actions each with 1–3 successors, labels
/// drawn from up to two label sets.
fn random_mdp() -> impl Strategy<Value = Mdp> {
    (2usize..6).prop_flat_map(|n| {
        let row = prop::collection::vec(prop::collection::vec((0..n as u32, 1u32..4), 1..4), 1..3);
        let label = prop::collection::vec((0u64..4, 1u32..4), 1..3);
        (
            prop::collection::vec(row, n),
            prop::collection::vec(label, n),
        )
            .prop_map(|(rows, labels)| {
                let norm = |v: Vec<(u64, u32)>| -> Vec<(u64, f64)> {
                    let total: u32 = v.iter().map(|e| e.1).sum();
                    v.into_iter()
                        .map(|(k, w)| (k, w as f64 / total as f64))
                        .collect()
                };
                let rows = rows
                    .into_iter()
                    .map(|acts| {
                        acts.into_iter()
                            .enumerate()
                            .map(|(a, succ)| {
                                let total: u32 = succ.iter().map(|e| e.1).sum();
                                let tr = succ
                                    .into_iter()
                                    .map(|(s, w)| t(s, w as f64 / total as f64))
                                    .collect();
                                (a as u32, tr)
                            })
                            .collect()
                    })
                    .collect();
                let labels = labels.into_iter().map(norm).collect();
                mdp(&["a", "b"], rows, labels)
            })
    })
}

const FORMULAS: [&str; 8] = [
    "GF a",
    "GF a & GF b",
    "G !b",
    "FG a",
    "GF a & G !b",
    "a U b",
    "GF a | FG b",
    "F (a & X b)",
];

/// Every state-action pair's successors, to build an explicit model by hand.
fn explicit_from(rows: &[Vec<(u64, Vec<u32>)>]) -> ExplicitModel {
    let mut m = ExplicitModel {
        kind: ModelKind::Product(ProductMode::Relaxed),
        ids: (0..rows.len() as u32).collect(),
        index: (0..rows.len() as u32).collect(),
        initial: vec![(0, 1.0)],
        state_start: vec![0],
        action: vec![],
        cost: vec![],
        marks: vec![],
        earned: vec![],
        reward: vec![],
        discount: vec![],
        choice_start: vec![0],
        target: vec![],
        prob: vec![],
        all_sets: 0b11,
        accept: vec![(0, 0b11)],
    };
    for row in rows {
        for (u, (marks, succ)) in row.iter().enumerate() {
            m.action.push(u as u32);
            m.cost.push(0);
            m.marks.push(*marks);
            m.earned.push(false);
            m.reward.push(0.0);
            m.discount.push(0.9);
            for &s in succ {
                m.target.push(s);
                m.prob.push(1.0 / succ.len() as f64);
            }
            m.choice_start.push(m.target.len() as u32);
        }
        m.state_start.push(m.action.len() as u32);
    }
    m
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn max_probability_bounds_every_policy(
        m in random_mdp(),
        fi in 0usize..FORMULAS.len(),
        seed in any::<u64>(),
    ) {
        let a = aut(FORMULAS[fi]);
        let f = feasibility(&m, &a).unwrap();
        prop_assert!(f.lower <= f.upper + 1e-15);
        prop_assert!((0.0..=1.0).contains(&f.lower) && (0.0..=1.0).contains(&f.upper));
        prop_assert!(f.upper - f.lower <= 2e-9 + 1e-15);
        // A shared MDP, as drawn (duplicate and unordered successors) and normalized: the
        // normalized one is shared, the other copied and normalized; the same figures.
        let normal = m.clone().normalized().unwrap();
        prop_assert!(normal.is_normalized());
        prop_assert_eq!(m.is_normalized(), m == normal);
        for shared in [m.clone(), normal] {
            let opts = FeasibilityOptions::default();
            let g = feasibility_shared(Arc::new(shared), &a, None, &opts).unwrap();
            prop_assert_eq!((g.lower, g.upper, g.feasible), (f.lower, f.upper, f.feasible));
            prop_assert_eq!(&g.scheduler.reach, &f.scheduler.reach);
        }
        prop_assert_eq!(f.feasible, f.upper > 0.0);
        // The optimal scheduler achieves the optimum, in both products with a frontier.
        for mode in [ProductMode::Relaxed, ProductMode::Standard] {
            let p = product(&m, &a, mode, RewardConfig::default());
            // The enumerations read the zero-cost actions from the product's list.
            for x in 0..p.num_states() {
                let (_, len) = p.row(x);
                let free: Vec<u32> = (0..len as u32).filter(|&u| p.action_cost(x, u) == 0).collect();
                prop_assert_eq!(p.free_actions(x).collect::<Vec<_>>(), free);
            }
            // From the product, sharing its MDP: the same figures and scheduler.
            let g = feasibility_of(&p, &FeasibilityOptions::default()).unwrap();
            prop_assert_eq!((g.lower, g.upper, g.feasible), (f.lower, f.upper, f.feasible));
            prop_assert_eq!((g.product_states, g.accepting_mecs), (f.product_states, f.accepting_mecs));
            prop_assert_eq!(&g.scheduler.reach, &f.scheduler.reach);
            prop_assert_eq!(&g.scheduler.toward, &f.scheduler.toward);
            let e = evaluate(&f.scheduler.to_policy(p.clone()).unwrap()).unwrap();
            prop_assert!((e.p_exact - f.max_p_phi).abs() < 1e-6,
                "{:?}: scheduler {} optimum {}", mode, e.p_exact, f.max_p_phi);
            // Random deterministic policies never beat the optimum.
            let mut state = seed;
            let actions = (0..p.num_states()).map(|x| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let (_, len) = p.row(x);
                let ok: Vec<u32> = (0..len as u32).filter(|&u| p.allowed(x, u)).collect();
                if ok.is_empty() { 0 } else { ok[(state >> 33) as usize % ok.len()] }
            }).collect();
            let pol = Policy { product: p.clone(), actions };
            let e = evaluate(&pol).unwrap();
            // The training return agrees with the value-iteration code's policy evaluation.
            let start = product_start(&p);
            let ids: Vec<u32> = start.iter().map(|s| s.0).collect();
            let v = policy_value(&p, &pol.actions, &ids, 1e-13, 10_000_000);
            let v0: f64 = start.iter().map(|&(x, w)| w * v[x as usize]).sum();
            prop_assert!((e.value - v0).abs() < 1e-8, "value {} vs {}", e.value, v0);
            prop_assert!(e.discounted_violation >= 0.0 && e.violation_rate >= 0.0);
            for v in [e.p_accept, e.p_exact] {
                prop_assert!((-1e-12..=1.0 + 1e-12).contains(&v));
            }
            prop_assert!(e.p_exact <= e.p_accept + 1e-9);
            prop_assert!(e.p_exact <= f.max_p_phi + 1e-6,
                "random policy {} beats optimum {}", e.p_exact, f.max_p_phi);
            let total: f64 = e.bsccs.iter().map(|b| b.probability).sum();
            prop_assert!((total - 1.0).abs() < 1e-9, "BSCC mass {}", total);
        }
    }

    #[test]
    fn mecs_are_closed_and_strongly_connected(
        rows in (1usize..8).prop_flat_map(|n| prop::collection::vec(
            prop::collection::vec((0u64..4, prop::collection::vec(0..n as u32, 1..3)), 0..3), n)),
    ) {
        let m = explicit_from(&rows);
        let mecs = mec_decomposition(&m, None);
        let owner = m.choice_states();
        let mut seen = vec![false; m.num_states()];
        for e in &mecs {
            let inside = |x: u32| e.states.binary_search(&x).is_ok();
            for &x in &e.states {
                prop_assert!(!seen[x as usize], "state {} in two MECs", x);
                seen[x as usize] = true;
                prop_assert!(e.choices.iter().any(|&c| owner[c as usize] == x));
            }
            for &c in &e.choices {
                prop_assert!(inside(owner[c as usize]));
                prop_assert!(m.targets(c as usize).iter().all(|&t| inside(t)));
            }
            // Strongly connected under the kept choices.
            let local: Vec<u32> = e.states.clone();
            let owner = &owner;
            let comp = sccs(local.len(), |i| {
                let x = local[i];
                e.choices.iter()
                    .filter(move |&&c| owner[c as usize] == x)
                    .flat_map(|&c| m.targets(c as usize).iter())
                    .map(|t| local.binary_search(t).unwrap())
                    .collect::<Vec<_>>()
            });
            prop_assert!(comp.iter().all(|&c| c == comp[0]));
        }
        // Maximality: a choice left out of every MEC leaves its MEC (or its state is in none).
        for x in 0..m.num_states() as u32 {
            let Some(e) = mecs.iter().find(|e| e.states.contains(&x)) else { continue };
            for c in m.choices(x) {
                if !e.choices.contains(&(c as u32)) {
                    prop_assert!(m.targets(c).iter().any(|t| !e.states.contains(t)));
                }
            }
        }
    }
}

fn case_1() -> (Mdp, Automaton) {
    let map = ". . . . B3\n. O . . .\n. . S . .\n. . . o .\nB1 . . . B2";
    let legend: Vec<(String, Vec<(String, f64)>)> = vec![
        ("B1".into(), vec![("b1".into(), 1.0)]),
        ("B2".into(), vec![("b2".into(), 1.0)]),
        ("B3".into(), vec![("b3".into(), 1.0)]),
        ("S".into(), vec![("sply".into(), 0.8)]),
        ("O".into(), vec![("obs".into(), 1.0)]),
        ("o".into(), vec![("obs".into(), 0.1)]),
    ];
    let grid = GridMap::parse(map, &legend).unwrap();
    (
        unicycle(&grid, (0, 0, 0)).unwrap(),
        aut("GF b1 & GF b2 & GF b3 & G !obs"),
    )
}

#[test]
fn theorem_1_guidance_with_and_without_violations() {
    let (m, a) = case_1();
    let p = product(&m, &a, ProductMode::Relaxed, RewardConfig::paper(8.0));
    let f = feasibility(&m, &a).unwrap();
    let pol = f.scheduler.to_policy(p.clone()).unwrap();
    let g = guidance(&p, Some(&pol)).unwrap();
    println!("{}", g.explain());
    // Worst case: astronomically large ratio (p_min^N), so the paper's r_acc/β fails it.
    assert!(g.worst_case.ratio_log10() > 100.0);
    assert!(!g.worst_case.satisfied(g.ratio(), g.gamma));
    // A violation-free witness needs nothing.
    let w = g.witness.as_ref().unwrap();
    assert_eq!((w.recurrent_cost, w.transient_cost), (0, 0));
    assert!(w.bounds.satisfied(g.ratio(), g.gamma));
    assert_eq!(w.bounds.binding, ldgba_core::analysis::Binding::None);
    // A faking witness on the corridor: the bounds bind on the recurrent class.
    let c = corridor(4);
    let a2 = aut("GF b1 & GF b2");
    let p2 = product(&c, &a2, ProductMode::Relaxed, RewardConfig::paper(1.0));
    let fake = policy_by(&p2, |_| (2, Some(a2.all_sets())));
    let g2 = guidance(&p2, Some(&fake)).unwrap();
    println!("{}", g2.explain());
    let w2 = g2.witness.unwrap();
    assert_eq!((w2.recurrent_states, w2.recurrent_cost), (1, 1));
    // One state, earning every step: (15) and (18) both need r_acc/β ≥ 1.
    assert!(w2.bounds.ratio_log10().abs() < 1e-12);
    assert!(w2.bounds.satisfied(10.0, 0.999));
    assert!(!w2.bounds.satisfied(0.5, 0.999));
}
