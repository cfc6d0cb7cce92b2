//! The `reproduce reasoning` experiment: fit on a training split, then on the
//! same test trials measure missing-object top-1/5/10, out-of-context
//! detection and scene category from theta, for LDA and the baselines; and
//! its report (Markdown, CSV). Owns the protocol; reading files is the CLI's.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::time::Instant;

use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{deveaud_2014, Corpus, LdaModel, LdaParams, Vocabulary};

use cinet::context_model::ContextModelParams;
use cinet::policy::{CinetPolicy, Decider};
use cinet::reasoning::outlier::argmin;
use cinet::reasoning::{distinct, FoldInMethod, Reasoner};

use baselines::{Cooccurrence, Popularity};

pub mod baselines;

/// One scene of a data set: its labels and its category, if it has a usable one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabeledScene {
    /// Object labels.
    pub labels: Vec<String>,
    /// Category; `None` for an empty one or `idk` (left out of the category task).
    pub category: Option<String>,
}

/// A data set split into training and test scenes.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Name for the report.
    pub name: String,
    /// How the split was made, for the report.
    pub split: String,
    /// Scenes to fit on.
    pub train: Vec<LabeledScene>,
    /// Scenes to evaluate on.
    pub test: Vec<LabeledScene>,
}

impl Dataset {
    /// Splits `scenes` (labels, category, split tag). If every scene's tag
    /// is `train` or `test` that split is used (SUN RGB-D's official one);
    /// otherwise a seeded stratified split puts `round(n / 3)` of each
    /// category's n scenes in test. Categories `""` and `idk` become `None`.
    pub fn split(
        name: &str,
        scenes: Vec<(Vec<String>, Option<String>, Option<String>)>,
        seed: u64,
    ) -> Dataset {
        let official = !scenes.is_empty()
            && scenes.iter().all(|s| matches!(s.2.as_deref(), Some("train" | "test")));
        let clean = |c: Option<String>| c.filter(|c| !c.is_empty() && c != "idk");
        let mut d =
            Dataset { name: name.into(), split: String::new(), train: vec![], test: vec![] };
        if official {
            d.split = "official split (the `split` field: fit on train, evaluate on test)".into();
            for (labels, c, s) in scenes {
                let scene = LabeledScene { labels, category: clean(c) };
                if s.as_deref() == Some("test") {
                    d.test.push(scene)
                } else {
                    d.train.push(scene)
                }
            }
            return d;
        }
        d.split = format!(
            "no official split: seeded stratified split (seed {seed}), a third of each category in test"
        );
        let mut by_cat: BTreeMap<Option<String>, Vec<Vec<String>>> = BTreeMap::new();
        for (labels, c, _) in scenes {
            by_cat.entry(clean(c)).or_default().push(labels);
        }
        let mut rng = Rng::new(seed);
        for (cat, mut group) in by_cat {
            shuffle(&mut group, &mut rng);
            let n_test = (group.len() as f64 / 3.0).round() as usize;
            for (i, labels) in group.into_iter().enumerate() {
                let scene = LabeledScene { labels, category: cat.clone() };
                if i < n_test {
                    d.test.push(scene)
                } else {
                    d.train.push(scene)
                }
            }
        }
        d
    }
}

