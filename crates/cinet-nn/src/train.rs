//! Mini-batch training with Adam, seeded shuffling and early stopping on a validation set.
//!
//! Owns: [`Dataset`], [`TrainConfig`], [`StopOn`], [`train`], [`evaluate`] and the report
//! types. Each epoch shuffles the training set with the seed, takes batches of `batch`, and
//! after the epoch scores the validation set; the best weights by the chosen criterion are
//! kept and restored. Does not own: the network's maths or the optimiser's.

use crate::error::{Error, Result};
use crate::loss::{bce_with_logits, Objective};
use crate::network::{Network, Tape};
use crate::optim::{Adam, AdamConfig};
use crate::rng::SplitMix64;
use crate::scalar::resolve_threads;

/// Labelled sequences, each `len × input` values (steps concatenated).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Dataset {
    input: usize,
    sequences: Vec<Vec<f32>>,
    labels: Vec<bool>,
}

impl Dataset {
    /// An empty set of sequences with `input` values per step.
    pub fn new(input: usize) -> Self {
        Self { input, sequences: Vec::new(), labels: Vec::new() }
    }

    /// Adds one sequence; refuses an empty one or one whose length is not a multiple of `input`.
    pub fn push(&mut self, steps: Vec<f32>, label: bool) -> Result<()> {
        if steps.is_empty() || self.input == 0 || !steps.len().is_multiple_of(self.input) {
            let (index, len, input) = (self.len(), steps.len(), self.input);
            return Err(Error::BadSequence { index, len, input });
        }
        self.sequences.push(steps);
        self.labels.push(label);
        Ok(())
    }

    /// Values per step.
    pub fn input(&self) -> usize {
        self.input
    }

    /// Number of sequences.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// No sequences.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// The sequences.
    pub fn sequences(&self) -> &[Vec<f32>] {
        &self.sequences
    }

    /// The labels.
    pub fn labels(&self) -> &[bool] {
        &self.labels
    }

    /// [`balanced_class_weights`] of the labels.
    pub fn balanced_class_weights(&self) -> [f32; 2] {
        balanced_class_weights(self.labels.iter().copied())
    }
}

/// Weights `[w_neg, w_pos] = n / (2 n_class)` that make both classes weigh the same
/// (sklearn's "balanced"); `[1, 1]` if a class is absent.
pub fn balanced_class_weights(labels: impl IntoIterator<Item = bool>) -> [f32; 2] {
    let (mut n, mut pos) = (0usize, 0usize);
    for y in labels {
        n += 1;
        pos += y as usize;
    }
    let neg = n - pos;
    if pos == 0 || neg == 0 {
        return [1.0, 1.0];
    }
    let n = n as f64;
    [(n / (2.0 * neg as f64)) as f32, (n / (2.0 * pos as f64)) as f32]
}

/// What early stopping watches on the validation set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopOn {
    /// Class-weighted BCE without the L2 term (lower is better).
    #[default]
    ValidLoss,
    /// Accuracy at threshold 0.5 (higher is better; ties keep the earlier epoch).
    ValidAccuracy,
}

/// Training hyperparameters. Defaults follow the paper where it says (batch 100, Adam) and the
/// project's guess where it does not (lr = λ = 1e-3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainConfig {
    /// Adam learning rate.
    pub lr: f32,
    /// λ of the L2 term `λ Σ W²` on weight matrices.
    pub l2: f32,
    /// Sequences per mini-batch (the last batch of an epoch may be smaller).
    pub batch: usize,
    /// Upper bound on epochs.
    pub max_epochs: usize,
    /// Epochs without improvement before stopping (only with a validation set).
    pub patience: usize,
    /// Seed of the epoch shuffles.
    pub seed: u64,
    /// `[w_negative, w_positive]` on the BCE terms; `None` = unweighted.
    pub class_weights: Option<[f32; 2]>,
    /// Early-stopping criterion.
    pub stop_on: StopOn,
    /// Threads for the large matrix products of training and validation: 0 means
    /// `min(2, available cores)`, 1 the calling thread only, 2 or more two threads. The weights
    /// are bit-identical whatever the count.
    pub threads: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            lr: 1e-3,
            l2: 1e-3,
            batch: 100,
            max_epochs: 100,
            patience: 5,
            seed: 0,
            class_weights: None,
            stop_on: StopOn::ValidLoss,
            threads: 0,
        }
    }
}

impl TrainConfig {
    /// The objective these settings minimise.
    pub fn objective(&self) -> Objective {
        Objective { l2: self.l2, class_weights: self.class_weights }
    }
}

/// Loss and accuracy of a network on a data set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Mean class-weighted BCE (no L2).
    pub loss: f64,
    /// Fraction classified right at threshold 0.5.
    pub accuracy: f64,
}

/// One epoch's numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpochStats {
    /// Epoch number, from 1.
    pub epoch: usize,
    /// Mean objective over the epoch's batches (with L2).
    pub train_loss: f64,
    /// Validation score after the epoch, if there is a validation set.
    pub valid: Option<Score>,
}

/// What [`train`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainReport {
    /// Every epoch run.
    pub epochs: Vec<EpochStats>,
    /// The epoch whose weights the network holds now (the last without validation set).
    pub best_epoch: usize,
    /// Stopped by patience before `max_epochs`.
    pub stopped_early: bool,
}

