//! Recurrent sequence classifiers for CINet: vanilla RNN, GRU and LSTM cells,
//! stacked, with backpropagation through time, binary cross-entropy, Adam and
//! safetensors weights. Knows nothing of LDA or scenes.
//!
//! A sequence is a `&[f32]` of `len × input` values (its steps concatenated); batches may mix
//! lengths. The decision is read at each sequence's own last step. Start at [`Network`]
//! (shape: [`NetworkConfig`]) and [`train()`] (settings: [`TrainConfig`]); weight files are in
//! [`weights`], with PyTorch's tensor names. Large matrix products run on one or two threads, as
//! the caller says ([`TrainConfig::threads`], the `threads` argument of [`Network::predict`]
//! and [`evaluate`]; 0 = `min(2, cores)`); results are bit-identical whatever the count.
//!
//! Throughput (`examples/throughput.rs`, batch 100, hidden 50, input 1000, length 10): LSTM-3
//! about 5,800 training sequences/s on one thread and 10,100-12,500 on two, GRU-1 10,100 /
//! 19,100-21,500, RNN-1 25,600 / 47,300-56,800 (2-core AVX-512 Xeon VM, shared and noisy; see the
//! README's speed section).
#![deny(missing_docs)]

mod activation;
pub mod bag;
mod batch;
pub mod cell;
pub mod error;
mod few_rows;
mod gemm_avx512;
mod layer;
mod linear;
pub mod loss;
pub mod network;
pub mod optim;
pub mod rng;
pub mod scalar;
pub mod train;
pub mod weights;

pub use bag::{BagConfig, BagNet};
pub use cell::CellKind;
pub use error::{Error, Result};
pub use loss::Objective;
pub use network::{Network, NetworkConfig, TensorSpec};
pub use optim::{Adam, AdamConfig};
pub use scalar::Scalar;
pub use train::{
    evaluate, train, train_observed, Dataset, EpochStats, Score, StopOn, TrainConfig, TrainReport,
};
pub use weights::{load, save, Checkpoint};
