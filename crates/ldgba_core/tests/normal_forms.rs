//! The library's NNF and simplifier keep the language (checked with the reference evaluator).

mod common;

use common::*;
use ldgba_core::ltl::{is_nnf, nnf, simplify};
use rand::Rng;

#[test]
fn nnf_and_simplify_preserve_semantics() {
    let failures = parallel_failures(3000, |i| {
        let mut rng = rng_for(0x4F, i as u64);
        let (mut arena, aps) = arena_with_aps(rng.random_range(2..=4));
        let size = rng.random_range(1..=20);
        let f = random_formula(&mut arena, &mut rng, size, &aps);
        let n = nnf(&mut arena, f);
        let s = simplify(&mut arena, f);
        if !is_nnf(&arena, n) || !is_nnf(&arena, s) {
            return Err(format!(
                "not in NNF: nnf {} / simplify {}",
                render(&arena, n),
                render(&arena, s)
            ));
        }
        let bits = identity_bits(&arena);
        let mut words: Vec<Lasso> = (0..40).map(|_| random_lasso(&mut rng, 0xF)).collect();
        words.extend(small_lassos(&letters_over(&[0, 1])));
        for w in words {
            let v = eval(&arena, f, &bits, &w);
            for (what, g) in [("nnf", n), ("simplify", s)] {
                if eval(&arena, g, &bits, &w) != v {
                    return Err(format!(
                        "{what} changed the truth value on {}: {} gives {}, original {} gives {v}",
                        w.show(arena.ap_names()),
                        render(&arena, g),
                        !v,
                        render(&arena, f)
                    ));
                }
            }
        }
        Ok(())
    });
    assert_no_failures("formulas", 3000, &failures);
}