/// Scores `net` on `data` (BCE weighted by `class_weights`, accuracy at 0.5), on up to `threads`
/// threads (0 = `min(2, available cores)`, as in [`TrainConfig::threads`]).
pub fn evaluate(
    net: &Network,
    data: &Dataset,
    class_weights: Option<[f32; 2]>,
    threads: usize,
) -> Result<Score> {
    if data.is_empty() {
        return Err(Error::EmptyData { what: "evaluation set" });
    }
    let obj = Objective { l2: 0.0, class_weights };
    let threads = resolve_threads(threads);
    let (mut loss, mut right) = (0.0, 0usize);
    for chunk in (0..data.len()).collect::<Vec<_>>().chunks(1000) {
        let seqs: Vec<&[f32]> = chunk.iter().map(|&i| &data.sequences[i][..]).collect();
        for (&z, &i) in net.logits(&seqs, threads)?.iter().zip(chunk) {
            let y = data.labels[i];
            loss += obj.weight(y) * bce_with_logits(z, y);
            right += usize::from((z > 0.0) == y);
        }
    }
    Ok(Score { loss: loss / data.len() as f64, accuracy: right as f64 / data.len() as f64 })
}

/// Whether `new` beats `best` under `stop_on`.
fn improves(stop_on: StopOn, new: Score, best: Option<Score>) -> bool {
    match (best, stop_on) {
        (None, _) => true,
        (Some(b), StopOn::ValidLoss) => new.loss < b.loss,
        (Some(b), StopOn::ValidAccuracy) => new.accuracy > b.accuracy,
    }
}

/// Trains `net` in place on `train_set`, early-stopping on `valid` if given, and leaves the best
/// weights in `net`. Deterministic: the same network, data and config give the same weights bit
/// for bit.
pub fn train(
    net: &mut Network,
    cfg: &TrainConfig,
    train_set: &Dataset,
    valid: Option<&Dataset>,
) -> Result<TrainReport> {
    train_observed(net, cfg, train_set, valid, &mut |_| {})
}

/// [`train`], calling `on_epoch` with each epoch's figures as it ends (for
/// progress reports; it cannot change the training).
pub fn train_observed(
    net: &mut Network,
    cfg: &TrainConfig,
    train_set: &Dataset,
    valid: Option<&Dataset>,
    on_epoch: &mut dyn FnMut(&EpochStats),
) -> Result<TrainReport> {
    check(net, cfg, train_set, valid)?;
    let threads = resolve_threads(cfg.threads);
    let adam_cfg = AdamConfig { lr: cfg.lr as f64, ..AdamConfig::default() };
    let mut adam = Adam::new(adam_cfg, net.params().len());
    let (mut rng, mut tape) = (SplitMix64::new(cfg.seed), Tape::default());
    let mut grad = vec![0.0f32; net.params().len()];
    let mut order: Vec<usize> = (0..train_set.len()).collect();
    let mut report = TrainReport { epochs: Vec::new(), best_epoch: 0, stopped_early: false };
    let (mut best, mut best_params, mut waited) = (None, net.params().to_vec(), 0);
    for epoch in 1..=cfg.max_epochs {
        rng.shuffle(&mut order);
        let mut total = 0.0;
        for chunk in order.chunks(cfg.batch) {
            let seqs: Vec<&[f32]> = chunk.iter().map(|&i| &train_set.sequences[i][..]).collect();
            let labels: Vec<bool> = chunk.iter().map(|&i| train_set.labels[i]).collect();
            let obj = cfg.objective();
            total += net.loss_and_grad_with(&mut tape, &seqs, &labels, &obj, &mut grad, threads)?;
            adam.step(net.params_mut(), &grad);
        }
        let train_loss = total / order.len().div_ceil(cfg.batch) as f64;
        let score = valid.map(|v| evaluate(net, v, cfg.class_weights, threads)).transpose()?;
        report.epochs.push(EpochStats { epoch, train_loss, valid: score });
        on_epoch(&report.epochs[report.epochs.len() - 1]);
        match score {
            None => report.best_epoch = epoch,
            Some(s) if improves(cfg.stop_on, s, best) => {
                (best, waited, report.best_epoch) = (Some(s), 0, epoch);
                best_params.copy_from_slice(net.params());
            }
            Some(_) => waited += 1,
        }
        if valid.is_some() && waited >= cfg.patience {
            report.stopped_early = epoch < cfg.max_epochs;
            break;
        }
    }
    if valid.is_some() {
        net.params_mut().copy_from_slice(&best_params);
    }
    Ok(report)
}

fn check(
    net: &Network,
    cfg: &TrainConfig,
    train_set: &Dataset,
    valid: Option<&Dataset>,
) -> Result<()> {
    let input = net.config().input;
    if train_set.is_empty() {
        return Err(Error::EmptyData { what: "training set" });
    }
    if valid.is_some_and(|v| v.is_empty()) {
        return Err(Error::EmptyData { what: "validation set" });
    }
    let bad = |field, value: String, expected| Error::InvalidConfig { field, value, expected };
    for d in std::iter::once(train_set).chain(valid) {
        if d.input() != input {
            return Err(bad("dataset input", d.input().to_string(), "the network's input"));
        }
    }
    if cfg.batch == 0 {
        return Err(bad("batch", "0".into(), "at least 1"));
    }
    if !(cfg.lr > 0.0 && cfg.lr.is_finite()) {
        return Err(bad("lr", cfg.lr.to_string(), "positive and finite"));
    }
    if !(cfg.l2 >= 0.0 && cfg.l2.is_finite()) {
        return Err(bad("l2", cfg.l2.to_string(), "non-negative and finite"));
    }
    Ok(())
}
