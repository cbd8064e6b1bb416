//! The PRISM explicit-file reader returns `Ok` or `Err` on any input; what it accepts is
//! valid. The input is split into the `.tra`, `.lab` and `.sta` texts at `\x00` bytes.
#![no_main]

use ldgba_core::mdp::Mdp;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let mut parts = text.split('\0');
    let tra = parts.next().unwrap_or("");
    let lab = parts.next().unwrap_or("");
    let sta = parts.next();
    match Mdp::from_explicit(tra, lab, sta) {
        Ok(mdp) => mdp.validate().expect("a loaded MDP is valid"),
        Err(e) => drop(e.to_string()),
    }
});
