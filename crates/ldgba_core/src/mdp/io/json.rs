//! The generic JSON format of docs/formats.md:
//!
//! ```json
//! {"aps": ["a", "obs"], "num_states": 3, "initial_state": 0,
//!  "state_names": ["s0", "s1", "s2"], "actions": ["go", "stay"],
//!  "transitions": [[0, "go", 1, 0.9], [0, "go", 0, 0.1], ...],
//!  "labels": [[1, ["a"], 0.8], [1, [], 0.2], ...]}
//! ```
//!
//! `state_names`, `actions`, `labels` and `initial_state` (default 0) are optional; a state with
//! no `labels` entry has the empty label with probability 1. Unknown keys are rejected so that
//! a misspelt key is not silently ignored.

use std::collections::HashMap;
use std::fmt::Write as _;

use serde::Deserialize;

use crate::mdp::error::{MdpError, MAX_APS, MAX_STATES};
use crate::mdp::model::{Choice, Mdp, Transition};
use crate::mdp::validate::len_u64;

/// The document as written; indices stay `u64` until checked against `num_states`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Doc {
    aps: Vec<String>,
    num_states: u64,
    #[serde(default)]
    initial_state: u64,
    #[serde(default)]
    state_names: Option<Vec<String>>,
    #[serde(default)]
    actions: Option<Vec<String>>,
    transitions: Vec<(u64, String, u64, f64)>,
    #[serde(default)]
    labels: Vec<(u64, Vec<String>, f64)>,
}

impl Mdp {
    /// Read an MDP from the JSON schema of docs/formats.md; the result is normalized and validated.
    pub fn from_json(text: &str) -> Result<Mdp, MdpError> {
        // A byte-order mark is no JSON; editors write one.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // serde would also take the fields as a positional array, with errors naming types.
        let start = text.len() - text.trim_start().len();
        if !matches!(text.trim_start().as_bytes().first(), None | Some(b'{')) {
            let before = &text[..start];
            return Err(MdpError::Json {
                message: "expected a JSON object with the keys aps, num_states, \
                          initial_state, transitions and labels (docs/formats.md)"
                    .into(),
                line: before.matches('\n').count() + 1,
                column: before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
            });
        }
        let doc: Doc = serde_json::from_str(text).map_err(|e| MdpError::from_json(&e))?;
        doc.into_mdp()
    }

    /// Write the MDP in the JSON schema of docs/formats.md, one transition or label entry per line.
    ///
    /// `state_names` and `actions` are always written so that [`Mdp::from_json`] gives back
    /// the same model; states whose label is `{}` with probability 1 get no `labels` entry.
    /// Meant for valid models: an action index or label bit without a name is written as
    /// `#i`, which reading rejects.
    pub fn to_json(&self) -> String {
        let list = |names: &[String]| -> String {
            let quoted: Vec<String> = names.iter().map(|a| json_str(a)).collect();
            quoted.join(", ")
        };
        let mut out = String::new();
        // Writing to a String cannot fail, so the fmt::Results below are ignored on purpose.
        let _ = writeln!(out, "{{");
        let _ = writeln!(out, "  \"aps\": [{}],", list(&self.aps));
        let _ = writeln!(out, "  \"num_states\": {},", self.num_states());
        let _ = writeln!(out, "  \"initial_state\": {},", self.initial);
        let _ = writeln!(out, "  \"state_names\": [{}],", list(&self.state_names));
        let _ = writeln!(out, "  \"actions\": [{}],", list(&self.action_names));
        // Quoted once, not once per transition.
        let actions: Vec<String> = self.action_names.iter().map(|a| json_str(a)).collect();
        out.push_str("  \"transitions\": [");
        let mut sep = Separator::default();
        for s in 0..self.num_states() {
            for c in self.choices(s) {
                let a = usize::try_from(c.action)
                    .ok()
                    .and_then(|i| actions.get(i))
                    .cloned()
                    .unwrap_or_else(|| json_str(&self.action_display(c.action)));
                for t in c.transitions {
                    sep.next(&mut out);
                    let _ = write!(out, "[{s}, {a}, {}, {}]", t.next, json_f64(t.prob));
                }
            }
        }
        sep.close(&mut out);
        out.push_str(",\n  \"labels\": [");
        let mut sep = Separator::default();
        for s in 0..self.num_states() {
            let dist = self.labels(s);
            if dist == [(0, 1.0)] {
                continue;
            }
            for &(label, p) in dist {
                let set: Vec<String> = (0..64)
                    .filter(|b| label >> b & 1 == 1)
                    .map(|b| match self.aps.get(b) {
                        Some(name) => json_str(name),
                        None => json_str(&format!("#{b}")),
                    })
                    .collect();
                sep.next(&mut out);
                let _ = write!(out, "[{s}, [{}], {}]", set.join(", "), json_f64(p));
            }
        }
        sep.close(&mut out);
        out.push_str("\n}\n");
        out
    }
}

