//! Recurrent sequence classifiers for CINet: vanilla RNN, GRU and LSTM cells,
//! stacked, with backpropagation through time, binary cross-entropy, Adam and
//! safetensors weights. Knows nothing of LDA or scenes.
#![deny(missing_docs)]
