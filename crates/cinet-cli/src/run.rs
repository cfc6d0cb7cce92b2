//! `cinet run`: the online loop over a stream of scenes, as a robot would
//! run it behind a detector. Each scene is read, learned from and reported
//! before the next line is read, so standard input works as a live stream.

use std::io::{BufRead, BufReader, Write};
use std::time::Instant;

use anyhow::{anyhow, bail, Result};
use cinet::context_model::ContextModel;
use cinet::online;
use cinet::policy::Decider;
use cinet_lda::scenes::{ReadOptions, SceneReader};
use serde_json::json;

use crate::args::RunArgs;

pub fn run(a: RunArgs) -> Result<()> {
    let Decider::Policy(mut policy) = crate::estimate::decider(&a.policy)? else {
        bail!(
            "--policy {}: a metric needs fits at every K of the whole corpus; use `cinet estimate`",
            a.policy.policy
        );
    };
    let mut model = match &a.resume {
        Some(p) => ContextModel::load(p)?,
        None => ContextModel::new(crate::estimate::params(&a.policy))?,
    };
    let schedule = cinet::Schedule {
        warmup: a.warmup,
        every: a.decide_every.max(1),
        ..cinet::Schedule::default()
    };
    schedule.check()?;
    let source = a.input.scenes.display().to_string();
    let reader: Box<dyn BufRead> = if source == "-" {
        Box::new(BufReader::new(std::io::stdin()))
    } else {
        Box::new(BufReader::new(
            std::fs::File::open(&a.input.scenes).map_err(|e| anyhow!("{source}: {e}"))?,
        ))
    };
    let opts = ReadOptions {
        skip_bad: a.input.skip_bad,
        ..ReadOptions::new(a.input.objects_field.clone())
    };
    let mut scenes = SceneReader::new(reader, &source, &opts);
    let start = Instant::now();
    let (mut increments, mut seen, mut failure) = (vec![], 0usize, None);
    let mut out = std::io::stdout().lock();
    for item in scenes.by_ref() {
        let raw = match item {
            Ok(raw) => raw,
            Err(e) if a.input.skip_bad => {
                eprintln!("cinet: skipped {e}");
                continue;
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        };
        let s = online::scheduled_step(&mut model, &raw.labels, policy.as_mut(), &schedule);
        seen += 1;
        if s.grew {
            increments.push(s.scene);
        }
        if a.json {
            writeln!(
                out,
                "{}",
                json!({"scene": s.scene, "contexts": s.contexts, "p_increment": s.p_increment, "context": s.context, "entropy": s.entropy, "theta": s.theta})
            )?;
        } else {
            writeln!(
                out,
                "scene {:5}: {} contexts, p(add) = {}, context {}, entropy {:.4}",
                s.scene,
                s.contexts,
                crate::p_text(s.p_increment),
                s.context,
                s.entropy
            )?;
        }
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
    let summary = json!({"summary": {
        "scenes": seen, "contexts": model.contexts(), "increments": increments,
        "skipped_lines": skipped, "seconds": start.elapsed().as_secs_f64(), "policy": policy.name(),
    }});
    if a.json {
        writeln!(out, "{summary}")?;
    } else {
        writeln!(
            out,
            "{} scenes, {} contexts (added at scenes {:?})",
            seen,
            model.contexts(),
            increments
        )?;
    }
    Ok(())
}
