//! Scene corpora, the LDA generative model, and collapsed Gibbs sampling.
//!
//! A *scene* is a bag of object labels; a *corpus* is a list of scenes over a
//! growing [`Vocabulary`]. A *context* is an LDA topic: a distribution over
//! objects. This crate reads corpora ([`scenes`]), samples synthetic worlds
//! from the LDA generative model ([`synth`]), fits LDA by collapsed Gibbs
//! sampling ([`LdaModel`]), grows and queries fitted models ([`incremental`]),
//! and measures fits ([`metrics`], [`recovery`]). It knows nothing of
//! networks or of the incremental loop built on it.
#![deny(missing_docs)]

pub mod calibrate;
pub mod context_stats;
pub mod corpus;
pub mod error;
mod gibbs;
pub mod hdp;
pub mod heldout;
pub mod incremental;
pub mod metrics;
mod model;
pub mod model_file;
mod params;
pub mod priors;
pub mod recovery;
pub mod remove;
pub mod rng;
pub mod scenes;
pub mod split_test;
pub mod synth;
pub mod vocabulary;

pub use corpus::{Cleanup, CleanupReport, Corpus, Scene};
pub use error::{Error, Result};
pub use heldout::{leave_one_out, mean_phi, mean_phi_every, HeldOutScore};
pub use incremental::{FoldIn, OnlineParams};
pub use metrics::{
    arun_2010, cao_juan_2009, deveaud_2014, griffiths_2004, log_likelihood, perplexity,
    system_entropy, EntropyOptions, LogLikelihood, SystemEntropy,
};
pub use model::{argmax, p_object, BlockSweeps, LdaModel};
pub use params::{LdaParams, LdaValidParams, Sampler, MAX_CONTEXTS};
pub use recovery::{hungarian, recover, total_variation, Recovery};
pub use scenes::{
    read_corpus, read_corpus_from, RawScene, ReadOptions, ReadReport, SceneReader, SkippedLine,
};
pub use split_test::{SplitTest, SPLIT_MAX_TOKENS, SPLIT_SWEEPS};
pub use vocabulary::Vocabulary;
