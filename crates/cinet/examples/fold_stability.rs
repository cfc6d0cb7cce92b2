//! A probe: how alike the contexts of models fitted on different folds are,
//! at each K (topic stability, after Greene, O'Callaghan and Cunningham 2014).
//! Each fold's model (the scenes not in the fold, as the held-out criterion
//! deals them) is grown one context at a time with the criterion's budget; at
//! every K each pair of folds' contexts are matched one to one (Hungarian, on
//! the cosine of their p(o|c)) and the matched cosines averaged.
//!
//! `cargo run --release -p cinet --example fold_stability -- SCENES.jsonl
//! MIN_SCENES ALPHA KMAX [FOLDS [SEED]]` prints `K mean min` a line, the mean and the
//! worst of the fold pairs' average matched cosine.

use cinet::heldout::HeldOut;
use cinet::{ContextModel, ContextModelParams};
use cinet_lda::rng::derive_seed;
use cinet_lda::{read_corpus, Cleanup, Corpus, ReadOptions};
use rayon::prelude::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let min_scenes: usize = args[2].parse().expect("MIN_SCENES");
    let alpha: f64 = args[3].parse().expect("ALPHA");
    let kmax: usize = args[4].parse().expect("KMAX");
    let folds: usize = args.get(5).map_or(5, |f| f.parse().expect("FOLDS"));
    let seed: u64 = args.get(6).map_or(0, |s| s.parse().expect("SEED"));
    let corpus = read_corpus(path, &ReadOptions::new("objects")).expect("scenes").corpus;
    let corpus = corpus.cleaned(&Cleanup { min_scenes, drop: vec![] }).0;
    let sweeps = HeldOut::default().sweeps_for(corpus.tokens());
    let mut models: Vec<ContextModel> = (0..folds)
        .into_par_iter()
        .map(|f| {
            let scenes = (0..corpus.len())
                .filter(|d| d % folds != f)
                .map(|d| corpus.scenes()[d].clone())
                .collect();
            let train = Corpus::from_parts(corpus.vocabulary().clone(), scenes).unwrap();
            let params = ContextModelParams {
                alpha,
                fit_sweeps: sweeps,
                grow_sweeps: sweeps,
                seed: derive_seed(seed, f as u64 + 1),
                threads: None,
                ..ContextModelParams::default()
            };
            ContextModel::fit(&train, params).unwrap()
        })
        .collect();
    for k in 1..=kmax {
        let phis: Vec<Vec<Vec<f64>>> =
            models.iter().map(|m| m.lda().p_object_given_context()).collect();
        let mut pairs = vec![];
        for a in 0..folds {
            for b in a + 1..folds {
                pairs.push(matched_cosine(&phis[a], &phis[b]));
            }
        }
        let mean = pairs.iter().sum::<f64>() / pairs.len() as f64;
        let min = pairs.iter().copied().fold(f64::INFINITY, f64::min);
        println!("{k} {mean:.4} {min:.4}");
        if k < kmax && models.par_iter_mut().map(|m| m.grow()).collect::<Vec<_>>().contains(&false)
        {
            break;
        }
    }
}

/// The mean cosine of the best one-to-one matching of two models' contexts.
fn matched_cosine(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    let unit = |v: &Vec<f64>| {
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
        v.iter().map(|x| x / n).collect::<Vec<f64>>()
    };
    let (a, b): (Vec<_>, Vec<_>) = (a.iter().map(unit).collect(), b.iter().map(unit).collect());
    let cost: Vec<Vec<f64>> = a
        .iter()
        .map(|x| b.iter().map(|y| -x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>()).collect())
        .collect();
    let pairs = cinet_lda::recovery::hungarian(&cost).expect("square, finite costs");
    -pairs.iter().map(|&(i, j)| cost[i][j]).sum::<f64>() / a.len() as f64
}
