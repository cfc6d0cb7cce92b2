//! The incremental model's experiments: `reproduce estimate` (the k each
//! decider finds on worlds the network never saw), `reproduce fig4` (the
//! network's p(add) over k0 at several true k) and `reproduce fig5` (system
//! entropy and contexts as scenes arrive, per policy). Each writes CSV and
//! Markdown or plots into its output directory.

use std::fmt::Write as _;
use std::time::Instant;

use anyhow::{anyhow, Result};
use cinet::context_model::{ContextModel, ContextModelParams};
use cinet::net::IncrementNet;
use cinet::online;
use cinet::policy::{self, Decider};
use cinet_experiments::sweep::{choose_with, sweep, Choices, SweepPoint, EPSILON_GRID, TAU_H_GRID};
use cinet_lda::synth::{sample_world, SceneSize, World, WorldParams};
use rayon::prelude::*;

use crate::args::{EstimateExperimentArgs, Fig4Args, Fig5Args};

/// The networks to compare, with their names: the default one when none is given.
fn nets(paths: &[std::path::PathBuf]) -> Result<Vec<(String, IncrementNet)>> {
    if paths.is_empty() {
        return Ok(vec![("cinet".into(), cinet::net::default_net())]);
    }
    paths
        .iter()
        .map(|p| {
            let stem = p.file_stem().map_or("?".into(), |s| s.to_string_lossy().into_owned());
            Ok((format!("cinet ({stem})"), IncrementNet::load(p).map_err(|e| anyhow!(e))?))
        })
        .collect()
}

/// Reads one method's answer from a sweep's choices.
type Pick = fn(&Choices) -> usize;
/// [`Pick`] for methods that carry state (which network).
type Method = Box<dyn Fn(&Choices) -> usize>;

/// The world of true k and seed index `s`, in one of the two corpus kinds.
/// Seeds are 9,000,000 + 1,000 k + s (+ 500 for presence-only): never those
/// of a training set, whose worlds are seeded through `derive_seed`.
fn world(k: usize, s: usize, scenes: usize, presence_only: bool) -> Result<World> {
    let mut p = WorldParams::new(k, scenes);
    p.seed = 9_000_000 + 1_000 * k as u64 + s as u64 + if presence_only { 500 } else { 0 };
    if presence_only {
        p.scene_size = SceneSize::Poisson(12.0);
        p.presence_only = true;
    }
    Ok(sample_world(&p)?)
}

fn net(path: &Option<std::path::PathBuf>) -> Result<IncrementNet> {
    match path {
        Some(p) => IncrementNet::load(p).map_err(|e| anyhow!(e)),
        None => Ok(cinet::net::default_net()),
    }
}

/// Sweeps of many worlds, two at a time (one thread each).
fn sweeps(
    jobs: &[(usize, usize)],
    scenes: usize,
    presence: bool,
    kmax: &(dyn Fn(usize) -> usize + Sync),
    nets: &[IncrementNet],
) -> Result<Vec<Vec<SweepPoint>>> {
    cinet_nn::set_threads(1);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    pool.install(|| {
        jobs.par_iter()
            .map(|&(k, s)| {
                let w = world(k, s, scenes, presence)?;
                let pts = sweep(&w.corpus, ContextModelParams::default(), nets, kmax(k));
                eprintln!("cinet: swept k = {k}, world {s}");
                Ok(pts)
            })
            .collect()
    })
}

