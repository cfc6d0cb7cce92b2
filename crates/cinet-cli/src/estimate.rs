//! `cinet estimate`: how many contexts a whole corpus holds.

use anyhow::Result;
use cinet::context_model::ContextModelParams;
use cinet::net::IncrementNet;
use cinet::online;
use cinet::policy::{self, Decider};
use serde_json::json;

use crate::args::{EstimateArgs, PolicyArgs};

pub fn run(a: EstimateArgs) -> Result<()> {
    let mut decider = decider(&a.policy)?;
    let report = crate::input::read(&a.input)?;
    let e = online::estimate(&report.corpus, params(&a.policy), &mut decider, a.sweep)?;
    if let Some(path) = &a.out {
        e.model.save(path)?;
    }
    let assignments = e.model.lda().scene_contexts();
    if a.json {
        crate::print_json(&json!({
            "contexts": e.contexts,
            "trace": e.trace,
            "assignments": assignments,
            "skipped_lines": report.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
        }));
    } else {
        for t in &e.trace {
            println!(
                "k0 = {:3}: p(add) = {}, entropy = {:.4}",
                t.contexts,
                crate::p_text(t.p_increment),
                t.entropy
            );
        }
        println!("{} contexts in {} scenes", e.contexts, report.corpus.len());
    }
    Ok(())
}

/// The decider the flags name, with the default network where none is given.
pub fn decider(p: &PolicyArgs) -> Result<Decider> {
    let net = match &p.model {
        Some(path) => Some(IncrementNet::load(path)?),
        None => None,
    };
    Ok(policy::parse(&p.policy, net, p.threshold)?)
}

/// The context model's settings from the flags.
pub fn params(p: &PolicyArgs) -> ContextModelParams {
    ContextModelParams {
        alpha: p.alpha,
        beta: p.beta,
        max_contexts: p.max_contexts,
        seed: p.seed,
        ..ContextModelParams::default()
    }
}
