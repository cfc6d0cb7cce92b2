//! `cinet reproduce ...`: the thin dispatch of the experiments in
//! `cinet-experiments`. Turns flags into each experiment's parameters, reads
//! its inputs (dataset, networks, scene file), calls it with a progress line
//! on standard error, and writes the texts and figures it returns into the
//! output directory. No experiment computes anything here.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{anyhow, bail, Context, Result};
use cinet::dataset::{store, DatasetParams};
use cinet::features::Design;
use cinet::net::IncrementNet;
use cinet_experiments::estimate::{self, EstimateParams};
use cinet_experiments::fig4::{self, Fig4Params};
use cinet_experiments::fig5::{self, Fig5Params};
use cinet_experiments::reasoning::{self, Dataset, ExperimentParams};
use cinet_experiments::table1::{self, Table1Params};
use cinet_experiments::{plot, Figure};
use cinet_lda::scenes::{read_corpus, ReadOptions};
use cinet_nn::CellKind;
use serde_json::json;

use crate::args::{
    EstimateExperimentArgs, Fig4Args, Fig5Args, ReproduceArgs, ReproduceReasoningArgs,
    ReproduceWhat, Table1Args,
};

pub fn run(a: ReproduceArgs) -> Result<()> {
    match a.what {
        ReproduceWhat::Table1(t) => table1(t),
        ReproduceWhat::Reasoning(r) => reasoning(r),
        ReproduceWhat::Estimate(e) => estimate(e),
        ReproduceWhat::Fig4(f) => fig4(f),
        ReproduceWhat::Fig5(f) => fig5(f),
    }
}

/// Progress lines of the experiments, on standard error.
fn progress(m: &str) {
    eprintln!("cinet: {m}");
}

/// Writes `text` to `path`, naming the file on failure.
fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| path.display().to_string())
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())
}

/// The items of a comma-separated flag, trimmed, each parsed by `parse`;
/// `want` says what the flag takes.
fn list<T>(flag: &str, want: &str, s: &str, parse: impl Fn(&str) -> Option<T>) -> Result<Vec<T>> {
    s.split(',')
        .map(|x| parse(x.trim()).ok_or_else(|| anyhow!("--{flag} {:?}: want {want}", x.trim())))
        .collect()
}

/// What `--input` and `--inputs` take.
pub const DESIGNS: &str = "pc, po, both, pc-masked or stats";

fn table1(a: Table1Args) -> Result<()> {
    let params = Table1Params {
        inputs: list("inputs", DESIGNS, &a.inputs, Design::from_name)?,
        cells: list("cells", "rnn, gru or lstm", &a.cells, |c| c.parse::<CellKind>().ok())?,
        layers: list("layers", "numbers of layers", &a.layers, |l| l.parse().ok())?,
        max_epochs: a.max_epochs,
        patience: a.patience,
        seed: a.seed,
    };
    create_dir(&a.out.join("nets"))?;
    let start = Instant::now();
    let d = match &a.dataset {
        Some(p) => store::load(p)?,
        None => {
            eprintln!("cinet: building the paper-scale dataset (use --dataset to reuse one)");
            let d = crate::dataset::build(&DatasetParams::paper(), (0, 1), None)?;
            store::save(&d, &a.out.join("dataset.bin"))?;
            d
        }
    };
    let build_seconds = start.elapsed().as_secs_f64();
    let t = table1::run(&d, &params, &progress)?;
    for (name, net) in &t.nets {
        net.save(&a.out.join("nets").join(format!("{name}.safetensors")))?;
    }
    let seconds = start.elapsed().as_secs_f64();
    write(&a.out.join("table1.json"), &t.json())?;
    let md = a.out.join("table1.md");
    write(&md, &t.markdown(build_seconds, seconds))?;
    eprintln!("cinet: wrote {} and table1.json in {seconds:.0} s", md.display());
    Ok(())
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

/// The scenes of `a.data` with their categories and split tags.
fn reasoning_data(a: &ReproduceReasoningArgs) -> Result<Dataset> {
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
    Ok(Dataset::split(&name, joined, a.seed))
}

fn reasoning(a: ReproduceReasoningArgs) -> Result<()> {
    let data = reasoning_data(&a)?;
    let params = ExperimentParams {
        sweeps: a.sweeps,
        seed: a.seed,
        min_trials: a.min_trials,
        ..ExperimentParams::default()
    };
    eprintln!("cinet: {} train, {} test scenes; {}", data.train.len(), data.test.len(), data.split);
    let report = reasoning::run(&data, &params)?;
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
        print!("{}", report.markdown(&command));
    }
    Ok(())
}

