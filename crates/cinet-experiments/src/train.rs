//! Training and scoring one increment network on a dataset's worlds, as
//! `cinet train`, `cinet evaluate` and Table I do it.
//!
//! For: turning a [`NetSpec`] into a trained `IncrementNet` (with its
//! provenance in the weights file's metadata) and scoring it on a split.
//! Not for: the training loop or the scores themselves (`cinet::training`,
//! `cinet-nn`), or reading and writing dataset and weights files (the CLI).

use std::collections::BTreeMap;

use cinet::dataset::{Dataset, Split};
use cinet::features::Design;
use cinet::net::IncrementNet;
use cinet::training::{self, Scores};
use cinet_nn::{CellKind, NetworkConfig, TrainConfig, TrainReport};

use crate::{Error, Result};

/// The network and how to train it.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `cell`, `layers`, `hidden` | LSTM, 3, 50 | the recurrent network |
/// | `design` | `pc` | the input design |
/// | `lr`, `l2` | 0.001, 0.001 | Adam's step size and the L2 penalty on the weights |
/// | `max_epochs`, `patience` | 100, 5 | early stopping on the validation loss |
/// | `class_weighted` | false | weigh both classes equally in the loss |
/// | `seed` | 0 | initial weights and batch order |
#[derive(Debug, Clone, PartialEq)]
pub struct NetSpec {
    /// Recurrent cell.
    pub cell: CellKind,
    /// Stacked layers.
    pub layers: usize,
    /// Units per layer.
    pub hidden: usize,
    /// Input design.
    pub design: Design,
    /// Step size.
    pub lr: f32,
    /// L2 penalty.
    pub l2: f32,
    /// Most epochs.
    pub max_epochs: usize,
    /// Epochs without a better validation loss before stopping.
    pub patience: usize,
    /// Weigh both classes equally.
    pub class_weighted: bool,
    /// Seed.
    pub seed: u64,
}

impl Default for NetSpec {
    fn default() -> Self {
        NetSpec {
            cell: CellKind::Lstm,
            layers: 3,
            hidden: 50,
            design: Design::Pc,
            lr: 1e-3,
            l2: 1e-3,
            max_epochs: 100,
            patience: 5,
            class_weighted: false,
            seed: 0,
        }
    }
}

impl NetSpec {
    /// The network's name in reports and file names: `cell-layers-design`,
    /// e.g. `gru-2-pc`.
    pub fn name(&self) -> String {
        format!("{}-{}-{}", self.cell.name(), self.layers, self.design.name())
    }

    /// The settings as the weights file's `cinet.train` metadata records
    /// them: a JSON object, `{"cell": "gru", "layers": 1, "hidden": 50,
    /// "input": "pc", "lr": 0.001, "l2": 0.001, "max_epochs": 100,
    /// "patience": 5, "class_weighted": false, "seed": 0}`. Files written
    /// before this (the default network among them) hold the Rust debug text
    /// `NetArgs { cell: "gru", ... }` there; nothing reads it back.
    pub fn provenance(&self) -> String {
        // The f32 rates as their shortest decimals (0.001, not 0.0010000000474974513).
        let decimal = |x: f32| x.to_string().parse::<f64>().unwrap_or(f64::from(x));
        serde_json::json!({
            "cell": self.cell.name(),
            "layers": self.layers,
            "hidden": self.hidden,
            "input": self.design.name(),
            "lr": decimal(self.lr),
            "l2": decimal(self.l2),
            "max_epochs": self.max_epochs,
            "patience": self.patience,
            "class_weighted": self.class_weighted,
            "seed": self.seed,
        })
        .to_string()
    }
}

/// Trains the network `n` describes on `d`'s training worlds, stopping early
/// on its validation worlds; `on_epoch` sees each epoch's figures as it ends.
pub fn train_net(
    d: &Dataset,
    n: &NetSpec,
    threads: usize,
    on_epoch: &mut dyn FnMut(&cinet_nn::EpochStats),
) -> Result<(IncrementNet, TrainReport)> {
    let tr = training::pairs_of(&d.pairs, Split::Train);
    let va = training::pairs_of(&d.pairs, Split::Validation);
    if tr.is_empty() {
        return Err(Error::Msg("the dataset has no training worlds".into()));
    }
    let weights = n.class_weighted.then(|| training::balanced_class_weights(&tr));
    let tc = TrainConfig {
        lr: n.lr,
        l2: n.l2,
        max_epochs: n.max_epochs,
        patience: n.patience,
        seed: n.seed,
        class_weights: weights,
        threads,
        ..TrainConfig::default()
    };
    let config = NetworkConfig { cell: n.cell, layers: n.layers, hidden: n.hidden, input: 0 };
    let (network, report) = training::train(config, &tc, n.design, &tr, &va, on_epoch)?;
    let mut metadata = BTreeMap::new();
    let params = serde_json::to_string(&d.params).map_err(|e| Error::Msg(e.to_string()))?;
    metadata.insert("cinet.dataset_params".into(), params);
    metadata.insert("cinet.train".into(), n.provenance());
    let slots = d.params.objects;
    Ok((IncrementNet::new(network, n.design, slots, metadata)?, report))
}

/// Scores `net` on `split` of `d`, deciding "add" when p exceeds `threshold`.
pub fn score(
    net: &IncrementNet,
    d: &Dataset,
    split: Split,
    threshold: f32,
    threads: usize,
) -> Scores {
    let pairs = training::pairs_of(&d.pairs, split);
    let p = training::predict(net.network(), &pairs, net.design(), threads);
    training::score(&pairs, &p, threshold)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn provenance_is_json() {
        let n = NetSpec {
            cell: CellKind::Gru,
            layers: 1,
            max_epochs: 12,
            patience: 3,
            seed: 2,
            ..NetSpec::default()
        };
        let v: serde_json::Value = serde_json::from_str(&n.provenance()).unwrap();
        assert_eq!(
            v,
            serde_json::json!({"cell": "gru", "layers": 1, "hidden": 50, "input": "pc",
                "lr": 0.001, "l2": 0.001, "max_epochs": 12, "patience": 3,
                "class_weighted": false, "seed": 2})
        );
        assert_eq!(n.name(), "gru-1-pc");
    }
}
