//! `cinet reproduce reasoning`: runs the scene-reasoning experiment on a
//! scene file and writes `DIR/reasoning.md` and `DIR/reasoning.csv`.

use std::path::Path;

use anyhow::{bail, Context, Result};
use cinet_experiments::reasoning::{self as experiment, Dataset, ExperimentParams};
use cinet_lda::scenes::{read_corpus, ReadOptions};
use serde_json::json;

use crate::args::{ReproduceArgs, ReproduceReasoningArgs, ReproduceWhat};

pub fn run(a: ReproduceArgs) -> Result<()> {
    match a.what {
        ReproduceWhat::Table1(t) => crate::table1::run(t),
        ReproduceWhat::Reasoning(r) => reasoning(r),
        ReproduceWhat::Estimate(e) => crate::experiments::estimate(e),
        ReproduceWhat::Fig4(f) => crate::experiments::fig4(f),
        ReproduceWhat::Fig5(f) => crate::experiments::fig5(f),
    }
}

/// (labels, value of `field`) per scene of `path`, in file order.
fn read_with(
    path: &Path,
    objects: &str,
    field: &str,
) -> Result<Vec<(Vec<String>, Option<String>)>> {
    let opts = ReadOptions::new(objects).with_category(field);
    let report = read_corpus(path, &opts)?;
    let v = &report.corpus.vocabulary;
    Ok(report
        .corpus
        .scenes
        .into_iter()
        .map(|s| (s.objects.iter().map(|&o| v.label(o).to_owned()).collect(), s.category))
        .collect())
}

fn reasoning(a: ReproduceReasoningArgs) -> Result<()> {
    let fields = match &a.category_field {
        Some(f) => vec![f.as_str()],
        None => vec!["scene_type", "room_type"],
    };
    let mut scenes = None;
    for f in &fields {
        let s = read_with(&a.data, &a.objects_field, f)?;
        if s.iter().any(|x| x.1.is_some()) {
            eprintln!("cinet: categories from the field {f:?}");
            scenes = Some(s);
            break;
        }
    }
    let Some(scenes) = scenes else {
        bail!(
            "{}: no scene has a category in {fields:?}; name it with --category-field",
            a.data.display()
        )
    };
    let splits = read_with(&a.data, &a.objects_field, "split")?;
    let joined = scenes.into_iter().zip(splits).map(|((l, c), (_, s))| (l, c, s)).collect();
    let name = a.data.display().to_string();
    let data = Dataset::split(&name, joined, a.seed);
    let params = ExperimentParams {
        sweeps: a.sweeps,
        seed: a.seed,
        min_trials: a.min_trials,
        ..ExperimentParams::default()
    };
    eprintln!("cinet: {} train, {} test scenes; {}", data.train.len(), data.test.len(), data.split);
    let report = experiment::run(&data, &params);
    std::fs::create_dir_all(&a.out).with_context(|| a.out.display().to_string())?;
    let command: Vec<String> = std::env::args().collect();
    let command = format!("cinet {}", command[1..].join(" "));
    let md = a.out.join("reasoning.md");
    std::fs::write(&md, report.markdown(&command)).with_context(|| md.display().to_string())?;
    let csv = a.out.join("reasoning.csv");
    std::fs::write(&csv, report.csv()).with_context(|| csv.display().to_string())?;
    if a.json {
        crate::print_json(&json!({
            "markdown": md, "csv": csv, "trials": report.trials, "seconds": report.seconds,
        }));
    } else {
        print!("{}", report.markdown(&command));
    }
    Ok(())
}
