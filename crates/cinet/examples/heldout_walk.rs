//! Dumps the held-out criterion's walk (every K's score by scene) for a
//! corpus, so that choice rules can be compared on the same walks without
//! refitting: `cargo run --release -p cinet --example heldout_walk --
//! SCENES.jsonl MIN_SCENES ALPHA[,ALPHA...] [FIRST_N] > walk.json` (rare objects
//! removed over the whole file first; `MIN_WALK=K` walks at least to K;
//! `AVERAGE=N EVERY=S`: phi averaged over N states, S sweeps apart; `SHED=1`:
//! the Ks below the best fitted again by shedding, `HeldOut::shed`; `FITS=N`:
//! only the first N folds fitted and scored; `BUDGET=T`: token updates a fit
//! is given, `HeldOut::budget`; `SEED=S`: the seed of every fit, 0 by default; `FOLDS=F`: F folds, 5 by default).

use cinet::heldout::{points, HeldOut};
use cinet::ContextModelParams;
use cinet_lda::{read_corpus, Cleanup, ReadOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = std::path::Path::new(&args[1]);
    let min_scenes: usize = args[2].parse().expect("MIN_SCENES");
    let alphas: Vec<f64> = args[3].split(',').map(|a| a.parse().expect("ALPHA")).collect();
    let corpus = read_corpus(path, &ReadOptions::new("objects")).expect("scenes").corpus;
    // Rare objects are removed over the whole file, then the first N kept, as `run` sees a prefix.
    let mut corpus = corpus.cleaned(&Cleanup { min_scenes, drop: vec![] }).0;
    if let Some(n) = args.get(4) {
        corpus.truncate(n.parse().expect("FIRST_N"));
    }
    let mut walks = vec![];
    for alpha in alphas {
        let seed = std::env::var("SEED").map_or(0, |s| s.parse().expect("SEED"));
        let params = ContextModelParams { alpha, seed, ..ContextModelParams::default() };
        let mut ho = HeldOut::default();
        if let Ok(k) = std::env::var("MIN_WALK") {
            ho.min_walk = k.parse().expect("MIN_WALK");
        }
        if let Ok(n) = std::env::var("AVERAGE") {
            ho.average = n.parse().expect("AVERAGE");
        }
        if let Ok(n) = std::env::var("EVERY") {
            ho.every = n.parse().expect("EVERY");
        }
        if let Ok(s) = std::env::var("SHED") {
            ho.shed = s == "1";
        }
        if let Ok(n) = std::env::var("FITS") {
            ho.fits = Some(n.parse().expect("FITS"));
        }
        if let Ok(n) = std::env::var("FOLDS") {
            ho.folds = n.parse().expect("FOLDS");
        }
        if let Ok(n) = std::env::var("BUDGET") {
            ho.budget = n.parse().expect("BUDGET");
        }
        let pts = points(&corpus, &params, &ho, params.max_contexts).unwrap();
        let pts: Vec<_> = pts
            .iter()
            .map(|p| {
                serde_json::json!({"contexts": p.contexts, "score": p.score,
                    "by_scene": p.by_scene, "scenes": p.scenes})
            })
            .collect();
        walks.push(serde_json::json!({"alpha": alpha, "points": pts}));
    }
    println!("{}", serde_json::json!({"scenes": corpus.len(), "walks": walks}));
}
