//! `cinet reproduce table1`: the paper's Table I (3 cells x 3 depths x 3
//! inputs) on held-out worlds, with balanced and stop-cell accuracy and k
//! estimation beside plain accuracy, plus the inputs that hide the
//! objects-seen count and the logistic regression on (k0, objects seen).

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::{anyhow, Result};
use cinet::dataset::{store, Dataset, DatasetParams, Split};
use cinet::training::{self, SeenCountBaseline};
use rayon::prelude::*;
use serde_json::{json, Value};

use crate::args::{NetArgs, Table1Args};

pub fn run(a: Table1Args) -> Result<()> {
    std::fs::create_dir_all(a.out.join("nets")).map_err(|e| anyhow!("{}: {e}", a.out.display()))?;
    let start = Instant::now();
    let d = match &a.dataset {
        Some(p) => store::load(p).map_err(|e| anyhow!(e))?,
        None => {
            eprintln!("cinet: building the paper-scale dataset (use --dataset to reuse one)");
            let d = crate::dataset::build(&DatasetParams::paper(), (0, 1), None)?;
            store::save(&d, &a.out.join("dataset.bin")).map_err(|e| anyhow!(e))?;
            d
        }
    };
    let build_seconds = start.elapsed().as_secs_f64();
    let mut jobs = vec![];
    for input in a.inputs.split(',') {
        for cell in a.cells.split(',') {
            for layers in a.layers.split(',') {
                jobs.push((
                    input.trim().to_string(),
                    cell.trim().to_string(),
                    layers.trim().parse::<usize>()?,
                ));
            }
        }
    }
    // Two networks at a time, one thread each: the cores are better used by
    // independent trainings than by splitting small products.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let rows: Vec<Result<Value>> = pool.install(|| {
        jobs.par_iter()
            .map(|(input, cell, layers)| {
                let n = NetArgs {
                    cell: cell.clone(),
                    layers: *layers,
                    hidden: 50,
                    input: input.clone(),
                    lr: 1e-3,
                    l2: 1e-3,
                    max_epochs: a.max_epochs,
                    patience: a.patience,
                    class_weighted: false,
                    seed: a.seed,
                };
                row(&d, &n, &a.out)
            })
            .collect()
    });
    let mut rows = rows.into_iter().collect::<Result<Vec<_>>>()?;
    rows.push(baseline_row(&d));
    let seconds = start.elapsed().as_secs_f64();
    std::fs::write(a.out.join("table1.json"), serde_json::to_string_pretty(&rows)?)?;
    std::fs::write(a.out.join("table1.md"), markdown(&rows, &d, build_seconds, seconds))?;
    eprintln!(
        "cinet: wrote {} and table1.json in {seconds:.0} s",
        a.out.join("table1.md").display()
    );
    Ok(())
}

fn row(d: &Dataset, n: &NetArgs, out: &Path) -> Result<Value> {
    let t = Instant::now();
    let (net, report) = crate::train::train_net(d, n, 1)?;
    let seconds = t.elapsed().as_secs_f64();
    let name = format!("{}-{}-{}", n.cell, n.layers, n.input);
    net.save(&out.join("nets").join(format!("{name}.safetensors"))).map_err(|e| anyhow!(e))?;
    let tr = crate::train::score(&net, d, Split::Train, 0.5, 1);
    let va = crate::train::score(&net, d, Split::Validation, 0.5, 1);
    let te = crate::train::score(&net, d, Split::Test, 0.5, 1);
    eprintln!(
        "cinet: {name}: test accuracy {:.3}, balanced {:.3} ({seconds:.0} s)",
        te.accuracy, te.balanced_accuracy
    );
    Ok(json!({
        "cell": n.cell, "layers": n.layers, "input": n.input,
        "train_accuracy": tr.accuracy, "test_accuracy": te.accuracy,
        "test_balanced_accuracy": te.balanced_accuracy, "test_stop_accuracy": te.stop_accuracy,
        "validation_k_exact": va.estimate.exact, "test_k_exact": te.estimate.exact,
        "test_k_mae": te.estimate.mean_abs_error, "test_per_cell": te.per_cell,
        "epochs": report.epochs.len(), "best_epoch": report.best_epoch, "train_seconds": seconds,
    }))
}

fn baseline_row(d: &Dataset) -> Value {
    let tr = training::pairs_of(&d.pairs, Split::Train);
    let te = training::pairs_of(&d.pairs, Split::Test);
    let b = SeenCountBaseline::fit(&tr);
    let s_tr = training::score(&tr, &b.predict(&tr), 0.5);
    let s = training::score(&te, &b.predict(&te), 0.5);
    json!({
        "cell": "logistic", "layers": 0, "input": "k0+objects-seen",
        "train_accuracy": s_tr.accuracy, "test_accuracy": s.accuracy,
        "test_balanced_accuracy": s.balanced_accuracy, "test_stop_accuracy": s.stop_accuracy,
        "test_k_exact": s.estimate.exact, "test_k_mae": s.estimate.mean_abs_error, "test_per_cell": s.per_cell,
    })
}

fn markdown(rows: &[Value], d: &Dataset, build_seconds: f64, seconds: f64) -> String {
    let count = |s| d.pairs.iter().filter(|p| p.split == s).count();
    let mut m = String::new();
    let _ = writeln!(m, "# Table I, reproduced\n");
    let _ = writeln!(
        m,
        "Pairs: {} train, {} validation (early stopping), {} test, the test worlds disjoint from the training worlds. \
         Dataset parameters: `{}`. Dataset {:.0} s, whole run {:.0} s.\n",
        count(Split::Train),
        count(Split::Validation),
        count(Split::Test),
        serde_json::to_string(&d.params).unwrap_or_default(),
        build_seconds,
        seconds
    );
    let _ = writeln!(m, "Accuracies in %. *stop* is accuracy on the k0 = k pairs; *k exact* walks k0 = 1, 2, ... on each test world and stops at the first p <= 0.5.\n");
    let _ = writeln!(m, "| cell | layers | input | train acc | test acc | test balanced | test stop | k exact (test) | k MAE | epochs |");
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|---|---|");
    let pct = |v: &Value| v.as_f64().map_or("-".into(), |x| format!("{:.1}", 100.0 * x));
    for r in rows {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r["cell"].as_str().unwrap_or(""),
            r["layers"],
            r["input"].as_str().unwrap_or(""),
            pct(&r["train_accuracy"]),
            pct(&r["test_accuracy"]),
            pct(&r["test_balanced_accuracy"]),
            pct(&r["test_stop_accuracy"]),
            pct(&r["test_k_exact"]),
            r["test_k_mae"].as_f64().map_or("-".into(), |x| format!("{x:.2}")),
            r.get("epochs").map_or("-".into(), |e| e.to_string()),
        );
    }
    m
}