/// Settings of the experiment.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `sweeps` | 300 | Gibbs sweeps of every LDA fit |
/// | `alphas`, `betas` | [0.1, 0.9], [0.01, 0.1] | priors tried; the pair with the best missing top-5 on the validation part of train is used |
/// | `validation_share` | 0.2 | share of train held out to choose the priors (never the test split) |
/// | `k_grid` | 2, 4, 6, 8, 10, 15, 20, 30, 45, 60 | K tried by Deveaud 2014 on train |
/// | `knn` | 10 | neighbours of the category kNN (cosine on theta) |
/// | `min_trials` | 1000 | test scenes are reused (fresh draws) until at least this many trials |
/// | `seed` | 0 | every fit and draw follows from it |
#[derive(Debug, Clone, PartialEq)]
pub struct ExperimentParams {
    /// Sweeps per fit.
    pub sweeps: usize,
    /// Scene-context priors tried.
    pub alphas: Vec<f64>,
    /// Context-object priors tried.
    pub betas: Vec<f64>,
    /// Share of train held out for choosing the priors.
    pub validation_share: f64,
    /// K tried by the Deveaud criterion.
    pub k_grid: Vec<usize>,
    /// Neighbours for the category kNN.
    pub knn: usize,
    /// Least number of trials per task.
    pub min_trials: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for ExperimentParams {
    fn default() -> Self {
        ExperimentParams {
            sweeps: 300,
            alphas: vec![0.1, 0.9],
            betas: vec![0.01, 0.1],
            validation_share: 0.2,
            k_grid: vec![2, 4, 6, 8, 10, 15, 20, 30, 45, 60],
            knn: 10,
            min_trials: 1000,
            seed: 0,
        }
    }
}

/// One method's results; `None` where the method does not do the task.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Method name.
    pub method: String,
    /// Contexts K, for LDA rows.
    pub contexts: Option<usize>,
    /// Missing object: top-1, top-5, top-10 accuracy.
    pub missing: Option<[f64; 3]>,
    /// Out of context, intruder drawn uniformly from the training vocabulary.
    pub outlier_uniform: Option<f64>,
    /// Out of context, intruder drawn by training popularity (harder).
    pub outlier_popular: Option<f64>,
    /// Scene category: kNN accuracy.
    pub category_knn: Option<f64>,
    /// Scene category: nearest-centroid accuracy.
    pub category_centroid: Option<f64>,
    /// Remarks.
    pub note: String,
}

impl Row {
    fn named(method: impl Into<String>) -> Row {
        Row {
            method: method.into(),
            contexts: None,
            missing: None,
            outlier_uniform: None,
            outlier_popular: None,
            category_knn: None,
            category_centroid: None,
            note: String::new(),
        }
    }
}

/// What the experiment found.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Data set name.
    pub dataset: String,
    /// How it was split.
    pub split: String,
    /// The settings.
    pub params: ExperimentParams,
    /// Training and test scenes.
    pub scenes: (usize, usize),
    /// Test scenes with at least two distinct known objects (the trials' pool).
    pub eligible: usize,
    /// Test scenes holding at least one label unseen in training.
    pub with_unknown: usize,
    /// Trials per task.
    pub trials: usize,
    /// Categories in train, and (train, test) scenes with a usable category.
    pub categories: (usize, usize, usize),
    /// Validation missing top-5 of each (alpha, beta) tried, and the pair chosen.
    pub validation: Vec<(f64, f64, f64)>,
    /// The chosen (alpha, beta).
    pub priors: (f64, f64),
    /// Deveaud 2014 score of each K tried, and the K chosen.
    pub deveaud: Vec<(usize, f64)>,
    /// One row per method.
    pub rows: Vec<Row>,
    /// Wall-clock seconds of the whole experiment.
    pub seconds: f64,
}

/// One test trial: a scene's known objects with one removed, and intruders.
struct Trial {
    rest: Vec<u32>,
    removed: u32,
    /// rest with a uniform intruder inserted, and the intruder.
    uniform: (Vec<u32>, u32),
    /// rest with a popularity-drawn intruder inserted, and the intruder.
    popular: (Vec<u32>, u32),
}

/// Scenes as ids over `vocabulary` (unknown labels dropped) and how many had any.
fn to_ids(scenes: &[LabeledScene], vocabulary: &Vocabulary) -> (Vec<Vec<u32>>, usize) {
    let mut with_unknown = 0;
    let ids = scenes
        .iter()
        .map(|s| {
            let ids: Vec<u32> = s.labels.iter().filter_map(|l| vocabulary.id(l)).collect();
            with_unknown += (ids.len() < s.labels.len()) as usize;
            ids
        })
        .collect();
    (ids, with_unknown)
}

fn corpus_of<'a>(scenes: impl IntoIterator<Item = &'a LabeledScene>) -> Corpus {
    let mut c = Corpus::new();
    for s in scenes {
        c.push_labels(&s.labels, s.category.clone());
    }
    c
}

