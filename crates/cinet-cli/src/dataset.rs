//! `cinet dataset`: build (a shard of) a training set, or merge shards.

use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use cinet::dataset::{self, store, DatasetParams};
use serde_json::json;

use crate::args::{BuildArgs, DatasetArgs};

pub fn run(a: DatasetArgs) -> Result<()> {
    let start = Instant::now();
    let d = if a.merge.is_empty() {
        let params = params(&a.build);
        let shard = a.shard.as_deref().map(parse_shard).transpose()?.unwrap_or((0, 1));
        build(&params, shard, a.threads)?
    } else {
        let shards = a.merge.iter().map(|p| store::load(p)).collect::<cinet::Result<Vec<_>>>()?;
        dataset::merge(shards)?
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
        println!(
            "wrote {} pairs ({tr} train, {va} validation, {te} test) to {} in {seconds:.1} s",
            d.pairs.len(),
            a.out.display()
        );
    }
    Ok(())
}

/// Resolves the build flags, applying `--paper`.
pub fn params(b: &BuildArgs) -> DatasetParams {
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
        varied: b.varied,
        seed: b.seed,
        ..base
    }
}

/// Builds with a progress bar on standard error.
pub fn build(
    params: &DatasetParams,
    shard: (usize, usize),
    threads: Option<usize>,
) -> Result<dataset::Dataset> {
    params.check()?;
    let total = (shard.0..params.worlds()).step_by(shard.1.max(1)).count();
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} worlds, eta {eta}",
        )
        .expect("a valid template"),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("thread pool")?;
    let d =
        pool.install(|| dataset::build(params, shard, &|done, _| bar.set_position(done as u64)));
    bar.finish_and_clear();
    Ok(d?)
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (i, n) = s.split_once('/').ok_or_else(|| anyhow!("--shard {s:?}: want I/N, e.g. 0/4"))?;
    let (i, n): (usize, usize) = (i.trim().parse()?, n.trim().parse()?);
    if n == 0 || i >= n {
        bail!("--shard {s}: want 0 <= I < N");
    }
    Ok((i, n))
}
