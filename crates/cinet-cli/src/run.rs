//! `cinet run`: the online loop over a stream of scenes, as a robot would
//! run it behind a detector. Each scene is read, learned from and reported
//! before the next line is read, so standard input works as a live stream.

use std::io::Write;
use std::time::Instant;

use anyhow::Result;
use cinet::context_model::ContextModel;
use cinet::online::{self, Step};
use serde_json::json;

use crate::resolve::{Run, Start};

pub fn run(mut a: Run) -> Result<()> {
    let mut model = match &a.start {
        Start::New(params) => ContextModel::new(params.clone())?,
        Start::Resume(path) => ContextModel::load(path)?,
    };
    let mut scenes = crate::input::scenes(&a.scenes)?;
    let start = Instant::now();
    let (mut increments, mut seen, mut failure) = (vec![], 0usize, None);
    let mut out = std::io::stdout().lock();
    for item in scenes.by_ref() {
        let mut raw = match item {
            Ok(raw) => raw,
            Err(e) if a.scenes.options.skip_bad => {
                eprintln!("cinet: skipped {e}");
                continue;
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        crate::input::drop_labels(&mut raw.labels, &a.scenes.cleanup);
        let s = online::scheduled_step(&mut model, &raw.labels, a.policy.as_mut(), &a.schedule);
        seen += 1;
        if s.grew {
            increments.push(s.scene);
        }
        writeln!(out, "{}", line(&s, a.json))?;
        out.flush()?;
    }
    // What was learned is kept even when a bad line stops the run.
    if let Some(path) = &a.out {
        model.save(path)?;
    }
    if let Some(e) = failure {
        return Err(anyhow::Error::new(e).context(format!("stopped after {seen} scenes")));
    }
    let skipped: Vec<usize> = scenes.skipped().iter().map(|s| s.line).collect();
    if a.json {
        let summary = json!({"summary": {
            "scenes": seen, "contexts": model.contexts(), "increments": increments,
            "skipped_lines": skipped, "seconds": start.elapsed().as_secs_f64(),
            "policy": a.policy.name(),
        }});
        writeln!(out, "{summary}")?;
    } else {
        let contexts = model.contexts();
        writeln!(out, "{seen} scenes, {contexts} contexts (added at scenes {increments:?})")?;
    }
    Ok(())
}

/// The line printed for one scene: its JSON object, or a sentence.
fn line(s: &Step, json: bool) -> String {
    if json {
        return json!({
            "scene": s.scene, "contexts": s.contexts, "p_increment": s.p_increment,
            "context": s.context, "entropy": s.entropy, "theta": s.theta,
        })
        .to_string();
    }
    format!(
        "scene {:5}: {} contexts, p(add) = {}, context {}, entropy {:.4}",
        s.scene,
        s.contexts,
        crate::p_text(s.p_increment),
        s.context,
        s.entropy
    )
}