fn shuffle<T>(xs: &mut [T], rng: &mut Rng) {
    for i in (1..xs.len()).rev() {
        xs.swap(i, rng.below(i + 1));
    }
}

/// Draws the trials: scenes with at least two distinct known objects, in
/// order, repeated (with fresh draws) until there are `min_trials`.
fn make_trials(
    scenes: &[Vec<u32>],
    pop: &Popularity,
    v: usize,
    min: usize,
    seed: u64,
) -> Vec<Trial> {
    let pool: Vec<Vec<u32>> = scenes.iter().map(|s| distinct(s)).filter(|s| s.len() >= 2).collect();
    if pool.is_empty() {
        return vec![];
    }
    let repeats = min.div_ceil(pool.len()).max(1);
    let weights: Vec<f64> = (0..v as u32).map(|o| pop.p(o)).collect();
    let mut trials = Vec::with_capacity(repeats * pool.len());
    for r in 0..repeats {
        for (i, s) in pool.iter().enumerate() {
            let mut rng = Rng::new(derive_seed(seed, (r * pool.len() + i) as u64));
            let mut rest = s.clone();
            let removed = rest.remove(rng.below(rest.len()));
            let absent = |o: u32| !s.contains(&o);
            let uniform = loop {
                let o = rng.below(v) as u32;
                if absent(o) {
                    break o;
                }
            };
            let popular = draw_weighted(&weights, &mut rng, absent);
            let with = |o: u32, rng: &mut Rng| {
                let mut x = rest.clone();
                x.insert(rng.below(x.len() + 1), o);
                (x, o)
            };
            let (uniform, popular) = (with(uniform, &mut rng), with(popular, &mut rng));
            trials.push(Trial { rest, removed, uniform, popular });
        }
    }
    trials
}

/// An index drawn with probability ∝ `w`, among those `keep` allows.
fn draw_weighted(w: &[f64], rng: &mut Rng, keep: impl Fn(u32) -> bool) -> u32 {
    let total: f64 = (0..w.len() as u32).filter(|&o| keep(o)).map(|o| w[o as usize]).sum();
    let mut u = rng.uniform() * total;
    let mut last = 0;
    for o in (0..w.len() as u32).filter(|&o| keep(o)) {
        last = o;
        u -= w[o as usize];
        if u < 0.0 {
            return o;
        }
    }
    last
}

/// Top-1/5/10 accuracy of a ranker over the trials.
fn missing_accuracy(trials: &[Trial], rank: impl Fn(usize, &[u32]) -> Vec<(u32, f64)>) -> [f64; 3] {
    let mut hits = [0usize; 3];
    for (i, t) in trials.iter().enumerate() {
        let top = rank(i, &t.rest);
        let pos = top.iter().position(|&(o, _)| o == t.removed);
        for (h, n) in hits.iter_mut().zip([1, 5, 10]) {
            *h += pos.is_some_and(|p| p < n) as usize;
        }
    }
    hits.map(|h| h as f64 / trials.len().max(1) as f64)
}

/// Share of trials whose intruder is named, for the uniform and popular draws.
fn outlier_accuracy(
    trials: &[Trial],
    score: impl Fn(usize, &[u32]) -> Vec<(u32, f64)>,
) -> (f64, f64) {
    let (mut u, mut p) = (0usize, 0usize);
    for (i, t) in trials.iter().enumerate() {
        u += (argmin(&score(i, &t.uniform.0)) == Some(t.uniform.1)) as usize;
        p += (argmin(&score(i, &t.popular.0)) == Some(t.popular.1)) as usize;
    }
    let n = trials.len().max(1) as f64;
    (u as f64 / n, p as f64 / n)
}

fn fit(
    corpus: &Corpus,
    k: usize,
    alpha: f64,
    beta: f64,
    p: &ExperimentParams,
    unit: u64,
) -> LdaModel {
    let params = LdaParams {
        alpha,
        beta,
        sweeps: p.sweeps,
        seed: derive_seed(p.seed, unit),
        ..LdaParams::new(k)
    };
    LdaModel::fit(corpus, &params.check().expect("the grid holds valid priors"))
}

