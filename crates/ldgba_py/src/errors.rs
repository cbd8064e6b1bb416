//! The exception tree of `ldgba_rl`, the one mapping from core errors, and the helper that
//! runs core code with the GIL released.

use std::convert::Infallible;

use ldgba_core::analysis::AnalysisError as CoreAnalysisError;
use ldgba_core::automaton::HoaError as CoreHoaError;
use ldgba_core::baselines::BaselineError as CoreBaselineError;
use ldgba_core::learn::{
    CheckpointError as CoreCheckpointError, MemoryError as CoreMemoryError,
    PolicyFileError as CorePolicyFileError,
};
use ldgba_core::mdp::MdpError as CoreMdpError;
use ldgba_core::product::{HardError as CoreHardError, ProductError as CoreProductError};
use ldgba_core::{ParseError as CoreParseError, TranslateError as CoreTranslateError};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    ldgba_rl,
    LdgbaError,
    PyException,
    "Base class of every error raised by ldgba_rl."
);
create_exception!(
    ldgba_rl,
    ParseError,
    LdgbaError,
    "An LTL formula does not parse; `offset` is the byte offset of the problem in `input`."
);
create_exception!(
    ldgba_rl,
    HoaError,
    LdgbaError,
    "A HOA text is malformed or unsupported; `line` and `column` are 1-based."
);
create_exception!(
    ldgba_rl,
    StateLimitError,
    LdgbaError,
    "The translation needed more states than `max_states`; `limit` is that cap."
);
create_exception!(
    ldgba_rl,
    TranslateError,
    LdgbaError,
    "The translation failed for another reason (too many APs or acceptance sets)."
);
create_exception!(
    ldgba_rl,
    UnknownApError,
    LdgbaError,
    "An AP name is not known (to the automaton or the MDP); `ap` is the name, `aps` the known ones."
);
create_exception!(
    ldgba_rl,
    MdpError,
    LdgbaError,
    "An MDP is invalid or its JSON or map is malformed; the message names the state, action or position."
);
create_exception!(
    ldgba_rl,
    ProductError,
    LdgbaError,
    "A product cannot be built: unsuitable automaton, invalid MDP, or too large."
);
create_exception!(
    ldgba_rl,
    TrainError,
    LdgbaError,
    "A hyper-parameter (reward, discount, schedule, episodes, horizon, threads) is invalid."
);
create_exception!(
    ldgba_rl,
    AnalysisError,
    LdgbaError,
    "An exact analysis cannot be carried out: the product exceeds the state cap, or a policy or Q-table does not fit it."
);
create_exception!(
    ldgba_rl,
    MemoryLimitError,
    LdgbaError,
    "Q-tables or product arrays would not fit in memory; `needed` and `limit` are bytes."
);
create_exception!(
    ldgba_rl,
    InternalError,
    LdgbaError,
    "A bug in ldgba_rl (a Rust panic); the message says where. Please report it."
);
create_exception!(
    ldgba_rl,
    CheckpointError,
    LdgbaError,
    "A checkpoint cannot be written or read (missing, damaged, other format or version); `path` is the file."
);
create_exception!(
    ldgba_rl,
    PolicyFileError,
    LdgbaError,
    "A policy file cannot be written or read; `path` is the file."
);

/// Every error the core can return, so that one `From` impl maps them all to exceptions.
#[derive(Debug)]
pub enum CoreError {
    /// An LTL syntax error.
    Parse(CoreParseError),
    /// A HOA syntax or support error.
    Hoa(CoreHoaError),
    /// A translation failure.
    Translate(CoreTranslateError),
    /// An invalid MDP, MDP JSON or grid map.
    Mdp(CoreMdpError),
    /// A product that cannot be built.
    Product(CoreProductError),
    /// A policy file that cannot be written or read.
    PolicyFile(CorePolicyFileError),
    /// Invalid training hyper-parameters, as the core's validation explains them.
    Train(String),
    /// An exact analysis that cannot be carried out.
    Analysis(CoreAnalysisError),
    /// A baseline automaton that cannot be built.
    Baseline(CoreBaselineError),
    /// A checkpoint that cannot be written or read.
    Checkpoint(CoreCheckpointError),
    /// Tables that would not fit in memory.
    Memory(CoreMemoryError),
    /// An automaton that cannot be converted to an LDGBA.
    Convert(ldgba_core::automaton::ConvertError),
}

impl From<ldgba_core::automaton::ConvertError> for CoreError {
    fn from(e: ldgba_core::automaton::ConvertError) -> Self {
        CoreError::Convert(e)
    }
}