/// The networks to compare, with their names: the default one when none is given.
fn nets(paths: &[PathBuf]) -> Result<Vec<(String, IncrementNet)>> {
    if paths.is_empty() {
        return Ok(vec![("cinet".into(), cinet::net::default_net())]);
    }
    paths
        .iter()
        .map(|p| {
            let stem = p.file_stem().map_or("?".into(), |s| s.to_string_lossy().into_owned());
            Ok((format!("cinet ({stem})"), IncrementNet::load(p)?))
        })
        .collect()
}

fn net(path: &Option<PathBuf>) -> Result<IncrementNet> {
    match path {
        Some(p) => Ok(IncrementNet::load(p)?),
        None => Ok(cinet::net::default_net()),
    }
}

fn estimate(a: EstimateExperimentArgs) -> Result<()> {
    create_dir(&a.out)?;
    let params = EstimateParams {
        nets: nets(&a.models)?,
        validation: a.validation,
        seeds: a.seeds,
        big_seeds: a.big_seeds,
        scenes: a.scenes,
        kmax: a.kmax,
    };
    let e = estimate::run(&params, &progress)?;
    let command = format!("cinet reproduce estimate{}", flags(&a));
    write(&a.out.join("estimate.csv"), &e.csv())?;
    write(&a.out.join("estimate.md"), &e.markdown(&command))?;
    eprintln!("cinet: wrote {}", a.out.join("estimate.md").display());
    Ok(())
}

/// The flags of an estimate experiment as a user would type them.
fn flags(a: &EstimateExperimentArgs) -> String {
    let mut f = String::new();
    if a.validation {
        f.push_str(" --validation");
    }
    if a.seeds != 2 {
        let _ = write!(f, " --seeds {}", a.seeds);
    }
    if a.big_seeds != 3 {
        let _ = write!(f, " --big-seeds {}", a.big_seeds);
    }
    if a.scenes != 1000 {
        let _ = write!(f, " --scenes {}", a.scenes);
    }
    if a.kmax != 30 {
        let _ = write!(f, " --kmax {}", a.kmax);
    }
    if !a.models.is_empty() {
        let names: Vec<String> = a.models.iter().map(|p| p.display().to_string()).collect();
        let _ = write!(f, " --models {}", names.join(","));
    }
    let _ = write!(f, " --out {}", a.out.display());
    f
}

/// Writes a figure's CSV and its plots as `DIR/NAME.csv`, `.svg` and `.png`.
fn write_figure(f: &Figure, out: &Path, name: &str) -> Result<()> {
    write(&out.join(format!("{name}.csv")), &f.data.csv())?;
    plot::write_panels(&f.panels, f.columns, &out.join(name))?;
    eprintln!("cinet: wrote {name}.csv, {name}.svg and {name}.png in {}", out.display());
    Ok(())
}

fn fig4(a: Fig4Args) -> Result<()> {
    create_dir(&a.out)?;
    let params = Fig4Params { net: net(&a.model)?, worlds: a.worlds, scenes: a.scenes };
    write_figure(&fig4::run(&params, &progress)?, &a.out, "fig4")
}

fn fig5(a: Fig5Args) -> Result<()> {
    create_dir(&a.out)?;
    let params = Fig5Params {
        net: net(&a.model)?,
        truths: a.truths,
        scenes: a.scenes,
        schedule: cinet::Schedule {
            every: a.decide_every,
            warmup: a.warmup,
            ..cinet::Schedule::default()
        },
    };
    write_figure(&fig5::run(&params, &progress)?, &a.out, "fig5")
}
