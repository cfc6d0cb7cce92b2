//! Incremental context modeling on top of `cinet-lda` and `cinet-nn`: features
//! of a fitted LDA state, the training-set builder, the online context model
//! and its policies, and scene reasoning (the query side). Knows nothing of
//! the command line, and holds no experiment or report writer: those are
//! in `cinet-experiments`.
//!
//! The main types are at the root: a [`ContextModel`] grows as scenes
//! arrive, a [`Policy`] built from a [`PolicySpec`] says when to add a
//! context, [`estimate`] walks a whole corpus, [`step`] is one scene of the
//! online loop, and a [`Reasoner`] answers scene questions.
//!
//! ```
//! use cinet::{estimate, step, ContextModel, ContextModelParams, PolicySpec, Reasoner};
//! use cinet::lda::synth::{sample_world, WorldParams};
//!
//! // A corpus of 200 scenes drawn from three contexts.
//! let world = sample_world(&WorldParams { seed: 1, ..WorldParams::new(3, 200) })?;
//! // How many contexts? Grow from one until the default network says stop.
//! let mut decider = "cinet".parse::<PolicySpec>()?.build(None, 0.5)?;
//! let found = estimate(&world.corpus, ContextModelParams::default(), &mut decider, None)?;
//! assert!(found.contexts >= 2 && found.contexts <= 4);
//!
//! // The online loop: one scene at a time, the policy asked after each.
//! let mut model = found.model;
//! let cinet::policy::Decider::Policy(mut policy) = decider else { unreachable!() };
//! let s = step(&mut model, &["o001", "o002", "o003"], policy.as_mut(), true);
//! assert_eq!(s.theta.len(), s.contexts);
//!
//! // Scene reasoning: what is likely missing from a scene.
//! let reasoner = Reasoner::new(model.lda(), cinet::reasoning::FoldInMethod::FixedPoint);
//! let missing = reasoner.missing(&["o001", "o002"], 3, 0);
//! assert_eq!(missing.missing.len(), 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod context_model;
pub mod dataset;
pub mod error;
pub mod features;
pub mod growth;
pub mod heldout;
pub mod inspect;
pub mod net;
pub mod online;
pub mod policy;
pub mod reasoning;
mod scene_cache;
pub mod training;

pub use cinet_lda as lda;
pub use context_model::{ContextModel, ContextModelParams};
pub use error::{Error, Result};
pub use net::{default_net, IncrementNet};
pub use online::{
    estimate, estimate_observed, scheduled_step, settle, step, Estimate, Schedule, Settled, Step,
};
pub use policy::{Decider, Policy, PolicySpec};
pub use reasoning::Reasoner;