/// Runs the experiment on `data`.
///
/// Protocol: the priors are chosen on a validation part of train by LDA
/// missing top-5 at K = the category count (fixed-point fold-in); the models
/// are then refitted on all of train. Unknown test labels are dropped from
/// every method's input. See the crate's `docs/results/` for the write-up.
pub fn run(data: &Dataset, p: &ExperimentParams) -> Report {
    let start = Instant::now();
    let cats: std::collections::BTreeSet<&str> =
        data.train.iter().filter_map(|s| s.category.as_deref()).collect();
    let k_cat = cats.len().max(2);
    let validation = choose_priors(data, k_cat, p);
    let best =
        validation.iter().copied().fold((0.0, 0.0, -1.0), |b, x| if x.2 > b.2 { x } else { b });
    let (alpha, beta) = (best.0, best.1);
    let train = corpus_of(&data.train);
    let v = train.vocabulary.len();
    let train_ids: Vec<Vec<u32>> = train.scenes.iter().map(|s| s.objects.clone()).collect();
    let (test_ids, with_unknown) = to_ids(&data.test, &train.vocabulary);
    let pop = Popularity::from_scenes(&train_ids, v);
    let co = Cooccurrence::from_scenes(&train_ids, v);
    let trials = make_trials(&test_ids, &pop, v, p.min_trials, derive_seed(p.seed, 1));
    let eligible = test_ids.iter().filter(|s| distinct(s).len() >= 2).count();
    let mut rows = vec![];
    let mut r = Row::named("popularity");
    r.missing = Some(missing_accuracy(&trials, |_, s| pop.missing(s, 10)));
    (r.outlier_uniform, r.outlier_popular) =
        split(outlier_accuracy(&trials, |_, s| pop.outlier_scores(s)));
    rows.push(r);
    let mut r = Row::named("co-occurrence");
    r.missing = Some(missing_accuracy(&trials, |_, s| co.missing(s, 10)));
    (r.outlier_uniform, r.outlier_popular) =
        split(outlier_accuracy(&trials, |_, s| co.outlier_scores(s)));
    rows.push(r);
    rows.extend(category_baselines(data, &train_ids, &test_ids));
    let fixed = fit(&train, k_cat, alpha, beta, p, 100);
    let mut deveaud = vec![];
    let mut chosen = (k_cat, f64::NEG_INFINITY, None);
    for &k in p.k_grid.iter().filter(|&&k| k >= 2 && k <= train.len() / 2) {
        let m = fit(&train, k, alpha, beta, p, 200 + k as u64);
        let score = deveaud_2014(&m.p_object_given_context()).expect("phi rows are equal length");
        deveaud.push((k, score));
        if score > chosen.1 {
            chosen = (k, score, Some(m));
        }
    }
    // The context model grown on train by the default network, with the
    // priors it was trained with (as `cinet estimate` runs for a user).
    let mut cinet =
        Decider::Policy(Box::new(CinetPolicy { net: cinet::net::default_net(), threshold: 0.5 }));
    let grown = cinet::online::estimate(
        &train,
        ContextModelParams { seed: p.seed, ..ContextModelParams::default() },
        &mut cinet,
        None,
    );
    let models = [
        (format!("LDA, fixed K = {k_cat} (category count)"), fixed),
        (
            format!("LDA, K = {} (Deveaud 2014 on train)", chosen.0),
            chosen.2.unwrap_or_else(|| fit(&train, k_cat, alpha, beta, p, 100)),
        ),
        (
            format!("cinet-grown, K = {} (default network on train)", grown.contexts),
            grown.model.lda().clone(),
        ),
    ];
    for (name, model) in &models {
        for method in [FoldInMethod::FixedPoint, FoldInMethod::Gibbs] {
            let re = Reasoner::new(model, method);
            let seed = |i: usize| derive_seed(p.seed, 1_000_000 + i as u64);
            let mut r = Row::named(format!("{name}, {} fold-in", method.name()));
            r.contexts = Some(model.contexts());
            r.missing = Some(missing_accuracy(&trials, |i, s| re.missing_ids(s, 10, seed(i))));
            (r.outlier_uniform, r.outlier_popular) =
                split(outlier_accuracy(&trials, |i, s| re.outlier_scores_ids(s, seed(i))));
            (r.category_knn, r.category_centroid) =
                split(category_from_theta(&re, data, &train_ids, &test_ids, p));
            rows.push(r);
        }
    }
    let n_cat = |s: &[LabeledScene]| s.iter().filter(|s| s.category.is_some()).count();
    Report {
        dataset: data.name.clone(),
        split: data.split.clone(),
        params: p.clone(),
        scenes: (data.train.len(), data.test.len()),
        eligible,
        with_unknown,
        trials: trials.len(),
        categories: (cats.len(), n_cat(&data.train), n_cat(&data.test)),
        validation,
        priors: (alpha, beta),
        deveaud,
        rows,
        seconds: start.elapsed().as_secs_f64(),
    }
}

