//! `reproduce krecovery`: the number of contexts every decider finds on
//! corpora of known k (2 to 30, three worlds each) of three kinds: the
//! paper's dense scenes, presence-only scenes of about 12 objects, and
//! worlds calibrated to real detections (`cinet_lda::calibrate`). Every
//! decider runs as a user gets it: the rules at their defaults (not tuned,
//! unlike `reproduce estimate`), each metric over the same model grown from 1
//! to KMAX contexts, and the whole-corpus counters (`hdp`, `irbm`, `dibm`,
//! `metric:perplexity`, `heldout`) through `cinet::online::estimate`, as
//! `cinet estimate --policy NAME` runs them.
//!
//! For: the protocol, the per-corpus answers and times (CSV), the summary
//! (Markdown) and the figure. Not for: the deciders themselves (`cinet`).

use std::fmt::Write as _;
use std::time::Instant;

use cinet::context_model::ContextModelParams;
use cinet::net::IncrementNet;
use cinet::online;
use cinet::policy::PolicySpec;
use cinet_lda::calibrate::calibrate;
use cinet_lda::Corpus;
use rayon::prelude::*;

use crate::plot::{Plot, Series};
use crate::sweep::{choose, sweep, Choices};
use crate::table::Table;
use crate::worlds::world;
use crate::{Figure, Progress, Result};

/// A kind of corpus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The paper's generator: 100 objects a scene, counted.
    Paper,
    /// The paper's generator, presence-only scenes of Poisson(12) objects.
    Presence,
    /// Worlds calibrated to real detections (`cinet synth --like`).
    Calibrated,
}

impl std::str::FromStr for Kind {
    type Err = String;

    fn from_str(name: &str) -> std::result::Result<Kind, String> {
        [Kind::Paper, Kind::Presence, Kind::Calibrated]
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| format!("unknown kind {name:?}: paper, presence or calibrated"))
    }
}

impl Kind {
    /// The kind's name in the CSV (and on the command line).
    pub fn name(self) -> &'static str {
        match self {
            Kind::Paper => "paper",
            Kind::Presence => "presence",
            Kind::Calibrated => "calibrated",
        }
    }

    /// What the kind is, as a heading says it.
    fn heading(self) -> &'static str {
        match self {
            Kind::Paper => "The paper's dense scenes (100 objects a scene, counted)",
            Kind::Presence => "Presence-only scenes (Poisson(12) objects, each once)",
            Kind::Calibrated => "Worlds calibrated to SUN RGB-D (cinet synth --like)",
        }
    }
}

/// Settings of the experiment.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `net` | the default network | the `cinet` policy's network |
/// | `truths` | 2, 3, 5, 7, 10, 15, 20, 30 | the true numbers of contexts |
/// | `seeds` | 3 | worlds at each k and kind |
/// | `scenes` | 1000 | scenes per world |
/// | `kmax` | 40 | every walk goes up to this many contexts (metrics pick within 1..=kmax) |
/// | `kinds` | all three | the kinds of corpus measured (the calibrated one only with `like`) |
/// | `like` | none | the real scenes the calibrated worlds are fitted to; none: that kind is left out |
/// | `like_sweeps` | 300 | sweeps of each calibration fit |
/// | `counters` | hdp, irbm, dibm, metric:perplexity | the deciders run on their own through `estimate` |
#[derive(Debug, Clone)]
pub struct KrecoveryParams {
    /// The `cinet` policy's network.
    pub net: IncrementNet,
    /// True numbers of contexts.
    pub truths: Vec<usize>,
    /// Worlds at each k and kind.
    pub seeds: usize,
    /// Scenes per world.
    pub scenes: usize,
    /// Walks go up to this many contexts.
    pub kmax: usize,
    /// The kinds of corpus measured.
    pub kinds: Vec<Kind>,
    /// Real scenes for the calibrated worlds.
    pub like: Option<Corpus>,
    /// Sweeps of each calibration fit.
    pub like_sweeps: usize,
    /// Deciders run on their own, through `cinet::online::estimate`.
    pub counters: Vec<PolicySpec>,
}

