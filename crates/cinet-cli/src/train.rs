//! `cinet train` and `cinet evaluate`.

use std::collections::BTreeMap;
use std::time::Instant;

use anyhow::{anyhow, Result};
use cinet::dataset::{store, Dataset, Split};
use cinet::features::Design;
use cinet::net::IncrementNet;
use cinet::training::{self, Scores};
use cinet_nn::{CellKind, NetworkConfig, TrainConfig};
use serde_json::json;

use crate::args::{EvaluateArgs, NetArgs, TrainArgs};

pub fn run(a: TrainArgs) -> Result<()> {
    let d = store::load(&a.dataset)?;
    let start = Instant::now();
    let (net, report) = train_net(&d, &a.net, 0)?;
    let seconds = start.elapsed().as_secs_f64();
    net.save(&a.out)?;
    let val = score(&net, &d, Split::Validation, 0.5, 0);
    let test = score(&net, &d, Split::Test, 0.5, 0);
    if a.json {
        crate::print_json(&json!({
            "epochs": report.epochs.len(), "best_epoch": report.best_epoch, "seconds": seconds,
            "validation": val, "test": test,
        }));
    } else {
        println!(
            "trained {} epochs (best {}) in {seconds:.1} s; wrote {}",
            report.epochs.len(),
            report.best_epoch,
            a.out.display()
        );
        print_scores("validation", &val);
        print_scores("test", &test);
    }
    Ok(())
}

pub fn evaluate(a: EvaluateArgs) -> Result<()> {
    let d = store::load(&a.dataset)?;
    let net = IncrementNet::load(&a.model)?;
    let split = match a.split.as_str() {
        "train" => Split::Train,
        "validation" => Split::Validation,
        "test" => Split::Test,
        s => return Err(anyhow!("--split {s:?}: want train, validation or test")),
    };
    let s = score(&net, &d, split, a.threshold, 0);
    if a.json {
        crate::print_json(&serde_json::to_value(&s)?);
    } else {
        print_scores(&a.split, &s);
    }
    Ok(())
}

/// Trains the network `n` describes on `d`'s training worlds.
pub fn train_net(
    d: &Dataset,
    n: &NetArgs,
    threads: usize,
) -> Result<(IncrementNet, cinet_nn::TrainReport)> {
    let cell: CellKind =
        n.cell.parse().map_err(|_| anyhow!("--cell {:?}: want rnn, gru or lstm", n.cell))?;
    let design = Design::from_name(&n.input)
        .ok_or_else(|| anyhow!("--input {:?}: want pc, po, both, pc-masked or stats", n.input))?;
    let tr = training::pairs_of(&d.pairs, Split::Train);
    let va = training::pairs_of(&d.pairs, Split::Validation);
    anyhow::ensure!(!tr.is_empty(), "the dataset has no training worlds");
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
    let config = NetworkConfig { cell, layers: n.layers, hidden: n.hidden, input: 0 };
    let (network, report) = training::train(config, &tc, design, &tr, &va)?;
    let mut metadata = BTreeMap::new();
    metadata.insert("cinet.dataset_params".into(), serde_json::to_string(&d.params)?);
    metadata.insert("cinet.train".into(), format!("{n:?}"));
    let slots = d.params.objects;
    Ok((IncrementNet { network, design, slots, metadata }, report))
}

/// Scores `net` on `split` of `d`.
pub fn score(
    net: &IncrementNet,
    d: &Dataset,
    split: Split,
    threshold: f32,
    threads: usize,
) -> Scores {
    let pairs = training::pairs_of(&d.pairs, split);
    let p = training::predict(&net.network, &pairs, net.design, threads);
    training::score(&pairs, &p, threshold)
}

fn print_scores(name: &str, s: &Scores) {
    println!(
        "{name}: {} pairs, accuracy {:.3}, balanced {:.3}, stop cells {:.3}; k estimated exactly on {:.3} of {} worlds (MAE {:.2})",
        s.pairs, s.accuracy, s.balanced_accuracy, s.stop_accuracy, s.estimate.exact, s.estimate.worlds, s.estimate.mean_abs_error
    );
}