fn split((a, b): (f64, f64)) -> (Option<f64>, Option<f64>) {
    (Some(a), Some(b))
}

/// Validation missing top-5 of each (alpha, beta): fit on the rest of train.
fn choose_priors(data: &Dataset, k: usize, p: &ExperimentParams) -> Vec<(f64, f64, f64)> {
    let mut order: Vec<usize> = (0..data.train.len()).collect();
    shuffle(&mut order, &mut Rng::new(derive_seed(p.seed, 2)));
    let n_val = (data.train.len() as f64 * p.validation_share).round() as usize;
    let fit_part = corpus_of(order[n_val..].iter().map(|&i| &data.train[i]));
    let val: Vec<LabeledScene> = order[..n_val].iter().map(|&i| data.train[i].clone()).collect();
    let (val_ids, _) = to_ids(&val, &fit_part.vocabulary);
    let v = fit_part.vocabulary.len();
    let fit_ids: Vec<Vec<u32>> = fit_part.scenes.iter().map(|s| s.objects.clone()).collect();
    let pop = Popularity::from_scenes(&fit_ids, v);
    let trials = make_trials(&val_ids, &pop, v, p.min_trials.min(500), derive_seed(p.seed, 3));
    let mut out = vec![];
    for &alpha in &p.alphas {
        for &beta in &p.betas {
            let m = fit(&fit_part, k, alpha, beta, p, 4);
            let re = Reasoner::new(&m, FoldInMethod::FixedPoint);
            let acc = missing_accuracy(&trials, |_, s| re.missing_ids(s, 10, 0));
            out.push((alpha, beta, acc[1]));
        }
    }
    out
}

/// Index of the majority among `votes` (category id, weight), ties to the lower id.
fn vote(votes: impl Iterator<Item = (usize, f64)>, n: usize) -> usize {
    let mut w = vec![0.0; n];
    votes.for_each(|(c, x)| w[c] += x);
    (0..n).fold(0, |b, c| if w[c] > w[b] { c } else { b })
}

/// Category ids of train and test scenes (None: left out) and the category count.
fn category_ids(data: &Dataset) -> (Vec<Option<usize>>, Vec<Option<usize>>, usize) {
    let mut names: Vec<&str> = data.train.iter().filter_map(|s| s.category.as_deref()).collect();
    names.sort_unstable();
    names.dedup();
    let id = |s: &LabeledScene| {
        s.category.as_deref().map(|c| names.binary_search(&c).unwrap_or(usize::MAX))
    };
    let train = data.train.iter().map(id).collect();
    let test = data.test.iter().map(id).collect();
    (train, test, names.len())
}

