//! `cinet estimate`: how many contexts a whole corpus holds.

use anyhow::Result;
use cinet::online;
use cinet::policy::cinet::SceneShape;
use serde_json::json;

use crate::resolve::Estimate;

pub fn run(mut a: Estimate) -> Result<()> {
    let (report, cleanup) = crate::input::read(&a.scenes)?;
    crate::input::require_objects(&a.scenes, &report)?;
    if let cinet::Decider::Policy(p) = &a.decider {
        if let Some(note) = SceneShape::of(&report.corpus).note(&p.name()) {
            crate::input::note_sparse(&note);
        }
    }
    let max_contexts = a.model.max_contexts;
    let kmax = a.sweep.unwrap_or(max_contexts).min(max_contexts);
    // A policy's walk runs up to the largest K it may try. The held-out walk goes up and
    // back down (shedding), once per alpha, to a length not known beforehand: it counts the
    // models it has scored.
    let heldout = matches!(a.decider, cinet::Decider::HeldOut(_));
    let progress = match heldout {
        true => crate::progress::Progress::new("estimate", 0, "models scored"),
        false => crate::progress::Progress::new("estimate", kmax as u64, "contexts"),
    };
    let mut scored = 0;
    let e =
        online::estimate_observed(&report.corpus, a.model, &mut a.decider, a.sweep, &mut |t| {
            scored += 1;
            progress.set(if heldout { scored } else { t.contexts as u64 })
        })?;
    progress.finish();
    // The policy still said "add" at the largest model allowed.
    let reached = match (&a.decider, e.trace.last()) {
        (cinet::Decider::Policy(p), Some(t)) if e.contexts >= max_contexts => {
            t.p_increment.is_some_and(|x| !cinet::policy::stops(x, p.threshold()))
        }
        _ => false,
    };
    if reached {
        eprintln!(
            "cinet: note: reached --max-contexts {max_contexts}; the policy asked for more \
             (raise --max-contexts to let it grow)"
        );
    }
    if let Some(path) = &a.out {
        e.model.save(path)?;
    }
    let assignments = e.model.lda().scene_contexts();
    if a.json {
        crate::print_json(&json!({
            "contexts": e.contexts,
            "alpha": e.model.params().alpha,
            "beta": e.model.params().beta,
            "learned_priors": crate::learned_priors(&e.model),
            "trace": e.trace,
            "assignments": assignments,
            "skipped_lines": report.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
            "cleanup": cleanup,
            "max_contexts_reached": reached,
        }));
    } else {
        for t in &e.trace {
            crate::outln!(
                "k0 = {:3}: p(add) = {}, entropy = {}",
                t.contexts,
                crate::p_text(t.p_increment),
                crate::num(t.entropy, 4)
            );
        }
        crate::outln!("{} contexts in {} scenes", e.contexts, report.corpus.len());
        // Said only where the walk chose among priors.
        if matches!(&a.decider, cinet::Decider::HeldOut(ho) if ho.alphas.len() > 1) {
            crate::outln!(
                "alpha = {} (the prior that predicted held-out objects best)",
                e.model.params().alpha
            );
        }
    }
    Ok(())
}
