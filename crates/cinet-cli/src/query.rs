//! What `missing` and `outlier` share: loading the model, reading scenes raw
//! (labels the model never saw kept, so they can be reported), and the
//! per-scene output loop.

use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};

use anyhow::{Context, Result};
use cinet::reasoning::{FoldInMethod, Reasoner};
use cinet_lda::scenes::{ReadOptions, SceneReader};
use cinet_lda::Error;

use crate::args::QueryArgs;

/// The reasoner that `a` asks for. `--model` takes an LDA model file
/// (`cinet fit --out`) or a context model file (`cinet estimate --out`,
/// `cinet run --out`), whose LDA state is used.
pub fn reasoner(a: &QueryArgs) -> Result<Reasoner> {
    let model = cinet::context_model::load_lda(&a.model)?;
    let method = match a.fold_in.as_str() {
        "gibbs" => FoldInMethod::Gibbs,
        _ => FoldInMethod::FixedPoint,
    };
    Ok(Reasoner::new(&model, method))
}

/// Calls `answer(i, labels)` for each scene of `a`'s input in order (i
/// 0-based over the scenes read), printing each returned line on standard
/// output as it comes; skipped lines are listed on standard error.
pub fn each_scene(
    a: &QueryArgs,
    mut answer: impl FnMut(usize, usize, &[String]) -> String,
) -> Result<()> {
    let input = &a.input;
    let opts =
        ReadOptions { skip_bad: input.skip_bad, ..ReadOptions::new(input.objects_field.clone()) };
    let reader: Box<dyn BufRead> = if input.scenes.as_os_str() == "-" {
        Box::new(io::stdin().lock())
    } else {
        let f = File::open(&input.scenes).map_err(|e| Error::io(&input.scenes, e))?;
        Box::new(BufReader::with_capacity(1 << 16, f))
    };
    let name = input.scenes.display().to_string();
    let mut scenes = SceneReader::new(reader, &name, &opts);
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let mut i = 0;
    for item in scenes.by_ref() {
        let raw = match item {
            Ok(raw) => raw,
            Err(Error::BadScene { .. }) if input.skip_bad => continue,
            Err(e) => return Err(e.into()),
        };
        writeln!(out, "{}", answer(i, raw.line, &raw.labels)).context("writing standard output")?;
        i += 1;
    }
    out.flush().context("writing standard output")?;
    if !scenes.skipped().is_empty() {
        eprintln!("cinet: skipped {} bad line(s) of {name}:", scenes.skipped().len());
        for s in scenes.skipped() {
            eprintln!("  line {}: {}", s.line, s.problem);
        }
    }
    Ok(())
}

/// A per-scene seed: the same (seed, scene) always folds in the same way.
pub fn scene_seed(seed: u64, scene: usize) -> u64 {
    cinet_lda::rng::derive_seed(seed, scene as u64)
}
