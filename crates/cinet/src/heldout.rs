//! The number of contexts by cross-validated held-out likelihood: the
//! scenes are dealt into folds; for each fold a model of the other scenes is
//! grown one context at a time, exactly as `estimate` grows its model, and
//! at every K each held-out scene's objects are predicted one at a time from
//! the rest of the scene (`cinet_lda::heldout`). The K that predicts the
//! unseen scenes best wins.
//!
//! Why: on sparse scenes (about ten objects, each seen once) every score of
//! the fitted contexts alone (split gains, Deveaud, Cao Juan, entropy) fails,
//! because the fits are poor and the scores read poor fits; prediction of
//! unseen scenes is the one signal that stays well founded there
//! (`../shared/docs/sparse-k.md`), once each fit is given enough sweeps and
//! its contexts are averaged over the chain.
//!
//! Not for: the online loop's per-scene decisions (a [`crate::Policy`] does
//! those); this is a whole-corpus decider, like the metrics.

use cinet_lda::rng::derive_seed;
use cinet_lda::{leave_one_out, mean_phi_every, Corpus, Scene};
use rayon::prelude::*;

use crate::context_model::{ContextModel, ContextModelParams};
use crate::error::{Error, Result};

/// How the held-out criterion fits and scores.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `folds` | 5 | scene d is held out in fold d mod 5 |
/// | `sweeps` | 1000 | Gibbs sweeps of each fit at one context and after each growth, at most |
/// | `budget` | 10,000,000 | token updates a fit is given: sweeps = budget / tokens, from 40 up to `sweeps` (sparse corpora need many sweeps, dense ones converge in few) |
/// | `scored` | 2,500 | held-out scenes scored at each K, at most (a seeded choice, the same at every K): leave-one-out costs a fold-in per object |
/// | `average` | 200 | states of the chain each scored phi is averaged over, at most |
/// | `every` | 10 | sweeps between two averaged states, at most (both are cut so that the states take at most twice a fit's sweeps: [`HeldOut::averaging`]) |
/// | `patience` | 8 | stop the walk this many contexts past the best so far (never before `min_walk`) |
/// | `alphas` | 0.9, 0.3, 0.1 | the scene-context priors tried; the one whose best K predicts best is kept (by `estimate`); none: the model's own |
/// | `min_walk` | 20 | walk at least this far: the score can dip below one context's before it rises |
/// | `fits` | every fold | the folds fitted and scored, from the first (1: one split, as a perplexity is usually measured) |
/// | `rule` | one standard error | how the walk's scores become a count |
/// | `shed` | on | after the walk, shed contexts one at a time from the best K's models, scoring each, while the rule steps down ([`walk`]) |
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOut {
    /// Number of folds (>= 2).
    pub folds: usize,
    /// Folds fitted and scored (1 to `folds`); `None`: every fold.
    pub fits: Option<usize>,
    /// How the walk's scores become a count.
    pub rule: HeldOutRule,
    /// Sweeps per fit and per growth, at most.
    pub sweeps: usize,
    /// Token updates per fit, which sets the sweeps below `sweeps`.
    pub budget: usize,
    /// Held-out scenes scored, at most, over all folds.
    pub scored: usize,
    /// States averaged into each scored phi (>= 1).
    pub average: usize,
    /// Sweeps between two averaged states (>= 1).
    pub every: usize,
    /// Contexts past the best before the walk stops.
    pub patience: usize,
    /// Contexts the walk reaches before patience applies.
    pub min_walk: usize,
    /// Scene-context priors to try (each > 0); empty: the model's own alpha.
    pub alphas: Vec<f64>,
    /// After the walk, fit the Ks below the best again by shedding from the
    /// best K's models (one standard error rule only; [`walk`]).
    pub shed: bool,
}

/// The most sweeps a budgeted fit is given ([`HeldOut::sweeps`]' default).
pub const MAX_FIT_SWEEPS: usize = 1000;

/// The sweeps a fit of `tokens` tokens gets from a budget of token updates:
/// budget / tokens, from 40 (or `max`, if less) up to `max`. Sparse corpora
/// need many sweeps, dense ones converge in few.
pub fn budget_sweeps(budget: usize, tokens: usize, max: usize) -> usize {
    (budget / tokens.max(1)).clamp(40.min(max), max)
}

/// How a held-out walk's scores become a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeldOutRule {
    /// The fewest contexts within one standard error of the best ([`choose`]).
    OneStandardError,
    /// The best score, as a topic-number metric reads a walk (`metric:perplexity`).
    Best,
}