impl From<CoreMemoryError> for CoreError {
    fn from(e: CoreMemoryError) -> Self {
        CoreError::Memory(e)
    }
}

impl From<CoreCheckpointError> for CoreError {
    fn from(e: CoreCheckpointError) -> Self {
        CoreError::Checkpoint(e)
    }
}

impl From<CoreBaselineError> for CoreError {
    fn from(e: CoreBaselineError) -> Self {
        CoreError::Baseline(e)
    }
}

impl From<CoreAnalysisError> for CoreError {
    fn from(e: CoreAnalysisError) -> Self {
        match e {
            CoreAnalysisError::Product(p) => CoreError::Product(p),
            other => CoreError::Analysis(other),
        }
    }
}

impl From<CoreMdpError> for CoreError {
    fn from(e: CoreMdpError) -> Self {
        CoreError::Mdp(e)
    }
}

impl From<ldgba_core::product::HardError> for CoreError {
    fn from(e: ldgba_core::product::HardError) -> Self {
        CoreError::Product(CoreProductError::Hard(e))
    }
}

impl From<CoreProductError> for CoreError {
    fn from(e: CoreProductError) -> Self {
        CoreError::Product(e)
    }
}

impl From<CorePolicyFileError> for CoreError {
    fn from(e: CorePolicyFileError) -> Self {
        CoreError::PolicyFile(e)
    }
}

impl From<CoreParseError> for CoreError {
    fn from(e: CoreParseError) -> Self {
        CoreError::Parse(e)
    }
}

impl From<CoreHoaError> for CoreError {
    fn from(e: CoreHoaError) -> Self {
        CoreError::Hoa(e)
    }
}

impl From<CoreTranslateError> for CoreError {
    fn from(e: CoreTranslateError) -> Self {
        CoreError::Translate(e)
    }
}

impl From<Infallible> for CoreError {
    fn from(e: Infallible) -> Self {
        match e {}
    }
}

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        Python::attach(|py| match e {
            CoreError::Parse(p) => {
                // The caret excerpt goes on the following lines, so the first line alone
                // still reads as a complete message (the CLI prints only that one).
                let err = ParseError::new_err(format!("{p}\n{}", p.excerpt()));
                with_attrs(py, err, |v| {
                    v.setattr("offset", p.offset)?;
                    v.setattr("input", &p.input)
                })
            }
            CoreError::Hoa(h) => with_attrs(py, HoaError::new_err(h.to_string()), |v| {
                v.setattr("line", h.line)?;
                v.setattr("column", h.column)
            }),
            CoreError::Translate(CoreTranslateError::Parse(p)) => CoreError::Parse(p).into(),
            CoreError::Translate(t @ CoreTranslateError::StateLimit { limit }) => {
                with_attrs(py, StateLimitError::new_err(t.to_string()), |v| {
                    v.setattr("limit", limit)
                })
            }
            CoreError::Translate(t) => TranslateError::new_err(t.to_string()),
            CoreError::Mdp(m) => mdp_error(py, m),
            CoreError::Product(CoreProductError::Reward(r)) => {
                TrainError::new_err(format!("invalid reward parameters: {r}"))
            }
            CoreError::Product(CoreProductError::Memory(m)) | CoreError::Memory(m) => {
                with_attrs(py, MemoryLimitError::new_err(m.to_string()), |v| {
                    v.setattr("needed", m.needed)?;
                    v.setattr("limit", m.limit)
                })
            }
            CoreError::Product(CoreProductError::UnknownAp { name, aps }) => unknown_ap_of(
                &name,
                &aps,
                "the MDP does not label the task's atomic proposition",
                "the MDP",
            ),
            CoreError::Product(CoreProductError::Hard(CoreHardError::UnknownAp { name, aps })) => {
                unknown_ap_of(
                    &name,
                    &aps,
                    "the MDP does not label the hard task's atomic proposition",
                    "the MDP",
                )
            }
            CoreError::Product(CoreProductError::Hard(CoreHardError::Translate(t))) => {
                CoreError::Translate(t).into()
            }
            CoreError::Product(CoreProductError::Convert(c)) => CoreError::Convert(c).into(),
            CoreError::Product(p) => ProductError::new_err(p.to_string()),
            CoreError::PolicyFile(f) => {
                let path = match &f {
                    CorePolicyFileError::Io { path, .. }
                    | CorePolicyFileError::Format { path, .. } => path.clone(),
                };
                with_attrs(py, PolicyFileError::new_err(f.to_string()), |v| {
                    v.setattr("path", path)
                })
            }
            CoreError::Train(t) => TrainError::new_err(t),
            CoreError::Analysis(CoreAnalysisError::Mdp(m)) => {
                MdpError::new_err(format!("invalid MDP: {m}"))
            }
            CoreError::Analysis(a @ CoreAnalysisError::TooManyStates { limit }) => {
                with_attrs(py, AnalysisError::new_err(a.to_string()), |v| {
                    v.setattr("limit", limit)
                })
            }
            CoreError::Analysis(a) => AnalysisError::new_err(a.to_string()),
            CoreError::Baseline(b @ CoreBaselineError::StateLimit { limit }) => {
                with_attrs(py, StateLimitError::new_err(b.to_string()), |v| {
                    v.setattr("limit", limit)
                })
            }
            CoreError::Baseline(b) => TranslateError::new_err(b.to_string()),
            CoreError::Convert(c @ ldgba_core::automaton::ConvertError::StateLimit { limit }) => {
                with_attrs(py, StateLimitError::new_err(c.to_string()), |v| {
                    v.setattr("limit", limit)
                })
            }
            CoreError::Convert(c) => TranslateError::new_err(c.to_string()),
            CoreError::Checkpoint(c) => {
                let path = match &c {
                    CoreCheckpointError::Io { path, .. }
                    | CoreCheckpointError::Format { path, .. } => path.clone(),
                };
                with_attrs(py, CheckpointError::new_err(c.to_string()), |v| {
                    v.setattr("path", path)
                })
            }
        })
    }
}

