//! `cinet train` and `cinet evaluate`: flags to a `NetSpec`, the dataset and
//! weights files read and written, scores printed; the training is
//! `cinet_experiments::train`'s.

use std::time::Instant;

use anyhow::{anyhow, Result};
use cinet::dataset::{store, Split};
use cinet::features::Design;
use cinet::net::IncrementNet;
use cinet::training::Scores;
use cinet_experiments::train::{score, train_net, NetSpec};
use cinet_nn::CellKind;
use serde_json::json;

use crate::args::{EvaluateArgs, NetArgs, TrainArgs};

pub fn run(a: TrainArgs) -> Result<()> {
    let d = store::load(&a.dataset)?;
    let start = Instant::now();
    let (net, report) = train_net(&d, &spec(&a.net)?, 0)?;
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

/// The network and training settings of `n`, its names parsed.
fn spec(n: &NetArgs) -> Result<NetSpec> {
    let cell: CellKind =
        n.cell.parse().map_err(|_| anyhow!("--cell {:?}: want rnn, gru or lstm", n.cell))?;
    let design = Design::from_name(&n.input)
        .ok_or_else(|| anyhow!("--input {:?}: want {}", n.input, crate::reproduce::DESIGNS))?;
    Ok(NetSpec {
        cell,
        layers: n.layers,
        hidden: n.hidden,
        design,
        lr: n.lr,
        l2: n.l2,
        max_epochs: n.max_epochs,
        patience: n.patience,
        class_weighted: n.class_weighted,
        seed: n.seed,
    })
}

fn print_scores(name: &str, s: &Scores) {
    println!(
        "{name}: {} pairs, accuracy {:.3}, balanced {:.3}, stop cells {:.3}; k estimated exactly on {:.3} of {} worlds (MAE {:.2})",
        s.pairs, s.accuracy, s.balanced_accuracy, s.stop_accuracy, s.estimate.exact, s.estimate.worlds, s.estimate.mean_abs_error
    );
}