/// The scene-context priors [`HeldOut`] tries by default: the paper's
/// generator value and two that let a scene be mostly one context, as real
/// scenes of a few objects are (on SUN RGB-D's 25-type subset alpha 0.1
/// predicts held-out objects 0.12 nats better than 0.9).
pub const HELDOUT_ALPHAS: [f64; 3] = [0.9, 0.3, 0.1];

impl Default for HeldOut {
    fn default() -> Self {
        HeldOut {
            folds: 5,
            fits: None,
            rule: HeldOutRule::OneStandardError,
            sweeps: MAX_FIT_SWEEPS,
            budget: 10_000_000,
            scored: 2500,
            average: 200,
            every: 10,
            patience: 8,
            min_walk: 20,
            alphas: HELDOUT_ALPHAS.to_vec(),
            shed: true,
        }
    }
}

impl HeldOut {
    /// `metric:perplexity`: the K of the lowest held-out perplexity (the best
    /// score: perplexity is exp(-score)) on one split, every fifth scene held
    /// out and a model of the others grown to the limit, at the model's own
    /// alpha. The classic way to pick a topic number (Blei, Ng and Jordan
    /// 2003, section 7.1), scored as the held-out criterion scores.
    pub fn perplexity() -> Self {
        HeldOut {
            fits: Some(1),
            rule: HeldOutRule::Best,
            patience: usize::MAX,
            min_walk: 0,
            alphas: vec![],
            ..HeldOut::default()
        }
    }

    /// The index of the point `self.rule` picks from a walk; `None` for an
    /// empty walk.
    pub fn pick(&self, points: &[HeldOutPoint]) -> Option<usize> {
        match self.rule {
            HeldOutRule::OneStandardError => choose(points),
            // The metrics' own rule: the first of equal bests, the fewest contexts.
            HeldOutRule::Best => {
                crate::policy::best_k(points.iter().enumerate().map(|(i, p)| (i, p.score)))
            }
        }
    }

    /// The alphas a walk is made at: `alphas`, or `own` where none are given.
    pub fn alphas_or(&self, own: f64) -> Vec<f64> {
        if self.alphas.is_empty() {
            vec![own]
        } else {
            self.alphas.clone()
        }
    }

    /// Checks the settings; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        if !(2..=100).contains(&self.folds) {
            return Err(Error::param("folds", self.folds, "must be 2 to 100"));
        }
        if let Some(fits) = self.fits.filter(|f| !(1..=self.folds).contains(f)) {
            return Err(Error::param("fits", fits, "must be 1 to the number of folds"));
        }
        if self.average == 0 {
            return Err(Error::param("average", 0, "must be at least 1"));
        }
        if self.every == 0 {
            return Err(Error::param("every", 0, "must be at least 1"));
        }
        if self.alphas.iter().any(|a| !(a.is_finite() && *a > 0.0)) {
            return Err(Error::param("alphas", format!("{:?}", self.alphas), "positive numbers"));
        }
        Ok(())
    }

    /// The sweeps of each fit of a corpus of `tokens` tokens.
    pub fn sweeps_for(&self, tokens: usize) -> usize {
        budget_sweeps(self.budget, tokens, self.sweeps)
    }

    /// The states a fold's scored phi is averaged over and the sweeps between
    /// two, for a fold of `tokens` tokens: `average` states `every` sweeps
    /// apart, moved closer (down to consecutive states) and then made fewer
    /// until they take at most twice the sweeps of a fit.
    ///
    /// Why so many: on sparse scenes one state's contexts are noisy, and 50
    /// consecutive states are still close to one state. On a sparse world of
    /// 20 contexts (`cargo run --release -p cinet-lda --example
    /// sparse_predictive -- 20 7020001`) a chain at K = 20 predicts held-out
    /// objects at -5.630 nats with 50 consecutive states, -5.594 with 200
    /// states 10 sweeps apart, and one context at -5.596; with the former the
    /// walk's score at the true K stayed below one context's. A dense corpus
    /// gets few sweeps a fit (its fits converge in few), so its states stay
    /// consecutive.
    pub fn averaging(&self, tokens: usize) -> (usize, usize) {
        let cap = 2 * self.sweeps_for(tokens);
        let every = self.every.min(cap / self.average.max(1)).max(1);
        let states = self.average.min(cap / every).max(1);
        (states, every)
    }

    /// Whether a walk that has reached `k` contexts with its best score at
    /// `best` should stop (below `kmax`).
    fn done(&self, k: usize, best: usize) -> bool {
        k >= self.min_walk && k >= best.saturating_add(self.patience)
    }
}

