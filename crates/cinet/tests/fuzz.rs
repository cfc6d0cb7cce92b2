//! Issue 14's fuzz targets as regression tests: every file of the committed
//! corpus (`fuzz/corpus/TARGET/`, the seeds and the cases the issue found)
//! goes through its target, then a fixed number of seeded mutations of it.
//! The long runs are `cargo run --release -p cinet --example fuzz -- TARGET SECONDS`.

mod fuzz_targets;

use fuzz_targets::{corpus, Mutator, TARGETS};

#[test]
fn issue_14_every_corpus_file_is_refused_or_round_trips_without_a_panic() {
    for (name, target) in TARGETS {
        let files = corpus(name);
        assert!(files.len() >= 3, "{name}: the corpus has {} files", files.len());
        for (path, bytes) in files {
            let r = std::panic::catch_unwind(|| target(&bytes));
            assert!(r.is_ok(), "{name}: {} panicked", path.display());
        }
    }
}

#[test]
fn issue_14_seeded_mutations_of_the_corpus_never_panic() {
    for (t, (name, target)) in TARGETS.into_iter().enumerate() {
        let files = corpus(name);
        let mut m = Mutator::new(t as u64);
        for i in 0..2000 {
            let input = &files[i % files.len()].1;
            let other = &files[(i * 7 + 3) % files.len()].1;
            let x = m.mutate(input, other);
            let r = std::panic::catch_unwind(|| target(&x));
            assert!(r.is_ok(), "{name}: mutation {i} panicked: {:?}", String::from_utf8_lossy(&x));
        }
    }
}
