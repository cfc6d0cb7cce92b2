//! The one error type of `cinet-rbm`: a parameter or an input out of range.

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong in `cinet-rbm`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter out of its range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParam {
        /// The parameter, as the documentation spells it.
        name: &'static str,
        /// Its value, as text.
        value: String,
        /// What range it must be in.
        reason: String,
    },
    /// An input the model cannot take (a value outside [0, 1], too many objects).
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

impl Error {
    pub(crate) fn param(
        name: &'static str,
        value: impl ToString,
        reason: impl Into<String>,
    ) -> Self {
        Error::InvalidParam { name, value: value.to_string(), reason: reason.into() }
    }
}
