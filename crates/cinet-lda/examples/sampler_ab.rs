//! The exact and the interleaved sampler in turns from the same random start,
//! each timed by the thread's CPU time (Linux: `/proc/thread-self/schedstat`),
//! so another process's load counts less than by the wall clock. Prints M
//! tokens/s of each, each round. The benchmark against tomotopy is
//! `bench/lda_vs_tomotopy.sh`; this is the A/B for working on the kernels.
//!
//! `cargo run --release -p cinet-lda --example sampler_ab` (the benchmark's
//! synthetic corpus, k = 10, 1,440 scenes of 100 objects), or with
//! `K=25 CORPUS=../shared/data/sunrgbd/scenes.jsonl` (JSON Lines with
//! `objects`); `SWEEPS` (100) and `ROUNDS` (3).

use cinet_lda::{scenes, synth, LdaModel, LdaParams, Sampler};

fn cpu_ns() -> u64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux schedstat");
    s.split_whitespace().next().and_then(|n| n.parse().ok()).expect("a CPU time in ns")
}

fn main() {
    let var = |n: &str, d: usize| std::env::var(n).ok().and_then(|s| s.parse().ok()).unwrap_or(d);
    let (k, sweeps, rounds) = (var("K", 10), var("SWEEPS", 100), var("ROUNDS", 3));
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
    for round in 0..rounds {
        for s in Sampler::ALL {
            let mut m = start.clone();
            let t0 = cpu_ns();
            m.run_sweeps_with(s, sweeps);
            let secs = (cpu_ns() - t0) as f64 / 1e9;
            let rate = sweeps as f64 * m.tokens() as f64 / secs / 1e6;
            println!("round {round} k {k} {}: {rate:.1} M tokens/s (CPU time)", s.name());
        }
    }
}
