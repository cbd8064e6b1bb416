//! The DRN reader returns `Ok` or `Err` on any text; what it accepts is valid, and our DRN
//! export of it reads back with one state per exported state. The export adds the label
//! `init`, so a model with 64 APs exports 65 labels: reading that back must fail with
//! `TooManyLabels` (found by this target; the documented limit, not a crash of the reader).
#![no_main]

use ldgba_core::mdp::{Mdp, MdpError, MAX_APS};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Mdp::from_drn(text) {
        Ok(mdp) => {
            mdp.validate().expect("a loaded MDP is valid");
            let ex = mdp.export_drn().expect("a valid MDP exports");
            match Mdp::from_drn(&ex.text) {
                Ok(back) => assert_eq!(back.num_states(), ex.origin.len()),
                Err(MdpError::TooManyLabels { .. }) if mdp.aps.len() >= MAX_APS => {}
                Err(e) => panic!("exported DRN does not read back: {e}\n{}", ex.text),
            }
        }
        Err(e) => drop(e.to_string()),
    }
});
