//! The one error type of `cinet-lda`: every variant names the file, line or
//! parameter at fault, so a user can act on the message alone.

use std::path::PathBuf;

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong in `cinet-lda`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file (`-` for standard input or output).
        path: PathBuf,
        /// The operating system's error (in the message, not a `source`, so it is printed once).
        error: std::io::Error,
    },
    /// A line of a scene file could not be used.
    #[error("{file}:{line}: {problem}")]
    BadScene {
        /// The file (`-` for standard input).
        file: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong with the line.
        problem: String,
    },
    /// A parameter is out of its range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParam {
        /// The parameter's name, as the command line spells it.
        name: &'static str,
        /// The value given.
        value: String,
        /// What the range is.
        reason: String,
    },
    /// Matrices or vectors given to a measure do not fit together.
    #[error("shape mismatch: {what}: expected {expected}, got {got}")]
    Shape {
        /// Which length is wrong (e.g. "theta row 3").
        what: String,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A file the project writes (model, truth) is damaged, foreign, or of
    /// another format version.
    #[error("{}{problem}", at(path))]
    BadFile {
        /// The file; empty for text parsed in memory.
        path: PathBuf,
        /// What is wrong with it.
        problem: String,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), error: source }
    }

    /// An [`Error::Shape`] unless `got == expected`.
    pub fn check_len(what: impl FnOnce() -> String, expected: usize, got: usize) -> Result<()> {
        if got == expected {
            Ok(())
        } else {
            Err(Error::Shape { what: what(), expected, got })
        }
    }

    /// An [`Error::BadFile`] for text parsed in memory; [`Error::in_file`] names the file.
    pub fn bad_file(problem: impl Into<String>) -> Self {
        Error::BadFile { path: PathBuf::new(), problem: problem.into() }
    }

    /// The error with `path` as the file of a [`Error::BadFile`] that names none.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            Error::BadFile { path: p, problem } if p.as_os_str().is_empty() => {
                Error::BadFile { path: path.into(), problem }
            }
            e => e,
        }
    }

    /// An [`Error::InvalidParam`].
    pub fn param(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        Error::InvalidParam { name, value: value.to_string(), reason: reason.into() }
    }
}

/// "PATH: " before a message about a file, nothing for text parsed in memory.
fn at(path: &std::path::Path) -> String {
    if path.as_os_str().is_empty() {
        String::new()
    } else {
        format!("{}: ", path.display())
    }
}