impl Default for KrecoveryParams {
    fn default() -> Self {
        KrecoveryParams {
            net: cinet::net::default_net(),
            truths: vec![2, 3, 5, 7, 10, 15, 20, 30],
            seeds: 3,
            scenes: 1000,
            kmax: 40,
            kinds: vec![Kind::Paper, Kind::Presence, Kind::Calibrated],
            like: None,
            like_sweeps: 300,
            counters: ["hdp", "irbm", "dibm", "metric:perplexity"]
                .map(|n| n.parse().expect("known policy names"))
                .into(),
        }
    }
}

/// How a walker reads its answer from a walk's choices.
type Read = fn(&Choices) -> usize;

/// The deciders that read the walk, by name, and how each reads its choices.
const WALKERS: [(&str, Read); 8] = [
    ("cinet", |c| c.cinet[0]),
    ("rule-split", |c| c.rule_split),
    ("rule-ambiguity", |c| c.rule_ambiguity),
    ("rule-entropy", |c| c.rule_entropy),
    ("metric:caojuan2009", |c| c.cao_juan),
    ("metric:deveaud2014", |c| c.deveaud),
    ("metric:griffiths2004", |c| c.griffiths),
    ("metric:arun2010", |c| c.arun),
];

/// One decider's answer on one corpus.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// The kind of corpus.
    pub kind: Kind,
    /// The true k.
    pub k: usize,
    /// The world's seed index.
    pub world: usize,
    /// The decider.
    pub method: String,
    /// The contexts it found.
    pub contexts: usize,
    /// Its seconds on this corpus (for the walkers, the one walk they share).
    pub seconds: f64,
}

/// What the experiment found.
#[derive(Debug, Clone)]
pub struct Krecovery {
    /// Every answer, kind by kind, corpus by corpus.
    pub answers: Vec<Answer>,
    /// The deciders, in report order.
    pub methods: Vec<String>,
    /// The kinds measured.
    pub kinds: Vec<Kind>,
    /// The true numbers of contexts.
    pub truths: Vec<usize>,
    /// Worlds at each k and kind.
    pub seeds: usize,
    /// Scenes per world.
    pub scenes: usize,
    /// The walks' limit.
    pub kmax: usize,
    /// Wall-clock seconds of the whole experiment.
    pub seconds: f64,
}

