//! The HOA reader returns `Ok` or `Err` on any text; what it accepts can be written,
//! checked, run and converted to an LDGBA. Streams of several automata are counted and their
//! second automaton read.
#![no_main]

use ldgba_core::automaton::{
    accepts_lasso, from_hoa, from_hoa_index, hoa_count, is_limit_deterministic, to_hoa,
    EpsilonMode,
};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let n = hoa_count(text);
    if let Ok(second) = from_hoa_index(text, 1) {
        assert!(n >= 2, "index 1 read from a text of {n} automata");
        let _ = second.to_ldgba(1000);
    }
    match from_hoa(text) {
        Ok(aut) => {
            let _ = is_limit_deterministic(&aut);
            let _ = accepts_lasso(&aut, &[0], &[u64::MAX, 1]);
            if let Ok(l) = aut.to_ldgba(1000) {
                assert!(is_limit_deterministic(&l), "conversion not limit-deterministic");
            }
            for mode in [EpsilonMode::Keep, EpsilonMode::Fold] {
                let written = to_hoa(&aut, mode);
                if let Err(e) = from_hoa(&written) {
                    panic!("written automaton does not read back: {e}\n{written}");
                }
            }
        }
        Err(e) => drop(e.to_string()),
    }
});