/// One K of the walk.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOutPoint {
    /// Contexts of the models.
    pub contexts: usize,
    /// Held-out log-likelihood per object over every fold (nats; larger is better).
    pub score: f64,
    /// The same sum per scored scene, in corpus order (0 for scenes of fewer
    /// than two objects).
    pub by_scene: Vec<f64>,
    /// The scored scenes' indices in the corpus, in the order of `by_scene`
    /// (scene d was held out in fold d mod folds).
    pub scenes: Vec<usize>,
}

/// The walk's answer: from the best score down, the fewest contexts whose
/// held-out scores stay within one standard error of the best's (the
/// standard error of the scene-by-scene differences, as totals over the
/// scenes), stepping over at most [`STEP_OVER`] K in a row that is not.
/// Past the true count the score levels off rather than falls, so the best
/// score alone overshoots by fit noise; the one-standard-error rule (Hastie,
/// Tibshirani and Friedman, 7.10) takes the simplest model the data cannot
/// tell from it. It walks down one K at a time rather than jumping to the
/// fewest within, since the score dips below one context's before it rises.
/// `None` for an empty walk.
pub fn choose(points: &[HeldOutPoint]) -> Option<usize> {
    let best = (0..points.len()).max_by(|&a, &b| points[a].score.total_cmp(&points[b].score))?;
    let within = |i: usize| {
        let diff: Vec<f64> =
            points[best].by_scene.iter().zip(&points[i].by_scene).map(|(b, x)| b - x).collect();
        let n = diff.len() as f64;
        let mean = diff.iter().sum::<f64>() / n;
        let var = diff.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        mean * n <= (var * n).sqrt()
    };
    // One K down at a time, or past a K none of whose fits is within; where
    // a K has two fits (grown, and shed from a larger K: `HeldOut::shed`),
    // the better of those within.
    let mut chosen = best;
    loop {
        let k = points[chosen].contexts;
        let below = (1..=STEP_OVER + 1).find_map(|step| {
            (0..points.len())
                .filter(|&i| points[i].contexts + step == k && within(i))
                .max_by(|&a, &b| points[a].score.total_cmp(&points[b].score))
        });
        match below {
            Some(i) => chosen = i,
            None => return Some(chosen),
        }
    }
}

/// The Ks in a row [`choose`] may step over on its way down when none of
/// their fits is within one standard error of the best. Why one: a single K
/// can be a poor local optimum in every fit, its grown and its shed one
/// alike, between two that are not (the paper's dense worlds at k = 3 and 7
/// scored K = 4 and 9 below both neighbours and answered 5 and 10), while
/// the dip below one context's at small K spans several.
pub const STEP_OVER: usize = 1;

/// Whether every scene lists each object at most once (real detections do).
pub fn presence_only(corpus: &Corpus) -> bool {
    let mut seen = vec![u32::MAX; corpus.vocabulary().len()];
    corpus.scenes().iter().enumerate().all(|(d, s)| {
        s.objects.iter().all(|&o| std::mem::replace(&mut seen[o as usize], d as u32) != d as u32)
    })
}

/// One fold: a model of the other scenes, and the scenes it predicts.
struct Fold {
    model: ContextModel,
    held: Held,
}

/// A fold's held-out scenes: their indices in the corpus, and their objects
/// less those the fold's other scenes never hold. Any model gives an object it
/// never saw only its smoothing mass, beta / (n_c + V beta), which grows with
/// K for no reason in the data (each context holds fewer objects): on scenes
/// with false detections or a long tail of rare labels, the score of unseen
/// objects alone rose with K without end (a world calibrated to SUN RGB-D at
/// k = 2 walked to 36; without its false detections, 2). The unseen objects
/// are the same at every K, so leaving them out keeps every K's score fair.
struct Held {
    scenes: Vec<usize>,
    known: Vec<Vec<u32>>,
}

/// Walks K = 1 up to `kmax` (or until [`HeldOut`]'s patience runs out),
/// growing one model per fold and, alongside, `full`, the model of the whole
/// corpus (grown with the same sweeps), which `visit` sees at every K with
/// the point just scored. Folds run in parallel; each has its own seed, so
/// the walk is the same on any number of threads.
///
/// With [`HeldOut::shed`], the walk then goes back down from the best K: the
/// best K's models (folds and whole corpus) shed their smallest context and
/// are scored again at K - 1, then K - 2, ..., for as long as [`choose`]
/// could still step down to the next (past [`STEP_OVER`] K), each such point
/// after the walk's own in the list. Why: a fit grown to K from K - 1 can
/// keep a poor split that the fit at K + 1 mends, so the score peaks one
/// past the true count (sparse worlds at k = 15 answered 16 on most seeds);
/// a fit shed from the best K keeps what the larger fit found.
///
/// # Errors
/// [`Error::InvalidParam`] for settings out of range or a corpus with fewer
/// scenes than folds.
pub fn walk(
    corpus: &Corpus,
    params: &ContextModelParams,
    ho: &HeldOut,
    kmax: usize,
    mut visit: impl FnMut(&ContextModel, &HeldOutPoint),
) -> Result<Vec<HeldOutPoint>> {
    walk_folds(corpus, params, ho, kmax, true, |full, point| {
        visit(full.expect("the whole corpus's model is grown"), point)
    })
}

