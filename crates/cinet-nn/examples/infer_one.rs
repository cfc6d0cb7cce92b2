//! Batch-of-one inference, as the online loop asks the network once a
//! decision: microseconds per sequence (median of several rounds) for the
//! default network's shape (LSTM-1, 50 hidden, 5 inputs a step: the `stats`
//! design) at 5, 10 and 20 contexts, and the paper's LSTM-3 on 1000 inputs
//! at length 10. It also writes each network (safetensors, PyTorch's
//! names), its inputs and its answers to DIR, so `bench/nn_infer_pytorch.py`
//! runs the same networks on the same inputs and checks the answers before
//! it times them.
//!
//! Run: `cargo run -p cinet-nn --release --example infer_one DIR [SHAPE]` (`bash
//! bench/nn_infer.sh` runs both sides; SHAPE runs one shape alone, for a profiler).

use std::collections::BTreeMap;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use cinet_nn::rng::SplitMix64;
use cinet_nn::{CellKind, Network, NetworkConfig};

/// (name, cell, layers, input, sequence length).
const SHAPES: [(&str, CellKind, usize, usize, usize); 4] = [
    ("lstm1-stats-len5", CellKind::Lstm, 1, 5, 5),
    ("lstm1-stats-len10", CellKind::Lstm, 1, 5, 10),
    ("lstm1-stats-len20", CellKind::Lstm, 1, 5, 20),
    ("lstm3-1000-len10", CellKind::Lstm, 3, 1000, 10),
];
/// Sequences per shape: answers checked on all, timings over all of them.
const SEQS: usize = 64;
const ROUNDS: usize = 30;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(std::env::args().nth(1).ok_or("usage: infer_one DIR")?);
    std::fs::create_dir_all(&dir)?;
    let only = std::env::args().nth(2);
    let mut rng = SplitMix64::new(1);
    for (name, cell, layers, input, len) in SHAPES {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        let net: Network = Network::new(NetworkConfig { cell, layers, hidden: 50, input }, 7)?;
        cinet_nn::save(&net, &dir.join(format!("{name}.safetensors")), &BTreeMap::new())?;
        let seqs: Vec<Vec<f32>> =
            (0..SEQS).map(|_| (0..len * input).map(|_| rng.next_f64() as f32).collect()).collect();
        let file = std::fs::File::create(dir.join(format!("{name}.inputs.f32")))?;
        let mut raw = std::io::BufWriter::new(file);
        for s in &seqs {
            s.iter().try_for_each(|x| raw.write_all(&x.to_le_bytes()))?;
        }
        raw.flush()?;
        let answers: Vec<String> = seqs
            .iter()
            .map(|s| net.predict_one(s).map(|p| format!("{p:.9}")))
            .collect::<Result<_, _>>()?;
        std::fs::write(dir.join(format!("{name}.p.txt")), answers.join("\n") + "\n")?;
        let mut per_seq: Vec<f64> = (0..ROUNDS)
            .map(|_| {
                let start = Instant::now();
                for s in &seqs {
                    std::hint::black_box(net.predict_one(std::hint::black_box(s)).unwrap());
                }
                start.elapsed().as_secs_f64() * 1e6 / SEQS as f64
            })
            .collect();
        per_seq.sort_by(f64::total_cmp);
        println!("{name}: {:.2} us a sequence (median of {ROUNDS} rounds)", per_seq[ROUNDS / 2]);
    }
    Ok(())
}
