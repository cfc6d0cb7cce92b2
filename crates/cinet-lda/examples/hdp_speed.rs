//! Tokens per second of the HDP sampler alone, for `bench/hdp_vs_tomotopy.sh`:
//! reads a JSON Lines corpus (field `objects`), sets the chain up with
//! `Hdp::fit` at zero sweeps (not timed), then times `Hdp::sweep` only and
//! prints one JSON line: tokens, seconds, tokens per second, live contexts
//! and the concentrations at the end.
//!
//! `cargo run --release -p cinet-lda --example hdp_speed -- FILE [SWEEPS] [SEED]
//! [INITIAL] [ALPHA] [GAMMA] [ETA]` (defaults: 500, 1, then `HdpParams`'
//! defaults; concentrations resampled every sweep, as by default).

use std::path::Path;
use std::time::Instant;

use cinet_lda::hdp::{Hdp, HdpParams};
use cinet_lda::{read_corpus, ReadOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: hdp_speed FILE [SWEEPS] [SEED] [INITIAL] [ALPHA] [GAMMA] [ETA]");
        std::process::exit(2);
    };
    let num = |i: usize, default: f64| -> f64 {
        args.get(i).map_or(default, |s| s.parse().expect("a number"))
    };
    let d = HdpParams::default();
    let sweeps = num(1, 500.0) as usize;
    let params = HdpParams {
        seed: num(2, 1.0) as u64,
        initial: num(3, d.initial as f64) as usize,
        alpha: num(4, d.alpha),
        gamma: num(5, d.gamma),
        eta: num(6, d.eta),
        sweeps: 0,
        ..d
    };
    let corpus = read_corpus(Path::new(path), &ReadOptions::default()).expect("a corpus").corpus;
    let mut hdp = Hdp::fit(&corpus, &params).expect("valid parameters");
    let start = Instant::now();
    for _ in 0..sweeps {
        hdp.sweep();
    }
    let secs = start.elapsed().as_secs_f64();
    let tokens = corpus.tokens();
    let out = serde_json::json!({
        "scenes": corpus.len(),
        "tokens": tokens,
        "objects": corpus.vocabulary().len(),
        "sweeps": sweeps,
        "seconds": secs,
        "tokens_per_second": (sweeps * tokens) as f64 / secs,
        "live": hdp.live(),
        "alpha": hdp.alpha(),
        "gamma": hdp.gamma(),
    });
    println!("{out}");
}
