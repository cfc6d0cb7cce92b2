//! `reproduce table1`: the paper's Table I (cells x depths x input designs)
//! on held-out worlds, with balanced and stop-cell accuracy and k estimation
//! beside plain accuracy, plus the logistic regression on (k0, objects seen)
//! that shows what the objects-seen count alone is worth.
//!
//! For: training and scoring every network of the grid and the table's JSON
//! and Markdown. Not for: building or loading the dataset, or saving the
//! networks (the CLI does both; [`run`] returns the networks).

use std::fmt::Write as _;
use std::time::Instant;

use cinet::dataset::{Dataset, Split};
use cinet::features::Design;
use cinet::net::IncrementNet;
use cinet::policy::SplitRule;
use cinet::training::{self, SeenCountBaseline};
use cinet_nn::CellKind;
use rayon::prelude::*;
use serde_json::{json, Value};

use crate::table::Table;
use crate::train::{score, train_net, NetSpec};
use crate::{Progress, Result};

/// The grid of networks and how each is trained (50 hidden units, Adam at
/// 0.001, L2 0.001, no class weights).
#[derive(Debug, Clone, PartialEq)]
pub struct Table1Params {
    /// Input designs (default: all five, `pc` first).
    pub inputs: Vec<Design>,
    /// Cells (default rnn, gru, lstm).
    pub cells: Vec<CellKind>,
    /// Depths (default 1, 2, 3).
    pub layers: Vec<usize>,
    /// Most epochs of each training (default 100).
    pub max_epochs: usize,
    /// Early-stopping patience (default 5).
    pub patience: usize,
    /// Seed of every network (default 0).
    pub seed: u64,
}

impl Default for Table1Params {
    fn default() -> Self {
        Table1Params {
            inputs: Design::ALL.to_vec(),
            cells: CellKind::ALL.to_vec(),
            layers: vec![1, 2, 3],
            max_epochs: 100,
            patience: 5,
            seed: 0,
        }
    }
}

/// What the experiment found, and the networks it trained.
#[derive(Debug, Clone)]
pub struct Table1 {
    /// One JSON object per network, in grid order, then the logistic baseline.
    rows: Vec<Value>,
    /// The trained networks with their names ([`NetSpec::name`]), in grid order.
    pub nets: Vec<(String, IncrementNet)>,
    /// Pairs of the train, validation and test splits.
    pairs: [usize; 3],
    /// The dataset's parameters as JSON.
    dataset_params: String,
}

/// Trains and scores every network of the grid (inputs, then cells, then
/// depths), two at a time on one thread each, and the logistic baseline;
/// `progress` hears of each network trained.
pub fn run(d: &Dataset, p: &Table1Params, progress: Progress) -> Result<Table1> {
    let mut jobs = vec![];
    for &design in &p.inputs {
        for &cell in &p.cells {
            for &layers in &p.layers {
                jobs.push(NetSpec {
                    cell,
                    layers,
                    design,
                    max_epochs: p.max_epochs,
                    patience: p.patience,
                    seed: p.seed,
                    ..NetSpec::default()
                });
            }
        }
    }
    // Two networks at a time, one thread each: the cores are better used by
    // independent trainings than by splitting small products.
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let done: Vec<Result<(Value, IncrementNet)>> =
        pool.install(|| jobs.par_iter().map(|n| row(d, n, progress)).collect());
    let mut rows = vec![];
    let mut nets = vec![];
    for (n, r) in jobs.iter().zip(done) {
        let (row, net) = r?;
        rows.push(row);
        nets.push((n.name(), net));
    }
    rows.push(baseline_row(d));
    rows.extend(split_row(d));
    let count = |s| d.pairs.iter().filter(|p| p.split == s).count();
    Ok(Table1 {
        rows,
        nets,
        pairs: [count(Split::Train), count(Split::Validation), count(Split::Test)],
        dataset_params: serde_json::to_string(&d.params).unwrap_or_default(),
    })
}

