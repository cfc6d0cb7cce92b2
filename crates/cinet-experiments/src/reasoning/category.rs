//! The scene-category task of `reproduce reasoning`: classifiers that name a
//! test scene's category from its theta (kNN on cosine, nearest centroid) or
//! without any model (majority class, kNN on the bag of objects).
//!
//! For: the two category columns of the report. Not for: estimating theta
//! (`cinet::reasoning::Reasoner` does, with phi fixed).

use cinet::reasoning::{distinct, Reasoner};
use cinet_lda::rng::derive_seed;

use super::{Dataset, ExperimentParams, LabeledScene, Row};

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
pub(super) fn category_from_theta(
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
pub(super) fn category_baselines(
    data: &Dataset,
    train: &[Vec<u32>],
    test: &[Vec<u32>],
) -> Vec<Row> {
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
