//! Training and scoring increment networks on a built dataset: turning pairs
//! into sequences for an input design, training with early stopping on the
//! validation worlds, and the honest scores (balanced accuracy, accuracy on
//! the stop cells k0 = k, per (k, k0) cell, and how well walking k0 = 1, 2, ...
//! until the network says stop estimates k). The networks are `cinet-nn`'s.

use std::collections::BTreeMap;

use cinet_nn::{Network, NetworkConfig, TrainConfig, TrainReport};
use serde::Serialize;

use crate::dataset::{Pair, Split};
use crate::features::Design;

/// The pairs of `split`.
pub fn pairs_of(pairs: &[Pair], split: Split) -> Vec<&Pair> {
    pairs.iter().filter(|p| p.split == split).collect()
}

/// The sequences and labels of `pairs` under `design`.
pub fn sequences(pairs: &[&Pair], design: Design) -> cinet_nn::Dataset {
    let slots = pairs.first().map_or(0, |p| p.summary.parts().slots);
    let mut d = cinet_nn::Dataset::new(design.width(slots));
    for p in pairs {
        d.push(p.summary.features(design), p.label()).expect("features have whole steps");
    }
    d
}

/// Class weights `[w_no, w_add]` that make both labels weigh the same in
/// the loss (about 82% of pairs say "add"): `cinet_nn`'s balanced weights.
pub fn balanced_class_weights(pairs: &[&Pair]) -> [f32; 2] {
    cinet_nn::train::balanced_class_weights(pairs.iter().map(|p| p.label()))
}

/// Trains a network of `config` on the training pairs, stopping early on the
/// validation pairs; `on_epoch` sees each epoch's figures as it ends.
pub fn train(
    config: NetworkConfig,
    train: &TrainConfig,
    design: Design,
    train_pairs: &[&Pair],
    validation_pairs: &[&Pair],
    on_epoch: &mut dyn FnMut(&cinet_nn::EpochStats),
) -> Result<(Network, TrainReport), cinet_nn::Error> {
    let tr = sequences(train_pairs, design);
    let va = sequences(validation_pairs, design);
    let mut net = Network::new(NetworkConfig { input: tr.input(), ..config }, train.seed)?;
    let va = (!va.is_empty()).then_some(&va);
    let report = cinet_nn::train_observed(&mut net, train, &tr, va, on_epoch)?;
    Ok((net, report))
}

/// The probability of "add a context" for each pair, on up to `threads`
/// threads (0 = `min(2, cores)`, as in [`TrainConfig::threads`]).
pub fn predict(net: &Network, pairs: &[&Pair], design: Design, threads: usize) -> Vec<f32> {
    let seqs: Vec<Vec<f32>> = pairs.iter().map(|p| p.summary.features(design)).collect();
    let mut out = Vec::with_capacity(seqs.len());
    for chunk in seqs.chunks(512) {
        out.extend(net.predict(chunk, threads).expect("features match the network's input"));
    }
    out
}

/// Scores of increment decisions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scores {
    /// Pairs scored.
    pub pairs: usize,
    /// Share of correct decisions.
    pub accuracy: f64,
    /// Mean of the accuracy on each class.
    pub balanced_accuracy: f64,
    /// Accuracy on the stop cells (k0 = k), the ones that decide k.
    pub stop_accuracy: f64,
    /// Accuracy per cell, keyed "k,k0".
    pub per_cell: BTreeMap<String, f64>,
    /// Walking k0 = 1.. up to each world's k and stopping at the first p <= threshold.
    pub estimate: Estimate,
}

/// How well stopping at the first "no" estimates each world's k.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// Worlds.
    pub worlds: usize,
    /// Share of worlds whose estimate is exactly k.
    pub exact: f64,
    /// Mean |estimate - k|, counting a walk that never stops as k + 1
    /// (the dataset holds no fit beyond k, so it is a lower bound there).
    pub mean_abs_error: f64,
    /// Exact share per true k.
    pub exact_by_k: BTreeMap<usize, f64>,
}

