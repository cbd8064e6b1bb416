//! The LTL parser returns `Ok` or `Err` on any text; what it accepts prints and re-parses
//! to the same formula.
#![no_main]

use ldgba_core::ltl::{nnf, parse, to_string};
use ldgba_core::Arena;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut arena = Arena::new();
    match parse(&mut arena, text) {
        Ok(f) => {
            let printed = to_string(&arena, f);
            let g = parse(&mut arena, &printed).expect("printed formula must re-parse");
            assert_eq!(f, g, "print/parse round trip changed {text:?} ({printed:?})");
            let _ = nnf(&mut arena, f);
        }
        Err(e) => drop((e.to_string(), e.excerpt())),
    }
});
