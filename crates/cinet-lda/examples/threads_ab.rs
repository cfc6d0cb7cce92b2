//! The partitioned sweep on one thread and on two against the one-thread
//! sweep of the same sampler, in turns from the same random start, timed by
//! the wall clock. Prints M tokens/s of each, each round, and the medians'
//! ratios. The benchmark against tomotopy is `bench/lda_threads.sh`; this is
//! the A/B for working on the partitioned sweep.
//!
//! `cargo run --release -p cinet-lda --example threads_ab` (the benchmark's
//! synthetic corpus, k = 10, 1,440 scenes of 100 objects), or with
//! `K=25 CORPUS=../shared/data/sunrgbd/scenes.jsonl` (JSON Lines with
//! `objects`); `SAMPLER` (interleaved), `SWEEPS` (100) and `ROUNDS` (5).

use std::time::Instant;

use cinet_lda::{scenes, synth, LdaModel, LdaParams, Sampler};

fn main() {
    let var = |n: &str, d: usize| std::env::var(n).ok().and_then(|s| s.parse().ok()).unwrap_or(d);
    let (k, sweeps, rounds) = (var("K", 10), var("SWEEPS", 100), var("ROUNDS", 5));
    let sampler = match std::env::var("SAMPLER").as_deref() {
        Ok("exact") => Sampler::Exact,
        _ => Sampler::Interleaved,
    };
    let corpus = match std::env::var("CORPUS") {
        Ok(p) => {
            let opts = scenes::ReadOptions::new("objects");
            scenes::read_corpus(std::path::Path::new(&p), &opts).expect("a scene file").corpus
        }
        Err(_) => {
            let w = synth::WorldParams { seed: 1, ..synth::WorldParams::new(k, 1440) };
            synth::sample_world(&w).expect("valid parameters").corpus
        }
    };
    let params = LdaParams { sweeps: 0, seed: 1, ..LdaParams::new(k) }.check().expect("valid K");
    let start = LdaModel::init(&corpus, &params);
    let rate = |secs: f64| (sweeps * start.tokens()) as f64 / secs / 1e6;
    let names =
        ["one thread", "partitioned, 1 thread", "partitioned, 2 threads", "two one-thread fits"];
    let mut got: [Vec<f64>; 4] = Default::default();
    for round in 0..rounds {
        for (i, name) in names.iter().enumerate() {
            let mut m = start.clone();
            let mut cut = (i == 1 || i == 2).then(|| m.block_sweeps_with(sampler));
            let t0 = Instant::now();
            match (&mut cut, i) {
                (Some(c), _) => c.run_on(&mut m, sweeps, i),
                (None, 0) => m.run_sweeps_with(sampler, sweeps),
                (None, _) => {
                    // What two threads that never meet do: the most two threads could.
                    let mut other = start.clone();
                    std::thread::scope(|s| {
                        s.spawn(|| other.run_sweeps_with(sampler, sweeps));
                        m.run_sweeps_with(sampler, sweeps);
                    });
                }
            }
            let mut r = rate(t0.elapsed().as_secs_f64());
            if i == 3 {
                r *= 2.0;
            }
            got[i].push(r);
            println!("round {round} {} {name}: {:.1} M tokens/s", sampler.name(), got[i][round]);
        }
    }
    let med: Vec<f64> = got
        .iter_mut()
        .map(|g| {
            g.sort_by(f64::total_cmp);
            g[g.len() / 2]
        })
        .collect();
    println!(
        "medians {:.1}, {:.1}, {:.1}, {:.1} M tokens/s; 2 threads / one thread {:.2}, / \
         partitioned 1 thread {:.2}, / two one-thread fits {:.2}; two fits / one {:.2}",
        med[0],
        med[1],
        med[2],
        med[3],
        med[2] / med[0],
        med[2] / med[1],
        med[2] / med[3],
        med[3] / med[0]
    );
}
