//! The reference evaluator of `common` on its own: hand-computed truth values, a second
//! evaluator written from the textbook semantics, dualities, and the checker on hand-built
//! automata. None of this depends on the parser, printer or translator.

mod common;

use common::*;
use ldgba_core::{Arena, Automaton, Cube, Edge, FId, Guard, Node, State};
use rand::Rng;
use std::collections::HashMap;

/// Evaluate a prefix-notation formula over `a, b, c, d` on a lasso written as in `lasso`.
fn holds(formula: &str, word: &str) -> bool {
    let (mut arena, _) = arena_with_aps(4);
    let f = prefix_formula(&mut arena, formula);
    eval(&arena, f, &identity_bits(&arena), &lasso(word))
}

#[test]
fn hand_computed_truth_values() {
    let cases: &[(&str, &str, bool)] = &[
        // Propositional.
        ("true", "| .", true),
        ("false", "| abcd", false),
        ("a", "a | .", true),
        ("a", ". | a", false),
        ("! a", ". | a", true),
        ("& a b", "ab | .", true),
        ("& a b", "a | b", false),
        ("| a b", "b | .", true),
        ("| c d", "ab | cd", false),
        ("-> a b", ". | .", true),
        ("-> a b", "a | b", false),
        ("<-> a b", ". | ab", true),
        ("<-> a b", "a | ab", false),
        ("^ a b", "a | .", true),
        ("^ a b", "ab | .", false),
        // Next, including at the loop boundary (successor of the last position is |u|).
        ("X a", ". a | .", true),
        ("X a", "a . | a", false),
        ("X a", "| a .", false),
        ("X a", "| . a", true),
        ("X a", ". | a", true),
        ("X X a", ". | a .", false),
        ("X X X a", ". | a .", true),
        ("X X X X a", "| a . .", false),
        ("X X X a", "| a . .", true),
        // Eventually and always.
        ("F a", ". . | . a", true),
        ("F a", "a | .", true),
        ("F a", "| .", false),
        ("G a", "a a | a", true),
        ("G a", "a | a .", false),
        ("G a", ". | a", false),
        ("X G a", ". | a", true),
        ("G F a", "| a .", true),
        ("G F a", "a a a | .", false),
        ("F G a", ". . | a", true),
        ("F G a", "| a .", false),
        ("F G a", "| a . a", false),
        ("G F & a X a", "| a a .", true),
        ("G F & a X a", "| a . a .", false),
        // Strong and weak until.
        ("U a b", "a a | b", true),
        ("U a b", "b | .", true),
        ("U a b", "a . | b", false),
        ("U a b", "| a", false),
        ("U a b", "| a a b", true),
        ("W a b", "| a", true),
        ("W a b", "a . | b", false),
        ("W a b", "a a | b", true),
        ("W a b", ". | a", false),
        // Release and strong release.
        ("R a b", "| b", true),
        ("R a b", "b ab | .", true),
        ("R a b", "b b | .", false),
        ("R a b", "b a | .", false),
        ("R a b", "ab | .", true),
        ("M a b", "| b", false),
        ("M a b", "b ab | .", true),
        ("M a b", "ab | .", true),
        ("M a b", "b a | ab", false),
        // Nesting.
        ("G -> a X b", "| a b", true),
        ("G -> a X b", "| a a b", false),
        ("G -> a F b", "| a . . b", true),
        ("G -> a F b", "a | .", false),
        ("U a U b c", "a b | c", true),
        ("U a U b c", "a b a | c", false),
        ("G U a b", "| a b", true),
        ("G U a b", "b | a", false),
        ("F & c X ! c", "| c c .", true),
        ("^ G F a G F b", "| a .", true),
    ];
    assert!(cases.len() >= 30);
    for &(f, w, expected) in cases {
        assert_eq!(holds(f, w), expected, "formula {f:?} on lasso {w:?}");
    }
}

