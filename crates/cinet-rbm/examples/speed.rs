//! Time per scene of `Irbm::observe_scene` and `Dibm::observe_scene` (default
//! settings), for `bench/rbm_speed.sh`: streams a synthetic presence-only
//! world (k = 10, 100 objects, 8 a scene, 1,000 scenes, alpha 0.1, beta
//! 0.02, seed 1) and, if the file is there, all of SUN RGB-D in file order
//! through each machine, timing every call, and prints the median and 90th
//! percentile in microseconds and the units at the end. One thread.
//!
//! `cargo run --release -p cinet-rbm --example speed [-- SCENES.jsonl]`
//! (default `../shared/data/sunrgbd/scenes.jsonl` beside the workspace).

use std::path::{Path, PathBuf};
use std::time::Instant;

use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_lda::{read_corpus, Corpus, ReadOptions};
use cinet_rbm::{Dibm, DibmParams, Irbm, IrbmParams};

/// Microseconds of each call of `observe` over the non-empty scenes of
/// `corpus` (an empty one is neither learnt nor counted by the machines).
fn time_scenes(corpus: &Corpus, mut observe: impl FnMut(&[u32])) -> Vec<f64> {
    corpus
        .scenes()
        .iter()
        .filter(|s| !s.objects.is_empty())
        .map(|s| {
            let start = Instant::now();
            observe(&s.objects);
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect()
}

/// The `q` quantile of `xs` by nearest rank (`xs` non-empty).
fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1]
}

fn report(name: &str, machine: &str, us: &[f64], units: &str) {
    let total: f64 = us.iter().sum();
    println!(
        "| {name} | {machine} | {} | {:.0} | {:.0} | {:.2} | {units} |",
        us.len(),
        quantile(us, 0.5),
        quantile(us, 0.9),
        total / 1e6
    );
}

fn run(name: &str, corpus: &Corpus) {
    let mut irbm = Irbm::new(IrbmParams::default()).expect("default params");
    let us = time_scenes(corpus, |s| {
        irbm.observe_scene(s).expect("a scene");
    });
    report(name, "iRBM", &us, &irbm.hidden().to_string());
    let mut dibm = Dibm::new(DibmParams::default()).expect("default params");
    let us = time_scenes(corpus, |s| {
        dibm.observe_scene(s).expect("a scene");
    });
    report(name, "diBM", &us, &format!("{:?}", dibm.sizes()));
}

fn main() {
    let sun = std::env::args().nth(1).map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/sunrgbd/scenes.jsonl"),
        PathBuf::from,
    );
    println!("| corpus | machine | scenes | median µs | p90 µs | total s | units at the end |");
    println!("|---|---|---|---|---|---|---|");
    let world = sample_world(&WorldParams {
        objects: 100,
        scene_size: SceneSize::Fixed(8),
        alpha: 0.1,
        beta: 0.02,
        presence_only: true,
        seed: 1,
        ..WorldParams::new(10, 1000)
    })
    .expect("valid world");
    run("synthetic k = 10", &world.corpus);
    if sun.exists() {
        let corpus = read_corpus(&sun, &ReadOptions::default()).expect("a corpus").corpus;
        run("SUN RGB-D", &corpus);
    } else {
        eprintln!("{}: not found, SUN RGB-D skipped", sun.display());
    }
}
