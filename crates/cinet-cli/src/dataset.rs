//! `cinet dataset`: build (a shard of) a training set, or merge shards.

use std::time::Instant;

use anyhow::{Context, Result};
use cinet::dataset::{self, store, DatasetParams};
use serde_json::json;

use crate::args::values::Shard;
use crate::resolve::{Dataset, DatasetJob};

pub fn run(a: Dataset) -> Result<()> {
    let start = Instant::now();
    let d = match a.job {
        DatasetJob::Build { params, shard, threads, real } => {
            build(&params, shard, threads, real.as_deref())?
        }
        DatasetJob::Merge(paths) => {
            let shards = paths.iter().map(|p| store::load(p)).collect::<cinet::Result<Vec<_>>>()?;
            dataset::merge(shards)?
        }
    };
    store::save(&d, &a.out)?;
    let seconds = start.elapsed().as_secs_f64();
    let count = |s| d.pairs.iter().filter(|p| p.split == s).count();
    let (tr, va, te) = (
        count(dataset::Split::Train),
        count(dataset::Split::Validation),
        count(dataset::Split::Test),
    );
    if a.json {
        crate::print_json(&json!({
            "pairs": d.pairs.len(), "train": tr, "validation": va, "test": te,
            "shard": format!("{}/{}", d.shard.0, d.shard.1), "seconds": seconds,
        }));
    } else {
        crate::outln!(
            "wrote {} pairs ({tr} train, {va} validation, {te} test) to {} in {seconds:.1} s",
            d.pairs.len(),
            a.out.display()
        );
    }
    Ok(())
}

/// Builds shard `shard` of the dataset `params` describes (checked), with a
/// progress bar on standard error.
pub fn build(
    params: &DatasetParams,
    shard: Shard,
    threads: Option<usize>,
    real: Option<&cinet_lda::Corpus>,
) -> Result<dataset::Dataset> {
    let total = (shard.index..params.worlds()).step_by(shard.count).count();
    let bar = crate::progress::Progress::new("dataset", total as u64, "worlds");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("thread pool")?;
    let bounds = (shard.index, shard.count);
    // The calibrations first (one fit per k), then the worlds.
    let calibrations = match real {
        Some(r) => Some(pool.install(|| dataset::Calibrations::fit(params, r))?),
        None => None,
    };
    let d = pool.install(|| {
        dataset::build_with(params, bounds, calibrations.as_ref(), &|done, _| bar.set(done as u64))
    });
    bar.finish();
    Ok(d?)
}
