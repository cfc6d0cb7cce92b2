//! Incremental context modeling on top of `cinet-lda` and `cinet-nn`: features
//! of a fitted LDA state, the training-set builder, the online context model
//! and its policies, and scene reasoning (the query side). Knows nothing of
//! the command line, nor of the experiments that measure all this (those are
//! `cinet-experiments`).
#![deny(missing_docs)]

pub mod context_model;
pub mod dataset;
pub mod features;
pub mod growth;
pub mod net;
pub mod online;
pub mod policy;
pub mod training;

pub use cinet_lda as lda;
pub mod reasoning;
