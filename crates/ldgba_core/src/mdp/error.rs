//! Errors of MDP validation, JSON reading and the builders. Every message says what is wrong
//! and where (state and action names, JSON line and column, map row and column), because the
//! Python front turns these into exceptions that a user reads without the Rust context.

/// Most states any MDP may have: larger inputs are mistakes, and refusing them early keeps a
/// short JSON text or a big `refine` factor from allocating gigabytes.
pub const MAX_STATES: usize = 10_000_000;

/// Most APs an MDP may have: labels are `u64` bitmasks.
pub const MAX_APS: usize = 64;

/// Most APs of one legend entry with a probability strictly between 0 and 1: each doubles the
/// number of label sets of the cell (2^16 sets is already far beyond any sensible map).
pub const MAX_UNCERTAIN_APS: usize = 16;

/// Tolerance on the sum of a distribution.
pub const SUM_TOLERANCE: f64 = 1e-9;

/// Why an MDP could not be built, read or validated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MdpError {
    /// A probability is NaN, infinite, negative or above 1.
    #[error("probability {prob} in {} is not a number in [0, 1]", site(.state, .action))]
    InvalidProbability {
        /// State name.
        state: String,
        /// Action name; `None` for the label distribution of the state.
        action: Option<String>,
        /// The offending value.
        prob: f64,
    },
    /// A distribution does not sum to 1 (within 1e-9) after merging duplicates.
    #[error("probabilities in {} sum to {sum}, not 1", site(.state, .action))]
    NotNormalized {
        /// State name.
        state: String,
        /// Action name; `None` for the label distribution of the state.
        action: Option<String>,
        /// The actual sum.
        sum: f64,
    },
    /// A state has no enabled action, so a run could not continue from it.
    #[error("state '{state}' has no actions")]
    NoActions {
        /// State name.
        state: String,
    },
    /// A state index (successor, initial state, JSON entry) is not below the number of states.
    #[error("state index {index} in {context} is out of range: the MDP has {num_states} states")]
    StateOutOfRange {
        /// Where the index occurs, e.g. `initial state` or `transitions[3] (successor)`.
        context: String,
        /// The offending index.
        index: u64,
        /// Number of states of the MDP.
        num_states: usize,
    },
    /// A choice names an action index with no action name.
    #[error(
        "action index {index} in state '{state}' is out of range: the MDP has {num_actions} actions"
    )]
    ActionOutOfRange {
        /// State name.
        state: String,
        /// The offending index.
        index: u32,
        /// Number of action names.
        num_actions: usize,
    },
    /// A label bitmask has bits with no AP name.
    #[error("label {label:#x} of state '{state}' uses bits beyond the MDP's {num_aps} APs")]
    LabelOutOfRange {
        /// State name.
        state: String,
        /// The offending bitmask.
        label: u64,
        /// Number of APs of the MDP.
        num_aps: usize,
    },
    /// An AP name is not one of the MDP's APs.
    #[error("unknown atomic proposition '{name}' in {context}; the MDP's APs are {aps:?}")]
    UnknownAp {
        /// The unknown name.
        name: String,
        /// Where it occurs, e.g. `the formula` or `labels[2]`.
        context: String,
        /// The MDP's APs.
        aps: Vec<String>,
    },
    /// An action name is not in the declared action list.
    #[error("unknown action '{name}' in {context}; the declared actions are {actions:?}")]
    UnknownAction {
        /// The unknown name.
        name: String,
        /// Where it occurs, e.g. `transitions[4]`.
        context: String,
        /// The declared actions.
        actions: Vec<String>,
    },
    /// The same action is enabled twice in one state (its distributions would be ambiguous).
    #[error("action '{action}' occurs twice in state '{state}'")]
    DuplicateAction {
        /// State name.
        state: String,
        /// Action name.
        action: String,
    },
    /// A name that must be unique (AP, action or state name) occurs twice.
    #[error("duplicate {kind} name '{name}'")]
    DuplicateName {
        /// `AP`, `action` or `state`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// Per-state vectors of the model have different lengths.
    #[error("{what} has {actual} entries, but the MDP has {expected} states")]
    ShapeMismatch {
        /// Which vector, e.g. `state_names`.
        what: &'static str,
        /// Number of states.
        expected: usize,
        /// Its length.
        actual: usize,
    },
    /// The JSON text is malformed or does not follow the schema.
    #[error("JSON error at line {line}, column {column}: {message}")]
    Json {
        /// What serde_json reported, without its position suffix.
        message: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
    },
    /// An explicit model file (DRN, PRISM `.tra`/`.lab`/`.sta`) is malformed.
    #[error("{format} error at line {line}, column {column}: {message}")]
    Syntax {
        /// Which file kind: `DRN`, `PRISM .tra`, `PRISM .lab` or `PRISM .sta`.
        format: &'static str,
        /// What is wrong.
        message: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (of the offending token).
        column: usize,
    },
    /// A well-formed model file describes something ldgba-rl cannot take (a CTMC, a
    /// parametric model, several initial states, ...); the message says what to do.
    #[error("{format} model not supported: {message}")]
    Unsupported {
        /// Which file kind, as in [`MdpError::Syntax`].
        format: &'static str,
        /// What is not supported and what to do instead.
        message: String,
    },
    /// A model file has more labels than an MDP can hold as APs.
    #[error(
        "the model has more than {limit} labels ('{label}' at line {line} of the {format} \
         file is one too many); keep only the labels the formula uses (Python: labels=[...], \
         CLI: --labels a,b)"
    )]
    TooManyLabels {
        /// Which file kind, as in [`MdpError::Syntax`].
        format: &'static str,
        /// The first label beyond the limit.
        label: String,
        /// Its line.
        line: usize,
        /// [`MAX_APS`].
        limit: usize,
    },
    /// The ASCII map is malformed.
    #[error("map error at row {row}, column {column}: {message}")]
    Map {
        /// What is wrong.
        message: String,
        /// 0-based map row (row 0 is the top non-blank line), as in cell coordinates.
        row: usize,
        /// 0-based cell column (index of the whitespace-separated token).
        column: usize,
    },
    /// A builder parameter is invalid (probability, start cell, legend, region name, ...).
    #[error("invalid parameter of {builder}: {message}")]
    InvalidParameter {
        /// Which builder, e.g. `unicycle`.
        builder: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A size exceeds a hard limit (states, APs, label sets).
    #[error("{what} is {count}, more than the limit of {limit}")]
    TooLarge {
        /// What was counted.
        what: String,
        /// The count (saturated at `u64::MAX` when it overflows).
        count: u64,
        /// The limit.
        limit: u64,
    },
}