/// Runs the experiment, two corpora at a time; `progress` hears of each corpus.
///
/// # Errors
/// No kind of corpus left to measure, a world that cannot be sampled or a
/// decider that fails on it.
pub fn run(p: &KrecoveryParams, progress: Progress) -> Result<Krecovery> {
    let start = Instant::now();
    let mut kinds = p.kinds.clone();
    kinds.retain(|&k| k != Kind::Calibrated || p.like.is_some());
    if kinds.is_empty() {
        return Err("no kind of corpus to measure (the calibrated one needs real scenes)"
            .to_string()
            .into());
    }
    // One calibration per k, shared by its worlds.
    let mut calibrations = vec![];
    if let (Some(real), true) = (&p.like, kinds.contains(&Kind::Calibrated)) {
        for &k in &p.truths {
            calibrations.push(calibrate(real, k, p.like_sweeps, 0)?);
            progress(&format!("calibrated {k} contexts to the real scenes"));
        }
    }
    let mut jobs = vec![];
    for &kind in &kinds {
        for (i, &k) in p.truths.iter().enumerate() {
            jobs.extend((0..p.seeds).map(|s| (kind, i, k, s)));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    let answers: Vec<Vec<Answer>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(kind, i, k, s)| {
                let corpus = match kind {
                    Kind::Paper => world(k, s, p.scenes, false)?.corpus,
                    Kind::Presence => world(k, s, p.scenes, true)?.corpus,
                    Kind::Calibrated => {
                        let seed = 9_700_000 + 1_000 * k as u64 + s as u64;
                        calibrations[i].sample(p.scenes, seed)?.corpus
                    }
                };
                let found = answers(&corpus, p)?;
                progress(&format!("k = {k}, {} world {s}", kind.name()));
                Ok(found
                    .into_iter()
                    .map(|(method, contexts, seconds)| Answer {
                        kind,
                        k,
                        world: s,
                        method,
                        contexts,
                        seconds,
                    })
                    .collect())
            })
            .collect::<Result<_>>()
    })?;
    let mut methods: Vec<String> = WALKERS.iter().map(|(n, _)| n.to_string()).collect();
    methods.extend(p.counters.iter().map(|c| c.to_string()));
    Ok(Krecovery {
        answers: answers.into_iter().flatten().collect(),
        methods,
        kinds,
        truths: p.truths.clone(),
        seeds: p.seeds,
        scenes: p.scenes,
        kmax: p.kmax,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Every decider's (name, contexts, seconds) on `corpus`.
fn answers(corpus: &Corpus, p: &KrecoveryParams) -> Result<Vec<(String, usize, f64)>> {
    let params = ContextModelParams::default();
    let t = Instant::now();
    let points = sweep(corpus, params.clone(), std::slice::from_ref(&p.net), p.kmax)?;
    let walk = t.elapsed().as_secs_f64();
    let choices = choose(&points, 0.5);
    let mut out: Vec<(String, usize, f64)> =
        WALKERS.iter().map(|(name, f)| (name.to_string(), f(&choices), walk)).collect();
    for &spec in &p.counters {
        let t = Instant::now();
        let mut decider = spec.build(Some(p.net.clone()), 0.5)?;
        let e = online::estimate(corpus, params.clone(), &mut decider, Some(p.kmax))?;
        out.push((spec.to_string(), e.contexts, t.elapsed().as_secs_f64()));
    }
    Ok(out)
}

impl Krecovery {
    /// The answers of `method` on corpora of `kind`, as (true k, found).
    fn found(&self, kind: Kind, method: &str) -> Vec<(usize, usize)> {
        self.answers
            .iter()
            .filter(|a| a.kind == kind && a.method == method)
            .map(|a| (a.k, a.contexts))
            .collect()
    }

    /// The share of exact answers and the mean absolute error of `method` on `kind`.
    pub fn score(&self, kind: Kind, method: &str) -> (usize, usize, f64) {
        let found = self.found(kind, method);
        let exact = found.iter().filter(|(k, f)| k == f).count();
        let mae = found.iter().map(|(k, f)| k.abs_diff(*f) as f64).sum::<f64>()
            / found.len().max(1) as f64;
        (exact, found.len(), mae)
    }

    /// One table per kind: each decider's exact answers, mean absolute
    /// error, its answers at every k and its median seconds per corpus.
    pub fn markdown(&self, command: &str) -> String {
        let mut md = String::new();
        let _ = writeln!(md, "# The number of contexts each decider finds (k recovery)\n");
        let _ = writeln!(
            md,
            "{} worlds of each kind at each k, {} scenes each, never seen by the network; every walk goes up to {} contexts. The rules run at their defaults, as a user gets them (`reproduce estimate` tunes them on other worlds first). The walkers (cinet, the rules and the four metrics of a model) read one model grown from 1 to {} contexts, so they share its seconds; the others run as `cinet estimate --policy NAME` does. Exact: answers equal to the truth; MAE: mean absolute error.\n",
            self.seeds, self.scenes, self.kmax, self.kmax
        );
        for &kind in &self.kinds {
            let _ = writeln!(md, "## {}\n", kind.heading());
            let mut header = vec!["method".to_string(), "exact".into(), "MAE".into()];
            header.extend(self.truths.iter().map(|k| format!("k = {k}")));
            header.push("s per corpus (median)".into());
            let mut t = Table::new(header);
            let best = self.methods.iter().map(|m| self.score(kind, m).0).max().unwrap_or(0);
            for m in &self.methods {
                let (exact, n, mae) = self.score(kind, m);
                let mark = if exact == best { " (best)" } else { "" };
                let mut row = vec![m.clone(), format!("{exact}/{n}{mark}"), format!("{mae:.2}")];
                for &k in &self.truths {
                    let at: Vec<String> = self
                        .found(kind, m)
                        .into_iter()
                        .filter(|(kk, _)| *kk == k)
                        .map(|(_, f)| f.to_string())
                        .collect();
                    row.push(at.join(", "));
                }
                let mut secs: Vec<f64> = self
                    .answers
                    .iter()
                    .filter(|a| a.kind == kind && a.method == *m)
                    .map(|a| a.seconds)
                    .collect();
                secs.sort_by(f64::total_cmp);
                row.push(secs.get(secs.len() / 2).map_or("-".into(), |s| format!("{s:.1}")));
                t.push(row);
            }
            let _ = writeln!(md, "{}", t.markdown());
        }
        let _ = writeln!(
            md,
            "Command: `{command}` ({:.0} s on this project's 2-core machine, two corpora at a time). Per-corpus answers and seconds: `krecovery.csv`; the figure: `krecovery.png`.",
            self.seconds
        );
        md
    }

    /// Every answer: kind, k, world, method, contexts, seconds.
    pub fn csv(&self) -> String {
        let mut t = Table::new(["kind", "k", "world", "method", "contexts", "seconds"]);
        for a in &self.answers {
            t.push([
                a.kind.name().to_string(),
                a.k.to_string(),
                a.world.to_string(),
                a.method.clone(),
                a.contexts.to_string(),
                format!("{:.3}", a.seconds),
            ]);
        }
        t.csv()
    }

    /// One panel per kind: each decider's mean answer against the true k,
    /// the truth as a line of its own.
    pub fn figure(&self) -> Figure {
        let mut data = Table::new(["kind", "method", "k", "mean contexts found"]);
        let mut panels = vec![];
        for &kind in &self.kinds {
            let truth = Series {
                name: "truth".into(),
                points: self.truths.iter().map(|&k| (k as f64, k as f64)).collect(),
                band: vec![],
            };
            let mut series = vec![truth];
            for m in &self.methods {
                let found = self.found(kind, m);
                let points: Vec<(f64, f64)> = self
                    .truths
                    .iter()
                    .map(|&k| {
                        let at: Vec<f64> = found
                            .iter()
                            .filter(|(kk, _)| *kk == k)
                            .map(|&(_, f)| f as f64)
                            .collect();
                        (k as f64, at.iter().sum::<f64>() / at.len().max(1) as f64)
                    })
                    .collect();
                for &(k, f) in &points {
                    data.push([
                        kind.name().to_string(),
                        m.clone(),
                        k.to_string(),
                        format!("{f:.3}"),
                    ]);
                }
                series.push(Series { name: m.clone(), points, band: vec![] });
            }
            panels.push(Plot {
                title: format!("{}: contexts found", kind.name()),
                x_label: "true k".into(),
                y_label: "contexts found (mean of the worlds)".into(),
                series,
                y_range: Some((0.0, self.kmax as f64 + 1.0)),
                x_range: None,
                vlines: vec![],
            });
        }
        Figure { data, panels, columns: self.kinds.len().min(3) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_decider_answers_on_every_corpus_and_the_tables_count_them() {
        let p = KrecoveryParams {
            truths: vec![2, 3],
            seeds: 1,
            scenes: 150,
            kmax: 5,
            counters: ["hdp", "irbm"].map(|n| n.parse().unwrap()).into(),
            ..KrecoveryParams::default()
        };
        let r = run(&p, &|_| {}).unwrap();
        // 2 kinds x 2 truths x 1 world x (8 walkers + 2 counters).
        assert_eq!(r.answers.len(), 2 * 2 * 10);
        assert!(r.answers.iter().all(|a| a.contexts >= 1 && a.seconds >= 0.0));
        let walked = r.answers.iter().filter(|a| WALKERS.iter().any(|w| w.0 == a.method));
        assert!(walked.clone().all(|a| a.contexts <= 5), "{:?}", r.answers);
        assert_eq!(walked.count(), 2 * 2 * 8);
        let (exact, n, mae) = r.score(Kind::Paper, "cinet");
        assert_eq!(n, 2);
        assert_eq!(exact, 2, "the paper's worlds at k = 2 and 3: {:?}", r.answers);
        assert_eq!(mae, 0.0);
        let md = r.markdown("cinet reproduce krecovery");
        assert!(md.contains("| metric:arun2010 |") && md.contains("| hdp |"), "{md}");
        assert_eq!(r.csv().lines().count(), 1 + r.answers.len());
        let f = r.figure();
        assert_eq!(f.panels.len(), 2);
        assert_eq!(f.panels[0].series.len(), 1 + 10);
    }
}