#[test]
fn values_at_every_position() {
    let (mut arena, _) = arena_with_aps(2);
    let bits = identity_bits(&arena);
    let w = lasso("a . a | b .");
    let f = prefix_formula(&mut arena, "U a b");
    assert_eq!(
        eval_positions(&arena, f, &bits, &w),
        [false, false, true, true, false]
    );
    let g = prefix_formula(&mut arena, "X a");
    assert_eq!(
        eval_positions(&arena, g, &bits, &w),
        [false, true, false, false, false]
    );
    let h = prefix_formula(&mut arena, "G F b");
    assert_eq!(eval_positions(&arena, h, &bits, &w), [true; 5]);
}

/// Positions visited from `p` in `len` steps; they include every position reachable from `p`.
fn path(w: &Lasso, mut p: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(w.len());
    for _ in 0..w.len() {
        out.push(p);
        p = w.succ(p);
    }
    out
}

/// Textbook semantics with quantifiers over the positions ahead, bounded by the lasso length.
fn reference(
    arena: &Arena,
    f: FId,
    w: &Lasso,
    p: usize,
    memo: &mut HashMap<(FId, usize), bool>,
) -> bool {
    if let Some(&v) = memo.get(&(f, p)) {
        return v;
    }
    let mut at = |g: FId, q: usize| reference(arena, g, w, q, memo);
    let ps = path(w, p);
    let v = match arena.node(f).clone() {
        Node::True => true,
        Node::False => false,
        Node::Ap(i) => w.letter(p) >> i & 1 == 1,
        Node::Not(a) => !at(a, p),
        Node::And(cs) => cs.iter().all(|&c| at(c, p)),
        Node::Or(cs) => cs.iter().any(|&c| at(c, p)),
        Node::Implies(a, b) => !at(a, p) || at(b, p),
        Node::Iff(a, b) => at(a, p) == at(b, p),
        Node::Xor(a, b) => at(a, p) != at(b, p),
        Node::Next(a) => at(a, w.succ(p)),
        Node::Finally(a) => ps.iter().any(|&q| at(a, q)),
        Node::Globally(a) => ps.iter().all(|&q| at(a, q)),
        Node::Until(a, b) => (0..ps.len()).any(|k| at(b, ps[k]) && (0..k).all(|j| at(a, ps[j]))),
        Node::WeakUntil(a, b) => {
            (0..ps.len()).any(|k| at(b, ps[k]) && (0..k).all(|j| at(a, ps[j])))
                || ps.iter().all(|&q| at(a, q))
        }
        Node::Release(a, b) => (0..ps.len()).all(|k| at(b, ps[k]) || (0..k).any(|j| at(a, ps[j]))),
        Node::StrongRelease(a, b) => {
            (0..ps.len()).any(|k| at(a, ps[k]) && (0..=k).all(|j| at(b, ps[j])))
        }
    };
    memo.insert((f, p), v);
    v
}

#[test]
fn agrees_with_textbook_semantics_on_every_subformula_and_position() {
    for i in 0..3000 {
        let mut rng = rng_for(0xE7A1, i);
        let (mut arena, aps) = arena_with_aps(4);
        let size = rng.random_range(1..=25);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        let w = random_lasso(&mut rng, 0xF);
        let mut memo = HashMap::new();
        for (g, vals) in eval_all(&arena, f, &identity_bits(&arena), &w) {
            for (p, &v) in vals.iter().enumerate() {
                assert_eq!(
                    v,
                    reference(&arena, g, &w, p, &mut memo),
                    "{} at {p} on {w}",
                    render(&arena, g)
                );
            }
        }
    }
}

