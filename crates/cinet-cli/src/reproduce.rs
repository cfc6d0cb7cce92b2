//! `cinet reproduce ...`: the thin dispatch of the experiments in
//! `cinet-experiments`. Takes each experiment's resolved parameters
//! (`crate::resolve`), reads its inputs (dataset, scene file), calls it with
//! a progress line on standard error, and writes the texts and figures it
//! returns into the output directory. No experiment computes anything here.

use std::path::Path;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use cinet::dataset::{store, DatasetParams};
use cinet_experiments::reasoning::{self, Dataset};
use cinet_experiments::{estimate, fig4, fig5, plot, table1, Figure};
use cinet_lda::scenes::ReadOptions;
use serde_json::json;

use crate::args::values::Shard;
use crate::resolve::{EstimateExperiment, Fig4, Fig5, Reasoning, Reproduce, Scenes, Table1};

pub fn run(r: Reproduce) -> Result<()> {
    match r {
        Reproduce::Table1(t) => run_table1(t),
        Reproduce::Reasoning(r) => run_reasoning(r),
        Reproduce::Estimate(e) => run_estimate(e),
        Reproduce::Fig4(f) => run_fig4(f),
        Reproduce::Fig5(f) => run_fig5(f),
    }
}

/// Progress lines of the experiments, on standard error (none with `--quiet`).
fn progress(m: &str) {
    if !crate::progress::quiet() {
        eprintln!("cinet: {m}");
    }
}

/// Writes `text` to `path`, naming the file on failure.
fn write(path: &Path, text: &str) -> Result<()> {
    cinet_bits::save::write_bytes_atomic(path, text.as_bytes())
        .with_context(|| path.display().to_string())
}

/// Creates `dir` and its parents, naming it on failure.
fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())
}

fn run_table1(a: Table1) -> Result<()> {
    create_dir(&a.out.join("nets"))?;
    let start = Instant::now();
    let d = match &a.dataset {
        Some(p) => store::load(p)?,
        None => {
            eprintln!("cinet: building the paper-scale dataset (use --dataset to reuse one)");
            let d = crate::dataset::build(&DatasetParams::paper(), Shard::WHOLE, None)?;
            store::save(&d, &a.out.join("dataset.bin"))?;
            d
        }
    };
    let build_seconds = start.elapsed().as_secs_f64();
    let t = table1::run(&d, &a.params, &progress)?;
    for (name, net) in &t.nets {
        net.save(&a.out.join("nets").join(format!("{name}.safetensors")))?;
    }
    let seconds = start.elapsed().as_secs_f64();
    write(&a.out.join("table1.json"), &t.json())?;
    let md = a.out.join("table1.md");
    write(&md, &t.markdown(build_seconds, seconds))?;
    eprintln!("cinet: wrote {} and table1.json in {seconds:.0} s", md.display());
    if a.json {
        let table: serde_json::Value = serde_json::from_str(&t.json()).context("table1.json")?;
        let files = [md, a.out.join("table1.json"), a.out.join("nets")];
        crate::print_json(&json!({ "files": files, "seconds": seconds, "table": table }));
    }
    Ok(())
}

/// (labels, value of `field`) per scene of `a.data`, in file order.
fn read_with(a: &Reasoning, field: &str) -> Result<Vec<(Vec<String>, Option<String>)>> {
    let options = ReadOptions::new(a.objects_field.as_str()).with_category(field);
    let scenes = Scenes { path: a.data.clone(), options, cleanup: Default::default() };
    let (report, _) = crate::input::read(&scenes)?;
    let v = &report.corpus.vocabulary();
    Ok(report
        .corpus
        .scenes()
        .iter()
        .map(|s| (s.objects.iter().map(|&o| v.label(o).to_owned()).collect(), s.category.clone()))
        .collect())
}

/// The scenes of `a.data` with their categories and split tags.
fn reasoning_data(a: &Reasoning) -> Result<Dataset> {
    let mut scenes = None;
    for f in &a.category_fields {
        let s = read_with(a, f)?;
        if s.iter().any(|x| x.1.is_some()) {
            eprintln!("cinet: categories from the field {f:?}");
            scenes = Some(s);
            break;
        }
    }
    let Some(scenes) = scenes else {
        bail!(
            "{}: no scene has a category in {:?}; name it with --category-field",
            a.data.display(),
            a.category_fields
        )
    };
    let splits = read_with(a, "split")?;
    let joined = scenes.into_iter().zip(splits).map(|((l, c), (_, s))| (l, c, s)).collect();
    let name = a.data.display().to_string();
    Ok(Dataset::split(&name, joined, a.params.seed))
}

fn run_reasoning(a: Reasoning) -> Result<()> {
    let data = reasoning_data(&a)?;
    eprintln!("cinet: {} train, {} test scenes; {}", data.train.len(), data.test.len(), data.split);
    let report = reasoning::run(&data, &a.params)?;
    create_dir(&a.out)?;
    let command: Vec<String> = std::env::args().collect();
    let command = format!("cinet {}", command[1..].join(" "));
    let md = a.out.join("reasoning.md");
    write(&md, &report.markdown(&command))?;
    let csv = a.out.join("reasoning.csv");
    write(&csv, &report.csv())?;
    if a.json {
        crate::print_json(&json!({
            "markdown": md, "csv": csv, "trials": report.trials, "seconds": report.seconds,
        }));
    } else {
        let md = report.markdown(&command);
        crate::outln!("{}", md.strip_suffix('\n').unwrap_or(&md));
    }
    Ok(())
}

fn run_estimate(a: EstimateExperiment) -> Result<()> {
    create_dir(&a.out)?;
    let start = Instant::now();
    let e = estimate::run(&a.params, &progress)?;
    let (csv, md) = (a.out.join("estimate.csv"), a.out.join("estimate.md"));
    write(&csv, &e.csv())?;
    write(&md, &e.markdown(&a.command))?;
    eprintln!("cinet: wrote {}", md.display());
    if a.json {
        let seconds = start.elapsed().as_secs_f64();
        crate::print_json(&json!({ "files": [md, csv], "seconds": seconds }));
    }
    Ok(())
}

/// Writes a figure's CSV and its plots as `DIR/NAME.csv`, `.svg` and `.png`;
/// with `json`, prints the files and the time since `start`.
fn write_figure(f: &Figure, out: &Path, name: &str, json: bool, start: Instant) -> Result<()> {
    write(&out.join(format!("{name}.csv")), &f.data.csv())?;
    plot::write_panels(&f.panels, f.columns, &out.join(name))?;
    eprintln!("cinet: wrote {name}.csv, {name}.svg and {name}.png in {}", out.display());
    if json {
        let files: Vec<_> = ["csv", "svg", "png"].map(|e| out.join(format!("{name}.{e}"))).into();
        let seconds = start.elapsed().as_secs_f64();
        crate::print_json(&json!({ "files": files, "seconds": seconds }));
    }
    Ok(())
}

fn run_fig4(a: Fig4) -> Result<()> {
    create_dir(&a.out)?;
    let start = Instant::now();
    write_figure(&fig4::run(&a.params, &progress)?, &a.out, "fig4", a.json, start)
}

fn run_fig5(a: Fig5) -> Result<()> {
    create_dir(&a.out)?;
    let start = Instant::now();
    write_figure(&fig5::run(&a.params, &progress)?, &a.out, "fig5", a.json, start)
}