/// Scores decisions `p > threshold` against the pairs' labels.
pub fn score(pairs: &[&Pair], p: &[f32], threshold: f32) -> Scores {
    let mut cells: BTreeMap<(u16, u16), (usize, usize)> = BTreeMap::new();
    let mut class = [(0usize, 0usize); 2];
    for (pair, &q) in pairs.iter().zip(p) {
        let ok = (q > threshold) == pair.label();
        let c = cells.entry((pair.k, pair.k0)).or_default();
        c.0 += ok as usize;
        c.1 += 1;
        let cl = &mut class[pair.label() as usize];
        cl.0 += ok as usize;
        cl.1 += 1;
    }
    let rate = |(a, n): (usize, usize)| if n == 0 { f64::NAN } else { a as f64 / n as f64 };
    let correct: usize = class.iter().map(|c| c.0).sum();
    let stop = cells
        .iter()
        .filter(|((k, k0), _)| k == k0)
        .fold((0, 0), |s, (_, c)| (s.0 + c.0, s.1 + c.1));
    let present: Vec<f64> = class.iter().filter(|c| c.1 > 0).map(|&c| rate(c)).collect();
    Scores {
        pairs: pairs.len(),
        accuracy: rate((correct, pairs.len())),
        balanced_accuracy: present.iter().sum::<f64>() / present.len().max(1) as f64,
        stop_accuracy: rate(stop),
        per_cell: cells.iter().map(|((k, k0), &c)| (format!("{k},{k0}"), rate(c))).collect(),
        estimate: estimate(pairs, p, threshold),
    }
}

fn estimate(pairs: &[&Pair], p: &[f32], threshold: f32) -> Estimate {
    // Per world: k, and the first k0 whose p is at or below the threshold.
    let mut worlds: BTreeMap<u32, (usize, Option<usize>)> = BTreeMap::new();
    let mut order: Vec<usize> = (0..pairs.len()).collect();
    order.sort_by_key(|&i| (pairs[i].world, pairs[i].k0));
    for i in order {
        let e = worlds.entry(pairs[i].world).or_insert((pairs[i].k as usize, None));
        if e.1.is_none() && p[i] <= threshold {
            e.1 = Some(pairs[i].k0 as usize);
        }
    }
    let mut by_k: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    let mut err = 0.0;
    for &(k, stop) in worlds.values() {
        let est = stop.unwrap_or(k + 1);
        err += est.abs_diff(k) as f64;
        let e = by_k.entry(k).or_default();
        e.0 += (est == k) as usize;
        e.1 += 1;
    }
    let n = worlds.len().max(1) as f64;
    Estimate {
        worlds: worlds.len(),
        exact: by_k.values().map(|c| c.0).sum::<usize>() as f64 / n,
        mean_abs_error: err / n,
        exact_by_k: by_k.into_iter().map(|(k, (a, m))| (k, a as f64 / m as f64)).collect(),
    }
}

/// The replication's baseline: logistic regression on (k0, objects seen),
/// fitted by Newton's method. Its accuracy measures how much a design lets a
/// network answer by counting objects instead of reading the contexts.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenCountBaseline {
    w: [f64; 3],
}

impl SeenCountBaseline {
    fn x(p: &Pair) -> [f64; 3] {
        [1.0, p.k0 as f64, (p.summary.parts().seen.len() as f64).ln_1p()]
    }

    /// Fits the baseline on `pairs`.
    pub fn fit(pairs: &[&Pair]) -> Self {
        let mut w = [0.0; 3];
        for _ in 0..50 {
            let mut g = [0.0; 3];
            let mut h = [[0.0; 3]; 3];
            for p in pairs {
                let x = Self::x(p);
                let q = 1.0 / (1.0 + (-(w[0] * x[0] + w[1] * x[1] + w[2] * x[2])).exp());
                let y = p.label() as u8 as f64;
                for i in 0..3 {
                    g[i] += (q - y) * x[i];
                    for j in 0..3 {
                        h[i][j] += q * (1.0 - q) * x[i] * x[j] + if i == j { 1e-6 } else { 0.0 };
                    }
                }
            }
            let step = solve3(h, g);
            for i in 0..3 {
                w[i] -= step[i];
            }
        }
        SeenCountBaseline { w }
    }

