//! The experiments of `cinet reproduce`, above `cinet` and below the CLI:
//! each one's protocol and computation, and the texts and figures it
//! reports. The CLI parses flags into the plain parameter structs here,
//! reads the input files, calls an experiment and writes what it returns.
//!
//! | module | for |
//! |---|---|
//! | [`table1`] | `reproduce table1`: Table I, networks trained and scored on a dataset |
//! | [`train`] | training and scoring one network on a dataset (Table I, `cinet train`) |
//! | [`estimate`] | `reproduce estimate`: the k each decider finds on unseen worlds |
//! | [`krecovery`] | `reproduce krecovery`: the k every decider finds on three kinds of corpus, k = 2..30 |
//! | [`fig4`] | `reproduce fig4`: p(add a context) over k0 |
//! | [`fig5`] | `reproduce fig5`: entropy and contexts as scenes arrive, per policy |
//! | [`machines`] | the incremental Boltzmann machines as lines of Figures 5 and 8 |
//! | [`reasoning`] | `reproduce reasoning`: missing object, out of context, scene category |
//! | [`sweep`] | one model grown from 1 to KMAX contexts, every decider's evidence at each k0 |
//! | `worlds` | the seeded synthetic worlds of `estimate`, `fig4` and `fig5` |
//! | [`table`] | the one table writer: Markdown and CSV |
//! | [`plot`] | the look of every figure (SVG and PNG) |
//! | [`error`] | what an experiment can fail on |
//!
//! Experiments return their texts (and figures' panels) and write no file;
//! they report progress through a [`Progress`] callback.
//!
//! Not for: algorithms a robot runs (the context model, policies, fold-in:
//! `cinet`), command-line flags, reading input files, progress bars or
//! printing (the CLI).
#![deny(missing_docs)]

pub mod error;
pub mod estimate;
pub mod fig4;
pub mod fig5;
pub mod krecovery;
pub mod like;
pub mod machines;
pub mod plot;
pub mod real;
pub mod reasoning;
pub mod sweep;
pub mod table;
pub mod table1;
pub mod train;
mod worlds;

pub use error::{Error, Result};

/// Where an experiment reports progress ("swept k = 5, world 0"): called
/// from worker threads, once per finished unit of work.
pub type Progress<'a> = &'a (dyn Fn(&str) + Sync);

/// What a figure experiment returns: the numbers behind the figure and its
/// panels, for [`plot::write_panels`].
#[derive(Debug, Clone)]
pub struct Figure {
    /// One row per point drawn (the figure's CSV).
    pub data: table::Table,
    /// The panels, row by row.
    pub panels: Vec<plot::Plot>,
    /// Panels per row.
    pub columns: usize,
}
