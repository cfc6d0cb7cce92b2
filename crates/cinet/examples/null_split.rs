//! Probe: the split gain against its own chance level. For each context of a
//! model grown from one context, the split test on the context's tokens and
//! on the same tokens shuffled across the context's scenes (each scene keeps
//! its count; the objects' co-occurrence within the context is destroyed, so
//! any gain left is chance). Prints, at each K, the largest gain, its null
//! and their difference (the excess), and the largest excess of any context.
//! `cargo run --release -p cinet --example null_split -- CORPUS.jsonl KMAX
//! [NULLS] [ALPHA]`

#[path = "common/mod.rs"]
mod common;

use cinet::ContextModelParams;
use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{read_corpus, Corpus, LdaModel, LdaParams, ReadOptions};
use common::context_scenes;

/// The gain of a two-context fit over one context on `corpus`, nats a token,
/// as `LdaModel::split_test` scores it.
fn gain(corpus: &Corpus, alpha: f64, beta: f64, seed: u64) -> f64 {
    let p = LdaParams { alpha, beta, sweeps: 30, seed, ..LdaParams::new(2) }.check().unwrap();
    let one = LdaModel::init(corpus, &LdaParams { contexts: 1, ..(*p).clone() }.check().unwrap());
    let two = LdaModel::fit(corpus, &p);
    (two.log_likelihood() + two.log_p_z() - one.log_likelihood()) / corpus.tokens() as f64
}

/// The scenes of labels made of `objects`, cut to the sizes of `scenes`.
fn corpus_of(m: &LdaModel, scenes: &[Vec<u32>], objects: &[u32]) -> Corpus {
    let v = m.vocabulary();
    let mut corpus = Corpus::new();
    let mut at = 0;
    for s in scenes {
        corpus.push_labels(objects[at..at + s.len()].iter().map(|&o| v.label(o)), None);
        at += s.len();
    }
    corpus
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let corpus = read_corpus(std::path::Path::new(&a[1]), &ReadOptions::new("objects"))
        .expect("scenes")
        .corpus;
    let kmax: usize = a[2].parse().expect("KMAX");
    let nulls: usize = a.get(3).map_or(3, |s| s.parse().expect("NULLS"));
    let alpha: f64 = a.get(4).map_or(0.9, |s| s.parse().expect("ALPHA"));
    let params = ContextModelParams { alpha, ..ContextModelParams::default() };
    let mut model = cinet::ContextModel::fit(&corpus, params).expect("a fit");
    loop {
        let m = model.lda();
        let k = m.contexts();
        let (mut best, mut excess_max) = ((f64::NEG_INFINITY, 0.0), f64::NEG_INFINITY);
        for c in 0..k {
            let seed = derive_seed(7, (k * 100 + c) as u64);
            let scenes = context_scenes(m, c, seed);
            let objects: Vec<u32> = scenes.iter().flatten().copied().collect();
            if objects.len() < 2 {
                continue;
            }
            let g = gain(&corpus_of(m, &scenes, &objects), m.alpha(), m.beta(), seed);
            let null = (0..nulls)
                .map(|i| {
                    let s = derive_seed(seed, i as u64 + 1);
                    let mut shuffled = objects.clone();
                    Rng::new(s).shuffle(&mut shuffled);
                    gain(&corpus_of(m, &scenes, &shuffled), m.alpha(), m.beta(), s)
                })
                .sum::<f64>()
                / nulls as f64;
            if g > best.0 {
                best = (g, null);
            }
            excess_max = excess_max.max(g - null);
        }
        println!(
            "k0 {k:2}: max gain {:+.4} (its null {:+.4}, excess {:+.4}) | max excess {excess_max:+.4}",
            best.0,
            best.1,
            best.0 - best.1
        );
        if k >= kmax || !model.grow() {
            break;
        }
    }
}
