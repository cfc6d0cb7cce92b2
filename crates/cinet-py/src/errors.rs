//! The core's errors as Python exceptions, each carrying the Rust message:
//! I/O failures as `OSError` (`FileNotFoundError`, `PermissionError`), a bad
//! line of a scene file as `cinet.SceneError` (with `file`, `line` and
//! `problem`), everything else the core refuses (a parameter out of range,
//! an unknown policy, a damaged, foreign or newer file) as `cinet.Error`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    cinet,
    Error,
    PyValueError,
    "What the cinet core refuses: a parameter out of range, an unknown policy, a damaged, \
     foreign or newer file. A ValueError; the message is the core's."
);

pyo3::create_exception!(
    cinet,
    SceneError,
    Error,
    "A line of a scene file that is not a valid scene. Attributes: `file` (the path), \
     `line` (1-based) and `problem` (what is wrong); the message is `file:line: problem`."
);

/// An error of the LDA layer as a Python exception.
pub fn lda(py: Python<'_>, e: cinet_lda::Error) -> PyErr {
    match e {
        cinet_lda::Error::Io { ref error, .. } => os_error(error.kind(), e.to_string()),
        cinet_lda::Error::BadScene { ref file, line, ref problem } => {
            let err = SceneError::new_err(e.to_string());
            let value = err.value(py);
            let set = value
                .setattr("file", file)
                .and_then(|_| value.setattr("line", line))
                .and_then(|_| value.setattr("problem", problem));
            set.err().unwrap_or(err)
        }
        e => Error::new_err(e.to_string()),
    }
}

/// An error of the `cinet` crate as a Python exception.
pub fn core(py: Python<'_>, e: cinet::Error) -> PyErr {
    match e {
        cinet::Error::Lda(e) => lda(py, e),
        cinet::Error::Io { ref error, .. } => os_error(error.kind(), e.to_string()),
        e => Error::new_err(e.to_string()),
    }
}

/// `cinet.Error` with a message of the bindings' own.
pub fn refused(message: impl Into<String>) -> PyErr {
    Error::new_err(message.into())
}

fn os_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    match kind {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// Results of the core, turned into Python results.
pub trait IntoPy<T> {
    /// The value, or the error as its Python exception.
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, cinet_lda::Error> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| lda(py, e))
    }
}

impl<T> IntoPy<T> for Result<T, cinet::Error> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| core(py, e))
    }
}
