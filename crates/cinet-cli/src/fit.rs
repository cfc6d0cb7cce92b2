//! `cinet fit`: fit LDA with K contexts to a corpus.

use std::time::Instant;

use anyhow::Result;
use cinet_lda::{metrics, recovery, synth::Truth, LdaModel};
use serde_json::json;

use crate::resolve::Fit;

/// The tokens a run of partitioned sweeps samples between progress reports.
const CHUNK_TOKENS: usize = 1 << 26;

pub fn run(f: Fit) -> Result<()> {
    let truth = f.truth.as_deref().map(Truth::load).transpose()?;
    let (report, cleanup) = crate::input::read(&f.scenes)?;
    crate::input::require_objects(&f.scenes, &report)?;
    let corpus = report.corpus;
    let mut model = LdaModel::init(&corpus, &f.lda);
    let (contexts, sweeps) = (f.lda.contexts, f.lda.sweeps);
    let start = Instant::now();
    let progress = crate::progress::Progress::new("fit", sweeps as u64, "sweeps");
    // The partition and its team: the calling thread and t - 1 scoped others.
    let mut blocks = f.lda.threads.map(|t| (model.block_sweeps_with(f.sampler), t));
    // In chunks (the same chain as one run of all of them), for progress:
    // ten sweeps, or for partitioned sweeps not learning priors (learnt
    // every ten) about 2^26 tokens' worth (half a second on two threads), at
    // least fifty, as each of their runs copies the state in and out and
    // starts its threads anew (0.3 ms, 2.5% of ten sweeps of the dense
    // benchmark's corpus on two threads).
    let chunk = match blocks {
        Some(_) if !f.learn_priors => (CHUNK_TOKENS / model.tokens().max(1)).max(50),
        _ => 10,
    };
    for done in (0..sweeps).step_by(chunk) {
        let n = chunk.min(sweeps - done);
        match &mut blocks {
            None => model.run_sweeps_with(f.sampler, n),
            Some((b, t)) => b.run_on(&mut model, n, *t),
        }
        // Burn-in first: priors learned from a random start would chase its noise.
        if f.learn_priors && done + 10 >= 50 {
            model.learn_priors(5);
        }
        progress.set((done + n) as u64);
    }
    progress.finish();
    let seconds = start.elapsed().as_secs_f64();
    if let Some(path) = &f.out {
        model.save(path)?;
    }
    let phi = model.p_object_given_context();
    let ll = model.log_likelihood();
    let point = model.point_log_likelihood();
    let perplexity = metrics::perplexity(point, model.tokens());
    let recovery =
        truth.map(|t| recovery::recover(&phi, &t.phi_over(model.vocabulary()))).transpose()?;
    let tokens_per_second = (sweeps * model.tokens()) as f64 / seconds.max(1e-12);
    if f.json {
        let mut v = json!({
            "contexts": contexts,
            "sweeps": sweeps,
            "threads": f.lda.threads,
            "sampler": f.sampler.name(),
            "log_likelihood": ll,
            "alpha": model.alpha(),
            "beta": model.beta(),
            "objects": model.vocabulary().labels(),
            "p_object_given_context": phi,
            "scenes": model.scenes(),
            "tokens": model.tokens(),
            "perplexity": perplexity,
            "sampling_seconds": seconds,
            "tokens_per_second": tokens_per_second,
            "skipped_lines": report.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
            "cleanup": cleanup,
        });
        if let Some(r) = &recovery {
            v["recovery"] = json!({ "mean_tv": r.mean_tv, "worst_tv": r.worst_tv });
        }
        crate::print_json(&v);
    } else {
        crate::outln!(
            "fitted {} contexts to {} scenes ({} objects, {} labels) in {} sweeps, {seconds:.3} s \
             ({:.1} M tokens/s)",
            contexts,
            model.scenes(),
            model.tokens(),
            model.vocabulary().len(),
            sweeps,
            tokens_per_second / 1e6
        );
        let (ll, perplexity) = (crate::num(ll, 1), crate::num(perplexity, 2));
        crate::outln!("log p(w|z) = {ll}, perplexity = {perplexity}");
        if let Some(r) = &recovery {
            crate::outln!(
                "topic recovery: mean total variation {:.4}, worst {:.4}",
                r.mean_tv,
                r.worst_tv
            );
        }
        print_top_objects(&model, &phi);
    }
    Ok(())
}

fn print_top_objects(model: &LdaModel, phi: &[Vec<f64>]) {
    let p_c = model.p_context();
    for (c, row) in phi.iter().enumerate() {
        let mut idx: Vec<usize> = (0..row.len()).collect();
        idx.sort_by(|&i, &j| row[j].total_cmp(&row[i]).then(i.cmp(&j)));
        let top: Vec<String> = idx
            .iter()
            .take(8)
            .map(|&w| format!("{} {:.2}", model.vocabulary().label(w as u32), row[w]))
            .collect();
        crate::outln!("context {c} (p = {:.3}): {}", p_c[c], top.join(", "));
    }
}