#[test]
fn dualities_and_expansions() {
    for i in 0..3000 {
        let mut rng = rng_for(0xD0A1, i);
        let (mut arena, aps) = arena_with_aps(4);
        let (s1, s2) = (rng.random_range(1..=12), rng.random_range(1..=12));
        let phi = random_formula(&mut arena, &mut rng, s1, &aps);
        let psi = random_formula(&mut arena, &mut rng, s2, &aps);
        let w = random_lasso(&mut rng, 0xF);
        let bits = identity_bits(&arena);
        let ev = |arena: &Arena, f: FId| eval(arena, f, &bits, &w);
        let ctx = format!(
            "phi = {}, psi = {}, word {w}",
            render(&arena, phi),
            render(&arena, psi)
        );
        let a = &mut arena;
        // Build both sides with raw nodes where the constructors would fold them away.
        let not_phi = a.not(phi);
        assert_eq!(ev(a, not_phi), !ev(a, phi), "negation: {ctx}");
        let u = a.until(phi, psi);
        let xu = a.next(u);
        let step = a.and2(phi, xu);
        let unfolded = a.or2(psi, step);
        assert_eq!(ev(a, u), ev(a, unfolded), "U expansion: {ctx}");
        let r = a.release(phi, psi);
        let not_psi = a.not(psi);
        let nu = a.until(not_phi, not_psi);
        let dual = a.not(nu);
        assert_eq!(ev(a, r), ev(a, dual), "R = !(!phi U !psi): {ctx}");
        let wu = a.weak_until(phi, psi);
        let g = a.globally(phi);
        let wdef = a.or2(u, g);
        assert_eq!(ev(a, wu), ev(a, wdef), "W = U | G: {ctx}");
        let m = a.strong_release(phi, psi);
        let both = a.and2(phi, psi);
        let mdef = a.until(psi, both);
        assert_eq!(ev(a, m), ev(a, mdef), "M = psi U (phi & psi): {ctx}");
        let fphi = a.finally(phi);
        let tu = a.until(a.tt(), phi);
        assert_eq!(ev(a, fphi), ev(a, tu), "F = true U: {ctx}");
        let nfn = a.finally(not_phi);
        let gdef = a.not(nfn);
        assert_eq!(ev(a, g), ev(a, gdef), "G = !F!: {ctx}");
        let xn = a.next(not_phi);
        let nx = a.next(phi);
        let nxn = a.not(nx);
        assert_eq!(ev(a, xn), ev(a, nxn), "X self-dual: {ctx}");
        let imp = a.implies(phi, psi);
        let impdef = a.or2(not_phi, psi);
        assert_eq!(ev(a, imp), ev(a, impdef), "->: {ctx}");
        let iff = a.iff(phi, psi);
        let xor = a.xor(phi, psi);
        assert_eq!(ev(a, iff), !ev(a, xor), "<-> vs xor: {ctx}");
    }
}

#[test]
fn invariant_under_unrolling_the_lasso() {
    for i in 0..3000 {
        let mut rng = rng_for(0x0770, i);
        let (mut arena, aps) = arena_with_aps(3);
        let size = rng.random_range(1..=20);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        let w = random_lasso(&mut rng, 0x7);
        let bits = identity_bits(&arena);
        let v = eval(&arena, f, &bits, &w);
        let mut rotated = w.prefix.clone();
        rotated.push(w.cycle[0]);
        let mut cycle = w.cycle[1..].to_vec();
        cycle.push(w.cycle[0]);
        let variants = [
            w.unroll_into_prefix(),
            w.double_cycle(),
            Lasso::new(rotated, cycle),
        ];
        for w2 in variants {
            assert_eq!(
                eval(&arena, f, &bits, &w2),
                v,
                "{} on {w} vs {w2}",
                render(&arena, f)
            );
        }
    }
}

/// Automaton over `aps` from `(source, target, cube as (care, value), marks)` edges.
fn automaton(
    aps: &[&str],
    num_sets: u32,
    edges: &[(u32, u32, (u64, u64), u64)],
    eps: &[(u32, u32)],
) -> Automaton {
    let mut aut = Automaton::new(aps.iter().map(|s| s.to_string()).collect(), num_sets);
    let n = edges
        .iter()
        .map(|e| e.0.max(e.1))
        .chain(eps.iter().map(|e| e.0.max(e.1)))
        .max()
        .unwrap_or(0);
    aut.states = vec![State::default(); n as usize + 1];
    for &(q, target, (care, value), marks) in edges {
        let guard = Guard {
            cubes: vec![Cube { care, value }],
        };
        aut.states[q as usize].edges.push(Edge {
            target,
            guard,
            marks,
        });
    }
    for &(q, t) in eps {
        aut.states[q as usize].epsilon.push(t);
    }
    aut.initial = vec![0];
    aut
}