/// The number of contexts the held-out criterion picks for `corpus` with
/// `params`'s alpha alone (the folds only: no model of the whole corpus).
///
/// # Errors
/// As [`walk`].
pub fn count(
    corpus: &Corpus,
    params: &ContextModelParams,
    ho: &HeldOut,
    kmax: usize,
) -> Result<usize> {
    let points = points(corpus, params, ho, kmax)?;
    Ok(points[ho.pick(&points).expect("a walk scores one context at least")].contexts)
}

/// The points of [`walk`] at `params`'s alpha, the folds only (no model of
/// the whole corpus): what [`count`] chooses from.
///
/// # Errors
/// As [`walk`].
pub fn points(
    corpus: &Corpus,
    params: &ContextModelParams,
    ho: &HeldOut,
    kmax: usize,
) -> Result<Vec<HeldOutPoint>> {
    walk_folds(corpus, params, ho, kmax, false, |_, _| {})
}

/// [`walk`], with the model of the whole corpus grown only if `with_full`.
fn walk_folds(
    corpus: &Corpus,
    params: &ContextModelParams,
    ho: &HeldOut,
    kmax: usize,
    with_full: bool,
    mut visit: impl FnMut(Option<&ContextModel>, &HeldOutPoint),
) -> Result<Vec<HeldOutPoint>> {
    let sweeps = ho.sweeps_for(corpus.tokens());
    // The folds share the cores out among them (rayon), so their own sweeps
    // stay on one thread each, whatever `params.threads` asks of the model.
    let fit_params = |seed| ContextModelParams {
        fit_sweeps: sweeps,
        grow_sweeps: sweeps,
        seed,
        threads: None,
        ..params.clone()
    };
    let mut folds: Vec<Fold> = deal(corpus, params, ho)?
        .into_iter()
        .enumerate()
        .map(|(f, (held, train))| {
            let model =
                ContextModel::fit(&train, fit_params(derive_seed(params.seed, f as u64 + 1)))?;
            Ok(Fold { model, held })
        })
        .collect::<Result<_>>()?;
    let mut full =
        if with_full { Some(ContextModel::fit(corpus, fit_params(params.seed))?) } else { None };
    let presence = presence_only(corpus);
    let shed = ho.shed && ho.rule == HeldOutRule::OneStandardError;
    let (mut points, mut best) = (Vec::<HeldOutPoint>::new(), 0usize);
    // The models of the best K so far, where the walk sheds from them after.
    let mut at_best: Option<(Vec<ContextModel>, Option<ContextModel>)> = None;
    loop {
        let k = folds[0].model.contexts();
        let models: Vec<_> = folds.iter().map(|f| (f.model.lda(), &f.held)).collect();
        let point = score_folds(params, ho, k, presence, &models);
        visit(full.as_ref(), &point);
        if points.is_empty() || point.score > points[best].score {
            best = points.len();
            if shed {
                at_best = Some((folds.iter().map(|f| f.model.clone()).collect(), full.clone()));
            }
        }
        points.push(point);
        if k >= kmax || ho.done(k, points[best].contexts) {
            break;
        }
        // The folds and the whole corpus grow together, one context each.
        let (grown, full_grew) = rayon::join(
            || folds.par_iter_mut().map(|f| f.model.grow()).collect::<Vec<bool>>(),
            || full.as_mut().is_none_or(|m| m.grow()),
        );
        if !full_grew || grown.contains(&false) {
            break;
        }
    }
    if let Some((mut models, mut full)) = at_best {
        // Each K below the best is fitted again, from the best K's models
        // less their smallest context, for as long as the rule steps down.
        let held: Vec<&Held> = folds.iter().map(|f| &f.held).collect();
        loop {
            let k = models[0].contexts();
            let (folds_shed, full_shed) = rayon::join(
                || models.par_iter_mut().map(ContextModel::shed).collect::<Vec<bool>>(),
                || full.as_mut().is_none_or(ContextModel::shed),
            );
            if !full_shed || folds_shed.contains(&false) {
                break;
            }
            let fits: Vec<_> =
                models.iter().map(ContextModel::lda).zip(held.iter().copied()).collect();
            let point = score_folds(params, ho, k - 1, presence, &fits);
            visit(full.as_ref(), &point);
            points.push(point);
            if !shed_on(&points, k - 1) {
                break;
            }
        }
    }
    Ok(points)
}

