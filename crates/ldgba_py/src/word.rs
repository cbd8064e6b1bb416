//! Conversions between Python values and the core's letters and guards.

use std::collections::HashMap;

use ldgba_core::{Cube, Guard};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::{unknown_ap, LdgbaError};

/// Maps AP names to letter bits for one automaton.
pub struct Alphabet<'a> {
    aps: &'a [String],
    bit: HashMap<&'a str, u64>,
}

impl<'a> Alphabet<'a> {
    /// The alphabet 2^aps; an AP beyond bit 63 cannot occur in a letter and is left out.
    pub fn new(aps: &'a [String]) -> Self {
        let bit = aps
            .iter()
            .enumerate()
            .filter_map(|(i, a)| Some((a.as_str(), 1u64.checked_shl(u32::try_from(i).ok()?)?)))
            .collect();
        Alphabet { aps, bit }
    }

    /// A word: an iterable of letters. `what` names the argument in error messages.
    pub fn word(&self, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<u64>> {
        reject_str(obj, &format!("{what} must be a list of letters"))?;
        let mut out = Vec::new();
        for item in obj.try_iter().map_err(|_| not_iterable(obj, what))? {
            out.push(self.letter(&item?)?);
        }
        Ok(out)
    }

    /// A letter: an iterable of the names of the APs that are true.
    pub fn letter(&self, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
        const HINT: &str = "a letter must be an iterable of AP names such as {\"a\", \"b\"}";
        // A bare str would iterate its characters, silently reading "ab" as {"a", "b"}.
        reject_str(obj, HINT)?;
        let iter = obj
            .try_iter()
            .map_err(|_| PyTypeError::new_err(format!("{HINT}, not {}", type_name(obj))))?;
        let mut mask = 0u64;
        for item in iter {
            let item = item?;
            let name: String = item.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{HINT}; got an element of type {}",
                    type_name(&item)
                ))
            })?;
            match self.bit.get(name.as_str()) {
                Some(b) => mask |= b,
                None if self.aps.contains(&name) => {
                    return Err(LdgbaError::new_err(format!(
                        "AP '{name}' is beyond the 64 APs a letter can hold"
                    )))
                }
                None => return Err(unknown_ap(&name, self.aps)),
            }
        }
        Ok(mask)
    }
}

fn reject_str(obj: &Bound<'_, PyAny>, msg: &str) -> PyResult<()> {
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("{msg}, not a str")));
    }
    Ok(())
}

fn not_iterable(obj: &Bound<'_, PyAny>, what: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "{what} must be a list of letters, not {}",
        type_name(obj)
    ))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".to_string())
}

/// A guard as LTL text over `aps` (`true`, `false`, or cubes joined by `|`), parseable again.
pub fn guard_text(aps: &[String], g: &Guard) -> String {
    if g.is_false() {
        return "false".to_string();
    }
    let cubes: Vec<String> = g.cubes.iter().map(|c| cube_text(aps, c)).collect();
    if cubes.len() == 1 {
        return cubes.into_iter().next().unwrap_or_default();
    }
    let parts: Vec<String> = cubes
        .into_iter()
        .map(|c| {
            if c.contains(" & ") {
                format!("({c})")
            } else {
                c
            }
        })
        .collect();
    parts.join(" | ")
}

fn cube_text(aps: &[String], c: &Cube) -> String {
    if c.care == 0 {
        return "true".to_string();
    }
    let lits: Vec<String> = (0..64u32)
        .filter(|i| c.care >> i & 1 == 1)
        .map(|i| {
            let name = aps
                .get(i as usize)
                .map(|a| ap_text(a))
                .unwrap_or_else(|| format!("\"ap{i}\""));
            if c.value >> i & 1 == 1 {
                name
            } else {
                format!("!{name}")
            }
        })
        .collect();
    lits.join(" & ")
}

/// An AP name as the parser reads it back: bare when it is a plain word that is not a keyword
/// and does not start with F, G or X (which would read as operators), else double-quoted.
pub fn ap_text(name: &str) -> String {
    const KEYWORDS: [&str; 10] = ["true", "false", "tt", "ff", "xor", "U", "W", "R", "V", "M"];
    let mut chars = name.chars();
    let plain = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !name.starts_with(['F', 'G', 'X'])
        && !KEYWORDS.contains(&name);
    if plain {
        name.to_string()
    } else {
        format!("\"{}\"", name.replace('\\', "\\\\").replace('"', "\\\""))
    }
}