fn checker_verdict(formula: &str, aut: &Automaton) -> Result<(), String> {
    let (mut arena, _) = arena_with_aps(4);
    let f = prefix_formula(&mut arena, formula);
    let mut rng = rng_for(7, 0);
    Checker::new(
        &arena,
        f,
        CheckConfig {
            random: 50,
            exhaustive_max_aps: 4,
        },
        &mut rng,
    )
    .check(aut, "hand")
}

#[test]
fn checker_accepts_correct_hand_built_automata() {
    let gfa = automaton(&["a"], 1, &[(0, 0, (1, 1), 1), (0, 0, (1, 0), 0)], &[]);
    checker_verdict("G F a", &gfa).unwrap();
    // FG a: guess the point from which a holds forever (an ε-jump into the deterministic part).
    let fga = automaton(
        &["a"],
        1,
        &[(0, 0, (0, 0), 0), (1, 1, (1, 1), 1)],
        &[(0, 1)],
    );
    checker_verdict("F G a", &fga).unwrap();
    // a U b over APs listed in another order than the arena's.
    let aub = automaton(
        &["b", "a"],
        1,
        &[(0, 1, (1, 1), 0), (0, 0, (3, 2), 0), (1, 1, (0, 0), 1)],
        &[],
    );
    checker_verdict("U a b", &aub).unwrap();
    // An AP of the formula that does not matter may be missing; an extra AP may be present.
    let all = automaton(&["a"], 0, &[(0, 0, (0, 0), 0)], &[]);
    checker_verdict("| a -> b b", &all).unwrap();
    let ga = automaton(&["z", "a"], 0, &[(0, 0, (2, 2), 0)], &[]);
    checker_verdict("G a", &ga).unwrap();
}

#[test]
fn checker_rejects_wrong_automata() {
    let gfa = automaton(&["a"], 1, &[(0, 0, (1, 1), 1), (0, 0, (1, 0), 0)], &[]);
    let err = checker_verdict("F G a", &gfa).unwrap_err();
    assert!(err.contains("disagree"), "{err}");
    // Missing AP that matters: `a` alone for `a & b`.
    let a = automaton(&["a"], 1, &[(0, 1, (1, 1), 0), (1, 1, (0, 0), 1)], &[]);
    assert!(checker_verdict("& a b", &a)
        .unwrap_err()
        .contains("missing from the automaton"));
    // Nondeterminism inside the marked part is not limit-deterministic.
    let nd = automaton(
        &["a"],
        1,
        &[(0, 0, (0, 0), 1), (0, 1, (0, 0), 0), (1, 1, (0, 0), 1)],
        &[],
    );
    assert!(checker_verdict("true", &nd)
        .unwrap_err()
        .contains("limit-deterministic"));
}

#[test]
#[should_panic(expected = "automaton and evaluator disagree")]
fn check_formula_panics_on_mismatch() {
    let (mut arena, _) = arena_with_aps(1);
    let f = prefix_formula(&mut arena, "G a");
    let wrong = automaton(&["a"], 0, &[(0, 0, (0, 0), 0)], &[]);
    check_formula(
        &arena,
        f,
        &wrong,
        "wrong",
        CheckConfig::STANDARD,
        &mut rng_for(1, 1),
    );
}

#[test]
fn small_lassos_cover_distinct_words() {
    let letters = letters_over(&[0, 1]);
    let ws = small_lassos(&letters);
    // 4 + 12 loops without prefix; with a prefix x, every loop not ending in x.
    assert_eq!(ws.len(), 16 + 4 * 12);
    let unique: std::collections::HashSet<_> = ws.iter().collect();
    assert_eq!(unique.len(), ws.len());
}

#[test]
fn random_formulas_use_every_operator() {
    let mut seen = std::collections::HashSet::new();
    for i in 0..500 {
        let mut rng = rng_for(0x0FE, i);
        let (mut arena, aps) = arena_with_aps(4);
        let f = random_formula(&mut arena, &mut rng, 20, &aps);
        let mut stack = vec![f];
        while let Some(g) = stack.pop() {
            seen.insert(std::mem::discriminant(arena.node(g)));
            stack.extend(arena.children(g));
        }
    }
    // Every variant of `Node`: True, False, Ap and the 13 operators.
    assert_eq!(seen.len(), 16);
}
