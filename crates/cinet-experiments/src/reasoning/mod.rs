//! The `reproduce reasoning` experiment: fit on a training split, then on the
//! same test trials measure missing-object top-1/5/10, out-of-context
//! detection and scene category from theta, for LDA, the context model the
//! default network grows, and model-free baselines; and its report
//! (Markdown, CSV).
//!
//! | module | for |
//! |---|---|
//! | this one | the settings, the protocol ([`run`]) and what it found ([`Report`]) |
//! | `data` | scenes with categories ([`Dataset`]), and the train/test split |
//! | `trials` | the trials every method is scored on, and the accuracies |
//! | `category` | the scene-category classifiers (kNN, centroid, majority) |
//! | [`baselines`] | popularity and co-occurrence, the model-free references |
//! | [`neighbours`] | the nearest training scenes, the third of them |
//! | `mixed` | the grown model with the scene memory and a completer mixed in |
//! | `report` | the Markdown and CSV texts ([`Report::markdown`], [`Report::csv`]) |
//!
//! Owns the protocol. Not for: reading scene files (the CLI's), or answering
//! a robot's queries (`cinet::reasoning`, whose answers are measured here).

use std::time::Instant;

use cinet::context_model::ContextModelParams;
use cinet::policy::{CinetPolicy, Decider};
use cinet::reasoning::{Ensemble, FoldInMethod, Reasoner};
use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{deveaud_2014, Corpus, LdaModel, LdaParams, Vocabulary};

use crate::Result;
use baselines::{Cooccurrence, Popularity};
use category::{category_baselines, category_from_theta};
use data::{corpus_of, to_ids};
use neighbours::Neighbours;
pub(crate) use report::{paired_cells, signed, PAIRED_COLUMNS};
pub use trials::Paired;
pub use trials::SIZE_BUCKETS;
use trials::{
    bucket_sizes, lead, make_trials, missing_accuracy, outlier_accuracy, pool_size, Hits,
    MissingScore, OutlierScore, Trial,
};

pub mod baselines;
mod category;
mod data;
mod mixed;
pub mod neighbours;
mod report;
pub(crate) mod trials;

pub use data::{Dataset, LabeledScene};

/// Settings of the experiment.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `sweeps` | 300 | Gibbs sweeps of every LDA fit |
/// | `alphas`, `betas` | [0.1, 0.9], [0.01, 0.1] | priors tried; the pair with the best missing top-5 on the validation part of train is used |
/// | `validation_share` | 0.2 | share of train held out to choose the priors (never the test split) |
/// | `k_grid` | 2, 4, 6, 8, 10, 15, 20, 30, 45, 60 | K tried by Deveaud 2014 on train, and by missing top-5 on the validation part of train |
/// | `knn` | 10 | neighbours of the category kNN (cosine on theta) |
/// | `min_trials` | 1000 | test scenes are reused (fresh draws) until at least this many trials |
/// | `min_scenes` | 1 | objects kept if seen in at least this many training scenes (removed from every scene otherwise) |
/// | `heldout` | `HeldOut::default()` | how the held-out criterion's model is grown on train |
/// | `states` | 50 | states of each chain its contexts are averaged over, in the rows that say so (`Reasoner::averaged`) |
/// | `states_every` | 1 | sweeps between two of those states (`Reasoner::averaged_every`), the ensemble row's too |
/// | `chains` | 5 | chains at the held-out criterion's K whose answers the ensemble row averages |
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
    /// K tried by the Deveaud criterion and by validation missing top-5.
    pub k_grid: Vec<usize>,
    /// Neighbours for the category kNN.
    pub knn: usize,
    /// Least number of trials per task.
    pub min_trials: usize,
    /// Objects kept if seen in at least this many training scenes.
    pub min_scenes: usize,
    /// The held-out criterion's settings.
    pub heldout: cinet::heldout::HeldOut,
    /// States each averaged row's contexts are averaged over.
    pub states: usize,
    /// Sweeps between two of those states (1: consecutive).
    pub states_every: usize,
    /// Chains of the ensemble row.
    pub chains: usize,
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
            min_scenes: 1,
            heldout: Default::default(),
            states: cinet::reasoning::DEFAULT_STATES,
            states_every: 1,
            chains: 5,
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
    /// Missing top-5 by scene size, one per [`SIZE_BUCKETS`] entry.
    pub missing_by_size: Option<[f64; 3]>,
    /// Out of context, intruder drawn uniformly from the training vocabulary.
    pub outlier_uniform: Option<f64>,
    /// The same by scene size, one per [`SIZE_BUCKETS`] entry.
    pub outlier_by_size: Option<[f64; 3]>,
    /// Out of context, intruder drawn by training popularity (harder).
    pub outlier_popular: Option<f64>,
    /// Scene category: kNN accuracy.
    pub category_knn: Option<f64>,
    /// Scene category: nearest-centroid accuracy.
    pub category_centroid: Option<f64>,
    /// Missing top-5 and the uniform intruder less co-occurrence's, paired
    /// on the same trials; `None` for co-occurrence itself and for rows
    /// without both tasks.
    pub vs_cooccurrence: Option<(Paired, Paired)>,
    /// Remarks.
    pub note: String,
    /// Each trial's missing top-5 and uniform intruder hit, for the pairing.
    hits: Hits,
}