/// kNN (cosine, `knn` neighbours, votes weighted by similarity) and
/// nearest-centroid (Euclidean, on the same unit-length theta) accuracy of the category from theta. A test
/// category absent from train counts as an error.
fn category_from_theta(
    re: &Reasoner,
    data: &Dataset,
    train: &[Vec<u32>],
    test: &[Vec<u32>],
    p: &ExperimentParams,
) -> (f64, f64) {
    let (ytr, yte, n) = category_ids(data);
    if n == 0 {
        return (0.0, 0.0);
    }
    let th = |ids: &[u32], i: usize| {
        normalize(re.theta_ids(ids, derive_seed(p.seed, 5_000_000 + i as u64)))
    };
    let tr: Vec<(Vec<f64>, usize)> = train
        .iter()
        .zip(&ytr)
        .enumerate()
        .filter_map(|(i, (s, y))| y.map(|y| (th(s, i), y)))
        .collect();
    let k = re.contexts();
    let mut centroids = vec![vec![0.0; k]; n];
    let mut counts = vec![0usize; n];
    for (t, y) in &tr {
        centroids[*y].iter_mut().zip(t).for_each(|(c, x)| *c += x);
        counts[*y] += 1;
    }
    centroids
        .iter_mut()
        .zip(&counts)
        .for_each(|(c, &m)| c.iter_mut().for_each(|x| *x /= m.max(1) as f64));
    let (mut knn_hits, mut cen_hits, mut total) = (0usize, 0usize, 0usize);
    for (i, (s, y)) in test.iter().zip(&yte).enumerate() {
        let Some(y) = *y else { continue };
        total += 1;
        let t = th(s, 1_000_000 + i);
        let mut sims: Vec<(f64, usize)> = tr.iter().map(|(u, c)| (dot(&t, u), *c)).collect();
        let kk = p.knn.min(sims.len());
        sims.select_nth_unstable_by(kk.saturating_sub(1), |a, b| b.0.total_cmp(&a.0));
        knn_hits += (vote(sims[..kk].iter().map(|&(s, c)| (c, s)), n) == y) as usize;
        let near = (0..n).map(|c| (l2(&t, &centroids[c]), c)).fold((f64::INFINITY, 0), |b, x| {
            if x.0 < b.0 {
                x
            } else {
                b
            }
        });
        cen_hits += (near.1 == y) as usize;
    }
    let n = total.max(1) as f64;
    (knn_hits as f64 / n, cen_hits as f64 / n)
}

