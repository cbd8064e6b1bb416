//! LTL printer. PLACEHOLDER: being written in a helper branch.

use super::formula::{Arena, FId};

/// Print a formula so that parsing the text gives the same formula back.
pub fn to_string(_arena: &Arena, f: FId) -> String {
    format!("{f:?}")
}