/// Whether the shed goes on below `last`, the K it scored last: while
/// [`choose`], where it now stands, is at most [`STEP_OVER`] K above it, so
/// that it could still step down to `last - 1` were that K within.
fn shed_on(points: &[HeldOutPoint], last: usize) -> bool {
    choose(points).is_none_or(|c| points[c].contexts <= last + STEP_OVER)
}

/// Deals `corpus` into `ho.folds` folds: scene d is held out in fold d mod
/// folds, and a seeded choice of each fold's held-out scenes (the same for
/// every K and every fit) is scored. Each fold's held-out scenes and the
/// corpus of its other scenes.
fn deal(corpus: &Corpus, params: &ContextModelParams, ho: &HeldOut) -> Result<Vec<(Held, Corpus)>> {
    ho.check()?;
    if corpus.len() < ho.folds {
        let reason = format!("need at least as many scenes as folds ({})", ho.folds);
        return Err(Error::param("scenes", corpus.len(), reason));
    }
    (0..ho.fits.unwrap_or(ho.folds))
        .map(|f| {
            let (mut held, train): (Vec<usize>, Vec<usize>) =
                (0..corpus.len()).partition(|d| d % ho.folds == f);
            // A seeded choice of the held-out scenes to score, whatever the file's order.
            cinet_lda::rng::Rng::new(derive_seed(params.seed, 77 + f as u64)).shuffle(&mut held);
            held.truncate(ho.scored.div_ceil(ho.folds));
            held.sort_unstable();
            let scenes: Vec<Scene> = train.iter().map(|&d| corpus.scenes()[d].clone()).collect();
            let mut seen = vec![false; corpus.vocabulary().len()];
            scenes.iter().flat_map(|s| &s.objects).for_each(|&o| seen[o as usize] = true);
            let known = held
                .iter()
                .map(|&d| {
                    corpus.scenes()[d]
                        .objects
                        .iter()
                        .copied()
                        .filter(|&o| seen[o as usize])
                        .collect()
                })
                .collect();
            let held = Held { scenes: held, known };
            Ok((held, Corpus::from_parts(corpus.vocabulary().clone(), scenes)?))
        })
        .collect()
}

/// Scores every fold's model at `k` contexts on its held-out scenes, in
/// parallel: phi averaged over states of each fold's chain ([`HeldOut::averaging`]), and
/// each held-out scene's objects predicted from the rest of the scene.
fn score_folds(
    params: &ContextModelParams,
    ho: &HeldOut,
    k: usize,
    presence: bool,
    folds: &[(&cinet_lda::LdaModel, &Held)],
) -> HeldOutPoint {
    let scored: Vec<(usize, Vec<(usize, f64)>)> = folds
        .par_iter()
        .enumerate()
        .map(|(f, &(lda, held))| {
            let mut lda = lda.clone();
            let (states, every) = ho.averaging(lda.tokens());
            let phi = mean_phi_every(&mut lda, states, every);
            let scenes: Vec<&[u32]> = held.known.iter().map(Vec::as_slice).collect();
            let seed = derive_seed(params.seed ^ 0x4E1D_u64, (k * 1000 + f) as u64);
            let (total, by) = leave_one_out(&phi, k, lda.alpha(), &scenes, presence, seed);
            (total.objects, held.scenes.iter().copied().zip(by).collect::<Vec<_>>())
        })
        .collect();
    let objects: usize = scored.iter().map(|s| s.0).sum();
    let mut scored: Vec<(usize, f64)> = scored.into_iter().flat_map(|s| s.1).collect();
    scored.sort_unstable_by_key(|&(d, _)| d);
    let (scenes, by_scene): (Vec<usize>, Vec<f64>) = scored.into_iter().unzip();
    let score = by_scene.iter().sum::<f64>() / objects.max(1) as f64;
    HeldOutPoint { contexts: k, score, by_scene, scenes }
}

