//! `cinet train` and `cinet evaluate`: the dataset and network files read
//! and written, scores printed; the training is
//! `cinet_experiments::train`'s.

use std::time::Instant;

use anyhow::Result;
use cinet::dataset::{store, Split};
use cinet::training::Scores;
use cinet_experiments::train::{score, train_net};
use serde_json::json;

use crate::resolve::{Evaluate, Train};

pub fn run(a: Train) -> Result<()> {
    let d = store::load(&a.dataset)?;
    let start = Instant::now();
    let (net, report) = train_net(&d, &a.spec, 0)?;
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
        crate::outln!(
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

pub fn evaluate(a: Evaluate) -> Result<()> {
    let d = store::load(&a.dataset)?;
    let s = score(&a.net, &d, a.split, a.threshold, 0);
    if a.json {
        crate::print_json(&serde_json::to_value(&s)?);
    } else {
        print_scores(crate::args::values::split_name(a.split), &s);
    }
    Ok(())
}

fn print_scores(name: &str, s: &Scores) {
    crate::outln!(
        "{name}: {} pairs, accuracy {:.3}, balanced {:.3}, stop cells {:.3}; k estimated exactly on {:.3} of {} worlds (MAE {:.2})",
        s.pairs, s.accuracy, s.balanced_accuracy, s.stop_accuracy, s.estimate.exact, s.estimate.worlds, s.estimate.mean_abs_error
    );
}
