//! Hyperparameters of an LDA fit, checked once (`LdaParams::check`) so the
//! sampler never has to.

use crate::{Error, Result};

/// The largest number of contexts a model may hold. Far above any use here;
/// it bounds memory (scenes x contexts counts) against a typo.
pub const MAX_CONTEXTS: usize = 4096;

/// Hyperparameters of a collapsed Gibbs LDA fit.
///
/// | name | default | purpose | range |
/// |---|---|---|---|
/// | `contexts` | - | number of contexts (topics) K | 1..=4096 |
/// | `alpha` | 0.9 | symmetric Dirichlet prior on each scene's contexts (the paper's generator) | > 0 |
/// | `beta` | 0.01 | symmetric Dirichlet prior on each context's objects (the paper's generator) | > 0 |
/// | `sweeps` | 200 | Gibbs sweeps over every token | >= 0 |
/// | `seed` | 0 | the fit follows from it, bit for bit | any |
/// | `threads` | `None` | `None`: the serial sampler; `Some(n)`: the partitioned sampler on n threads | >= 1 |
#[derive(Debug, Clone, PartialEq)]
pub struct LdaParams {
    /// Number of contexts.
    pub contexts: usize,
    /// Scene-context prior.
    pub alpha: f64,
    /// Context-object prior.
    pub beta: f64,
    /// Sweeps to run in [`crate::LdaModel::fit`].
    pub sweeps: usize,
    /// Seed of the sampler.
    pub seed: u64,
    /// `None` (the default) runs the serial sweep, whose draws the
    /// bit-for-bit tests pin. `Some(n)` runs the partitioned sweep
    /// ([`crate::LdaModel::run_block_sweeps`]) on n threads: a
    /// different chain from the serial one, but the same model for a seed at
    /// every n, since the partition does not depend on it.
    pub threads: Option<usize>,
}

/// Which Gibbs kernel runs a fit's sweeps: on one thread
/// ([`crate::LdaModel::run_sweeps_with`]), or in each cell of the
/// partitioned sweep ([`crate::LdaModel::block_sweeps_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sampler {
    /// The exact sequential chain of collapsed Gibbs sampling: every draw
    /// sees every earlier one. Every committed result was made with it.
    #[default]
    Exact,
    /// Two scenes in flight, a draw from each at a time, both computed from
    /// the counts before the pair, so the CPU runs two chains of draws at
    /// once: faster, and not the exact chain (n_k up to 32 draws stale, and
    /// a pair's second draw misses the first's move when both tokens are the
    /// same object; the counts stay exact). Same seed, same fit.
    Interleaved,
}

impl Sampler {
    /// Every sampler, in the order of their names.
    pub const ALL: [Sampler; 2] = [Sampler::Exact, Sampler::Interleaved];

    /// The sampler's name, as `cinet fit --sampler` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Exact => "exact",
            Sampler::Interleaved => "interleaved",
        }
    }
}

impl std::str::FromStr for Sampler {
    type Err = Error;

    /// A sampler by its [`Sampler::name`].
    fn from_str(s: &str) -> Result<Sampler> {
        Sampler::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| Error::param("sampler", s, "must be exact or interleaved"))
    }
}

/// [`LdaParams`] that passed [`LdaParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct LdaValidParams(LdaParams);

impl LdaParams {
    /// Defaults for `contexts` contexts.
    pub fn new(contexts: usize) -> Self {
        LdaParams { contexts, alpha: 0.9, beta: 0.01, sweeps: 200, seed: 0, threads: None }
    }

    /// Checks every parameter's range.
    pub fn check(self) -> Result<LdaValidParams> {
        if self.contexts == 0 || self.contexts > MAX_CONTEXTS {
            return Err(Error::param("contexts", self.contexts, "must be in 1..=4096"));
        }
        for (name, v) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be a positive number"));
            }
        }
        if self.threads == Some(0) {
            return Err(Error::param("threads", 0, "must be at least 1"));
        }
        Ok(LdaValidParams(self))
    }
}

impl std::ops::Deref for LdaValidParams {
    type Target = LdaParams;
    fn deref(&self) -> &LdaParams {
        &self.0
    }
}