/// Trains network `n` and scores it on every split.
fn row(d: &Dataset, n: &NetSpec, progress: Progress) -> Result<(Value, IncrementNet)> {
    let t = Instant::now();
    let (net, report) = train_net(d, n, 1, &mut |_| {})?;
    let seconds = t.elapsed().as_secs_f64();
    let tr = score(&net, d, Split::Train, 0.5, 1);
    let va = score(&net, d, Split::Validation, 0.5, 1);
    let te = score(&net, d, Split::Test, 0.5, 1);
    progress(&format!(
        "{}: test accuracy {:.3}, balanced {:.3} ({seconds:.0} s)",
        n.name(),
        te.accuracy,
        te.balanced_accuracy
    ));
    let row = json!({
        "cell": n.cell.name(), "layers": n.layers, "input": n.design.name(),
        "train_accuracy": tr.accuracy, "test_accuracy": te.accuracy,
        "test_balanced_accuracy": te.balanced_accuracy, "test_stop_accuracy": te.stop_accuracy,
        "validation_k_exact": va.estimate.exact, "test_k_exact": te.estimate.exact,
        "test_k_mae": te.estimate.mean_abs_error, "test_per_cell": te.per_cell,
        "epochs": report.epochs.len(), "best_epoch": report.best_epoch, "train_seconds": seconds,
    });
    Ok((row, net))
}

/// The logistic regression on (k0, objects seen), fitted on the training pairs.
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

/// `rule-split`: a threshold on the largest split gain, fitted on the
/// training pairs (`SplitRule::fit`); `None` without both labels there.
fn split_row(d: &Dataset) -> Option<Value> {
    let tr = training::pairs_of(&d.pairs, Split::Train);
    let te = training::pairs_of(&d.pairs, Split::Test);
    let examples: Vec<(f64, bool)> = tr.iter().map(|p| (p.max_split_gain(), p.label())).collect();
    let rule = SplitRule { tau: SplitRule::fit(&examples)? };
    let p = |pairs: &[&cinet::dataset::Pair]| -> Vec<f32> {
        pairs.iter().map(|x| rule.adds([x.max_split_gain()]) as u8 as f32).collect()
    };
    let (s_tr, s) = (training::score(&tr, &p(&tr), 0.5), training::score(&te, &p(&te), 0.5));
    Some(json!({
        "cell": "rule-split", "layers": 0, "input": format!("max split gain > {:.4}", rule.tau),
        "train_accuracy": s_tr.accuracy, "test_accuracy": s.accuracy,
        "test_balanced_accuracy": s.balanced_accuracy, "test_stop_accuracy": s.stop_accuracy,
        "test_k_exact": s.estimate.exact, "test_k_mae": s.estimate.mean_abs_error, "test_per_cell": s.per_cell,
    }))
}

impl Table1 {
    /// Every row as pretty-printed JSON (an array of objects).
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(&self.rows).expect("JSON values serialise")
    }

    /// The table in Markdown, with the dataset's size and parameters;
    /// `build_seconds` (getting the dataset) and `seconds` (the whole run)
    /// are the caller's timings.
    pub fn markdown(&self, build_seconds: f64, seconds: f64) -> String {
        let mut m = String::new();
        let _ = writeln!(m, "# Table I, reproduced\n");
        let _ = writeln!(
            m,
            "Pairs: {} train, {} validation (early stopping), {} test, the test worlds disjoint from the training worlds. \
             Dataset parameters: `{}`. Dataset {:.0} s, whole run {:.0} s.\n",
            self.pairs[0], self.pairs[1], self.pairs[2], self.dataset_params, build_seconds, seconds
        );
        let _ = writeln!(m, "Accuracies in %. *stop* is accuracy on the k0 = k pairs; *k exact* walks k0 = 1, 2, ... on each test world and stops at the first p <= 0.5.\n");
        let mut t = Table::new([
            "cell",
            "layers",
            "input",
            "train acc",
            "test acc",
            "test balanced",
            "test stop",
            "k exact (test)",
            "k MAE",
            "epochs",
        ]);
        let pct = |v: &Value| v.as_f64().map_or("-".into(), |x| format!("{:.1}", 100.0 * x));
        for r in &self.rows {
            t.push([
                r["cell"].as_str().unwrap_or("").to_string(),
                r["layers"].to_string(),
                r["input"].as_str().unwrap_or("").to_string(),
                pct(&r["train_accuracy"]),
                pct(&r["test_accuracy"]),
                pct(&r["test_balanced_accuracy"]),
                pct(&r["test_stop_accuracy"]),
                pct(&r["test_k_exact"]),
                r["test_k_mae"].as_f64().map_or("-".into(), |x| format!("{x:.2}")),
                r.get("epochs").map_or("-".into(), |e| e.to_string()),
            ]);
        }
        m.push_str(&t.markdown());
        m
    }
}
