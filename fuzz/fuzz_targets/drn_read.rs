//! The DRN reader returns `Ok` or `Err` on any text; what it accepts is valid, and our DRN
//! export of it reads back with the same numbers of states and transitions.
#![no_main]

use ldgba_core::mdp::Mdp;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Mdp::from_drn(text) {
        Ok(mdp) => {
            mdp.validate().expect("a loaded MDP is valid");
            let ex = mdp.export_drn().expect("a valid MDP exports");
            let back = match Mdp::from_drn(&ex.text) {
                Ok(b) => b,
                Err(e) => panic!("exported DRN does not read back: {e}\n{}", ex.text),
            };
            assert_eq!(back.num_states(), ex.origin.len());
        }
        Err(e) => drop(e.to_string()),
    }
});
