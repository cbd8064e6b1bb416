//! The MDP JSON loader returns `Ok` or `Err` on any text; what it accepts is valid and
//! survives a write/read round trip.
#![no_main]

use ldgba_core::mdp::Mdp;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Mdp::from_json(text) {
        Ok(mdp) => {
            mdp.validate().expect("a loaded MDP is valid");
            let written = mdp.to_json();
            if let Err(e) = Mdp::from_json(&written) {
                panic!("written MDP does not read back: {e}\n{written}");
            }
            let _ = mdp.normalized();
        }
        Err(e) => drop(e.to_string()),
    }
});
