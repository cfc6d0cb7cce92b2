//! Recurrent sequence classifiers for CINet: vanilla RNN, GRU and LSTM cells,
//! stacked, with backpropagation through time, binary cross-entropy, Adam and
//! safetensors weights. Knows nothing of LDA or scenes.
//!
//! A sequence is a `&[f32]` of `len × input` values (its steps concatenated); batches may mix
//! lengths. The decision is read at each sequence's own last step. Start at [`Network`]
//! (shape: [`NetworkConfig`]) and [`train()`] (settings: [`TrainConfig`]); weight files are in
//! [`weights`], with PyTorch's tensor names.
#![deny(missing_docs)]

mod activation;
mod batch;
pub mod cell;
pub mod error;
mod layer;
mod linear;
pub mod loss;
pub mod network;
pub mod optim;
pub mod reference;
pub mod rng;
pub mod scalar;
pub mod train;
pub mod weights;

pub use cell::CellKind;
pub use error::{NnError, Result};
pub use loss::Objective;
pub use network::{Network, NetworkConfig, TensorSpec};
pub use optim::{Adam, AdamConfig};
pub use scalar::{set_threads, threads, Scalar};
pub use train::{evaluate, train, Dataset, EpochStats, Score, StopOn, TrainConfig, TrainReport};
pub use weights::{load, save, Checkpoint};
