//! Panics caught at an API boundary and turned into a one-line message, so that front ends
//! (the Python bindings) report a bug as an ordinary error instead of unwinding into a
//! caller that cannot handle it.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Run `f`; a panic becomes `Err` with [`panic_message`] for the call named `what`.
pub fn catch<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, String> {
    // The state `f` touched is dropped or left to the caller, who only reports the error.
    catch_unwind(AssertUnwindSafe(f)).map_err(|payload| panic_message(what, payload.as_ref()))
}

/// The one-line message of a caught panic: where, the panic text, and that it is our bug.
pub fn panic_message(what: &str, payload: &(dyn Any + Send)) -> String {
    let detail = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    let detail = detail.lines().next().unwrap_or_default();
    format!("internal error in {what}: {detail} (this is a bug in ldgba_rl; please report it)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_pass_through() {
        assert_eq!(catch("add", || 1 + 1), Ok(2));
    }

    #[test]
    fn panics_of_every_payload_become_one_line_messages() {
        let e = catch("parse", || -> u8 { panic!("index out of bounds") }).unwrap_err();
        assert_eq!(
            e,
            "internal error in parse: index out of bounds (this is a bug in ldgba_rl; please report it)"
        );
        let n = 3;
        let e = catch("run", || -> u8 { panic!("bad state {n}\nsecond line") }).unwrap_err();
        assert!(e.starts_with("internal error in run: bad state 3 ("), "{e}");
        let e = catch("odd", || std::panic::panic_any(42u32)).unwrap_err();
        assert!(e.contains("unknown panic"), "{e}");
    }
}
