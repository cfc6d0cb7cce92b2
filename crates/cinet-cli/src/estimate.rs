//! `cinet estimate`: how many contexts a whole corpus holds.

use anyhow::Result;
use cinet::online;
use serde_json::json;

use crate::resolve::Estimate;

pub fn run(mut a: Estimate) -> Result<()> {
    let (report, cleanup) = crate::input::read(&a.scenes)?;
    crate::input::require_objects(&a.scenes, &report)?;
    let e = online::estimate(&report.corpus, a.model, &mut a.decider, a.sweep)?;
    if let Some(path) = &a.out {
        e.model.save(path)?;
    }
    let assignments = e.model.lda().scene_contexts();
    if a.json {
        crate::print_json(&json!({
            "contexts": e.contexts,
            "alpha": e.model.params().alpha,
            "trace": e.trace,
            "assignments": assignments,
            "skipped_lines": report.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
            "cleanup": cleanup,
        }));
    } else {
        for t in &e.trace {
            crate::outln!(
                "k0 = {:3}: p(add) = {}, entropy = {:.4}",
                t.contexts,
                crate::p_text(t.p_increment),
                t.entropy
            );
        }
        crate::outln!("{} contexts in {} scenes", e.contexts, report.corpus.len());
        if matches!(a.decider, cinet::Decider::HeldOut(_)) {
            crate::outln!(
                "alpha = {} (the prior that predicted held-out objects best)",
                e.model.params().alpha
            );
        }
    }
    Ok(())
}
