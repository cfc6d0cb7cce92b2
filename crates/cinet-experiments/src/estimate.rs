//! `reproduce estimate`: the number of contexts each decider finds on worlds
//! the network never saw: the networks, both metrics and both rules, the
//! rules' thresholds tuned on other worlds of the same kind first. Two kinds
//! of corpus: the paper's defaults and presence-only scenes of Poisson(12)
//! objects.
//!
//! For: the protocol, the per-world answers (CSV) and the summary (Markdown).
//! Not for: estimating k of a user's corpus (`cinet::online::estimate`), or
//! the stop rules themselves ([`crate::sweep::choose_with`]).

use std::fmt::Write as _;
use std::time::Instant;

use cinet::net::IncrementNet;

use crate::sweep::{choose_with, Choices, SweepPoint, EPSILON_GRID, SPLIT_GRID, TAU_H_GRID};
use crate::table::Table;
use crate::worlds::sweeps;
use crate::{Progress, Result};

/// Settings of the experiment.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `nets` | the default network, named `cinet` | networks to compare, with their names in the report |
/// | `validation` | false | validation worlds (seed indices 200..) instead of the test worlds (0..) |
/// | `seeds` | 2 | worlds at each k = 3..10 (and rule-tuning worlds at each k) |
/// | `big_seeds` | 3 | worlds at k = 15 and 20 |
/// | `scenes` | 1000 | scenes per world |
/// | `kmax` | 30 | every model is grown to this many contexts |
#[derive(Debug, Clone)]
pub struct EstimateParams {
    /// The networks, each with its name.
    pub nets: Vec<(String, IncrementNet)>,
    /// Validation worlds instead of test worlds.
    pub validation: bool,
    /// Worlds at each k = 3..10.
    pub seeds: usize,
    /// Worlds at k = 15 and 20.
    pub big_seeds: usize,
    /// Scenes per world.
    pub scenes: usize,
    /// Contexts every model is grown to.
    pub kmax: usize,
}

impl Default for EstimateParams {
    fn default() -> Self {
        EstimateParams {
            nets: vec![("cinet".into(), cinet::net::default_net())],
            validation: false,
            seeds: 2,
            big_seeds: 3,
            scenes: 1000,
            kmax: 30,
        }
    }
}

/// One corpus kind's results.
#[derive(Debug, Clone)]
struct Section {
    /// What the worlds are like, as the heading says it.
    kind: &'static str,
    /// Worlds the rules were tuned on.
    tuned_on: usize,
    /// The tuned threshold of rule (A).
    tau_h: f64,
    /// The tuned entropy drop of rule (B).
    epsilon: f64,
    /// The tuned threshold of `rule-split`.
    split_tau: f64,
    /// One row per method: exact, MAE, answers at k = 15 and 20.
    summary: Table,
}

/// What the experiment found.
#[derive(Debug, Clone)]
pub struct Estimate {
    validation: bool,
    scenes: usize,
    kmax: usize,
    sections: Vec<Section>,
    /// corpus, k, world, method, contexts.
    answers: Table,
    /// Wall-clock seconds of the whole experiment.
    pub seconds: f64,
}

/// Reads one method's answer from a sweep's choices.
type Pick = fn(&Choices) -> usize;
/// [`Pick`] for methods that carry state (which network).
type Method = Box<dyn Fn(&Choices) -> usize>;

