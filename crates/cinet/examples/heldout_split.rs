//! Probe: the split test scored on scenes it did not fit. For each context of
//! a model grown from one context, the context's tokens are taken scene by
//! scene (as the split test takes them); every fifth of those scenes is held
//! out, a two-context LDA is fitted to the others, and each held-out scene's
//! tokens are scored exactly under it (its mixture weights integrated over
//! their Dirichlet prior) and under one context of the same tokens. The
//! held-out gain is the difference in nats per held-out token: above zero
//! only where the two halves predict unseen scenes better than one. Prints,
//! at each K, the largest in-sample gain, the largest held-out gain and how
//! many contexts have a held-out gain above zero.
//! `cargo run --release -p cinet --example heldout_split -- CORPUS.jsonl KMAX [ALPHA]`

#[path = "common/mod.rs"]
mod common;

use cinet::ContextModelParams;
use cinet_lda::rng::derive_seed;
use cinet_lda::{read_corpus, Corpus, LdaModel, LdaParams, ReadOptions};
use common::context_scenes;
use std::collections::HashMap;

/// ln of the probability of `w` (ratios to the one-context phi already
/// taken) under a two-context mixture whose weights are integrated over
/// Dirichlet(alpha, alpha): a sum over how many tokens go to context 0.
fn log_mixture(r0: &[f64], r1: &[f64], alpha: f64) -> f64 {
    let m = r0.len();
    // dp[j]: the sum over assignments of the tokens so far with j in context 0.
    let mut dp = vec![0.0; m + 1];
    dp[0] = 1.0;
    for (i, (&a, &b)) in r0.iter().zip(r1).enumerate() {
        for j in (0..=i + 1).rev() {
            let from0 = if j > 0 { dp[j - 1] * a } else { 0.0 };
            dp[j] = dp[j] * b + from0;
        }
    }
    let lg = libm::lgamma;
    let base = lg(2.0 * alpha) - lg(m as f64 + 2.0 * alpha) - 2.0 * lg(alpha);
    let terms: Vec<f64> = (0..=m)
        .filter(|&j| dp[j] > 0.0)
        .map(|j| dp[j].ln() + base + lg(j as f64 + alpha) + lg((m - j) as f64 + alpha))
        .collect();
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    top + terms.iter().map(|t| (t - top).exp()).sum::<f64>().ln()
}

/// The held-out gain of splitting the tokens in `scenes` (see the module docs).
fn heldout_gain(scenes: &[Vec<u32>], alpha: f64, beta: f64, seed: u64) -> Option<f64> {
    let (train, test): (Vec<_>, Vec<_>) = scenes.iter().enumerate().partition(|(i, _)| i % 5 != 4);
    let objects: Vec<u32> = {
        let mut o: Vec<u32> = scenes.iter().flatten().copied().collect();
        o.sort_unstable();
        o.dedup();
        o
    };
    let v = objects.len() as f64;
    let mut corpus = Corpus::new();
    for (_, s) in &train {
        corpus.push_labels(s.iter().map(|o| o.to_string()), None);
    }
    if corpus.tokens() < 2 || test.is_empty() {
        return None;
    }
    let p = LdaParams { alpha, beta, sweeps: 30, seed, ..LdaParams::new(2) }.check().unwrap();
    let two = LdaModel::fit(&corpus, &p);
    let label_of: HashMap<String, u32> = (0..two.vocabulary().len())
        .map(|w| (two.vocabulary().label(w as u32).to_string(), w as u32))
        .collect();
    let nk = two.context_counts();
    let n = corpus.tokens() as f64;
    let (mut gain, mut tokens) = (0.0, 0usize);
    for (_, s) in &test {
        let (mut r0, mut r1) = (vec![], vec![]);
        for o in s.iter() {
            let counts =
                label_of.get(&o.to_string()).map_or(&[0u32, 0][..], |&w| two.object_counts(w));
            let p1 = ((counts[0] + counts[1]) as f64 + beta) / (n + v * beta);
            let p0 = (counts[0] as f64 + beta) / (nk[0] as f64 + v * beta);
            let p_1 = (counts[1] as f64 + beta) / (nk[1] as f64 + v * beta);
            r0.push(p0 / p1);
            r1.push(p_1 / p1);
        }
        gain += log_mixture(&r0, &r1, alpha);
        tokens += s.len();
    }
    Some(gain / tokens as f64)
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let corpus = read_corpus(std::path::Path::new(&a[1]), &ReadOptions::new("objects"))
        .expect("scenes")
        .corpus;
    let kmax: usize = a[2].parse().expect("KMAX");
    let alpha: f64 = a.get(3).map_or(0.9, |s| s.parse().expect("ALPHA"));
    let params = ContextModelParams { alpha, ..ContextModelParams::default() };
    let mut model = cinet::ContextModel::fit(&corpus, params).expect("a fit");
    loop {
        let m = model.lda();
        let k = m.contexts();
        let in_sample = m.split_tests(7).iter().map(|t| t.gain()).fold(f64::NEG_INFINITY, f64::max);
        let gains: Vec<f64> = (0..k)
            .filter_map(|c| {
                let seed = derive_seed(7, (k * 100 + c) as u64);
                heldout_gain(&context_scenes(m, c, seed), m.alpha(), m.beta(), seed)
            })
            .collect();
        let best = gains.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let above = gains.iter().filter(|&&g| g > 0.0).count();
        println!(
            "k0 {k:2}: max gain {in_sample:+.4} | max held-out gain {best:+.5}, {above} above 0"
        );
        if k >= kmax || !model.grow() {
            break;
        }
    }
}
