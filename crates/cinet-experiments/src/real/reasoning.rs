//! Scene reasoning on each set of `reproduce real`. These sets have no split
//! of their own, so a seeded fifth of the scenes is held out. Each policy
//! grows its model on the other scenes, as `estimate` would. The held-out
//! scenes' trials then score that model: one object removed (is it in the
//! model's top 5?) and one intruder added (is it the least explained?). The
//! rows beside it are the model-free references and LDA at the yardstick's
//! best fixed K.
//!
//! For: the reasoning table of `real.md`. Not for: the protocol on SUN
//! RGB-D's official split with its choices made on a validation part
//! (`reproduce reasoning`, whose trials and baselines these are).

use cinet::context_model::ContextModelParams;
use cinet::policy::{Decider, FixedPolicy};
use cinet::reasoning::memory::{DEFAULT_NEIGHBOURS, DEFAULT_SHARE};
use cinet::reasoning::{distinct, Ensemble, FoldInMethod, Memory, DEFAULT_STATES};
use cinet::{online, PolicySpec, Reasoner};
use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{Corpus, LdaModel};

use super::RealParams;
use crate::reasoning::baselines::{Cooccurrence, Popularity};
use crate::reasoning::neighbours::Neighbours;
use crate::reasoning::trials::{
    lead, make_trials, missing_accuracy, outlier_accuracy, Hits, MissingScore, OutlierScore, Trial,
};
use crate::reasoning::Paired;
use crate::reasoning::NEIGHBOURS;
use crate::Result;

/// Trials per task, at least: the held-out scenes are reused with fresh draws
/// up to this many, as `reproduce reasoning` does.
pub const MIN_TRIALS: usize = 1000;

/// One method's scores on a set's held-out trials.
#[derive(Debug, Clone, PartialEq)]
pub struct ReasoningRow {
    /// The policy, or the reference's name.
    pub method: String,
    /// Contexts of its model (none for the model-free references).
    pub contexts: Option<usize>,
    /// Missing object: the removed one among the top 5.
    pub missing_top5: f64,
    /// Out of context, the intruder drawn uniformly from the vocabulary.
    pub intruder: f64,
    /// Out of context, the intruder drawn by popularity (harder).
    pub intruder_popular: f64,
    /// Missing top-5 and the uniform intruder less co-occurrence's, on the
    /// same trials (none for co-occurrence itself).
    pub vs_cooccurrence: Option<(Paired, Paired)>,
    /// Each trial's missing top-5 and uniform intruder hit, for the pairing.
    hits: Hits,
}

/// What one set's reasoning gave.
#[derive(Debug, Clone, PartialEq)]
pub struct SetReasoning {
    /// Scenes the models were grown on, and scenes held out.
    pub scenes: (usize, usize),
    /// Trials per task.
    pub trials: usize,
    /// The references first, then one row per policy; none without trials.
    pub rows: Vec<ReasoningRow>,
}

/// The reasoning rows of one set: `corpus` split, the references, LDA at
/// `best_k` (alpha `yard_alpha`, the yardstick's), then each of `p.policies`
/// grown on the training scenes from `p.seed`.
///
/// # Errors
/// A policy that does not parse or whose growth fails (too few scenes for the
/// held-out folds).
pub(super) fn reasoning(
    corpus: &Corpus,
    p: &RealParams,
    best_k: usize,
    yard_alpha: f64,
) -> Result<SetReasoning> {
    let (train, test) = split(corpus, p.seed);
    let v = corpus.vocabulary().len();
    let train_ids: Vec<Vec<u32>> = train.scenes().iter().map(|s| s.objects.clone()).collect();
    // Objects the training scenes never hold are dropped from the queries.
    let mut seen = vec![false; v];
    train_ids.iter().flatten().for_each(|&o| seen[o as usize] = true);
    let test_ids: Vec<Vec<u32>> = test
        .iter()
        .map(|&d| {
            distinct(&corpus.scenes()[d].objects)
                .into_iter()
                .filter(|&o| seen[o as usize])
                .collect()
        })
        .collect();
    let pop = Popularity::from_scenes(&train_ids, v);
    let trials = make_trials(&test_ids, &pop, v, MIN_TRIALS, derive_seed(p.seed, 41));
    let scenes = (train.len(), test.len());
    if trials.is_empty() {
        // No held-out scene can make a trial: nothing to score, no row.
        return Ok(SetReasoning { scenes, trials: 0, rows: vec![] });
    }
    let co = Cooccurrence::from_scenes(&train_ids, v);
    let near = Neighbours::from_scenes(&train_ids, v, NEIGHBOURS);
    let mut rows = vec![
        score_free("popularity", &trials, |s| pop.missing(s, 5), |s| pop.outlier_scores(s)),
        score_free("co-occurrence", &trials, |s| co.missing(s, 5), |s| co.outlier_scores(s)),
        score_free(
            &format!("nearest training scenes ({NEIGHBOURS})"),
            &trials,
            |s| near.missing(s, 5),
            |s| near.outlier_scores(s),
        ),
    ];
    let base = ContextModelParams { seed: p.seed, ..ContextModelParams::default() };
    let fixed = online::estimate(
        &train,
        ContextModelParams { alpha: yard_alpha, ..base.clone() },
        &mut Decider::Policy(Box::new(FixedPolicy(best_k))),
        None,
    )?;
    let name = format!("fixed K = {best_k} (the yardstick's best), alpha {yard_alpha}");
    rows.push(score_model(&name, fixed.model.lda(), &trials, p.seed));
    for name in &p.policies {
        let spec: PolicySpec = name.parse()?;
        let mut decider = spec.build(Some(p.net.clone()), 0.5)?;
        if let Decider::HeldOut(ho) = &mut decider {
            *ho = cinet::heldout::HeldOut { alphas: ho.alphas.clone(), ..p.heldout.clone() };
        }
        let e = online::estimate(&train, base.clone(), &mut decider, None)?;
        rows.push(score_model(name, e.model.lda(), &trials, p.seed));
        rows.push(score_with_memory(name, e.model.lda(), &trials));
    }
    let co = rows.iter().find(|r| r.method == "co-occurrence").map(|r| r.hits.clone());
    for r in rows.iter_mut().filter(|r| r.method != "co-occurrence") {
        r.vs_cooccurrence = co.as_ref().and_then(|co| lead(&trials, &r.hits, co));
    }
    Ok(SetReasoning { scenes, trials: trials.len(), rows })
}

