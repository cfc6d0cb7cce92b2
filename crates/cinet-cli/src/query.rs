//! What `missing` and `outlier` share: loading the model, reading scenes raw
//! (labels the model never saw kept, so they can be reported), and the
//! per-scene output loop.

use std::io::{self, Write};

use anyhow::{Context, Result};
use cinet::reasoning::{Completer, Ensemble, Memory, Missing, Outlier, Reasoner};
use cinet_lda::scenes::{RawScene, ReadOptions};
use cinet_lda::Error;
use serde_json::Value;

use crate::resolve::Query;

/// The reasoner that `q` asks for. `--model` takes an LDA model file
/// (`cinet fit --out`) or a context model file (`cinet estimate --out`,
/// `cinet run --out`), whose LDA state is used; a network file is refused
/// with a pointer to `--net`.
pub fn reasoner(q: &Query) -> Result<Answerer> {
    let model = cinet::context_model::load_lda(&q.model)?;
    let (chains, sweeps) = q.chains;
    let (states, every) = q.states;
    let many = if chains > 1 {
        let corpus = Ensemble::model_corpus(&model);
        Ensemble::fit(&model, &corpus, chains, q.states, sweeps, q.seed)
    } else if q.memory.is_some() || q.completer.is_some() {
        Ensemble::of(Reasoner::averaged_every(&model, states, every, q.fold_in))
    } else {
        return Ok(Answerer::One(Reasoner::averaged_every(&model, states, every, q.fold_in)));
    };
    let many = match q.memory {
        Some((neighbours, share)) => {
            many.with_memory(Memory::from_model(&model, neighbours), share)
        }
        None => many,
    };
    Ok(Answerer::Many(match &q.completer {
        Some((file, share)) => {
            many.with_completer(Completer::load(file)?.align(model.vocabulary()), *share)
        }
        None => many,
    }))
}

/// What answers `missing` and `outlier`: the model alone, or it and more
/// chains (`--chains`), the scenes it learned from (`--neighbours`) and a
/// completer (`--completer`).
pub enum Answerer {
    /// The model's contexts.
    One(Reasoner),
    /// Several chains' answers averaged, or one's with a memory mixed in.
    Many(Ensemble),
}

impl Answerer {
    /// The objects most likely missing from the scene `labels`.
    pub fn missing(&self, labels: &[String], top: usize, seed: u64) -> Missing {
        match self {
            Answerer::One(r) => r.missing(labels, top, seed),
            Answerer::Many(e) => e.missing(labels, top),
        }
    }

    /// The object of the scene `labels` least explained by the rest.
    pub fn outlier(&self, labels: &[String], seed: u64) -> Outlier {
        match self {
            Answerer::One(r) => r.outlier(labels, seed),
            Answerer::Many(e) => e.outlier(labels),
        }
    }
}

/// Calls `answer(i, scene)` for each scene of `q`'s input in order (its
/// error stops the command, after the lines before it are printed)
/// (i 0-based over the scenes read, `scene.line` 1-based in the input),
/// printing each returned line on standard output as it comes; skipped
/// lines are listed on standard error, and so is progress (`what`: the command).
pub fn each_scene(
    q: &Query,
    what: &str,
    mut answer: impl FnMut(usize, &RawScene) -> Result<String>,
) -> Result<()> {
    let progress = crate::progress::Progress::new(what, 0, "scenes");
    let mut scenes = crate::input::scenes(&q.scenes)?;
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let mut i = 0;
    for item in scenes.by_ref() {
        let mut raw = match item {
            Ok(raw) => raw,
            Err(Error::BadScene { .. }) if q.scenes.options.skip_bad => continue,
            Err(e) => return Err(e.into()),
        };
        crate::input::drop_labels(&mut raw.labels, &q.scenes.cleanup);
        let line = answer(i, &raw)?;
        writeln!(out, "{line}").context("writing standard output")?;
        i += 1;
        progress.set(i as u64);
    }
    out.flush().context("writing standard output")?;
    progress.finish();
    crate::input::report_skipped(&crate::input::name(&q.scenes), scenes.skipped());
    Ok(())
}

/// A per-scene seed: the same (seed, scene) always folds in the same way.
pub fn scene_seed(seed: u64, scene: usize) -> u64 {
    cinet_lda::rng::derive_seed(seed, scene as u64)
}

/// A per-scene JSON line: `scene`, then `id` where `--id-field` is given
/// (`null` for a line without one), `line`, then `fields`.
pub fn scene_line(i: usize, raw: &RawScene, opts: &ReadOptions, fields: Value) -> Value {
    let mut v = serde_json::Map::new();
    v.insert("scene".into(), i.into());
    if opts.id_field.is_some() {
        v.insert("id".into(), raw.id.clone().unwrap_or(Value::Null));
    }
    v.insert("line".into(), raw.line.into());
    if let Value::Object(f) = fields {
        v.extend(f);
    }
    Value::Object(v)
}

/// "scene I" for text output, with the scene's id where `--id-field` gives one.
pub fn scene_text(i: usize, raw: &RawScene) -> String {
    match &raw.id {
        Some(Value::String(s)) => format!("scene {i} ({s})"),
        Some(id) => format!("scene {i} ({id})"),
        None => format!("scene {i}"),
    }
}
