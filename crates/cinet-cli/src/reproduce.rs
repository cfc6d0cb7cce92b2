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
use crate::resolve::{EstimateExperiment, Fig4, Fig5, Krecovery, Real, Reasoning, Reproduce};
use crate::resolve::{Scenes, Table1};

pub fn run(r: Reproduce) -> Result<()> {
    match r {
        Reproduce::Table1(t) => run_table1(t),
        Reproduce::Reasoning(r) => run_reasoning(r),
        Reproduce::Estimate(e) => run_estimate(e),
        Reproduce::Fig4(f) => run_fig4(f),
        Reproduce::Fig5(f) => run_fig5(f),
        Reproduce::Real(r) => run_real(r),
        Reproduce::Like(l) => run_like(l),
        Reproduce::Krecovery(k) => run_krecovery(k),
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
            let d = crate::dataset::build(&DatasetParams::paper(), Shard::WHOLE, None, None)?;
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
    read_categories(&a.data, &a.objects_field, field)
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
    let trials = a.out.join("trials.jsonl");
    write(&trials, &report.trials_jsonl())?;
    if a.json {
        crate::print_json(&json!({
            "markdown": md, "csv": csv, "trials_file": trials, "trials": report.trials,
            "seconds": report.seconds,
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

/// (labels under `objects`, value of `field`) per scene of the JSON Lines file `path`.
fn read_categories(
    path: &Path,
    objects: &str,
    field: &str,
) -> Result<Vec<(Vec<String>, Option<String>)>> {
    let options = ReadOptions::new(objects).with_category(field);
    let scenes = Scenes { path: path.to_owned(), options, cleanup: Default::default() };
    let (report, _) = crate::input::read(&scenes)?;
    let v = report.corpus.vocabulary();
    Ok(report
        .corpus
        .scenes()
        .iter()
        .map(|s| (s.objects.iter().map(|&o| v.label(o).to_owned()).collect(), s.category.clone()))
        .collect())
}

fn run_real(r: Real) -> Result<()> {
    use cinet_experiments::real::{self, RealParams, RealSet};
    let a = r.args;
    let start = Instant::now();
    let (mut sun, mut sets) = (None, vec![]);
    for name in &a.sets {
        let set = if name == "ai2" {
            let path = a.data.join("ai2thor/floorplans.jsonl");
            let source = format!("{} (room_type)", path.display());
            RealSet {
                name: name.clone(),
                source,
                scenes: read_categories(&path, "objects", "room_type")?,
            }
        } else {
            if sun.is_none() {
                let path = a.data.join("sunrgbd/scenes.jsonl");
                let source = format!("{} (scene_type)", path.display());
                let scenes = read_categories(&path, "objects", "scene_type")?;
                sun = Some(RealSet { name: "sun".into(), source, scenes });
            }
            let all = sun.as_ref().expect("read above");
            match name.as_str() {
                "sun8" => RealSet::subset(name, all, 8, 110, a.seed),
                "sun25" => RealSet::subset(name, all, 25, 35, a.seed),
                "sun8all" => RealSet::subset(name, all, 8, usize::MAX, a.seed),
                _ => all.clone(),
            }
        };
        sets.push(set);
    }
    if a.write_sets {
        create_dir(&a.out)?;
        for set in &sets {
            let text: String = set
                .scenes
                .iter()
                .map(|(labels, c)| json!({ "objects": labels, "category": c }).to_string() + "\n")
                .collect();
            write(&a.out.join(format!("{}.jsonl", set.name)), &text)?;
        }
    }
    let params = RealParams {
        sets,
        policies: a.policies.clone(),
        net: r.net,
        min_scenes: a.min_scenes,
        fixed_kmax: a.fixed_kmax,
        fig7_kmax: a.fig7_kmax,
        heldout: Default::default(),
        schedule: Default::default(),
        seed: a.seed,
        seeds: a.seeds,
        reasoning: !a.no_reasoning,
    };
    let reports = real::run(&params, &progress)?;
    create_dir(&a.out)?;
    let command: Vec<String> = std::env::args().collect();
    let command = format!("cinet {}", command[1..].join(" "));
    let md = a.out.join("real.md");
    write(&md, &real::markdown(&reports, &command))?;
    write(&a.out.join("real.csv"), &real::csv(&reports))?;
    write(&a.out.join("real-seeds.csv"), &real::seeds_csv(&reports))?;
    if params.reasoning {
        write(&a.out.join("real-reasoning.csv"), &real::reasoning_csv(&reports))?;
    }
    let figure = real::figure(&reports)?;
    write(&a.out.join("real-figures.csv"), &figure.data.csv())?;
    plot::write_panels(&figure.panels, figure.columns, &a.out.join("real-figures"))?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "cinet: wrote real.md, real.csv, real-seeds.csv{} and real-figures.* in {} ({seconds:.0} s)",
        if params.reasoning { ", real-reasoning.csv" } else { "" },
        a.out.display()
    );
    if a.json {
        let sets: Vec<_> = reports
            .iter()
            .map(|s| {
                let rows: Vec<_> = s
                    .rows
                    .iter()
                    .map(|r| {
                        let f = r.first();
                        json!({
                            "policy": r.policy, "estimate": f.estimate, "run": f.run,
                            "run_stream": f.run_stream, "alpha": r.alpha, "nmi": f.nmi,
                            "purity": f.purity, "nmi_infer": f.nmi_infer, "heldout": r.heldout,
                            "gap_percent": s.gap(r.heldout),
                            "seeds": r.seeds.iter().map(|f| json!({
                                "seed": f.seed, "estimate": f.estimate, "run": f.run,
                                "run_stream": f.run_stream, "nmi": f.nmi, "purity": f.purity,
                                "nmi_infer": f.nmi_infer,
                            })).collect::<Vec<_>>(),
                        })
                    })
                    .collect();
                let reasoning = s.reasoning.as_ref().map(|x| {
                    json!({
                        "train_scenes": x.scenes.0, "test_scenes": x.scenes.1, "trials": x.trials,
                        "rows": x.rows.iter().map(|r| json!({
                            "method": r.method, "contexts": r.contexts,
                            "missing_top5": r.missing_top5, "intruder": r.intruder,
                            "intruder_popular": r.intruder_popular,
                            "vs_cooccurrence": r.vs_cooccurrence.map(|(m, o)| json!({
                                "missing_top5": m.diff, "missing_top5_half": m.half,
                                "intruder": o.diff, "intruder_half": o.half,
                            })),
                        })).collect::<Vec<_>>(),
                    })
                });
                json!({ "set": s.name, "scenes": s.scenes, "categories": s.categories,
                        "best_fixed_k": s.best_fixed().0, "rows": rows, "reasoning": reasoning })
            })
            .collect();
        let mut files: Vec<_> =
            ["real.md", "real.csv", "real-seeds.csv"].iter().map(|f| a.out.join(f)).collect();
        if params.reasoning {
            files.push(a.out.join("real-reasoning.csv"));
        }
        files.extend(
            ["real-figures.csv", "real-figures.svg", "real-figures.png"].map(|f| a.out.join(f)),
        );
        crate::print_json(&json!({ "files": files, "seconds": seconds, "sets": sets }));
    } else {
        let text = real::markdown(&reports, &command);
        crate::outln!("{}", text.strip_suffix('\n').unwrap_or(&text));
    }
    Ok(())
}

/// A corpus of `path`'s scenes, with the categories under `category`.
fn read_corpus(path: &Path, category: &str) -> Result<cinet_lda::Corpus> {
    let mut c = cinet_lda::Corpus::new();
    for (labels, c_) in read_categories(path, "objects", category)? {
        c.push_labels(&labels, c_);
    }
    Ok(c)
}

fn run_like(a: crate::args::LikeArgs) -> Result<()> {
    use cinet_experiments::like::{self, LikeParams};
    let start = Instant::now();
    let sets = vec![
        (
            "sun".to_owned(),
            read_corpus(&a.data.join("sunrgbd/scenes.jsonl"), "scene_type")?,
            a.sun_contexts,
        ),
        (
            "ai2".to_owned(),
            read_corpus(&a.data.join("ai2thor/floorplans.jsonl"), "room_type")?,
            a.ai2_contexts,
        ),
    ];
    let reports = like::run(&LikeParams { sets, sweeps: a.sweeps, seed: a.seed }, &progress)?;
    create_dir(&a.out)?;
    let command: Vec<String> = std::env::args().collect();
    let command = format!("cinet {}", command[1..].join(" "));
    let md = a.out.join("like.md");
    write(&md, &like::markdown(&reports, &command))?;
    write_figure(&like::figure(&reports), &a.out, "like", a.json, start)?;
    if !a.json {
        let text = like::markdown(&reports, &command);
        crate::outln!("{}", text.strip_suffix('\n').unwrap_or(&text));
    }
    Ok(())
}

fn run_krecovery(k: Krecovery) -> Result<()> {
    use cinet_experiments::krecovery::{self, KrecoveryParams};
    let a = k.args;
    let start = Instant::now();
    let like = if a.like.as_os_str() == "none" {
        if a.kinds.contains(&krecovery::Kind::Calibrated) {
            eprintln!("cinet: note: --like none: the calibrated worlds are left out");
        }
        None
    } else {
        Some(read_corpus(&a.like, "scene_type")?)
    };
    let params = KrecoveryParams {
        net: k.net,
        truths: a.truths,
        seeds: a.seeds,
        scenes: a.scenes,
        kmax: a.kmax,
        kinds: a.kinds,
        like,
        counters: a.counters,
        ..KrecoveryParams::default()
    };
    let r = krecovery::run(&params, &progress)?;
    create_dir(&a.out)?;
    let command: Vec<String> = std::env::args().collect();
    let command = format!("cinet {}", command[1..].join(" "));
    let md = r.markdown(&command);
    write(&a.out.join("krecovery.md"), &md)?;
    write(&a.out.join("krecovery.csv"), &r.csv())?;
    let f = r.figure();
    write(&a.out.join("krecovery-figure.csv"), &f.data.csv())?;
    plot::write_panels(&f.panels, f.columns, &a.out.join("krecovery"))?;
    eprintln!("cinet: wrote krecovery.md, .csv, .svg and .png in {}", a.out.display());
    if a.json {
        let files: Vec<_> =
            ["md", "csv", "svg", "png"].map(|e| a.out.join(format!("krecovery.{e}"))).into();
        let seconds = start.elapsed().as_secs_f64();
        crate::print_json(&json!({ "files": files, "seconds": seconds }));
    } else {
        crate::outln!("{}", md.strip_suffix('\n').unwrap_or(&md));
    }
    Ok(())
}
