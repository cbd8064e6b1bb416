//! The allowed values of a parameter, checked on its JSON form so that one rule serves the
//! scenario reader, the Python keywords and the CLI overrides alike.

use serde_json::Value;

/// The values a parameter may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Range {
    /// An integer at least the bound (and at most `u64::MAX`).
    IntAtLeast(u64),
    /// A number in [0, 1].
    Unit,
    /// A number in (0, 1).
    OpenUnit,
    /// A number in (0, 1].
    UnitOpenLeft,
    /// A finite number ≥ 0.
    NonNegative,
    /// A finite number ≥ 0, or `null` for "derived" (documented per parameter).
    OptionalNonNegative,
    /// Any finite number.
    Finite,
    /// `true` or `false`.
    Bool,
    /// One of the given names.
    OneOf(&'static [&'static str]),
    /// A schedule table `{kind = ..., ...}`, checked by the schedule's own reader.
    Schedule(&'static str),
}

impl Range {
    /// The rule in words, as messages and the docs table show it.
    pub fn describe(&self) -> String {
        match *self {
            Range::IntAtLeast(lo) => format!("an integer >= {lo}"),
            Range::Unit => "a number in [0, 1]".into(),
            Range::OpenUnit => "a number in (0, 1)".into(),
            Range::UnitOpenLeft => "a number in (0, 1]".into(),
            Range::NonNegative => "a finite number >= 0".into(),
            Range::OptionalNonNegative => "a finite number >= 0 (unset: derived)".into(),
            Range::Finite => "a finite number".into(),
            Range::Bool => "true or false".into(),
            Range::OneOf(names) => {
                let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
                format!("one of {}", quoted.join(", "))
            }
            Range::Schedule(kinds) => format!("a schedule table ({kinds})"),
        }
    }

    /// Whether `v` satisfies the rule (schedules are checked when they are read).
    pub fn admits(&self, v: &Value) -> bool {
        let num = |v: &Value| v.as_f64().filter(|x| x.is_finite() && !v.is_boolean());
        match *self {
            Range::IntAtLeast(lo) => v.as_u64().is_some_and(|x| x >= lo),
            Range::Unit => num(v).is_some_and(|x| (0.0..=1.0).contains(&x)),
            Range::OpenUnit => num(v).is_some_and(|x| x > 0.0 && x < 1.0),
            Range::UnitOpenLeft => num(v).is_some_and(|x| x > 0.0 && x <= 1.0),
            Range::NonNegative => num(v).is_some_and(|x| x >= 0.0),
            Range::OptionalNonNegative => v.is_null() || num(v).is_some_and(|x| x >= 0.0),
            Range::Finite => num(v).is_some(),
            Range::Bool => v.is_boolean(),
            Range::OneOf(names) => v.as_str().is_some_and(|s| names.contains(&s)),
            Range::Schedule(_) => v.is_object() || v.is_string(),
        }
    }
}

/// A JSON value as a message shows it: numbers and names as written, not as JSON text.
pub(crate) fn shown(v: &Value) -> String {
    match v {
        Value::String(s) => format!("'{s}'"),
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() && x.fract() == 0.0 && x.abs() < 1e15 => format!("{x:.1}"),
            _ => n.to_string(),
        },
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn rules_admit_what_they_describe() {
        assert!(Range::IntAtLeast(1).admits(&json!(1)));
        assert!(!Range::IntAtLeast(1).admits(&json!(0)));
        assert!(!Range::IntAtLeast(1).admits(&json!(1.5)));
        assert!(!Range::IntAtLeast(0).admits(&json!(-1)));
        assert!(Range::OpenUnit.admits(&json!(0.5)));
        assert!(!Range::OpenUnit.admits(&json!(1.0)));
        assert!(!Range::Finite.admits(&json!(true)));
        assert!(Range::OptionalNonNegative.admits(&Value::Null));
        assert!(Range::OneOf(&["a", "b"]).admits(&json!("b")));
        assert_eq!(Range::OneOf(&["a", "b"]).describe(), "one of 'a', 'b'");
        assert_eq!(shown(&json!(-1.0)), "-1.0");
        assert_eq!(shown(&json!(3)), "3");
    }
}
