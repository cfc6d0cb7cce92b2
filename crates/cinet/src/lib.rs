//! Incremental context modeling on top of `cinet-lda` and `cinet-nn`: features
//! of a fitted LDA state, the training-set builder, the online context model
//! and its policies, and scene reasoning. Knows nothing of the command line.
#![deny(missing_docs)]

pub use cinet_lda as lda;
pub mod reasoning;