    /// p(add a context) for each pair.
    pub fn predict(&self, pairs: &[&Pair]) -> Vec<f32> {
        pairs
            .iter()
            .map(|p| {
                let x = Self::x(p);
                (1.0 / (1.0 + (-(self.w[0] * x[0] + self.w[1] * x[1] + self.w[2] * x[2])).exp()))
                    as f32
            })
            .collect()
    }
}

/// Solves the 3x3 system h s = g by Cramer's rule.
fn solve3(h: [[f64; 3]; 3], g: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(h);
    if d.abs() < 1e-300 {
        return [0.0; 3];
    }
    let mut s = [0.0; 3];
    for (c, out) in s.iter_mut().enumerate() {
        let mut m = h;
        for r in 0..3 {
            m[r][c] = g[r];
        }
        *out = det(m) / d;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{build, DatasetParams};

    fn tiny() -> Vec<Pair> {
        let p = DatasetParams {
            k_min: 1,
            k_max: 4,
            train_worlds: 40,
            test_worlds: 12,
            scenes: 60,
            scene_size: 30,
            objects: 200,
            sweeps: 30,
            grow_sweeps: 15,
            seed: 5,
            ..DatasetParams::default()
        };
        build(&p, (0, 1), &|_, _| {}).unwrap().pairs
    }

    #[test]
    fn scores_count_cells_classes_and_estimates() {
        let pairs = tiny();
        let all: Vec<&Pair> = pairs.iter().collect();
        let truth: Vec<f32> = all.iter().map(|p| if p.label() { 0.9 } else { 0.1 }).collect();
        let s = score(&all, &truth, 0.5);
        assert_eq!((s.accuracy, s.balanced_accuracy, s.stop_accuracy), (1.0, 1.0, 1.0));
        assert_eq!(s.estimate.exact, 1.0);
        let always: Vec<f32> = vec![1.0; all.len()];
        let s = score(&all, &always, 0.5);
        assert_eq!(s.balanced_accuracy, 0.5);
        assert_eq!(s.stop_accuracy, 0.0);
        assert_eq!(s.estimate.exact, 0.0);
        assert_eq!(s.estimate.mean_abs_error, 1.0);
        assert_eq!(s.per_cell["3,3"], 0.0);
        assert_eq!(s.per_cell["3,1"], 1.0);
    }

    #[test]
    fn the_stats_design_learns_when_to_stop_on_held_out_worlds() {
        let pairs = tiny();
        let (tr, va, te) = (
            pairs_of(&pairs, Split::Train),
            pairs_of(&pairs, Split::Validation),
            pairs_of(&pairs, Split::Test),
        );
        let config =
            NetworkConfig { cell: cinet_nn::CellKind::Gru, layers: 1, hidden: 16, input: 0 };
        let tc = TrainConfig {
            max_epochs: 150,
            patience: 150,
            lr: 1e-2,
            seed: 1,
            class_weights: Some(balanced_class_weights(&tr)),
            ..TrainConfig::default()
        };
        let (net, _) = train(config, &tc, Design::Stats, &tr, &va, &mut |_| {}).unwrap();
        let s = score(&te, &predict(&net, &te, Design::Stats, 0), 0.5);
        assert!(s.balanced_accuracy > 0.85, "{s:?}");
        // The objects-seen baseline fits and predicts probabilities.
        let b = SeenCountBaseline::fit(&tr);
        assert!(b.predict(&te).iter().all(|q| (0.0..=1.0).contains(q)));
    }
}