/// The yardstick that needs no categories: the held-out score of a plain
/// fixed-K LDA at each K of `ks`, on the folds and held-out scenes that
/// [`walk`] scores, each fold fitted from a random start with K contexts and
/// the sweeps `walk` gives a fit. A count is good if its score is close to
/// the best of these.
///
/// # Errors
/// As [`walk`], and for K = 0.
pub fn fixed(
    corpus: &Corpus,
    params: &ContextModelParams,
    ho: &HeldOut,
    ks: &[usize],
) -> Result<Vec<HeldOutPoint>> {
    let sweeps = ho.sweeps_for(corpus.tokens());
    let dealt = deal(corpus, params, ho)?;
    let presence = presence_only(corpus);
    ks.iter()
        .map(|&k| {
            if k == 0 {
                return Err(Error::param("contexts", 0, "must be at least 1"));
            }
            let fits: Vec<cinet_lda::LdaModel> = dealt
                .par_iter()
                .enumerate()
                .map(|(f, (_, train))| {
                    let lp = cinet_lda::LdaParams {
                        alpha: params.alpha,
                        beta: params.beta,
                        sweeps,
                        seed: derive_seed(params.seed ^ 0xF1_u64, (k * 1000 + f) as u64),
                        ..cinet_lda::LdaParams::new(k)
                    };
                    Ok(cinet_lda::LdaModel::fit(train, &lp.check()?))
                })
                .collect::<Result<_>>()?;
            let folds: Vec<_> = fits.iter().zip(&dealt).map(|(m, (h, _))| (m, h)).collect();
            Ok(score_folds(params, ho, k, presence, &folds))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::synth::{sample_world, SceneSize, WorldParams};

    /// Scene-by-scene scores of 100 scenes: +-0.5 about `l`, alternately.
    fn level(l: f64) -> Vec<f64> {
        near(l, 1.0)
    }

    /// As [`level`], the spread scaled by `spread`.
    fn near(l: f64, spread: f64) -> Vec<f64> {
        (0..100).map(|i| l + spread * [0.5, -0.5][i % 2]).collect()
    }

    fn point(contexts: usize, by_scene: Vec<f64>) -> HeldOutPoint {
        let score = by_scene.iter().sum::<f64>() / by_scene.len() as f64;
        let scenes = (0..by_scene.len()).collect();
        HeldOutPoint { contexts, score, by_scene, scenes }
    }

    #[test]
    fn states_are_spaced_on_sparse_corpora_and_stay_consecutive_on_dense_ones() {
        let ho = HeldOut::default();
        // A sparse fold of 8,000 tokens gets 1,000 sweeps a fit: 200 states 10 apart.
        assert_eq!(ho.averaging(8_000), (200, 10));
        // A dense fold of 115,000 tokens gets 86 sweeps a fit: 172 consecutive states.
        assert_eq!(ho.averaging(115_000), (172, 1));
        for tokens in [1, 100, 5_000, 20_000, 60_000, 1_000_000, 100_000_000] {
            let (states, every) = ho.averaging(tokens);
            assert!(states >= 1 && every >= 1, "{tokens}: {states} x {every}");
            assert!(states * every <= 2 * ho.sweeps_for(tokens), "{tokens}: {states} x {every}");
        }
    }

    #[test]
    fn the_answer_is_the_fewest_contexts_within_one_standard_error_of_the_best() {
        // One context, a dip, a rise to a plateau at 4..=6, a fall.
        let pts = vec![
            point(1, level(-5.0)),
            point(2, level(-5.2)),
            point(3, level(-4.5)),
            point(4, level(-4.0)),
            point(5, near(-4.0 + 0.01, 0.5)),
            point(6, level(-4.01)),
            point(7, level(-4.3)),
        ];
        // The best is 5, but 4 is within its standard error; 3 is not, so the
        // walk down stops at 4 and never reaches one context past the dip.
        assert_eq!(choose(&pts).map(|i| pts[i].contexts), Some(4));
        assert_eq!(choose(&pts[..1]), Some(0));
        assert_eq!(choose(&[]), None);
    }

    #[test]
    fn a_second_fit_at_a_k_lets_the_rule_step_down_where_the_first_did_not() {
        let mut pts = vec![
            point(1, level(-5.0)),
            point(2, level(-4.6)),
            point(3, level(-4.3)),
            point(4, level(-4.0)),
            point(5, level(-4.2)),
        ];
        // The grown fit at 3 is out of the best's standard error.
        assert_eq!(choose(&pts).map(|i| pts[i].contexts), Some(4));
        // Fits shed from 4: 3 is within and 2 is not, so the walk stops at the shed 3.
        pts.push(point(3, near(-4.0 - 0.001, 0.5)));
        pts.push(point(2, level(-4.5)));
        assert_eq!(choose(&pts), Some(5));
        // A shed fit that beats every grown one is the best, and the walk goes on from it.
        pts[6] = point(2, level(-3.99));
        assert_eq!(choose(&pts), Some(6));
    }

    #[test]
    fn one_poor_k_between_two_good_ones_is_stepped_over_and_two_are_not() {
        // A dense world of k = 3 as the walk scored it: K = 4 a poor fit, 5 the best by a hair.
        let mut pts = vec![
            point(1, level(-4.0)),
            point(2, level(-3.9)),
            point(3, near(-3.75 - 0.001, 0.5)),
            point(4, level(-3.8)),
            point(5, level(-3.75)),
        ];
        assert_eq!(choose(&pts).map(|i| pts[i].contexts), Some(3));
        // Two poor Ks in a row stop the walk down where it stands.
        pts[2] = point(3, level(-3.8));
        pts[1] = point(2, near(-3.75 - 0.001, 0.5));
        assert_eq!(choose(&pts).map(|i| pts[i].contexts), Some(5));
    }

    #[test]
    fn the_shed_goes_on_while_the_rule_could_still_step_down_and_stops_after_two_poor_ks() {
        // Grown to 6, the best; then shed fits at 5, 4, 3, ... as the loop scores them.
        let mut pts: Vec<HeldOutPoint> =
            (1..=6).map(|k| point(k, level(-4.0 - 0.1 * (6 - k) as f64))).collect();
        let best = near(-4.0 - 0.001, 0.5);
        pts.push(point(5, best.clone()));
        // 5 is within: the rule stands on it and could step to 4.
        assert!(shed_on(&pts, 5));
        pts.push(point(4, level(-4.2)));
        // 4 is not, but one poor K may be stepped over: 3 is still worth a fit.
        assert!(shed_on(&pts, 4));
        let mut stepped = pts.clone();
        pts.push(point(3, level(-4.3)));
        // 4 and 3 both poor: the answer stays 5 whatever lies below, so the shed stops.
        assert!(!shed_on(&pts, 3));
        assert_eq!(choose(&pts).map(|i| pts[i].contexts), Some(5));
        // Had 3 been within, the rule would stand on it and the shed go on to 2.
        stepped.push(point(3, best));
        assert_eq!(choose(&stepped).map(|i| stepped[i].contexts), Some(3));
        assert!(shed_on(&stepped, 3));
    }

    #[test]
    fn presence_only_corpora_are_told_from_counted_ones() {
        let mut p = WorldParams { seed: 3, ..WorldParams::new(2, 30) };
        assert!(!presence_only(&sample_world(&p).unwrap().corpus));
        p.presence_only = true;
        p.scene_size = SceneSize::Poisson(8.0);
        assert!(presence_only(&sample_world(&p).unwrap().corpus));
    }

    #[test]
    fn the_walk_finds_the_contexts_of_a_sparse_world_on_any_thread_count() {
        let mut p = WorldParams::new(3, 400);
        p.seed = 21;
        p.scene_size = SceneSize::Poisson(12.0);
        p.presence_only = true;
        let w = sample_world(&p).unwrap();
        let ho = HeldOut {
            folds: 3,
            sweeps: 150,
            average: 10,
            patience: 2,
            min_walk: 4,
            budget: usize::MAX,
            scored: 1000,
            alphas: vec![0.9],
            shed: false,
            ..HeldOut::default()
        };
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut sizes = vec![];
            let pts = pool.install(|| {
                walk(&w.corpus, &ContextModelParams::default(), &ho, 8, |m, _| {
                    sizes.push(m.contexts())
                })
            });
            (pts.unwrap(), sizes)
        };
        let (pts, sizes) = run(2);
        let best = pts.iter().max_by(|a, b| a.score.total_cmp(&b.score)).unwrap();
        assert_eq!(best.contexts, 3, "{:?}", pts.iter().map(|p| p.score).collect::<Vec<_>>());
        // Patience: two past the best, and never short of min_walk.
        assert_eq!(pts.len(), 5);
        assert_eq!(sizes, vec![1, 2, 3, 4, 5]);
        assert_eq!(run(1).0, pts);
        // Shedding from the best K's models: the same walk, then fits below
        // the best for as long as the rule steps down, on any thread count.
        let shed = HeldOut { shed: true, ..ho.clone() };
        let shed_run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| points(&w.corpus, &ContextModelParams::default(), &shed, 8)).unwrap()
        };
        let with_shed = shed_run(2);
        assert_eq!(with_shed[..pts.len()], pts[..]);
        let below: Vec<usize> = with_shed[pts.len()..].iter().map(|p| p.contexts).collect();
        assert_eq!(below[0], 2, "shed points {below:?}");
        assert!(below.windows(2).all(|w| w[1] + 1 == w[0]), "{below:?}");
        assert_eq!(with_shed[choose(&with_shed).unwrap()].contexts, 3);
        assert_eq!(shed_run(1), with_shed);
        // The fixed-K yardstick scores the same scenes, and the true K beats one context.
        let yard = fixed(&w.corpus, &ContextModelParams::default(), &ho, &[1, 3]).unwrap();
        assert_eq!(yard[0].by_scene.len(), pts[0].by_scene.len());
        assert!(yard[1].score > yard[0].score + 0.1, "{} {}", yard[1].score, yard[0].score);
        assert!(fixed(&w.corpus, &ContextModelParams::default(), &ho, &[0]).is_err());
    }

    #[test]
    fn false_detections_never_seen_in_training_do_not_make_the_walk_run_on() {
        // Two contexts over 60 objects, and a false detection in most scenes,
        // uniform over 3,000 more labels: most of those are seen once, so a
        // held-out scene's false detection is usually unseen by its fold.
        let mut p = WorldParams::new(2, 500);
        p.seed = 4;
        p.objects = 60;
        p.alpha = 0.1;
        p.scene_size = SceneSize::Poisson(8.0);
        p.presence_only = true;
        let w = sample_world(&p).unwrap();
        let labels: Vec<String> = (0..3060).map(|o| format!("o{o}")).collect();
        let mut rng = cinet_lda::rng::Rng::new(9);
        let scenes: Vec<Scene> = w
            .corpus
            .scenes()
            .iter()
            .map(|s| {
                let mut objects = s.objects.clone();
                for _ in 0..2 {
                    if rng.uniform() < 0.6 {
                        objects.push(60 + (rng.uniform() * 3000.0) as u32 % 3000);
                    }
                }
                objects.sort_unstable();
                objects.dedup();
                Scene { objects, category: None }
            })
            .collect();
        let corpus =
            Corpus::from_parts(cinet_lda::Vocabulary::from_labels(&labels), scenes).unwrap();
        let ho = HeldOut {
            folds: 3,
            sweeps: 200,
            average: 10,
            patience: 3,
            min_walk: 6,
            budget: usize::MAX,
            scored: 1000,
            alphas: vec![0.1],
            ..HeldOut::default()
        };
        let params = ContextModelParams { alpha: 0.1, ..ContextModelParams::default() };
        let pts = points(&corpus, &params, &ho, 10).unwrap();
        let scores: Vec<f64> = pts.iter().map(|p| p.score).collect();
        assert_eq!(pts[choose(&pts).unwrap()].contexts, 2, "{scores:?}");
        // Past the truth the score falls, rather than rising with the smoothing mass.
        assert!(scores[5] < scores[1], "{scores:?}");
    }

    #[test]
    fn perplexity_walks_one_split_to_the_limit_and_takes_the_best_score() {
        let pts = vec![point(1, vec![-5.0; 4]), point(2, vec![-4.0; 4]), point(3, vec![-4.0; 4])];
        let ho = HeldOut::perplexity();
        // The first of equal bests; the one-standard-error rule would also say 2 here.
        assert_eq!(ho.pick(&pts), Some(1));
        let dip = vec![point(1, vec![-4.0, -4.2]), point(2, vec![-3.9, -4.25])];
        assert_eq!(ho.pick(&dip), Some(1), "the best score, however close");
        assert_eq!(choose(&dip), Some(0), "one context is within a standard error");
        assert_eq!(ho.pick(&[]), None);
        assert_eq!(ho.alphas_or(0.3), vec![0.3]);

        let mut p = WorldParams::new(3, 300);
        p.seed = 5;
        let w = sample_world(&p).unwrap();
        let ho = HeldOut { sweeps: 100, average: 5, ..HeldOut::perplexity() };
        let params = ContextModelParams::default();
        let pts = points(&w.corpus, &params, &ho, 6).unwrap();
        // No patience: the walk reaches the limit; one fold of 60 scenes is scored.
        assert_eq!(pts.iter().map(|p| p.contexts).collect::<Vec<_>>(), vec![1, 2, 3, 4, 5, 6]);
        assert_eq!(pts[0].scenes, (0..300).step_by(5).collect::<Vec<_>>());
        assert_eq!(count(&w.corpus, &params, &ho, 6).unwrap(), 3);
        assert!(HeldOut { fits: Some(0), ..ho.clone() }.check().is_err());
        assert!(HeldOut { fits: Some(6), ..ho }.check().is_err());
    }
}
