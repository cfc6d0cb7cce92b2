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
    let progress = crate::progress::Progress::new("train", a.spec.max_epochs as u64, "epochs");
    let (net, report) = train_net(&d, &a.spec, 0, &mut |e| progress.set(e.epoch as u64))?;
    progress.finish();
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
    use crate::num;
    crate::outln!(
        "{name}: {} pairs, accuracy {}, balanced {}, stop cells {}; k exact on {}% of {} worlds (MAE {})",
        s.pairs,
        num(s.accuracy, 3),
        num(s.balanced_accuracy, 3),
        num(s.stop_accuracy, 3),
        num(100.0 * s.estimate.exact, 1),
        s.estimate.worlds,
        num(s.estimate.mean_abs_error, 2)
    );
}
