//! The HOA reader returns `Ok` or `Err` on any text; what it accepts can be written,
//! checked and run.
#![no_main]

use ldgba_core::automaton::{accepts_lasso, from_hoa, is_limit_deterministic, to_hoa, EpsilonMode};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match from_hoa(text) {
        Ok(aut) => {
            let _ = is_limit_deterministic(&aut);
            let _ = accepts_lasso(&aut, &[0], &[u64::MAX, 1]);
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
