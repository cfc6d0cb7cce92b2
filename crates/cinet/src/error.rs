//! The one error type of `cinet`, beside `cinet_lda::Error` and
//! `cinet_nn::Error`, which it wraps: every variant says which file or
//! parameter is at fault, so a user can act on the message alone.

use std::path::{Path, PathBuf};

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong in `cinet`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// From the LDA layer: scene files, LDA model files, LDA parameters.
    #[error(transparent)]
    Lda(#[from] cinet_lda::Error),
    /// From the network layer: weights files, network configurations.
    #[error(transparent)]
    Nn(#[from] cinet_nn::Error),
    /// From the Boltzmann-machine baselines: their parameters and inputs.
    #[error(transparent)]
    Rbm(#[from] cinet_rbm::Error),
    /// Reading or writing a file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error (in the message, not a `source`, so it is printed once).
        error: std::io::Error,
    },
    /// A file of another kind than the one asked for (a network where a
    /// model was expected, a foreign file).
    #[error("{}not a cinet {expected} file ({found})", at(path))]
    WrongKind {
        /// The file; empty for bytes parsed in memory.
        path: PathBuf,
        /// The kind wanted, e.g. "context model".
        expected: &'static str,
        /// What the file is instead.
        found: String,
    },
    /// A file of the right kind but another format version.
    #[error("{}{what} format version {found}; this cinet reads version {supported}", at(path))]
    Version {
        /// The file; empty for bytes parsed in memory.
        path: PathBuf,
        /// The kind of file.
        what: &'static str,
        /// The version the file has.
        found: String,
        /// The version this build reads.
        supported: u32,
    },
    /// A file of the right kind and version whose contents do not hold together.
    #[error("{}damaged {what}: {problem}", at(path))]
    Damaged {
        /// The file; empty for bytes parsed in memory.
        path: PathBuf,
        /// The kind of file.
        what: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// A file a user wrote (a names file) that says something impossible.
    #[error("{}{what}: {problem}", at(path))]
    BadInput {
        /// The file; empty for text parsed in memory.
        path: PathBuf,
        /// The kind of file, e.g. "names file".
        what: &'static str,
        /// What is wrong, and where in the file.
        problem: String,
    },
    /// A policy name that no policy has.
    #[error("unknown policy {name:?}: want {known}")]
    UnknownPolicy {
        /// The name given.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A parameter out of its range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParam {
        /// The parameter, as the command line spells it.
        name: &'static str,
        /// The value given.
        value: String,
        /// Its range.
        reason: String,
    },
}

impl Error {
    /// An [`Error::InvalidParam`].
    pub fn param(name: &'static str, value: impl ToString, reason: impl Into<String>) -> Self {
        Error::InvalidParam { name, value: value.to_string(), reason: reason.into() }
    }

    /// An [`Error::BadInput`], naming no file yet.
    pub fn bad_input(what: &'static str, problem: impl Into<String>) -> Self {
        Error::BadInput { path: PathBuf::new(), what, problem: problem.into() }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), error: source }
    }

    /// An [`Error::Damaged`] naming no file yet.
    pub fn damaged(what: &'static str, problem: impl Into<String>) -> Self {
        Error::Damaged { path: PathBuf::new(), what, problem: problem.into() }
    }

    /// An [`Error::WrongKind`] naming no file yet.
    pub fn wrong_kind(expected: &'static str, found: impl Into<String>) -> Self {
        Error::WrongKind { path: PathBuf::new(), expected, found: found.into() }
    }

    /// The error with `path` as its file, where it names none yet.
    pub fn in_file(self, file: &Path) -> Self {
        let set = |p: PathBuf| if p.as_os_str().is_empty() { file.to_path_buf() } else { p };
        match self {
            Error::WrongKind { path, expected, found } => {
                Error::WrongKind { path: set(path), expected, found }
            }
            Error::Version { path, what, found, supported } => {
                Error::Version { path: set(path), what, found, supported }
            }
            Error::Damaged { path, what, problem } => {
                Error::Damaged { path: set(path), what, problem }
            }
            Error::BadInput { path, what, problem } => {
                Error::BadInput { path: set(path), what, problem }
            }
            Error::Lda(e) => Error::Lda(e.in_file(file)),
            e => e,
        }
    }
}

/// "PATH: " before a message about a file, nothing for bytes parsed in memory.
fn at(path: &Path) -> String {
    if path.as_os_str().is_empty() {
        String::new()
    } else {
        format!("{}: ", path.display())
    }
}