/// "state 'x', action 'a'" or "the label distribution of state 'x'".
fn site(state: &str, action: &Option<String>) -> String {
    match action {
        Some(a) => format!("state '{state}', action '{a}'"),
        None => format!("the label distribution of state '{state}'"),
    }
}

impl MdpError {
    /// Convert a serde_json error, keeping its position in separate fields.
    pub(crate) fn from_json(e: &serde_json::Error) -> MdpError {
        let text = e.to_string();
        // serde_json appends " at line L column C"; the position goes to its own fields.
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = text.strip_suffix(&suffix).unwrap_or(&text).to_string();
        MdpError::Json {
            message,
            line: e.line(),
            column: e.column(),
        }
    }

    /// A builder parameter error.
    pub(crate) fn param(builder: &'static str, message: impl Into<String>) -> MdpError {
        MdpError::InvalidParameter {
            builder,
            message: message.into(),
        }
    }

    /// A size-limit error.
    pub(crate) fn too_large(what: impl Into<String>, count: u64, limit: usize) -> MdpError {
        MdpError::TooLarge {
            what: what.into(),
            count,
            limit: u64::try_from(limit).unwrap_or(u64::MAX),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_place() {
        let e = MdpError::InvalidProbability {
            state: "r0c0".into(),
            action: Some("FR".into()),
            prob: 1.5,
        };
        assert_eq!(
            e.to_string(),
            "probability 1.5 in state 'r0c0', action 'FR' is not a number in [0, 1]"
        );
        let e = MdpError::NotNormalized {
            state: "s1".into(),
            action: None,
            sum: 0.5,
        };
        assert_eq!(
            e.to_string(),
            "probabilities in the label distribution of state 's1' sum to 0.5, not 1"
        );
        let e = MdpError::UnknownAp {
            name: "c".into(),
            context: "the formula".into(),
            aps: vec!["a".into(), "b".into()],
        };
        assert_eq!(
            e.to_string(),
            "unknown atomic proposition 'c' in the formula; the MDP's APs are [\"a\", \"b\"]"
        );
    }

    #[test]
    fn json_position_is_split_off() {
        let Err(e) = serde_json::from_str::<serde_json::Value>("{\n  \"a\": ]") else {
            panic!("malformed JSON parsed");
        };
        let MdpError::Json {
            message,
            line,
            column,
        } = MdpError::from_json(&e)
        else {
            panic!("not a JSON error");
        };
        assert_eq!((line, column), (2, 8));
        assert!(!message.contains("line"), "{message}");
    }

    #[test]
    fn too_large_saturates() {
        let e = MdpError::too_large("number of states", u64::MAX, MAX_STATES);
        assert_eq!(
            e.to_string(),
            "number of states is 18446744073709551615, more than the limit of 10000000"
        );
    }
}
