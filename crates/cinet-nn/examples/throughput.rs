//! Training throughput on the `../shared/docs/performance.md` workload: batch 100, hidden 50, input 1000,
//! length 10, BCE + L2, Adam. Prints training sequences per second (median and best of 5 rounds of
//! one epoch over 3000 sequences) for LSTM-3, GRU-1 and RNN-1, and LSTM-3 one-sequence inference.
//!
//! Run: `cargo run -p cinet-nn --release --example throughput [threads]` (default: the
//! crate's default, `min(2, cores)`; results are bit-identical whatever the count).

use std::time::Instant;

use cinet_nn::rng::SplitMix64;
use cinet_nn::{train, CellKind, Dataset, Network, NetworkConfig, TrainConfig};

const INPUT: usize = 1000;
const LEN: usize = 10;
const N: usize = 3000;

fn dataset() -> Dataset {
    let mut rng = SplitMix64::new(1);
    let mut d = Dataset::new(INPUT);
    for _ in 0..N {
        let seq: Vec<f32> = (0..LEN * INPUT).map(|_| rng.next_f64() as f32).collect();
        let label = rng.next_f64() < 0.5;
        d.push(seq, label).expect("valid sequence");
    }
    d
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn best(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

fn main() {
    // The crate's default (threads = 0), spelt out to print it.
    let threads = match std::env::args().nth(1) {
        Some(n) => n.parse().expect("thread count"),
        None => std::thread::available_parallelism().map_or(1, |n| n.get().min(2)),
    };
    println!("threads: {threads}");
    let data = dataset();
    let cfg = TrainConfig { max_epochs: 1, threads, ..TrainConfig::default() };
    for (cell, layers) in [(CellKind::Lstm, 3), (CellKind::Gru, 1), (CellKind::Rnn, 1)] {
        let net_cfg = NetworkConfig { cell, layers, hidden: 50, input: INPUT };
        let mut net: Network = Network::new(net_cfg, 7).expect("config");
        let rates: Vec<f64> = (0..5)
            .map(|_| {
                let start = Instant::now();
                train(&mut net, &cfg, &data, None).expect("training");
                N as f64 / start.elapsed().as_secs_f64()
            })
            .collect();
        let (b, m) = (best(&rates), median(rates));
        println!("{cell}-{layers}: {m:.0} training sequences/s (median; best {b:.0})");
    }
    let net_cfg = NetworkConfig { cell: CellKind::Lstm, layers: 3, hidden: 50, input: INPUT };
    let net: Network = Network::new(net_cfg, 7).expect("config");
    let seq = &data.sequences()[0];
    let times = (0..200)
        .map(|_| {
            let start = Instant::now();
            std::hint::black_box(net.predict_one(seq).expect("predict"));
            start.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    println!("lstm-3 inference, one sequence: {:.0} us (median of 200)", median(times));
}