/// Writes the line breaks of an array with one entry per line.
#[derive(Default)]
struct Separator {
    any: bool,
}

impl Separator {
    /// Before an entry.
    fn next(&mut self, out: &mut String) {
        out.push_str(if self.any { ",\n    " } else { "\n    " });
        self.any = true;
    }

    /// After the last entry (an empty array stays `[]`).
    fn close(self, out: &mut String) {
        out.push_str(if self.any { "\n  ]" } else { "]" });
    }
}

impl Doc {
    /// Check indices and names against the declared sizes, then build and normalize.
    fn into_mdp(self) -> Result<Mdp, MdpError> {
        if self.aps.len() > MAX_APS {
            return Err(MdpError::too_large(
                "number of APs",
                len_u64(self.aps.len()),
                MAX_APS,
            ));
        }
        let n = match usize::try_from(self.num_states) {
            Ok(n) if n <= MAX_STATES => n,
            _ => {
                return Err(MdpError::too_large(
                    "num_states",
                    self.num_states,
                    MAX_STATES,
                ))
            }
        };
        let state = |context: String, index: u64| -> Result<u32, MdpError> {
            match u32::try_from(index) {
                Ok(i) if u64::from(i) < self.num_states => Ok(i),
                _ => Err(MdpError::StateOutOfRange {
                    context,
                    index,
                    num_states: n,
                }),
            }
        };
        let initial = state("initial_state".into(), self.initial_state)?;
        if let Some(names) = &self.state_names {
            if names.len() != n {
                return Err(MdpError::ShapeMismatch {
                    what: "state_names",
                    expected: n,
                    actual: names.len(),
                });
            }
        }
        // Every state needs a transition, so a valid document has at least `n` entries: check
        // that with a bitmap before allocating per-state vectors, or a two-line document with
        // a huge `num_states` would allocate gigabytes only to fail on state 0.
        let mut has_action = vec![false; n];
        for (i, t) in self.transitions.iter().enumerate() {
            let s = state(format!("transitions[{i}] (source)"), t.0)?;
            if let Some(flag) = usize::try_from(s).ok().and_then(|s| has_action.get_mut(s)) {
                *flag = true;
            }
        }
        if let Some(s) = has_action.iter().position(|&f| !f) {
            let state = match &self.state_names {
                Some(names) => names.get(s).cloned().unwrap_or_default(),
                None => format!("s{s}"),
            };
            return Err(MdpError::NoActions { state });
        }
        let state_names = self
            .state_names
            .unwrap_or_else(|| (0..n).map(|i| format!("s{i}")).collect());
        let declared = self.actions.is_some();
        let mut action_names = self.actions.unwrap_or_default();
        let mut action_index: HashMap<String, u32> = HashMap::new();
        for (i, a) in action_names.iter().enumerate() {
            // A repeated declaration keeps its first index; validation then reports it.
            let i = u32::try_from(i).map_err(|_| {
                MdpError::too_large("number of actions", len_u64(i), u32::MAX as usize)
            })?;
            action_index.entry(a.clone()).or_insert(i);
        }
        let mut choices: Vec<Vec<Choice>> = vec![Vec::new(); n];
        // (state, action) → position in choices[state]: a linear search per entry would be
        // quadratic on a state with many actions.
        let mut position: HashMap<(u32, u32), usize> = HashMap::new();
        for (i, (s, a, next, prob)) in self.transitions.into_iter().enumerate() {
            let s = state(format!("transitions[{i}] (source)"), s)?;
            let next = state(format!("transitions[{i}] (successor)"), next)?;
            let a = match action_index.get(&a) {
                Some(&a) => a,
                None if declared => {
                    return Err(MdpError::UnknownAction {
                        name: a,
                        context: format!("transitions[{i}]"),
                        actions: action_names,
                    })
                }
                None => {
                    let idx = u32::try_from(action_names.len()).map_err(|_| {
                        MdpError::too_large(
                            "number of actions",
                            len_u64(action_names.len()),
                            u32::MAX as usize,
                        )
                    })?;
                    action_names.push(a.clone());
                    action_index.insert(a, idx);
                    idx
                }
            };
            let Some(list) = usize::try_from(s).ok().and_then(|s| choices.get_mut(s)) else {
                continue; // unreachable: `state` checked s < n
            };
            let pos = *position.entry((s, a)).or_insert_with(|| {
                list.push(Choice {
                    action: a,
                    transitions: Vec::new(),
                });
                list.len() - 1
            });
            if let Some(choice) = list.get_mut(pos) {
                choice.transitions.push(Transition { next, prob });
            }
        }
        let ap_index: HashMap<&str, usize> = self
            .aps
            .iter()
            .enumerate()
            .map(|(i, a)| (a.as_str(), i))
            .collect();
        let mut labels: Vec<Vec<(u64, f64)>> = vec![Vec::new(); n];
        for (i, (s, set, prob)) in self.labels.into_iter().enumerate() {
            let s = state(format!("labels[{i}]"), s)?;
            let mut label = 0u64;
            for name in set {
                let Some(&b) = ap_index.get(name.as_str()) else {
                    return Err(MdpError::UnknownAp {
                        name,
                        context: format!("labels[{i}]"),
                        aps: self.aps.clone(),
                    });
                };
                label |= 1u64 << b;
            }
            if let Some(dist) = usize::try_from(s).ok().and_then(|s| labels.get_mut(s)) {
                dist.push((label, prob));
            }
        }
        for dist in &mut labels {
            if dist.is_empty() {
                dist.push((0, 1.0));
            }
        }
        Mdp::new(
            self.aps,
            state_names,
            action_names,
            choices,
            labels,
            initial,
        )
        .normalized()
    }
}