/// An MDP error with its position as attributes where it has one (JSON line/column, map
/// row/column), and unknown AP names as `UnknownApError`.
fn mdp_error(py: Python<'_>, m: CoreMdpError) -> PyErr {
    let text = m.to_string();
    match m {
        CoreMdpError::UnknownAp { name, aps, .. } => {
            let err = UnknownApError::new_err(text);
            with_attrs(py, err, |v| {
                v.setattr("ap", name)?;
                v.setattr("aps", aps)
            })
        }
        CoreMdpError::Json { line, column, .. } => with_attrs(py, MdpError::new_err(text), |v| {
            v.setattr("line", line)?;
            v.setattr("column", column)
        }),
        CoreMdpError::Map { row, column, .. } => with_attrs(py, MdpError::new_err(text), |v| {
            v.setattr("row", row)?;
            v.setattr("column", column)
        }),
        _ => MdpError::new_err(text),
    }
}

/// The error for a letter naming an AP outside `aps`.
pub fn unknown_ap(ap: &str, aps: &[String]) -> PyErr {
    unknown_ap_of(ap, aps, "unknown atomic proposition", "the automaton")
}

/// `UnknownApError` for `ap` missing from `owner`'s `aps`; `what` starts the message.
pub fn unknown_ap_of(ap: &str, aps: &[String], what: &str, owner: &str) -> PyErr {
    let known = if aps.is_empty() {
        format!("{owner} has no atomic propositions")
    } else {
        let quoted: Vec<String> = aps.iter().map(|a| format!("'{a}'")).collect();
        format!("{owner}'s atomic propositions are {}", quoted.join(", "))
    };
    let err = UnknownApError::new_err(format!("{what} '{ap}'; {known}"));
    Python::attach(|py| {
        with_attrs(py, err, |v| {
            v.setattr("ap", ap)?;
            v.setattr("aps", aps.to_vec())
        })
    })
}

/// Attach attributes to an exception instance; a failure to do so replaces the exception.
fn with_attrs(
    py: Python<'_>,
    err: PyErr,
    set: impl FnOnce(&Bound<'_, pyo3::exceptions::PyBaseException>) -> PyResult<()>,
) -> PyErr {
    match set(err.value(py)) {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// Run core code with the GIL released, turning a panic into `InternalError` (an
/// `LdgbaError`; the message comes from `ldgba_core::panic_guard`) instead of letting
/// `PanicException` (a `BaseException`) escape `except Exception`.
pub fn detached<T, F>(py: Python<'_>, what: &str, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| ldgba_core::panic_guard::catch(what, f))
        .map_err(InternalError::new_err)
}

/// [`detached`] for fallible core calls, mapping the core error to its exception.
pub fn core_call<T, E, F>(py: Python<'_>, what: &str, f: F) -> PyResult<T>
where
    T: Send,
    E: Send,
    CoreError: From<E>,
    F: FnOnce() -> Result<T, E> + Send,
{
    detached(py, what, f)?.map_err(|e| CoreError::from(e).into())
}