impl Row {
    fn set_missing(&mut self, m: MissingScore) {
        (self.missing, self.missing_by_size) = (Some(m.top), Some(m.top5_by_size));
        self.hits.0 = m.hits;
    }

    fn set_outlier(&mut self, o: OutlierScore) {
        (self.outlier_uniform, self.outlier_popular) = (Some(o.uniform), Some(o.popular));
        self.outlier_by_size = Some(o.uniform_by_size);
        self.hits.1 = o.hits;
    }

    fn named(method: impl Into<String>) -> Row {
        Row {
            method: method.into(),
            contexts: None,
            missing: None,
            missing_by_size: None,
            outlier_uniform: None,
            outlier_by_size: None,
            outlier_popular: None,
            category_knn: None,
            category_centroid: None,
            vs_cooccurrence: None,
            note: String::new(),
            hits: (vec![], vec![]),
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
    /// Objects removed by `min_scenes`, and the objects of train that remain.
    pub rare: (usize, usize),
    /// Trials per task.
    pub trials: usize,
    /// Trials in each of [`SIZE_BUCKETS`].
    pub trials_by_size: [usize; 3],
    /// Categories in train, and (train, test) scenes with a usable category.
    pub categories: (usize, usize, usize),
    /// Validation missing top-5 of each (alpha, beta) tried, and the pair chosen.
    pub validation: Vec<(f64, f64, f64)>,
    /// The chosen (alpha, beta).
    pub priors: (f64, f64),
    /// Deveaud 2014 score of each K tried, and the K chosen.
    pub deveaud: Vec<(usize, f64)>,
    /// Validation missing top-5 of each K tried (the fixed K that reasons best).
    pub validation_k: Vec<(usize, f64)>,
    /// One row per method.
    pub rows: Vec<Row>,
    /// Wall-clock seconds of the whole experiment.
    pub seconds: f64,
    /// The training scenes as the methods saw them, the vocabulary and the
    /// trials: what [`Report::trials_jsonl`] writes.
    queries: (Vocabulary, Vec<Vec<u32>>, Vec<Trial>),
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
/// every method's input. See the repository's `docs/results/` for the write-up.
pub fn run(data: &Dataset, p: &ExperimentParams) -> Result<Report> {
    let start = Instant::now();
    let (cleaned, rare) = data.without_rare(p.min_scenes);
    let data = &cleaned;
    let cats: std::collections::BTreeSet<&str> =
        data.train.iter().filter_map(|s| s.category.as_deref()).collect();
    let k_cat = cats.len().max(2);
    let validation = choose_priors(data, k_cat, p);
    let best =
        validation.iter().copied().fold((0.0, 0.0, -1.0), |b, x| if x.2 > b.2 { x } else { b });
    let (alpha, beta) = (best.0, best.1);
    let train = corpus_of(&data.train);
    let v = train.vocabulary().len();
    let train_ids: Vec<Vec<u32>> = train.scenes().iter().map(|s| s.objects.clone()).collect();
    let (test_ids, with_unknown) = to_ids(&data.test, train.vocabulary());
    let pop = Popularity::from_scenes(&train_ids, v);
    let trials = make_trials(&test_ids, &pop, v, p.min_trials, derive_seed(p.seed, 1));
    let eligible = pool_size(&test_ids, v);
    let mut rows = baseline_rows(&trials, pop, &train_ids, v);
    rows.extend(category_baselines(data, &train_ids, &test_ids));
    let validation_k = choose_k(data, (alpha, beta), p);
    let k_best = best_k(&validation_k).unwrap_or(k_cat);
    let (models, deveaud) = models(&train, k_cat, k_best, (alpha, beta), p)?;
    let seed = |i: usize| derive_seed(p.seed, 1_000_000 + i as u64);
    let states = match p.states_every {
        1 => format!("{} states", p.states),
        e => format!("{} states {e} sweeps apart", p.states),
    };
    for (name, model) in &models {
        let variants = [
            (Reasoner::new(model, FoldInMethod::FixedPoint), "fixed-point fold-in".to_owned()),
            (Reasoner::new(model, FoldInMethod::Gibbs), "gibbs fold-in".to_owned()),
            (
                Reasoner::averaged_every(model, p.states, p.states_every, FoldInMethod::FixedPoint),
                format!("{states}, fixed-point fold-in"),
            ),
        ];
        for (re, how) in variants {
            let mut r = Row::named(format!("{name}, {how}"));
            r.contexts = Some(model.contexts());
            r.set_missing(missing_accuracy(&trials, |i, s| re.missing_ids(s, 10, seed(i))));
            r.set_outlier(outlier_accuracy(&trials, |i, s| re.outlier_scores_ids(s, seed(i))));
            (r.category_knn, r.category_centroid) =
                split(category_from_theta(&re, data, &train_ids, &test_ids, p));
            rows.push(r);
        }
    }
    // The held-out criterion's model with more chains at its K beside it.
    let (_, held) = models.last().expect("models() returns the held-out model last");
    let averaging = (p.states, p.states_every);
    let ens = Ensemble::fit(held, &train, p.chains, averaging, p.sweeps, derive_seed(p.seed, 5));
    let mut r = Row::named(format!(
        "heldout-grown and {} more chains at K = {}, {states} each, fixed-point fold-in",
        p.chains.saturating_sub(1),
        held.contexts(),
    ));
    r.note = format!(
        "the grown model and {} chains fitted from scratch at its K ({} sweeps), each averaged \
         over {states}; each answer is the mean of the chains' p(o|s) (no category: the \
         chains' contexts are not one another's)",
        p.chains.saturating_sub(1),
        p.sweeps,
    );
    r.contexts = Some(held.contexts());
    r.set_missing(missing_accuracy(&trials, |_, s| ens.missing_ids(s, 10)));
    r.set_outlier(outlier_accuracy(&trials, |_, s| ens.outlier_scores_ids(s)));
    rows.push(r);
    rows.extend(mixed::memory_rows(held, &ens, averaging, &states, &trials));
    rows.extend(mixed::completer_rows(held, &ens, averaging, &states, &trials)?);
    against_cooccurrence(&mut rows, &trials);
    let n_cat = |s: &[LabeledScene]| s.iter().filter(|s| s.category.is_some()).count();
    Ok(Report {
        dataset: data.name.clone(),
        split: data.split.clone(),
        params: p.clone(),
        scenes: (data.train.len(), data.test.len()),
        eligible,
        with_unknown,
        rare: (rare, v),
        trials: trials.len(),
        trials_by_size: bucket_sizes(&trials),
        categories: (cats.len(), n_cat(&data.train), n_cat(&data.test)),
        validation,
        priors: (alpha, beta),
        deveaud,
        validation_k,
        rows,
        seconds: start.elapsed().as_secs_f64(),
        queries: (train.vocabulary().clone(), train_ids, trials),
    })
}

/// The rows of the model-free baselines on the missing and out-of-context
/// tasks: popularity and co-occurrence, counted over the training scenes.
fn baseline_rows(trials: &[Trial], pop: Popularity, train: &[Vec<u32>], v: usize) -> Vec<Row> {
    let co = Cooccurrence::from_scenes(train, v);
    let mut r = Row::named("popularity");
    r.set_missing(missing_accuracy(trials, |_, s| pop.missing(s, 10)));
    r.set_outlier(outlier_accuracy(trials, |_, s| pop.outlier_scores(s)));
    let mut c = Row::named("co-occurrence");
    c.set_missing(missing_accuracy(trials, |_, s| co.missing(s, 10)));
    c.set_outlier(outlier_accuracy(trials, |_, s| co.outlier_scores(s)));
    let near = Neighbours::from_scenes(train, v, NEIGHBOURS);
    let mut n = Row::named(format!("nearest training scenes ({NEIGHBOURS}, no LDA)"));
    n.note = format!(
        "the {NEIGHBOURS} training scenes most like the query by cosine on their sets of \
         objects, each voting by its similarity (for the intruder, the neighbours of the rest \
         of the scene)"
    );
    n.set_missing(missing_accuracy(trials, |_, s| near.missing(s, 10)));
    n.set_outlier(outlier_accuracy(trials, |_, s| near.outlier_scores(s)));
    vec![r, c, n]
}

/// Fills each row's `vs_cooccurrence` from the hits of the row named
/// `co-occurrence`, on the same trials.
fn against_cooccurrence(rows: &mut [Row], trials: &[Trial]) {
    let Some(co) = rows.iter().find(|r| r.method == "co-occurrence").map(|r| r.hits.clone()) else {
        return;
    };
    for r in rows.iter_mut().filter(|r| r.method != "co-occurrence") {
        r.vs_cooccurrence = lead(trials, &r.hits, &co);
    }
}

/// The neighbours the nearest-scenes baseline reads (the count the issue's
/// measurement used; not tuned here).
pub const NEIGHBOURS: usize = 50;

/// A model with its name in the report.
type Named = (String, LdaModel);

/// A score at each K tried, (K, score).
type Scores = Vec<(usize, f64)>;

/// The K of the highest score, the fewest contexts among equals.
fn best_k(scores: &Scores) -> Option<usize> {
    scores
        .iter()
        .fold(None, |b: Option<(usize, f64)>, &(k, x)| match b {
            Some((_, y)) if y >= x => b,
            _ => Some((k, x)),
        })
        .map(|(k, _)| k)
}

/// The models fitted on all of train, with their row names: LDA at K = the
/// category count, at the K Deveaud 2014 prefers on `k_grid` (with the score
/// of each K tried) and at `k_best` (the validation's choice), the context
/// model the default network grows, and the ones the held-out criterion
/// grows (learned priors, then its own: last).
fn models(
    train: &Corpus,
    k_cat: usize,
    k_best: usize,
    (alpha, beta): (f64, f64),
    p: &ExperimentParams,
) -> Result<(Vec<Named>, Scores)> {
    let fixed = fit(train, k_cat, alpha, beta, p, 100);
    let mut deveaud = vec![];
    let mut chosen = (k_cat, f64::NEG_INFINITY, None);
    let mut at_best = None;
    for &k in p.k_grid.iter().filter(|&&k| k >= 2 && k <= train.len() / 2) {
        let m = fit(train, k, alpha, beta, p, 200 + k as u64);
        let score = deveaud_2014(&m.p_object_given_context()).expect("phi rows are equal length");
        deveaud.push((k, score));
        if k == k_best {
            at_best = Some(m.clone());
        }
        if score > chosen.1 {
            chosen = (k, score, Some(m));
        }
    }
    let at_best =
        at_best.unwrap_or_else(|| fit(train, k_best, alpha, beta, p, 200 + k_best as u64));
    // The context model grown on train by the default network, with the
    // priors it was trained with (as `cinet estimate` runs for a user).
    let mut cinet =
        Decider::Policy(Box::new(CinetPolicy { net: cinet::net::default_net(), threshold: 0.5 }));
    let grown = cinet::online::estimate(
        train,
        ContextModelParams { seed: p.seed, ..ContextModelParams::default() },
        &mut cinet,
        None,
    )?;
    // The model `cinet estimate --policy heldout` grows on train: its own
    // alphas (held-out likelihood picks one) and K by the held-out criterion.
    let mut heldout = Decider::HeldOut(p.heldout.clone());
    let held = cinet::online::estimate(
        train,
        ContextModelParams { seed: p.seed, ..ContextModelParams::default() },
        &mut heldout,
        Some(60),
    )?;
    let held_name = format!(
        "heldout-grown, K = {} (held-out criterion on train, alpha {})",
        held.contexts,
        held.model.params().alpha
    );
    // The same criterion with the priors learned, as `cinet estimate --policy
    // heldout --learn-priors` runs it: one walk from the default start.
    let mut heldout = Decider::HeldOut(p.heldout.clone());
    let params = ContextModelParams { seed: p.seed, learn_priors: true, ..Default::default() };
    let learned = cinet::online::estimate(train, params, &mut heldout, Some(60))?;
    let learned_name = format!(
        "learned-priors heldout-grown, K = {} (held-out criterion on train, alpha {:.4} and \
         beta {:.4} learned)",
        learned.contexts,
        learned.model.lda().alpha(),
        learned.model.lda().beta()
    );
    let models = vec![
        (format!("LDA, fixed K = {k_cat} (category count)"), fixed),
        (
            format!("LDA, K = {} (Deveaud 2014 on train)", chosen.0),
            chosen.2.unwrap_or_else(|| fit(train, k_cat, alpha, beta, p, 100)),
        ),
        (format!("LDA, K = {k_best} (best validation missing top-5 on train)"), at_best),
        (
            format!("cinet-grown, K = {} (default network on train)", grown.contexts),
            grown.model.lda().clone(),
        ),
        (learned_name, learned.model.lda().clone()),
        (held_name, held.model.lda().clone()),
    ];
    Ok((models, deveaud))
}

fn split((a, b): (f64, f64)) -> (Option<f64>, Option<f64>) {
    (Some(a), Some(b))
}

/// The validation part of train: the scenes models are fitted on, and the
/// missing-object trials drawn from the rest (at least `min_trials`).
fn validation(data: &Dataset, p: &ExperimentParams, min_trials: usize) -> (Corpus, Vec<Trial>) {
    let mut order: Vec<usize> = (0..data.train.len()).collect();
    Rng::new(derive_seed(p.seed, 2)).shuffle(&mut order);
    let n_val = (data.train.len() as f64 * p.validation_share).round() as usize;
    let fit_part = corpus_of(order[n_val..].iter().map(|&i| &data.train[i]));
    let val: Vec<LabeledScene> = order[..n_val].iter().map(|&i| data.train[i].clone()).collect();
    let (val_ids, _) = to_ids(&val, fit_part.vocabulary());
    let v = fit_part.vocabulary().len();
    let fit_ids: Vec<Vec<u32>> = fit_part.scenes().iter().map(|s| s.objects.clone()).collect();
    let pop = Popularity::from_scenes(&fit_ids, v);
    let trials = make_trials(&val_ids, &pop, v, min_trials, derive_seed(p.seed, 3));
    (fit_part, trials)
}

/// Validation missing top-5 of a model fitted on the fitting part.
fn validation_top5(m: &LdaModel, trials: &[Trial]) -> f64 {
    let re = Reasoner::new(m, FoldInMethod::FixedPoint);
    missing_accuracy(trials, |_, s| re.missing_ids(s, 10, 0)).top[1]
}

/// Validation missing top-5 of each (alpha, beta): fit on the rest of train.
fn choose_priors(data: &Dataset, k: usize, p: &ExperimentParams) -> Vec<(f64, f64, f64)> {
    let (fit_part, trials) = validation(data, p, p.min_trials.min(500));
    let mut out = vec![];
    for &alpha in &p.alphas {
        for &beta in &p.betas {
            let m = fit(&fit_part, k, alpha, beta, p, 4);
            out.push((alpha, beta, validation_top5(&m, &trials)));
        }
    }
    out
}

/// Validation missing top-5 at each K of `p.k_grid` with the chosen priors,
/// on at least `p.min_trials` trials: which fixed K reasons best, chosen on
/// train alone.
fn choose_k(data: &Dataset, (alpha, beta): (f64, f64), p: &ExperimentParams) -> Scores {
    let (fit_part, trials) = validation(data, p, p.min_trials);
    p.k_grid
        .iter()
        .filter(|&&k| k >= 1 && k <= fit_part.len() / 2)
        .map(|&k| (k, validation_top5(&fit(&fit_part, k, alpha, beta, p, 400 + k as u64), &trials)))
        .collect()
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
            .scenes()
            .iter()
            .zip(&w.truth.theta)
            .map(|(s, th)| {
                let labels =
                    s.objects.iter().map(|&o| w.corpus.vocabulary().label(o).to_owned()).collect();
                let c = (0..3).max_by(|&a, &b| th[a].total_cmp(&th[b])).unwrap();
                (labels, Some(format!("room{c}")), None)
            })
            .collect();
        Dataset::split("synthetic", scenes, 1)
    }

    #[test]
    fn the_best_k_is_the_fewest_contexts_among_equal_scores() {
        assert_eq!(best_k(&vec![(2, 0.3), (4, 0.5), (6, 0.5), (8, 0.4)]), Some(4));
        assert_eq!(best_k(&vec![]), None);
    }

    #[test]
    fn the_experiment_runs_and_lda_finds_the_structure() {
        let data = dataset();
        assert_eq!((data.train.len(), data.test.len()), (160, 80));
        let p = ExperimentParams {
            sweeps: 60,
            k_grid: vec![2, 3, 4],
            min_trials: 100,
            heldout: cinet::heldout::HeldOut {
                sweeps: 100,
                average: 10,
                min_walk: 5,
                patience: 2,
                alphas: vec![0.1],
                ..Default::default()
            },
            states: 5,
            chains: 2,
            ..Default::default()
        };
        let r = run(&data, &p).unwrap();
        assert_eq!(r.categories.0, 3);
        assert!(r.trials >= 100);
        let row = |name: &str| r.rows.iter().find(|x| x.method.starts_with(name)).unwrap();
        let lda = row("LDA, fixed K = 3 (category count), fixed-point");
        let pop = row("popularity");
        assert!(lda.missing.unwrap()[1] > pop.missing.unwrap()[1], "{:?}", r.rows);
        assert!(lda.category_knn.unwrap() > 0.9, "{:?}", lda);
        assert!(lda.outlier_popular.unwrap() > 0.7, "{:?}", lda);
        assert!(row("cinet-grown").missing.is_some());
        let learned = row("learned-priors heldout-grown");
        assert!(learned.missing.unwrap()[1] > pop.missing.unwrap()[1], "{:?}", learned);
        assert!(learned.method.contains("alpha 0.") && learned.contexts >= Some(2), "{learned:?}");
        let averaged = row("LDA, fixed K = 3 (category count), 5 states");
        assert!(averaged.outlier_popular.unwrap() > 0.7, "{:?}", averaged);
        let ensemble = row("heldout-grown and 1 more chains");
        assert!(ensemble.missing.unwrap()[1] > pop.missing.unwrap()[1], "{:?}", ensemble);
        assert!(ensemble.outlier_popular.unwrap() > 0.7, "{:?}", ensemble);
        assert_eq!(ensemble.category_knn, None);
        // The fixed K that reasons best on the validation part of train.
        assert_eq!(r.validation_k.iter().map(|x| x.0).collect::<Vec<_>>(), [2, 3, 4]);
        let chosen = r.rows.iter().find(|x| x.method.contains("best validation")).unwrap();
        assert_eq!(chosen.contexts, best_k(&r.validation_k), "{:?}", r.validation_k);
        assert!(chosen.missing.unwrap()[1] > pop.missing.unwrap()[1], "{chosen:?}");
        // The held-out criterion finds the three rooms.
        assert_eq!(row("heldout-grown").contexts, Some(3), "{:?}", r.rows);
        // The grown model with the training scenes mixed in, and the memory alone.
        let mixed = row("heldout-grown, K = 3, 5 states, with memory");
        assert_eq!(mixed.contexts, Some(3));
        assert!(mixed.missing.unwrap()[1] > pop.missing.unwrap()[1], "{mixed:?}");
        assert!(mixed.outlier_popular.unwrap() > 0.7, "{mixed:?}");
        assert!(row("heldout-grown and 1 more chains, with memory").missing.is_some());
        assert_eq!(row("memory alone").contexts, None);
        // And a completer trained on the training scenes mixed in too.
        let net = row("heldout-grown, K = 3, 5 states, with memory and completer");
        assert!(net.missing.unwrap()[1] > pop.missing.unwrap()[1], "{net:?}");
        assert!(net.outlier_uniform.unwrap() > pop.outlier_uniform.unwrap(), "{net:?}");
        assert!(row("heldout-grown and 1 more chains, with memory and completer")
            .missing
            .is_some());
        let alone = row("completer alone");
        assert!(alone.contexts.is_none() && alone.missing.unwrap()[1] > pop.missing.unwrap()[1]);
        let md = r.markdown("cinet reproduce reasoning");
        assert!(md.contains("| popularity |") && md.contains("Deveaud"));
        assert_eq!(r.csv().lines().count(), r.rows.len() + 1);
        // Same seed, same report (but for the time).
        let again = run(&data, &p).unwrap();
        assert_eq!(again.rows, r.rows);
    }
}
