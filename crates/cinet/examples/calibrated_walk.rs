//! Probe: which difference of a calibrated world from LDA misleads the
//! held-out criterion. `cargo run --release -p cinet --example calibrated_walk
//! -- REAL.jsonl K FALSE_SHARE|fit ALPHA[,ALPHA] [SEED]`: calibrates K contexts
//! to the real scenes, samples 1,000 scenes (the false share as fitted, or the
//! one given), and prints each alpha's walk and the count it picks
//! (`LEARN=1`: each fit learns its priors, the alpha given the start).

use cinet::heldout::{choose, points, HeldOut};
use cinet::ContextModelParams;
use cinet_lda::calibrate::calibrate;
use cinet_lda::{read_corpus, ReadOptions};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let real = read_corpus(std::path::Path::new(&a[1]), &ReadOptions::new("objects"))
        .expect("scenes")
        .corpus;
    let k: usize = a[2].parse().expect("K");
    let mut cal = calibrate(&real, k, 300, 0).expect("calibration");
    eprintln!(
        "calibrated k {k}: alpha {:.4} beta {:.4} false share {:.4} objects {}",
        cal.alpha,
        cal.beta,
        cal.false_share,
        cal.objects.len()
    );
    if a[3] != "fit" {
        cal.false_share = a[3].parse().expect("FALSE_SHARE");
    }
    let seed: u64 = a.get(5).map_or(1, |s| s.parse().expect("SEED"));
    let world = cal.sample(1000, seed).expect("sample");
    let corpus = world.corpus;
    let used = {
        let mut seen = vec![false; corpus.vocabulary().len()];
        corpus.scenes().iter().flat_map(|s| &s.objects).for_each(|&o| seen[o as usize] = true);
        seen.iter().filter(|&&s| s).count()
    };
    eprintln!("{} scenes, {} tokens, {} objects seen", corpus.len(), corpus.tokens(), used);
    for alpha in a[4].split(',').map(|x| x.parse::<f64>().expect("ALPHA")) {
        let learn_priors = std::env::var("LEARN").is_ok_and(|v| v == "1");
        let params = ContextModelParams { alpha, learn_priors, ..ContextModelParams::default() };
        let pts = points(&corpus, &params, &HeldOut::default(), 40).expect("walk");
        let pick = choose(&pts).unwrap();
        let curve: Vec<String> =
            pts.iter().map(|p| format!("{}:{:.4}", p.contexts, p.score)).collect();
        println!("k {k} alpha {alpha}: picks {} | {}", pts[pick].contexts, curve.join(" "));
    }
}
