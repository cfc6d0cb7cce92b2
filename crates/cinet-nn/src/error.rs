//! The crate's one error type.
//!
//! Owns: [`Error`], whose variants name the file, tensor or parameter at fault.
//! Does not own: panics for programming errors (mismatched slice lengths inside the crate).

use std::path::PathBuf;

/// Everything that can go wrong in `cinet-nn`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A cell name other than `rnn`, `gru` or `lstm` (any case).
    #[error("unknown cell {name:?} (expected rnn, gru or lstm)")]
    UnknownCell {
        /// The name given.
        name: String,
    },
    /// A configuration field is out of range.
    #[error("invalid configuration: {field} = {value} ({expected})")]
    InvalidConfig {
        /// The offending field, e.g. `layers`.
        field: &'static str,
        /// Its value, printed.
        value: String,
        /// What was expected, e.g. `1..=3`.
        expected: &'static str,
    },
    /// A sequence is empty or its length is not a multiple of the input dimension.
    #[error(
        "sequence {index}: {len} values is not a positive multiple of input dimension {input}"
    )]
    BadSequence {
        /// Index of the sequence in its data set or batch.
        index: usize,
        /// Number of f32 values given.
        len: usize,
        /// The network's input dimension.
        input: usize,
    },
    /// A bag network's settings, items or file are wrong ([`crate::bag`]).
    #[error("{0}")]
    Bag(String),
    /// A data set or batch is empty where data is needed.
    #[error("empty data set: {what}")]
    EmptyData {
        /// Which set, e.g. `training set`.
        what: &'static str,
    },
    /// Reading or writing a weight file failed.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error (in the message, not a `source`, so it is printed once).
        error: std::io::Error,
    },
    /// The file is not a readable safetensors file (truncated, corrupted header, bad offsets).
    #[error("{}: damaged safetensors file: {reason}", path.display())]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What the safetensors parser said.
        reason: String,
    },
    /// The file is not a safetensors file at all (text, JSON, a dataset).
    #[error("{}: not a network file ({found})", path.display())]
    NotSafetensors {
        /// The file.
        path: PathBuf,
        /// What it looks like instead.
        found: String,
    },
    /// The file is a safetensors file but not a `cinet-nn` one (missing or other `format`).
    #[error("{}: not a cinet-nn weight file ({})", path.display(), shown("format", found))]
    ForeignFormat {
        /// The file.
        path: PathBuf,
        /// The `format` metadata found, if any.
        found: Option<String>,
    },
    /// The file is a `cinet-nn` file of another format version.
    #[error("{}: {}, this build reads version {expected}", path.display(), shown("format_version", found))]
    FormatVersion {
        /// The file.
        path: PathBuf,
        /// The version found, if any.
        found: Option<String>,
        /// The version this build reads.
        expected: &'static str,
    },
    /// A metadata entry (`cell`, `layers`, `hidden`, `input`) is missing or unreadable.
    #[error("{}: metadata {key}: {problem}", path.display())]
    BadMetadata {
        /// The file.
        path: PathBuf,
        /// The metadata key.
        key: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// A tensor the configuration requires is missing.
    #[error("{}: tensor {tensor} missing", path.display())]
    MissingTensor {
        /// The file.
        path: PathBuf,
        /// The tensor name, e.g. `weight_ih_l0`.
        tensor: String,
    },
    /// A tensor has the wrong shape or element type.
    #[error("{}: tensor {tensor}: expected F32 {expected:?}, found {found}", path.display())]
    TensorShape {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
        /// The expected shape.
        expected: Vec<usize>,
        /// The dtype and shape found, printed.
        found: String,
    },
    /// The file holds a tensor this configuration does not know.
    #[error("{}: unexpected tensor {tensor}", path.display())]
    UnexpectedTensor {
        /// The file.
        path: PathBuf,
        /// The tensor name.
        tensor: String,
    },
}

/// Result alias with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// `key "value"`, or `no key` for a missing metadata entry.
fn shown(key: &str, found: &Option<String>) -> String {
    found.as_ref().map_or(format!("no {key}"), |f| format!("{key} {f:?}"))
}
