//! The one error type of `cinet-experiments`.
//!
//! For: what an experiment can fail on (sampling a world, training a network,
//! a thread pool, drawing a figure, a policy name) wrapped so the CLI can
//! print it. Not for: errors of reading or writing the experiments' files,
//! which the CLI does and reports itself.

/// A `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong in an experiment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Sampling a world or fitting a model failed.
    #[error(transparent)]
    Lda(#[from] cinet_lda::Error),
    /// Building or training a network failed.
    #[error(transparent)]
    Nn(#[from] cinet_nn::Error),
    /// From the context model, its policies, datasets and networks.
    #[error(transparent)]
    Cinet(#[from] cinet::Error),
    /// An incremental Boltzmann machine refused a scene.
    #[error(transparent)]
    Rbm(#[from] cinet_rbm::Error),
    /// The experiment's thread pool could not be built.
    #[error(transparent)]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// One of this crate's own checks.
    #[error("{0}")]
    Msg(String),
}

impl From<String> for Error {
    fn from(s: String) -> Self {
        Error::Msg(s)
    }
}
