//! Where do held-out scores of sparse fits lose to the truth? One fold of a
//! sparse presence-only world (every fifth scene held out), scored by
//! presence-only leave-one-out as `cinet::heldout` scores: the true phi, one
//! context, and chains at the true k started from the truth and at random,
//! their phi averaged over states taken at several spacings. A research
//! probe, not a test.
//!
//! `cargo run --release -p cinet-lda --example sparse_predictive -- K SEED [BURN]`
//! (`STATES=50x1,200x10`: states x sweeps between them, each from the burnt-in chain)

use cinet_lda::rng::Rng;
use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_lda::{leave_one_out, Corpus, LdaModel, LdaParams};

fn score(phi: &[f64], k: usize, alpha: f64, held: &[&[u32]]) -> f64 {
    let (s, _) = leave_one_out(phi, k, alpha, held, true, 7);
    s.log_likelihood / s.objects as f64
}

/// phi averaged over `states` states, one every `every` sweeps.
fn averaged(m: &mut LdaModel, states: usize, every: usize) -> Vec<f64> {
    let mut acc = vec![0.0; m.phi_by_object().len()];
    for _ in 0..states {
        m.run_sweeps(every);
        acc.iter_mut().zip(m.phi_by_object()).for_each(|(a, p)| *a += p);
    }
    acc.iter_mut().for_each(|a| *a /= states as f64);
    acc
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let k: usize = args[0].parse().unwrap();
    let seed: u64 = args[1].parse().unwrap();
    let burn: usize = args.get(2).map_or(1000, |a| a.parse().unwrap());
    let mut p = WorldParams::new(k, 1000);
    p.seed = seed;
    p.scene_size = SceneSize::Poisson(12.0);
    p.presence_only = true;
    let w = sample_world(&p).unwrap();
    let (mut train, mut theta, mut held) = (vec![], vec![], vec![]);
    for (d, s) in w.corpus.scenes().iter().enumerate() {
        if d % 5 == 0 {
            held.push(s.objects.clone());
        } else {
            train.push(s.clone());
            theta.push(w.truth.theta[d].clone());
        }
    }
    let train = Corpus::from_parts(w.corpus.vocabulary().clone(), train).unwrap();
    // Held-out objects the training scenes never hold are left out, as cinet::heldout does.
    let mut seen = vec![false; train.vocabulary().len()];
    train.scenes().iter().flat_map(|s| &s.objects).for_each(|&o| seen[o as usize] = true);
    let held: Vec<Vec<u32>> =
        held.iter().map(|s| s.iter().copied().filter(|&o| seen[o as usize]).collect()).collect();
    let held: Vec<&[u32]> = held.iter().map(|s| s.as_slice()).collect();
    let truth = w.truth.phi_over(train.vocabulary());
    let v = train.vocabulary().len();
    let true_phi: Vec<f64> = (0..v).flat_map(|o| truth.iter().map(move |t| t[o])).collect();
    println!("k={k} seed={seed} train tokens {}", train.tokens());
    println!("  true phi, alpha 0.9: {:.4}", score(&true_phi, k, 0.9, &held));
    let one =
        LdaModel::fit(&train, &LdaParams { sweeps: 10, ..LdaParams::new(1) }.check().unwrap());
    println!("  one context:         {:.4}", score(&one.phi_by_object(), 1, 0.9, &held));
    // The truth's start: each token's context drawn from its posterior under the true phi and theta.
    let mut rng = Rng::new(5);
    let mut z = vec![];
    for (d, sc) in train.scenes().iter().enumerate() {
        for &o in &sc.objects {
            let p: Vec<f64> = (0..k).map(|c| theta[d][c] * truth[c][o as usize]).collect();
            let mut u = rng.uniform() * p.iter().sum::<f64>();
            let mut c = 0;
            while c + 1 < k && u > p[c] {
                u -= p[c];
                c += 1;
            }
            z.push(c as u32);
        }
    }
    let pk = LdaParams { sweeps: burn, seed, ..LdaParams::new(k) }.check().unwrap();
    for (name, start) in [("truth-started", true), ("random", false)] {
        let m = if start {
            let mut m = LdaModel::from_assignments(&train, &pk, &z).unwrap();
            m.run_sweeps(burn);
            m
        } else {
            LdaModel::fit(&train, &pk)
        };
        let mut line = format!("  {name:13} K={k}:");
        let spec = std::env::var("STATES").unwrap_or("1x1,50x1,50x20,200x10".into());
        for (states, every) in spec.split(',').map(|x| {
            let (a, b) = x.split_once('x').unwrap();
            (a.parse::<usize>().unwrap(), b.parse::<usize>().unwrap())
        }) {
            let mut c = m.clone();
            let phi = averaged(&mut c, states, every);
            line += &format!("  {states}x{every} {:.4}", score(&phi, k, 0.9, &held));
        }
        println!("{line}");
    }
}
