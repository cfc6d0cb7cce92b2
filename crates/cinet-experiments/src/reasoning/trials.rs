//! The trials of `reproduce reasoning` and how a method is scored on them:
//! a test scene with one known object removed (what is missing?) and the same
//! scene with an intruder added, drawn uniformly or by popularity (what is
//! out of context?).
//!
//! For: drawing the trials once, so every method sees the same ones, and the
//! accuracies over them. Not for: the methods' answers themselves (LDA's are
//! `cinet::reasoning`'s, the baselines' [`super::baselines`]').

use cinet::reasoning::distinct;
use cinet::reasoning::outlier::argmin;
use cinet_lda::rng::{derive_seed, Rng};

use super::baselines::Popularity;

/// One test trial: a scene's known objects with one removed, and intruders.
pub(super) struct Trial {
    rest: Vec<u32>,
    removed: u32,
    /// rest with a uniform intruder inserted, and the intruder.
    uniform: (Vec<u32>, u32),
    /// rest with a popularity-drawn intruder inserted, and the intruder.
    popular: (Vec<u32>, u32),
}

/// Draws the trials: scenes with at least two distinct known objects, in
/// order, repeated (with fresh draws) until there are `min_trials`.
pub(super) fn make_trials(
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
pub(super) fn missing_accuracy(
    trials: &[Trial],
    rank: impl Fn(usize, &[u32]) -> Vec<(u32, f64)>,
) -> [f64; 3] {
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
pub(super) fn outlier_accuracy(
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
