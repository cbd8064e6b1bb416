//! The exception tree of `ldgba_rl`, the one mapping from core errors, and the helper that
//! runs core code with the GIL released.

use std::any::Any;
use std::convert::Infallible;
use std::panic::{catch_unwind, AssertUnwindSafe};

use ldgba_core::automaton::HoaError as CoreHoaError;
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
    "A letter names an AP the automaton does not know; `ap` is the name, `aps` the known ones."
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
        })
    }
}

/// The error for a letter naming an AP outside `aps`.
pub fn unknown_ap(ap: &str, aps: &[String]) -> PyErr {
    let known = if aps.is_empty() {
        "the automaton has no atomic propositions".to_string()
    } else {
        let quoted: Vec<String> = aps.iter().map(|a| format!("'{a}'")).collect();
        format!(
            "the automaton's atomic propositions are {}",
            quoted.join(", ")
        )
    };
    let err = UnknownApError::new_err(format!("unknown atomic proposition '{ap}'; {known}"));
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

/// Run core code with the GIL released, turning a panic into `LdgbaError` instead of letting
/// `PanicException` (a `BaseException`) escape `except Exception`.
pub fn detached<T, F>(py: Python<'_>, what: &str, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|payload| internal_error(what, payload.as_ref()))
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

fn internal_error(what: &str, payload: &(dyn Any + Send)) -> PyErr {
    let detail = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    LdgbaError::new_err(format!(
        "internal error in {what}: {detail} (this is a bug in ldgba_rl; please report it)"
    ))
}
