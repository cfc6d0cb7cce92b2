//! How fast `missing` and `outlier` answer one scene: a model of 25 contexts
//! over 1,000 objects (fitted to a synthetic world), then the median time per
//! scene over many scenes, in microseconds, for both fold-in methods and for
//! scenes of 10 objects (real detections: SUN RGB-D has about 8) and of 100
//! (the CINet paper's synthetic scenes).
//!
//! `cargo run --release -p cinet --example reasoning_speed`

use std::time::Instant;

use cinet::reasoning::{FoldInMethod, Reasoner};
use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_lda::{LdaModel, LdaParams};

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn main() {
    let fit_world = sample_world(&WorldParams { seed: 1, ..WorldParams::new(25, 1000) }).unwrap();
    let params = LdaParams { sweeps: 50, seed: 1, ..LdaParams::new(25) }.check().unwrap();
    let model = LdaModel::fit(&fit_world.corpus, &params);
    println!(
        "model: {} contexts, {} objects; median over 300 scenes, microseconds per scene",
        model.contexts(),
        model.vocabulary().len()
    );
    println!("| fold-in | scene size | missing (top 10) | outlier |\n|---|---|---|---|");
    for size in [10, 100] {
        let world = sample_world(&WorldParams {
            seed: 2,
            scene_size: SceneSize::Fixed(size),
            presence_only: true,
            ..WorldParams::new(25, 300)
        })
        .unwrap();
        let v = &world.corpus.vocabulary();
        let scenes: Vec<Vec<&str>> = world
            .corpus
            .scenes()
            .iter()
            .map(|s| s.objects.iter().map(|&o| v.label(o)).collect())
            .collect();
        for method in [FoldInMethod::FixedPoint, FoldInMethod::Gibbs] {
            let r = Reasoner::new(&model, method);
            let (mut tm, mut to, mut sink) = (vec![], vec![], 0.0);
            for (i, s) in scenes.iter().enumerate() {
                let t = Instant::now();
                sink += r.missing(s, 10, i as u64).missing[0].1;
                tm.push(t.elapsed().as_secs_f64() * 1e6);
                let t = Instant::now();
                sink += r.outlier(s, i as u64).scores.len() as f64;
                to.push(t.elapsed().as_secs_f64() * 1e6);
            }
            println!("| {} | {size} | {:.0} | {:.0} |", method.name(), median(tm), median(to));
            assert!(sink.is_finite());
        }
    }
}