/// Runs the experiment; `progress` hears of each world swept.
pub fn run(p: &EstimateParams, progress: Progress) -> Result<Estimate> {
    let start = Instant::now();
    let nets: Vec<IncrementNet> = p.nets.iter().map(|(_, n)| n.clone()).collect();
    // Test worlds have seed indices 0.., rule-tuning worlds 100..; with
    // validation, 200.. and 300.., for choosing a network without the test worlds.
    let base = if p.validation { 200 } else { 0 };
    let mut jobs = vec![];
    for k in 3..=10 {
        jobs.extend((0..p.seeds).map(|s| (k, base + s)));
    }
    for k in [15, 20] {
        jobs.extend((0..p.big_seeds).map(|s| (k, base + s)));
    }
    let mut answers = Table::new(["corpus", "k", "world", "method", "contexts"]);
    let mut sections = vec![];
    for presence in [false, true] {
        let kind = if presence {
            "presence-only, Poisson(12) objects per scene"
        } else {
            "paper defaults, 100 objects per scene"
        };
        // The rules' thresholds are tuned on other worlds of the same kind.
        let tuning_jobs: Vec<(usize, usize)> =
            (3..=10).flat_map(|k| (0..p.seeds).map(move |s| (k, base + 100 + s))).collect();
        let tuning = sweeps(&tuning_jobs, p.scenes, presence, &|k| k + 5, &nets, progress)?;
        let (tau, epsilon, split_tau) = tune(&tuning_jobs, &tuning);
        let all = sweeps(&jobs, p.scenes, presence, &|_| p.kmax, &nets, progress)?;
        let choices: Vec<Choices> =
            all.iter().map(|p| choose_with(p, 0.5, tau, epsilon, split_tau)).collect();
        let methods = methods(&p.nets);
        let corpus = if presence { "presence" } else { "paper" };
        for (&(k, s), c) in jobs.iter().zip(&choices) {
            for (name, f) in &methods {
                answers.push([
                    corpus.to_string(),
                    k.to_string(),
                    s.to_string(),
                    name.clone(),
                    f(c).to_string(),
                ]);
            }
        }
        sections.push(Section {
            kind,
            tuned_on: tuning_jobs.len(),
            tau_h: TAU_H_GRID[tau],
            epsilon,
            split_tau,
            summary: summary(&methods, &jobs, &choices),
        });
    }
    Ok(Estimate {
        validation: p.validation,
        scenes: p.scenes,
        kmax: p.kmax,
        sections,
        answers,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The methods compared, with their names: each network, then the metrics
/// and the rules.
fn methods(nets: &[(String, IncrementNet)]) -> Vec<(String, Method)> {
    let mut methods: Vec<(String, Method)> = vec![];
    for (i, (name, _)) in nets.iter().enumerate() {
        methods.push((name.clone(), Box::new(move |c: &Choices| c.cinet[i])));
    }
    let pick: [(&str, Pick); 5] = [
        ("rule-split", |c| c.rule_split),
        ("metric:caojuan2009", |c| c.cao_juan),
        ("metric:deveaud2014", |c| c.deveaud),
        ("rule-ambiguity", |c| c.rule_ambiguity),
        ("rule-entropy", |c| c.rule_entropy),
    ];
    for (name, f) in pick {
        methods.push((name.to_string(), Box::new(f)));
    }
    methods
}

/// Each method's exact share and mean absolute error over the worlds with
/// k <= 10, and its answers at k = 15 and k = 20.
fn summary(methods: &[(String, Method)], jobs: &[(usize, usize)], choices: &[Choices]) -> Table {
    let mut t = Table::new([
        "method",
        "exact, k = 3..10",
        "MAE, k = 3..10",
        "answers at k = 15",
        "answers at k = 20",
    ]);
    for (name, f) in methods {
        let small: Vec<(usize, usize)> = jobs
            .iter()
            .zip(choices)
            .filter(|((k, _), _)| *k <= 10)
            .map(|(&(k, _), c)| (k, f(c)))
            .collect();
        let exact = small.iter().filter(|(k, e)| k == e).count();
        let mae = small.iter().map(|(k, e)| k.abs_diff(*e) as f64).sum::<f64>()
            / small.len().max(1) as f64;
        let at = |kk: usize| {
            jobs.iter()
                .zip(choices)
                .filter(|((k, _), _)| *k == kk)
                .map(|(_, c)| f(c).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        t.push([
            name.clone(),
            format!("{exact}/{}", small.len()),
            format!("{mae:.2}"),
            at(15),
            at(20),
        ]);
    }
    t
}

/// The rule thresholds (index into `TAU_H_GRID`, epsilon, split threshold)
/// with the most exact answers on the tuning sweeps; ties to the first on the grid.
fn tune(jobs: &[(usize, usize)], sweeps: &[Vec<SweepPoint>]) -> (usize, f64, f64) {
    let exact = |f: &dyn Fn(&[SweepPoint]) -> usize| {
        jobs.iter().zip(sweeps).filter(|((k, _), p)| f(p) == *k).count()
    };
    let tau = (0..TAU_H_GRID.len())
        .max_by_key(|&t| {
            (exact(&|p| choose_with(p, 0.5, t, 0.0, 0.0).rule_ambiguity), std::cmp::Reverse(t))
        })
        .expect("a grid");
    let eps = EPSILON_GRID
        .iter()
        .enumerate()
        .max_by_key(|&(i, &e)| {
            (exact(&|p| choose_with(p, 0.5, 0, e, 0.0).rule_entropy), std::cmp::Reverse(i))
        })
        .map(|(_, &e)| e)
        .expect("a grid");
    let split = SPLIT_GRID
        .iter()
        .enumerate()
        .max_by_key(|&(i, &t)| {
            (exact(&|p| choose_with(p, 0.5, 0, 0.0, t).rule_split), std::cmp::Reverse(i))
        })
        .map(|(_, &t)| t)
        .expect("a grid");
    (tau, eps, split)
}

impl Estimate {
    /// The summary in Markdown; `command` (as a user would type it) and the
    /// run's wall-clock time end it.
    pub fn markdown(&self, command: &str) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# The number of contexts each method finds\n");
        let _ = writeln!(md, "{} worlds the network never saw, {} scenes each; every method reads the same models, grown from 1 to {} contexts by splitting (one sweep per world). Exact: share of worlds where the method's k equals the truth; MAE: mean absolute error.\n", if self.validation { "Validation" } else { "Test" }, self.scenes, self.kmax);
        for s in &self.sections {
            let _ = writeln!(md, "## {}\n", s.kind);
            let _ = writeln!(
                md,
                "Rule thresholds tuned on {} other worlds of this kind (k = 3..10): rule-ambiguity tau_H = {}, rule-entropy epsilon = {} nats, rule-split threshold = {} nats per token.\n",
                s.tuned_on, s.tau_h, s.epsilon, s.split_tau
            );
            let _ = writeln!(md, "{}", s.summary.markdown());
        }
        let _ = writeln!(md, "Command: `{command}` ({:.0} s on this project's 2-core machine). Per-world answers: `estimate.csv`.", self.seconds);
        md
    }

    /// Every method's answer on every world: corpus, k, world, method, contexts.
    pub fn csv(&self) -> String {
        self.answers.csv()
    }
}
