//! The interleaved sampler (`Sampler::Interleaved`): the same fit for a
//! seed, a different chain from the exact sampler's, and topic recovery as
//! good as the exact sampler's on synthetic worlds, with long scenes
//! and, with short scenes at K = 25 (the SUN RGB-D shape, where streams
//! change scenes every few draws), a likelihood as high.

use cinet_lda::synth::{self, SceneSize, WorldParams};
use cinet_lda::{recover, LdaModel, LdaParams, Sampler};

fn fit(world: &synth::World, k: usize, sweeps: usize, seed: u64, s: Sampler) -> LdaModel {
    let params = LdaParams { sweeps: 0, seed, ..LdaParams::new(k) }.check().unwrap();
    let mut m = LdaModel::init(&world.corpus, &params);
    m.run_sweeps_with(s, sweeps);
    m
}

fn mean_tv(world: &synth::World, m: &LdaModel) -> f64 {
    let r = recover(&m.p_object_given_context(), &world.truth.phi_over(m.vocabulary())).unwrap();
    assert!(r.is_complete());
    r.mean_tv
}

/// The mean over seeds of each sampler's mean total variation.
fn recovery(world: &synth::World, k: usize, sweeps: usize) -> (f64, f64) {
    let seeds = [1, 2, 3];
    let mut tv = [0.0; 2];
    for seed in seeds {
        for (i, s) in [Sampler::Exact, Sampler::Interleaved].into_iter().enumerate() {
            tv[i] += mean_tv(world, &fit(world, k, sweeps, seed, s)) / seeds.len() as f64;
        }
    }
    println!("mean TV: exact {:.4}, interleaved {:.4}", tv[0], tv[1]);
    (tv[0], tv[1])
}

#[test]
fn long_scenes_recover_as_well_as_the_exact_sampler() {
    let world = synth::sample_world(&WorldParams { seed: 42, ..WorldParams::new(8, 500) }).unwrap();
    let (exact, interleaved) = recovery(&world, 8, 150);
    assert!(exact < 0.08, "the exact sampler did not converge: {exact:.4}");
    assert!(interleaved <= exact + 0.005, "interleaved {interleaved:.4}, exact {exact:.4}");
}

#[test]
fn short_scenes_at_k25_fit_as_well_as_the_exact_sampler() {
    // Eight objects a scene, K = 25: topics are hard to recover here for
    // any sampler, so the measure is the one the SUN RGB-D bench uses,
    // log p(w | z) per token, against the spread of the exact sampler's
    // seeds.
    let world = synth::sample_world(&WorldParams {
        seed: 5,
        objects: 300,
        scene_size: SceneSize::Poisson(8.4),
        ..WorldParams::new(25, 3000)
    })
    .unwrap();
    let ll = |s: Sampler| -> Vec<f64> {
        (1..=3)
            .map(|seed| {
                let m = fit(&world, 25, 150, seed, s);
                m.log_likelihood() / m.tokens() as f64
            })
            .collect()
    };
    let (exact, interleaved) = (ll(Sampler::Exact), ll(Sampler::Interleaved));
    println!("log p(w|z) per token: exact {exact:?}, interleaved {interleaved:?}");
    let lo = exact.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = exact.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = interleaved.iter().sum::<f64>() / 3.0;
    assert!(mean >= lo - (hi - lo), "interleaved {mean:.4}, exact {lo:.4} to {hi:.4}");
}

#[test]
fn same_seed_same_fit_and_not_the_exact_chain() {
    let world = synth::sample_world(&WorldParams { seed: 9, ..WorldParams::new(5, 60) }).unwrap();
    let a = fit(&world, 5, 20, 3, Sampler::Interleaved);
    assert_eq!(a, fit(&world, 5, 20, 3, Sampler::Interleaved));
    assert_ne!(a, fit(&world, 5, 20, 4, Sampler::Interleaved));
    assert_ne!(a, fit(&world, 5, 20, 3, Sampler::Exact));
    assert_eq!(a.sweeps_done(), 20);
    // Run in pieces, the same chain.
    let params = LdaParams { sweeps: 0, seed: 3, ..LdaParams::new(5) }.check().unwrap();
    let mut b = LdaModel::init(&world.corpus, &params);
    b.run_sweeps_with(Sampler::Interleaved, 7);
    b.run_sweeps_with(Sampler::Interleaved, 13);
    assert_eq!(a, b);
}

#[test]
fn the_exact_sampler_by_name_is_run_sweeps() {
    let world = synth::sample_world(&WorldParams { seed: 9, ..WorldParams::new(4, 40) }).unwrap();
    let params = LdaParams { sweeps: 10, seed: 2, ..LdaParams::new(4) }.check().unwrap();
    assert_eq!(fit(&world, 4, 10, 2, Sampler::Exact), LdaModel::fit(&world.corpus, &params));
    for s in Sampler::ALL {
        assert_eq!(s.name().parse::<Sampler>().unwrap(), s);
    }
    assert!("fast".parse::<Sampler>().is_err());
    assert_eq!(Sampler::default(), Sampler::Exact);
}
