//! Resolving the network commands: `dataset`, `train`, `evaluate`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use cinet::dataset::{DatasetParams, Like, Split};
use cinet::IncrementNet;
use cinet_experiments::train::NetSpec;

use crate::args::values::Shard;
use crate::args::{BuildArgs, DatasetArgs, EvaluateArgs, NetSpecArgs, TrainArgs};

/// What `cinet dataset` does.
pub enum DatasetJob {
    /// Builds one shard of the dataset these parameters describe.
    Build {
        /// The dataset (checked).
        params: Box<DatasetParams>,
        /// Which worlds.
        shard: Shard,
        /// Worker threads; `None` for all cores.
        threads: Option<usize>,
        /// The real scenes of `--like`, read.
        real: Option<Box<cinet_lda::Corpus>>,
    },
    /// Joins these shard files.
    Merge(Vec<PathBuf>),
}

/// `cinet dataset`, resolved.
pub struct Dataset {
    /// Build or merge.
    pub job: DatasetJob,
    /// The dataset file to write.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

/// The most worker threads `--threads` takes: more than any machine here
/// has cores, fewer than would exhaust the process's thread limit.
pub const MAX_THREADS: usize = 1024;
/// The most hidden units per layer `train --hidden` takes (the paper's
/// networks have 50; 4,096 at 3 layers is already about 400 MB of weights and moments).
pub const MAX_HIDDEN: usize = 4096;
/// The most stacked layers `train --layers` takes.
pub const MAX_LAYERS: usize = 16;

/// Resolves `cinet dataset`.
pub fn dataset(a: DatasetArgs) -> Result<Dataset> {
    if let Some(t) = a.threads.filter(|&t| t > MAX_THREADS) {
        let reason = format!("at most {MAX_THREADS} (0 or none: all cores)");
        return Err(cinet::Error::param("threads", t, reason).into());
    }
    super::check_out(&a.out)?;
    let job = if a.merge.is_empty() {
        let mut params = build(&a.build);
        let real = match &a.build.like {
            None => None,
            Some(path) => {
                let bytes =
                    std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
                params.like = Some(Like {
                    file: path.display().to_string(),
                    digest: Like::digest_of(&bytes),
                    share: a.build.like_share,
                    sweeps: a.build.like_sweeps,
                });
                let scenes = super::Scenes {
                    path: path.clone(),
                    options: cinet_lda::ReadOptions::new("objects"),
                    cleanup: Default::default(),
                };
                let (report, _) = crate::input::read(&scenes)?;
                crate::input::require_objects(&scenes, &report)?;
                Some(Box::new(report.corpus))
            }
        };
        params.check()?;
        let shard = a.shard.unwrap_or(Shard::WHOLE);
        DatasetJob::Build { params: Box::new(params), shard, threads: a.threads, real }
    } else {
        DatasetJob::Merge(a.merge)
    };
    Ok(Dataset { job, out: a.out, json: a.json })
}

/// The build flags as dataset parameters, `--paper` applied.
fn build(b: &BuildArgs) -> DatasetParams {
    let base = if b.paper { DatasetParams::paper() } else { DatasetParams::default() };
    DatasetParams {
        k_min: b.k_min,
        k_max: b.k_max,
        train_worlds: b.train_worlds.unwrap_or(base.train_worlds),
        test_worlds: b.test_worlds.unwrap_or(base.test_worlds),
        scenes: b.scenes,
        scene_size: b.scene_size,
        sweeps: b.sweeps,
        grow_sweeps: b.grow_sweeps,
        budget: b.budget,
        varied: b.varied,
        seed: b.seed,
        ..base
    }
}

/// `cinet train`, resolved.
pub struct Train {
    /// The dataset file.
    pub dataset: PathBuf,
    /// The network and its training.
    pub spec: NetSpec,
    /// The network file to write.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet train`.
pub fn train(a: TrainArgs) -> Result<Train> {
    super::check_out(&a.out)?;
    Ok(Train { dataset: a.dataset, spec: spec(a.net)?, out: a.out, json: a.json })
}

/// The network and its training. `NetSpec` has no `check()`: the step
/// sizes are checked here with cinet-nn's ranges, so that a bad one is
/// refused (exit 2) before the dataset is read.
fn spec(n: NetSpecArgs) -> Result<NetSpec> {
    if !(n.lr > 0.0 && n.lr.is_finite()) {
        return Err(cinet::Error::param("lr", n.lr, "must be positive and finite").into());
    }
    if !(n.l2 >= 0.0 && n.l2.is_finite()) {
        return Err(cinet::Error::param("l2", n.l2, "must be non-negative and finite").into());
    }
    if !(1..=MAX_HIDDEN).contains(&n.hidden) {
        let reason = format!("must be 1 to {MAX_HIDDEN}");
        return Err(cinet::Error::param("hidden", n.hidden, reason).into());
    }
    if !(1..=MAX_LAYERS).contains(&n.layers) {
        let reason = format!("must be 1 to {MAX_LAYERS}");
        return Err(cinet::Error::param("layers", n.layers, reason).into());
    }
    Ok(NetSpec {
        cell: n.cell,
        layers: n.layers,
        hidden: n.hidden,
        design: n.input,
        lr: n.lr,
        l2: n.l2,
        max_epochs: n.max_epochs,
        patience: n.patience,
        class_weighted: n.class_weighted,
        seed: n.seed,
    })
}

/// `cinet evaluate`, resolved.
pub struct Evaluate {
    /// The dataset file.
    pub dataset: PathBuf,
    /// The network scored.
    pub net: IncrementNet,
    /// Which worlds.
    pub split: Split,
    /// "add" when p exceeds this (in [0, 1]).
    pub threshold: f32,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet evaluate`.
pub fn evaluate(a: EvaluateArgs) -> Result<Evaluate> {
    if let Some(never) = a.model {
        match never {}
    }
    if !(0.0..=1.0).contains(&a.threshold) {
        return Err(cinet::Error::param("threshold", a.threshold, "must be in [0, 1]").into());
    }
    let net = super::load_net(&a.net)?;
    Ok(Evaluate { dataset: a.dataset, net, split: a.split, threshold: a.threshold, json: a.json })
}