pub fn estimate(a: EstimateExperimentArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out)?;
    let start = Instant::now();
    let named = nets(&a.models)?;
    let nets: Vec<IncrementNet> = named.iter().map(|(_, n)| n.clone()).collect();
    // Test worlds have seed indices 0.., rule-tuning worlds 100..; with
    // --validation, 200.. and 300.., for choosing a network without the test worlds.
    let base = if a.validation { 200 } else { 0 };
    let mut jobs = vec![];
    for k in 3..=10 {
        jobs.extend((0..a.seeds).map(|s| (k, base + s)));
    }
    for k in [15, 20] {
        jobs.extend((0..a.big_seeds).map(|s| (k, base + s)));
    }
    let mut csv = String::from("corpus,k,world,method,contexts\n");
    let mut md = String::new();
    let _ = writeln!(md, "# The number of contexts each method finds\n");
    let _ = writeln!(md, "{} worlds the network never saw, {} scenes each; every method reads the same models, grown from 1 to {} contexts by splitting (one sweep per world). Exact: share of worlds where the method's k equals the truth; MAE: mean absolute error.\n", if a.validation { "Validation" } else { "Test" }, a.scenes, a.kmax);
    for presence in [false, true] {
        let kind = if presence {
            "presence-only, Poisson(12) objects per scene"
        } else {
            "paper defaults, 100 objects per scene"
        };
        // The rules' thresholds are tuned on other worlds of the same kind.
        let tuning_jobs: Vec<(usize, usize)> =
            (3..=10).flat_map(|k| (0..a.seeds).map(move |s| (k, base + 100 + s))).collect();
        let tuning = sweeps(&tuning_jobs, a.scenes, presence, &|k| k + 5, &nets)?;
        let (tau, epsilon) = tune(&tuning_jobs, &tuning);
        let all = sweeps(&jobs, a.scenes, presence, &|_| a.kmax, &nets)?;
        let choices: Vec<Choices> = all.iter().map(|p| choose_with(p, 0.5, tau, epsilon)).collect();
        let mut methods: Vec<(String, Method)> = vec![];
        for (i, (name, _)) in named.iter().enumerate() {
            methods.push((name.clone(), Box::new(move |c: &Choices| c.cinet[i])));
        }
        let pick: [(&str, Pick); 4] = [
            ("metric:caojuan2009", |c| c.cao_juan),
            ("metric:deveaud2014", |c| c.deveaud),
            ("rule-ambiguity", |c| c.rule_ambiguity),
            ("rule-entropy", |c| c.rule_entropy),
        ];
        for (name, f) in pick {
            methods.push((name.to_string(), Box::new(f)));
        }
        let corpus = if presence { "presence" } else { "paper" };
        for (&(k, s), c) in jobs.iter().zip(&choices) {
            for (name, f) in &methods {
                let _ = writeln!(csv, "{corpus},{k},{s},{name},{}", f(c));
            }
        }
        let _ = writeln!(md, "## {kind}\n");
        let _ = writeln!(
            md,
            "Rule thresholds tuned on {} other worlds of this kind (k = 3..10): rule-ambiguity tau_H = {}, rule-entropy epsilon = {} nats.\n",
            tuning_jobs.len(),
            TAU_H_GRID[tau],
            epsilon
        );
        let _ = writeln!(md, "| method | exact, k = 3..10 | MAE, k = 3..10 | answers at k = 15 | answers at k = 20 |");
        let _ = writeln!(md, "|---|---|---|---|---|");
        for (name, f) in &methods {
            let small: Vec<(usize, usize)> = jobs
                .iter()
                .zip(&choices)
                .filter(|((k, _), _)| *k <= 10)
                .map(|(&(k, _), c)| (k, f(c)))
                .collect();
            let exact = small.iter().filter(|(k, e)| k == e).count();
            let mae = small.iter().map(|(k, e)| k.abs_diff(*e) as f64).sum::<f64>()
                / small.len().max(1) as f64;
            let at = |kk: usize| {
                jobs.iter()
                    .zip(&choices)
                    .filter(|((k, _), _)| *k == kk)
                    .map(|(_, c)| f(c).to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let _ = writeln!(
                md,
                "| {name} | {exact}/{} | {mae:.2} | {} | {} |",
                small.len(),
                at(15),
                at(20)
            );
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "Command: `cinet reproduce estimate{}` ({:.0} s on this project's 2-core machine). Per-world answers: `estimate.csv`.", flags(&a), start.elapsed().as_secs_f64());
    std::fs::write(a.out.join("estimate.csv"), csv)?;
    std::fs::write(a.out.join("estimate.md"), md)?;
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

/// The rule thresholds (index into `TAU_H_GRID`, epsilon) with the most
/// exact answers on the tuning sweeps; ties to the first on the grid.
fn tune(jobs: &[(usize, usize)], sweeps: &[Vec<SweepPoint>]) -> (usize, f64) {
    let exact = |f: &dyn Fn(&[SweepPoint]) -> usize| {
        jobs.iter().zip(sweeps).filter(|((k, _), p)| f(p) == *k).count()
    };
    let tau = (0..TAU_H_GRID.len())
        .max_by_key(|&t| {
            (exact(&|p| choose_with(p, 0.5, t, 0.0).rule_ambiguity), std::cmp::Reverse(t))
        })
        .expect("a grid");
    let eps = EPSILON_GRID
        .iter()
        .enumerate()
        .max_by_key(|&(i, &e)| {
            (exact(&|p| choose_with(p, 0.5, 0, e).rule_entropy), std::cmp::Reverse(i))
        })
        .map(|(_, &e)| e)
        .expect("a grid");
    (tau, eps)
}

pub fn fig4(a: Fig4Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)?;
    let net = net(&a.model)?;
    let nets = [net.clone()];
    let truths = [5usize, 7, 10, 15, 20];
    let jobs: Vec<(usize, usize)> =
        truths.iter().flat_map(|&k| (0..a.worlds).map(move |s| (k, s))).collect();
    let all = sweeps(&jobs, a.scenes, false, &|k| k + 5, &nets)?;
    let mut csv = String::from("k,world,k0,p_increment,entropy\n");
    for (&(k, s), pts) in jobs.iter().zip(&all) {
        for p in pts {
            let _ = writeln!(csv, "{k},{s},{},{:.6},{:.6}", p.contexts, p.p_cinet[0], p.entropy);
        }
    }
    std::fs::write(a.out.join("fig4.csv"), csv)?;
    let mut panels = vec![];
    for &k in &truths {
        let runs: Vec<&Vec<SweepPoint>> =
            jobs.iter().zip(&all).filter(|((kk, _), _)| *kk == k).map(|(_, p)| p).collect();
        let mut points = vec![];
        let mut band = vec![];
        for k0 in 1..=k + 5 {
            let ps: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.iter().find(|p| p.contexts == k0))
                .map(|p| p.p_cinet[0])
                .collect();
            if ps.is_empty() {
                continue;
            }
            let mean = ps.iter().sum::<f64>() / ps.len() as f64;
            let (lo, hi) = ps.iter().fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
            points.push((k0 as f64, mean));
            band.push((k0 as f64, lo, hi));
        }
        panels.push(cinet_experiments::plot::Plot {
            title: format!("true k = {k} ({} worlds; mean, min-max)", runs.len()),
            x_label: "contexts in the model (k0)".into(),
            y_label: "p(add a context)".into(),
            series: vec![cinet_experiments::plot::Series { name: "cinet".into(), points, band }],
            y_range: Some((0.0, 1.0)),
            x_range: Some((1.0, (k + 5) as f64)),
            vlines: vec![(k as f64, "true k".into())],
        });
    }
    cinet_experiments::plot::write_panels(&panels, 3, &a.out.join("fig4"))?;
    eprintln!("cinet: wrote fig4.csv, fig4.svg and fig4.png in {}", a.out.display());
    Ok(())
}

pub fn fig5(a: Fig5Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)?;
    let net = net(&a.model)?;
    let mut csv = String::from("k,policy,scene,contexts,entropy\n");
    let mut panels = vec![];
    for &k in &a.truths {
        let w = world(k, 0, a.scenes, false)?;
        let labels: Vec<Vec<String>> = w
            .corpus
            .scenes
            .iter()
            .map(|s| s.objects.iter().map(|&o| w.corpus.vocabulary.label(o).to_string()).collect())
            .collect();
        // cinet last, so its line is drawn over fixed:k where the two coincide.
        let names = [
            format!("fixed:{k}"),
            "rule-ambiguity".into(),
            "rule-entropy".into(),
            "cinet".to_string(),
        ];
        let runs: Vec<Result<Vec<online::Step>>> = names
            .par_iter()
            .map(|name| {
                let Decider::Policy(mut p) =
                    policy::parse(name, Some(net.clone()), 0.5).map_err(|e| anyhow!(e))?
                else {
                    unreachable!("fig5 runs policies only")
                };
                let mut m = ContextModel::new(ContextModelParams::default());
                let steps = labels
                    .iter()
                    .enumerate()
                    .map(|(i, l)| {
                        online::step(
                            &mut m,
                            l,
                            p.as_mut(),
                            i + 1 >= a.warmup && (i + 1) % a.decide_every == 0,
                        )
                    })
                    .collect();
                eprintln!("cinet: ran {name} on the k = {k} world");
                Ok(steps)
            })
            .collect();
        let mut entropy = vec![];
        let mut contexts = vec![];
        for (name, run) in names.iter().zip(runs) {
            let run = run?;
            for s in &run {
                let _ = writeln!(csv, "{k},{name},{},{},{:.6}", s.scene, s.contexts, s.entropy);
            }
            entropy.push(cinet_experiments::plot::Series {
                name: name.clone(),
                points: run.iter().map(|s| (s.scene as f64, s.entropy)).collect(),
                band: vec![],
            });
            contexts.push(cinet_experiments::plot::Series {
                name: name.clone(),
                points: run.iter().map(|s| (s.scene as f64, s.contexts as f64)).collect(),
                band: vec![],
            });
        }
        let plot = |title: String, y: &str, series| cinet_experiments::plot::Plot {
            title,
            x_label: "scenes seen".into(),
            y_label: y.into(),
            series,
            y_range: None,
            x_range: None,
            vlines: vec![],
        };
        panels.push(plot(
            format!("system entropy, true k = {k}"),
            "H = 0.9 H(o|c) + 0.1 H(c|s) (nats)",
            entropy,
        ));
        panels.push(plot(format!("contexts, true k = {k}"), "contexts", contexts));
    }
    std::fs::write(a.out.join("fig5.csv"), csv)?;
    cinet_experiments::plot::write_panels(&panels, 2, &a.out.join("fig5"))?;
    eprintln!("cinet: wrote fig5.csv, fig5.svg and fig5.png in {}", a.out.display());
    Ok(())
}
