//! Tokens per second of the Gibbs sweep on the benchmark corpus
//! (k = 10, 1,440 scenes of 100 objects, paper defaults), one thread.
//! `cargo run --release -p cinet-lda --example sweep_speed [SWEEPS] [K]`
//! (K other than 10 draws the world and fits with K contexts).

use cinet_lda::{synth, LdaModel, LdaParams};

fn main() {
    let arg = |i: usize, default: usize| -> usize {
        std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(default)
    };
    let (sweeps, k) = (arg(1, 200), arg(2, 10));
    let world =
        synth::sample_world(&synth::WorldParams { seed: 1, ..synth::WorldParams::new(k, 1440) })
            .expect("valid parameters");
    let params = LdaParams { sweeps: 0, seed: 1, ..LdaParams::new(k) }.check().unwrap();
    let mut model = LdaModel::init(&world.corpus, &params);
    let start = std::time::Instant::now();
    model.run_sweeps(sweeps);
    let secs = start.elapsed().as_secs_f64();
    let tps = (sweeps * model.tokens()) as f64 / secs;
    println!("k = {k}: {sweeps} sweeps in {secs:.3} s: {:.1} M tokens/s", tps / 1e6);
}
