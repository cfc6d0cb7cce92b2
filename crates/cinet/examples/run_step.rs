//! The online loop's cost per scene at 25 contexts and 1,000 objects: the
//! online update of one scene plus the cinet policy's decision (split-test
//! refreshes included when they fall due). Prints the median and the 90th
//! percentile over 300 scenes, then the cost of one growth step (24 to 25
//! contexts: fresh split tests, the split, the sweeps and the re-tests),
//! median of 5.
//! `cargo run --release -p cinet --example run_step`

use std::time::Instant;

use cinet::context_model::{ContextModel, ContextModelParams};
use cinet::online;
use cinet::policy::CinetPolicy;
use cinet_lda::synth::{sample_world, WorldParams};

fn main() {
    let w =
        sample_world(&WorldParams { seed: 3, ..WorldParams::new(25, 800) }).expect("valid world");
    let labels: Vec<Vec<&str>> = w
        .corpus
        .scenes()
        .iter()
        .map(|s| s.objects.iter().map(|&o| w.corpus.vocabulary().label(o)).collect())
        .collect();
    let mut first = w.corpus.clone();
    first.truncate(500);
    let mut model = ContextModel::fit(&first, ContextModelParams::default()).expect("defaults");
    while model.contexts() < 24 {
        model.grow();
    }
    let mut grow_times: Vec<f64> = (0..5)
        .map(|_| {
            let mut m = model.clone();
            let t = Instant::now();
            std::hint::black_box(m.grow());
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    grow_times.sort_by(f64::total_cmp);
    model.grow();
    // A threshold above 1 keeps the model at 25 contexts while the policy is still asked.
    let mut policy = CinetPolicy { net: cinet::net::default_net(), threshold: 1.1 };
    let mut times: Vec<f64> = labels[500..]
        .iter()
        .map(|l| {
            let t = Instant::now();
            std::hint::black_box(online::step(&mut model, l, &mut policy, true));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let q = |f: f64| times[((times.len() - 1) as f64 * f) as usize];
    println!(
        "run step at {} contexts, {} objects, {} scenes in the model: median {:.3} ms, p90 {:.3} ms, max {:.3} ms",
        model.contexts(),
        model.lda().vocabulary().len(),
        model.lda().scenes(),
        q(0.5),
        q(0.9),
        q(1.0)
    );
    println!("growth step 24 -> 25 contexts, 500 scenes: median {:.1} ms", grow_times[2]);
}
