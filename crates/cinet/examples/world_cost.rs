//! Seconds to build the pairs of one world at each k (one thread), to size
//! dataset builds. `cargo run --release -p cinet --example world_cost [SCENES]`

use cinet::dataset::{world_pairs, DatasetParams};

fn main() {
    let scenes = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(500);
    let p = DatasetParams { scenes, train_worlds: 20, test_worlds: 0, ..DatasetParams::default() };
    let mut total = 0.0;
    for w in 0..10 {
        let t = std::time::Instant::now();
        let pairs = world_pairs(&p, w);
        let s = t.elapsed().as_secs_f64();
        total += s;
        let gains: Vec<String> = pairs
            .iter()
            .map(|x| {
                format!(
                    "{:.2}",
                    x.summary.parts().stats.chunks(5).map(|c| c[0]).fold(f32::MIN, f32::max)
                )
            })
            .collect();
        println!("k = {:2}: {s:.2} s; max split gain by k0: {}", p.k_of(w), gains.join(" "));
    }
    println!("mean {:.2} s per world", total / 10.0);
}