fn normalize(mut x: Vec<f64>) -> Vec<f64> {
    let n = dot(&x, &x).sqrt().max(1e-300);
    x.iter_mut().for_each(|v| *v /= n);
    x
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn l2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The category rows without LDA: the majority class, and kNN on the bag of
/// objects itself (cosine of binary vectors), a model-free reference.
fn category_baselines(data: &Dataset, train: &[Vec<u32>], test: &[Vec<u32>]) -> Vec<Row> {
    let (ytr, yte, n) = category_ids(data);
    if n == 0 {
        return vec![];
    }
    let majority = vote(ytr.iter().flatten().map(|&c| (c, 1.0)), n);
    let sets = |s: &[u32]| {
        let mut d = distinct(s);
        d.sort_unstable();
        d
    };
    let tr: Vec<(Vec<u32>, usize)> =
        train.iter().zip(&ytr).filter_map(|(s, y)| y.map(|y| (sets(s), y))).collect();
    let (mut maj, mut knn, mut total) = (0usize, 0usize, 0usize);
    for (s, y) in test.iter().zip(&yte) {
        let Some(y) = *y else { continue };
        total += 1;
        maj += (majority == y) as usize;
        let a = sets(s);
        let mut sims: Vec<(f64, usize)> = tr
            .iter()
            .map(|(b, c)| {
                (overlap(&a, b) as f64 / ((a.len() * b.len()) as f64).sqrt().max(1.0), *c)
            })
            .collect();
        let kk = 10.min(sims.len());
        sims.select_nth_unstable_by(kk.saturating_sub(1), |a, b| b.0.total_cmp(&a.0));
        knn += (vote(sims[..kk].iter().map(|&(s, c)| (c, s)), n) == y) as usize;
    }
    let total = total.max(1) as f64;
    let mut m = Row::named("majority class");
    m.category_knn = Some(maj as f64 / total);
    m.category_centroid = m.category_knn;
    m.note = "always the most frequent training category (both category columns)".into();
    let mut o = Row::named("objects kNN (no LDA)");
    o.category_knn = Some(knn as f64 / total);
    o.note = "cosine on the binary bag of objects, 10 neighbours".into();
    vec![m, o]
}

/// |a ∩ b| of two sorted id lists.
fn overlap(a: &[u32], b: &[u32]) -> usize {
    let (mut i, mut j, mut n) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    n
}

/// A number as the tables print it: three decimals, or `—` for none.
fn cell(x: Option<f64>) -> String {
    x.map_or("—".into(), |x| format!("{x:.3}"))
}

impl Report {
    /// The report as Markdown; `command` and its wall-clock time head it.
    pub fn markdown(&self, command: &str) -> String {
        let mut s = String::new();
        let p = &self.params;
        let _ = writeln!(s, "# Scene reasoning: {}\n", self.dataset);
        let _ = writeln!(s, "Command: `{command}`  ");
        let _ = writeln!(s, "Time: {:.1} s (one thread).\n", self.seconds);
        let _ = writeln!(
            s,
            "- Split: {}; {} train, {} test scenes.",
            self.split, self.scenes.0, self.scenes.1
        );
        let _ = writeln!(
            s,
            "- Trials: {} per task, drawn from the {} test scenes with at least two distinct objects known to the \
             training vocabulary (each reused with fresh draws until there are at least {}). Labels unseen in \
             training are dropped from every method's input; {} test scenes held one or more.",
            self.trials, self.eligible, p.min_trials, self.with_unknown
        );
        let _ = writeln!(
            s,
            "- Missing: one known object removed at random; the rest of the training vocabulary ranked. \
             Out of context: the same removal, plus an intruder absent from the scene, drawn uniformly from the \
             training vocabulary (*uniform*) or by training popularity (*popular*, harder); a trial counts if the \
             intruder gets the lowest score."
        );
        let _ = writeln!(
            s,
            "- Category: {} categories in train; {} train and {} test scenes with a category (empty and `idk` \
             left out). kNN: cosine on theta, {} neighbours, similarity-weighted vote. Centroid: nearest mean of \
             unit-length theta. theta of train scenes is also from fold-in, as at test time.",
            self.categories.0, self.categories.1, self.categories.2, p.knn
        );
        let _ = writeln!(
            s,
            "- LDA: collapsed Gibbs, {} sweeps, alpha = {}, beta = {} (chosen on a {:.0}% validation part of \
             train by missing top-5, never on test; table below). Seed {}.\n",
            p.sweeps, self.priors.0, self.priors.1, p.validation_share * 100.0, p.seed
        );
        let half = 1.96 * (0.25 / self.trials.max(1) as f64).sqrt();
        let _ = writeln!(
            s,
            "Accuracies are shares of the {} trials; the 95% binomial half-width is at most {half:.3} \
             (all methods see the same trials, so their differences are paired and somewhat tighter).\n",
            self.trials
        );
        let _ = writeln!(s, "| method | K | missing top-1 | top-5 | top-10 | out of context (uniform) | (popular) | category kNN | category centroid |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
        for r in &self.rows {
            let m = r.missing.map(|m| m.map(Some)).unwrap_or([None; 3]);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.method,
                r.contexts.map_or("—".into(), |k| k.to_string()),
                cell(m[0]),
                cell(m[1]),
                cell(m[2]),
                cell(r.outlier_uniform),
                cell(r.outlier_popular),
                cell(r.category_knn),
                cell(r.category_centroid)
            );
        }
        let notes: Vec<&Row> = self.rows.iter().filter(|r| !r.note.is_empty()).collect();
        if !notes.is_empty() {
            let _ = writeln!(s);
            for r in notes {
                let _ = writeln!(s, "- *{}*: {}", r.method, r.note);
            }
        }
        let _ = writeln!(s, "\n## Choices made on train\n\n| alpha | beta | validation missing top-5 |\n|---|---|---|");
        for (a, b, t) in &self.validation {
            let _ = writeln!(s, "| {a} | {b} | {t:.3} |");
        }
        let _ = writeln!(s, "\n| K | Deveaud 2014 (higher is better) |\n|---|---|");
        for (k, d) in &self.deveaud {
            let _ = writeln!(s, "| {k} | {d:.4} |");
        }
        s
    }

    /// The results table as CSV, one line per method, empty cells for `—`.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "dataset,method,contexts,missing_top1,missing_top5,missing_top10,outlier_uniform,outlier_popular,category_knn,category_centroid,trials\n",
        );
        let f = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:.4}"));
        for r in &self.rows {
            let m = r.missing.map(|m| m.map(Some)).unwrap_or([None; 3]);
            let _ = writeln!(
                s,
                "{},\"{}\",{},{},{},{},{},{},{},{},{}",
                self.dataset,
                r.method,
                r.contexts.map_or(String::new(), |k| k.to_string()),
                f(m[0]),
                f(m[1]),
                f(m[2]),
                f(r.outlier_uniform),
                f(r.outlier_popular),
                f(r.category_knn),
                f(r.category_centroid),
                self.trials
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::synth::{sample_world, SceneSize, WorldParams};

    /// A small world whose scenes each come from one context, named by it.
    fn dataset() -> Dataset {
        let params = WorldParams {
            objects: 120,
            scene_size: SceneSize::Fixed(8),
            alpha: 0.02,
            presence_only: true,
            seed: 3,
            ..WorldParams::new(3, 240)
        };
        let w = sample_world(&params).unwrap();
        let scenes = w
            .corpus
            .scenes
            .iter()
            .zip(&w.truth.theta)
            .map(|(s, th)| {
                let labels =
                    s.objects.iter().map(|&o| w.corpus.vocabulary.label(o).to_owned()).collect();
                let c = (0..3).max_by(|&a, &b| th[a].total_cmp(&th[b])).unwrap();
                (labels, Some(format!("room{c}")), None)
            })
            .collect();
        Dataset::split("synthetic", scenes, 1)
    }

    #[test]
    fn the_experiment_runs_and_lda_finds_the_structure() {
        let data = dataset();
        assert_eq!((data.train.len(), data.test.len()), (160, 80));
        let p = ExperimentParams {
            sweeps: 60,
            k_grid: vec![2, 3, 4],
            min_trials: 100,
            ..Default::default()
        };
        let r = run(&data, &p);
        assert_eq!(r.categories.0, 3);
        assert!(r.trials >= 100);
        let row = |name: &str| r.rows.iter().find(|x| x.method.starts_with(name)).unwrap();
        let lda = row("LDA, fixed K = 3 (category count), fixed-point");
        let pop = row("popularity");
        assert!(lda.missing.unwrap()[1] > pop.missing.unwrap()[1], "{:?}", r.rows);
        assert!(lda.category_knn.unwrap() > 0.9, "{:?}", lda);
        assert!(lda.outlier_popular.unwrap() > 0.7, "{:?}", lda);
        assert!(row("cinet-grown").missing.is_some());
        let md = r.markdown("cinet reproduce reasoning");
        assert!(md.contains("| popularity |") && md.contains("Deveaud"));
        assert_eq!(r.csv().lines().count(), r.rows.len() + 1);
        // Same seed, same report (but for the time).
        let again = run(&data, &p);
        assert_eq!(again.rows, r.rows);
    }

    #[test]
    fn an_official_split_is_kept_and_idk_is_no_category() {
        let s = |t: &str, c: &str| (vec!["a".to_owned()], Some(c.to_owned()), Some(t.to_owned()));
        let d = Dataset::split("x", vec![s("train", "idk"), s("test", ""), s("train", "k")], 0);
        assert_eq!((d.train.len(), d.test.len()), (2, 1));
        assert_eq!(d.train[0].category, None);
        assert_eq!(d.test[0].category, None);
        assert_eq!(d.train[1].category.as_deref(), Some("k"));
        assert!(d.split.starts_with("official"));
    }
}