/// The training corpus and the held-out scenes' indices: every fifth scene
/// of a seeded order is held out (at least one, and never all).
fn split(corpus: &Corpus, seed: u64) -> (Corpus, Vec<usize>) {
    let mut order: Vec<usize> = (0..corpus.len()).collect();
    Rng::new(derive_seed(seed, 40)).shuffle(&mut order);
    let n_test = (corpus.len() / 5).clamp(1, corpus.len().saturating_sub(1).max(1));
    let mut test = order[..n_test].to_vec();
    test.sort_unstable();
    let mut train: Vec<usize> = order[n_test..].to_vec();
    train.sort_unstable();
    let scenes = train.iter().map(|&d| corpus.scenes()[d].clone()).collect();
    let train = Corpus::from_parts(corpus.vocabulary().clone(), scenes)
        .expect("the scenes are the corpus's own");
    (train, test)
}

/// A model-free reference's scores.
fn score_free(
    method: &str,
    trials: &[Trial],
    missing: impl Fn(&[u32]) -> Vec<(u32, f64)>,
    outlier: impl Fn(&[u32]) -> Vec<(u32, f64)>,
) -> ReasoningRow {
    let m = missing_accuracy(trials, |_, s| missing(s));
    row(method, None, m, outlier_accuracy(trials, |_, s| outlier(s)))
}

/// A model's scores, its contexts averaged over `cinet missing`'s default
/// number of states, fold-in by fixed point (the answers a user gets).
fn score_model(method: &str, lda: &LdaModel, trials: &[Trial], seed: u64) -> ReasoningRow {
    let re = Reasoner::averaged(lda, DEFAULT_STATES, FoldInMethod::FixedPoint);
    let at = |i: usize| derive_seed(seed, 1_000_000 + i as u64);
    let m = missing_accuracy(trials, |i, s| re.missing_ids(s, 5, at(i)));
    let o = outlier_accuracy(trials, |i, s| re.outlier_scores_ids(s, at(i)));
    row(method, Some(lda.contexts()), m, o)
}

/// [`score_model`]'s answers with the memory of the training scenes mixed
/// in at the library's defaults (`cinet missing --neighbours 200`).
fn score_with_memory(policy: &str, lda: &LdaModel, trials: &[Trial]) -> ReasoningRow {
    let re = Reasoner::averaged(lda, DEFAULT_STATES, FoldInMethod::FixedPoint);
    let e =
        Ensemble::of(re).with_memory(Memory::from_model(lda, DEFAULT_NEIGHBOURS), DEFAULT_SHARE);
    let m = missing_accuracy(trials, |_, s| e.missing_ids(s, 5));
    let o = outlier_accuracy(trials, |_, s| e.outlier_scores_ids(s));
    let name =
        format!("{policy}, with memory ({DEFAULT_NEIGHBOURS} scenes, share {DEFAULT_SHARE})");
    row(&name, Some(lda.contexts()), m, o)
}

/// The row of one method's scores.
fn row(method: &str, contexts: Option<usize>, m: MissingScore, o: OutlierScore) -> ReasoningRow {
    ReasoningRow {
        method: method.into(),
        contexts,
        missing_top5: m.top[1],
        intruder: o.uniform,
        intruder_popular: o.popular,
        vs_cooccurrence: None,
        hits: (m.hits, o.hits),
    }
}