/// A JSON string literal.
fn json_str(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

/// A JSON number that reads back as the same `f64` (serde_json prints the shortest such form);
/// non-finite values become `null`, which reading rejects.
fn json_f64(p: f64) -> String {
    serde_json::Value::from(p).to_string()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing)] // tests: a panic is the failure report
mod tests {
    use super::*;
    use proptest::prelude::*;

    const EXAMPLE: &str = r#"{
        "aps": ["a", "obs"], "num_states": 3, "initial_state": 1,
        "transitions": [[0, "go", 1, 0.5], [0, "go", 2, 0.25], [0, "go", 2, 0.25],
                        [0, "stay", 0, 1], [1, "go", 2, 1.0], [2, "stay", 2, 1]],
        "labels": [[1, ["a"], 0.8], [1, [], 0.2], [2, ["obs", "a"], 1]]
    }"#;

    #[test]
    fn a_document_that_is_not_an_object_is_named_as_such() {
        assert!(Mdp::from_json(&format!("\u{feff}{EXAMPLE}")).is_ok());
        for (text, line, column) in [("[1, 2]", 1, 1), ("\n  \"x\"", 2, 3), ("3", 1, 1)] {
            match Mdp::from_json(text) {
                Err(MdpError::Json {
                    message,
                    line: l,
                    column: c,
                }) => {
                    assert!(message.starts_with("expected a JSON object"), "{message}");
                    assert_eq!((l, c), (line, column), "{text:?}");
                }
                other => panic!("{text:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn reads_the_spec_schema() {
        let m = Mdp::from_json(EXAMPLE).unwrap();
        assert_eq!(m.num_states(), 3);
        assert_eq!(m.initial, 1);
        assert_eq!(m.state_names, ["s0", "s1", "s2"]);
        assert_eq!(m.action_names, ["go", "stay"]);
        assert_eq!(m.choices(0).len(), 2);
        assert_eq!(
            m.choice(0, "go").unwrap().transitions,
            vec![
                Transition { next: 1, prob: 0.5 },
                Transition { next: 2, prob: 0.5 }
            ]
        );
        assert_eq!(m.labels(0), vec![(0, 1.0)]);
        assert_eq!(m.labels(1), vec![(0, 0.2), (1, 0.8)]);
        assert_eq!(m.labels(2), vec![(3, 1.0)]);
    }

    #[test]
    fn round_trip() {
        let m = Mdp::from_json(EXAMPLE).unwrap();
        let text = m.to_json();
        assert_eq!(Mdp::from_json(&text).unwrap(), m);
        assert!(text.contains("\n    [0, \"go\", 1, 0.5],\n"), "{text}");
    }

    #[test]
    fn declared_actions_fix_the_order_and_names() {
        let text = r#"{"aps": [], "num_states": 1, "actions": ["stay", "go"],
                       "transitions": [[0, "go", 0, 1], [0, "stay", 0, 1]]}"#;
        let m = Mdp::from_json(text).unwrap();
        assert_eq!(m.action_names, ["stay", "go"]);
        assert_eq!(m.choice_at(0, 0).unwrap().action, 1);
        let text = r#"{"aps": [], "num_states": 1, "actions": ["stay"],
                       "transitions": [[0, "jump", 0, 1]]}"#;
        assert_eq!(
            Mdp::from_json(text).unwrap_err(),
            MdpError::UnknownAction {
                name: "jump".into(),
                context: "transitions[0]".into(),
                actions: vec!["stay".into()]
            }
        );
    }

    #[test]
    fn duplicate_declared_action() {
        let text = r#"{"aps": [], "num_states": 1, "actions": ["a", "a"],
                       "transitions": [[0, "a", 0, 1]]}"#;
        assert_eq!(
            Mdp::from_json(text).unwrap_err(),
            MdpError::DuplicateName {
                kind: "action",
                name: "a".into()
            }
        );
    }

    #[test]
    fn syntax_and_schema_errors_have_positions() {
        let e = Mdp::from_json("{\"aps\": [],\n \"num_states\": -1}").unwrap_err();
        assert!(matches!(e, MdpError::Json { line: 2, .. }), "{e}");
        let e = Mdp::from_json("{\"aps\": [], \"num_states\": 1, \"transitons\": []}");
        let e = e.unwrap_err();
        assert!(
            matches!(&e, MdpError::Json { message, .. } if message.contains("transitons")),
            "{e}"
        );
        let e = Mdp::from_json(r#"{"aps": [], "num_states": 1, "transitions": [[0, "a", 0]]}"#);
        assert!(matches!(e.unwrap_err(), MdpError::Json { .. }));
        let e =
            Mdp::from_json(r#"{"aps": [], "num_states": 1, "transitions": [[0, "a", 0, NaN]]}"#);
        assert!(matches!(e.unwrap_err(), MdpError::Json { .. }));
    }

    #[test]
    fn semantic_errors_name_the_entry() {
        let e = Mdp::from_json(
            r#"{"aps": [], "num_states": 2, "transitions": [[0, "a", 1, 1], [1, "a", 2, 1]]}"#,
        )
        .unwrap_err();
        assert_eq!(
            e,
            MdpError::StateOutOfRange {
                context: "transitions[1] (successor)".into(),
                index: 2,
                num_states: 2
            }
        );
        let e = Mdp::from_json(
            r#"{"aps": ["a"], "num_states": 1, "transitions": [[0, "a", 0, 1]],
                "labels": [[0, ["b"], 1]]}"#,
        )
        .unwrap_err();
        assert!(
            matches!(&e, MdpError::UnknownAp { name, context, aps }
                if name == "b" && context == "labels[0]" && aps == &["a"]),
            "{e}"
        );
        let e = Mdp::from_json(
            r#"{"aps": [], "num_states": 2, "initial_state": 5,
                "transitions": [[0, "a", 1, 1], [1, "a", 0, 1]]}"#,
        )
        .unwrap_err();
        assert!(matches!(e, MdpError::StateOutOfRange { index: 5, .. }));
        let e = Mdp::from_json(
            r#"{"aps": [], "num_states": 2, "state_names": ["x"],
                "transitions": [[0, "a", 1, 1], [1, "a", 0, 1]]}"#,
        )
        .unwrap_err();
        assert!(matches!(e, MdpError::ShapeMismatch { actual: 1, .. }));
        let e = Mdp::from_json(
            r#"{"aps": [], "num_states": 2, "state_names": ["x", "y"],
                "transitions": [[0, "a", 1, 0.5], [1, "a", 0, 1]]}"#,
        )
        .unwrap_err();
        assert_eq!(
            e,
            MdpError::NotNormalized {
                state: "x".into(),
                action: Some("a".into()),
                sum: 0.5
            }
        );
        let e = Mdp::from_json(r#"{"aps": [], "num_states": 2, "transitions": [[0, "a", 1, 1]]}"#);
        assert_eq!(e.unwrap_err(), MdpError::NoActions { state: "s1".into() });
    }

    #[test]
    fn absurd_sizes_are_refused_before_allocating() {
        let e = Mdp::from_json(r#"{"aps": [], "num_states": 1000000000000, "transitions": []}"#);
        assert!(matches!(e.unwrap_err(), MdpError::TooLarge { .. }));
        // Within the limit but with one transition: fails on the bitmap, not after allocating.
        let e = Mdp::from_json(
            r#"{"aps": [], "num_states": 10000000, "transitions": [[0, "a", 0, 1]]}"#,
        );
        assert_eq!(e.unwrap_err(), MdpError::NoActions { state: "s1".into() });
        let aps: Vec<String> = (0..65).map(|i| format!("\"p{i}\"")).collect();
        let text = format!(
            r#"{{"aps": [{}], "num_states": 1, "transitions": []}}"#,
            aps.join(",")
        );
        assert!(matches!(
            Mdp::from_json(&text).unwrap_err(),
            MdpError::TooLarge { count: 65, .. }
        ));
    }

    #[test]
    fn odd_names_survive_the_round_trip() {
        let text = r#"{"aps": ["door \"open\"", "ü"], "num_states": 1,
            "state_names": ["line\nbreak"], "transitions": [[0, "a\\b", 0, 1]],
            "labels": [[0, ["door \"open\"", "ü"], 1]]}"#;
        let m = Mdp::from_json(text).unwrap();
        assert_eq!(Mdp::from_json(&m.to_json()).unwrap(), m);
    }

    /// Random valid documents: per state and action a random positive weight vector,
    /// normalized by division (sums within a few ulps of 1).
    fn doc() -> impl Strategy<Value = String> {
        (1usize..6, 0usize..4, 1usize..4).prop_flat_map(|(n, k, na)| {
            let succ = prop::collection::vec((0..n, 1u32..100), 1..4);
            let state = prop::collection::btree_map(0..na, succ, 1..4);
            let label = prop::collection::vec((0u64..(1 << k), 1u32..100), 0..3);
            (
                Just(n),
                Just(k),
                prop::collection::vec(state, n),
                prop::collection::vec(label, n),
                0..n,
            )
                .prop_map(|(n, k, states, labels, init)| {
                    let mut tr = Vec::new();
                    for (s, choices) in states.iter().enumerate() {
                        for (a, succ) in choices {
                            let total: u32 = succ.iter().map(|x| x.1).sum();
                            for (t, w) in succ {
                                let p = f64::from(*w) / f64::from(total);
                                tr.push(serde_json::json!([s, format!("act{a}"), t, p]));
                            }
                        }
                    }
                    let mut lb = Vec::new();
                    for (s, dist) in labels.iter().enumerate() {
                        let total: u32 = dist.iter().map(|x| x.1).sum();
                        for (l, w) in dist {
                            let set: Vec<String> = (0..k)
                                .filter(|b| l >> b & 1 == 1)
                                .map(|b| format!("p{b}"))
                                .collect();
                            lb.push(serde_json::json!([
                                s,
                                set,
                                f64::from(*w) / f64::from(total)
                            ]));
                        }
                    }
                    let aps: Vec<String> = (0..k).map(|b| format!("p{b}")).collect();
                    serde_json::json!({
                        "aps": aps, "num_states": n, "initial_state": init,
                        "transitions": tr, "labels": lb,
                    })
                    .to_string()
                })
        })
    }

    proptest! {
        #[test]
        fn random_valid_documents_round_trip(text in doc()) {
            let m = Mdp::from_json(&text).unwrap();
            let again = Mdp::from_json(&m.to_json()).unwrap();
            prop_assert_eq!(&again, &m);
            prop_assert_eq!(again.to_json(), m.to_json());
        }

        #[test]
        fn garbage_never_panics(text in "\\PC{0,200}") {
            let _ = Mdp::from_json(&text);
        }

        #[test]
        fn mangled_documents_never_panic(text in doc(), cut in 0usize..2000, byte in 0u8..128) {
            // Truncation always breaks the document; replacing a character may or may not.
            let chars: Vec<char> = text.chars().collect();
            let cut = cut % chars.len();
            let truncated: String = chars[..cut].iter().collect();
            prop_assert!(Mdp::from_json(&truncated).is_err());
            let mut replaced = chars;
            replaced[cut] = char::from(byte);
            let _ = Mdp::from_json(&replaced.into_iter().collect::<String>());
        }

        #[test]
        fn random_json_values_never_panic(v in json_value()) {
            let _ = Mdp::from_json(&v.to_string());
            let wrapped = serde_json::json!({"aps": ["a"], "num_states": 2, "transitions": v});
            let _ = Mdp::from_json(&wrapped.to_string());
            let wrapped = serde_json::json!({"aps": ["a"], "num_states": 1,
                "transitions": [[0, "x", 0, 1]], "labels": v});
            let _ = Mdp::from_json(&wrapped.to_string());
        }
    }

    /// Arbitrary JSON trees, biased towards the shapes of the schema.
    fn json_value() -> impl Strategy<Value = serde_json::Value> {
        let leaf = prop_oneof![
            Just(serde_json::Value::Null),
            any::<bool>().prop_map(serde_json::Value::from),
            any::<i64>().prop_map(serde_json::Value::from),
            (-3i64..5).prop_map(serde_json::Value::from),
            any::<f64>().prop_map(serde_json::Value::from),
            "[a-z]{0,3}".prop_map(serde_json::Value::from),
        ];
        leaf.prop_recursive(4, 32, 5, |inner| {
            prop_oneof![
                prop::collection::vec(inner.clone(), 0..5).prop_map(serde_json::Value::from),
                prop::collection::btree_map(
                    prop_oneof![
                        Just("aps".to_string()),
                        Just("num_states".to_string()),
                        Just("transitions".to_string()),
                        "[a-z]{1,3}"
                    ],
                    inner,
                    0..4
                )
                .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
            ]
        })
    }
}
