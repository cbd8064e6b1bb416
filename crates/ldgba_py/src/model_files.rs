//! Reading explicit model files for `MDP.from_drn` / `MDP.from_explicit`: a source is a path
//! or the text itself, and a core error is raised as `MdpError` naming the file, line and
//! column (`path`, `line`, `column` attributes).

use std::fs::File;
use std::io::{BufRead, BufReader};

use ldgba_core::mdp::{Mdp, MdpError as CoreMdpError, ReadOptions};
use pyo3::exceptions::{PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::{CoreError, MdpError};

/// A model source: the text, or a file to stream from.
pub enum Source {
    /// Text given directly.
    Text(String),
    /// A file path.
    Path(String),
}

impl Source {
    /// A `str` with a line break is text; any other `str` or an `os.PathLike` is a path.
    pub fn extract(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Source> {
        if let Ok(s) = obj.cast::<PyString>() {
            let s = s.to_str()?.to_owned();
            return Ok(if s.contains('\n') {
                Source::Text(s)
            } else {
                Source::Path(s)
            });
        }
        let fspath = obj.py().import("os")?.getattr("fspath")?;
        match fspath.call1((obj,)).and_then(|p| p.extract::<String>()) {
            Ok(p) => Ok(Source::Path(p)),
            Err(_) => Err(PyTypeError::new_err(format!(
                "{what} must be a path or the file's text (str), not {}",
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))),
        }
    }

    /// A buffered reader of the source (files are opened here, with the GIL held).
    fn reader(&self) -> PyResult<Box<dyn BufRead + Send>> {
        match self {
            Source::Text(t) => Ok(Box::new(std::io::Cursor::new(t.clone().into_bytes()))),
            Source::Path(p) => File::open(p)
                .map(|f| Box::new(BufReader::with_capacity(1 << 16, f)) as Box<dyn BufRead + Send>)
                .map_err(|e| PyOSError::new_err(format!("cannot read {p:?}: {e}"))),
        }
    }

    fn path(&self) -> Option<&str> {
        match self {
            Source::Text(_) => None,
            Source::Path(p) => Some(p),
        }
    }
}

/// `ReadOptions` from the Python keyword arguments.
pub fn options(labels: Option<Vec<String>>, declared: Option<Vec<String>>) -> ReadOptions {
    ReadOptions {
        labels,
        declared: declared.unwrap_or_default(),
    }
}

/// Read a DRN model.
pub fn drn(py: Python<'_>, src: &Source, opts: ReadOptions) -> PyResult<Mdp> {
    let reader = src.reader()?;
    let result = crate::errors::detached(py, "MDP.from_drn", move || {
        ldgba_core::mdp::read_drn(reader, &opts)
    })?;
    result.map_err(|e| located(py, e, |_| src.path()))
}

/// Read PRISM explicit files.
pub fn explicit(
    py: Python<'_>,
    tra: &Source,
    lab: &Source,
    sta: Option<&Source>,
    opts: ReadOptions,
) -> PyResult<Mdp> {
    let (t, l) = (tra.reader()?, lab.reader()?);
    let s = sta.map(Source::reader).transpose()?;
    let result = crate::errors::detached(py, "MDP.from_explicit", move || {
        ldgba_core::mdp::read_explicit(t, l, s, &opts)
    })?;
    result.map_err(|e| {
        located(py, e, |format| match format {
            "PRISM .lab" => lab.path(),
            "PRISM .sta" => sta.and_then(Source::path),
            _ => tra.path(),
        })
    })
}

/// The core error as an exception; with a file, the message starts `FILE:LINE:COL: ` (or
/// `FILE: `) and the exception has `path`, `line` and `column`.
fn located<'a>(
    py: Python<'_>,
    e: CoreMdpError,
    file: impl Fn(&'static str) -> Option<&'a str>,
) -> PyErr {
    let (format, line, column) = match &e {
        CoreMdpError::Syntax {
            format,
            line,
            column,
            ..
        } => (Some(*format), Some(*line), Some(*column)),
        CoreMdpError::Unsupported { format, .. } | CoreMdpError::TooManyLabels { format, .. } => {
            (Some(*format), None, None)
        }
        _ => (Some("PRISM .tra"), None, None),
    };
    let Some(path) = format.and_then(&file).map(str::to_owned) else {
        return CoreError::Mdp(e).into();
    };
    let message = match (&e, line, column) {
        (CoreMdpError::Syntax { message, .. }, Some(l), Some(c)) => {
            format!("{path}:{l}:{c}: {message}")
        }
        _ => format!("{path}: {e}"),
    };
    let err = MdpError::new_err(message);
    let set = |v: &Bound<'_, pyo3::exceptions::PyBaseException>| -> PyResult<()> {
        v.setattr("path", &path)?;
        v.setattr("line", line)?;
        v.setattr("column", column)
    };
    match set(err.value(py)) {
        Ok(()) => err,
        Err(e) => e,
    }
}
