//! Timed fuzzing of one of issue 14's targets on the stable toolchain:
//! seeded mutations of the committed corpus until the time is up. A panic
//! saves its input as `fuzz/corpus/TARGET/crash-HASH` and exits 1.
//!
//!     cargo run --release -p cinet --example fuzz -- TARGET SECONDS [SEED]
//!
//! TARGET is scenes, lda_model, context_model, dataset, network or all.

#[path = "../tests/fuzz_targets/mod.rs"]
mod fuzz_targets;

use std::time::{Duration, Instant};

use fuzz_targets::{corpus, corpus_dir, Mutator, TARGETS};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(which), Some(secs)) = (args.get(1), args.get(2).and_then(|s| s.parse::<f64>().ok()))
    else {
        eprintln!("usage: fuzz TARGET SECONDS [SEED]");
        std::process::exit(2);
    };
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let chosen: Vec<_> = TARGETS.iter().filter(|(n, _)| which == "all" || n == which).collect();
    if chosen.is_empty() {
        eprintln!("unknown target {which}");
        std::process::exit(2);
    }
    // The targets' refusals are expected; only panics are news.
    std::panic::set_hook(Box::new(|_| {}));
    for (name, target) in chosen {
        let files = corpus(name);
        let mut m = Mutator::new(seed);
        let (start, limit) = (Instant::now(), Duration::from_secs_f64(secs));
        let mut execs = 0u64;
        while start.elapsed() < limit {
            let i = execs as usize;
            let x = m.mutate(&files[i % files.len()].1, &files[(i * 7 + 3) % files.len()].1);
            if std::panic::catch_unwind(|| target(&x)).is_err() {
                let path = corpus_dir(name).join(format!("crash-{:016x}", cinet_bits::fnv1a(&x)));
                std::fs::write(&path, &x).unwrap();
                eprintln!("{name}: panic after {execs} inputs; input saved to {}", path.display());
                std::process::exit(1);
            }
            execs += 1;
        }
        let s = start.elapsed().as_secs_f64();
        println!("{name}: {execs} inputs in {s:.0} s ({:.0}/s), no panic", execs as f64 / s);
    }
}
