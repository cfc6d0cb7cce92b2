//! The experiments of `cinet reproduce`, above `cinet` and below the CLI:
//! each one's protocol and computation, and the texts and figures it
//! reports. The CLI parses flags into the plain parameter structs here,
//! reads the input files, calls an experiment and writes what it returns.
//!
//! | module | for |
//! |---|---|
//! | [`reasoning`] | `reproduce reasoning`: missing object, out of context, scene category |
//! | [`sweep`] | one model grown from 1 to KMAX contexts, every decider's evidence at each k0 |
//! | [`table`] | the one table writer: Markdown and CSV |
//! | [`plot`] | the look of every figure (SVG and PNG) |
//! | [`error`] | what an experiment can fail on |
//!
//! Not for: algorithms a robot runs (the context model, policies, fold-in:
//! `cinet`), command-line flags, reading input files, progress bars or
//! printing (the CLI).
#![deny(missing_docs)]

pub mod error;
pub mod plot;
pub mod reasoning;
pub mod sweep;
pub mod table;

pub use error::{Error, Result};
