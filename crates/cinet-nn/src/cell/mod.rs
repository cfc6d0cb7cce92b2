//! The three recurrent cells, as elementwise step functions over the rows of one time step.
//!
//! Owns: [`CellKind`] and, per cell, `forward_rows` / `backward_rows`: the gate equations of
//! `torch.nn.RNN` (tanh), `torch.nn.GRU` (gates r, z, n) and `torch.nn.LSTM` (gates i, f, g, o),
//! given the input and recurrent projections already computed by matrix products.
//! Does not own: the products, the time loop or the weight gradients (see `layer`).

pub(crate) mod gru;
pub(crate) mod lstm;
pub(crate) mod rnn;

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};

/// Which recurrent cell a network uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum CellKind {
    /// Elman RNN, `h' = tanh(W_ih x + b_ih + W_hh h + b_hh)` (`torch.nn.RNN`).
    Rnn,
    /// Gated recurrent unit, gates r, z, n (`torch.nn.GRU`).
    Gru,
    /// Long short-term memory, gates i, f, g, o (`torch.nn.LSTM`).
    #[default]
    Lstm,
}

impl CellKind {
    /// All cells, for tests and benchmarks.
    pub const ALL: [CellKind; 3] = [CellKind::Rnn, CellKind::Gru, CellKind::Lstm];

    /// Number of gate blocks G: rows of `weight_ih` are `G × hidden`.
    pub fn gates(self) -> usize {
        match self {
            CellKind::Rnn => 1,
            CellKind::Gru => 3,
            CellKind::Lstm => 4,
        }
    }

    /// The name stored in weight files: `rnn`, `gru` or `lstm`.
    pub fn name(self) -> &'static str {
        match self {
            CellKind::Rnn => "rnn",
            CellKind::Gru => "gru",
            CellKind::Lstm => "lstm",
        }
    }
}

impl fmt::Display for CellKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CellKind {
    type Err = Error;

    /// Parses `rnn`, `gru` or `lstm` (case-insensitive); anything else is
    /// [`Error::UnknownCell`].
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "rnn" => Ok(CellKind::Rnn),
            "gru" => Ok(CellKind::Gru),
            "lstm" => Ok(CellKind::Lstm),
            _ => Err(Error::UnknownCell { name: s.to_string() }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_in_any_case_and_others_are_a_typed_error() {
        for cell in CellKind::ALL {
            assert_eq!(cell.name().to_uppercase().parse::<CellKind>().unwrap(), cell);
        }
        let err = "lstm2".parse::<CellKind>().unwrap_err();
        assert!(matches!(&err, Error::UnknownCell { name } if name == "lstm2"));
        assert_eq!(err.to_string(), r#"unknown cell "lstm2" (expected rnn, gru or lstm)"#);
    }
}
