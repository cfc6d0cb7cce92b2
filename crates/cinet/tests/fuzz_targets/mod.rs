//! The fuzz targets of issue 14 and the mutator that feeds them, shared by
//! the regression test (`tests/fuzz.rs`: the committed corpus, then a fixed
//! number of seeded mutations) and the timed runs (`examples/fuzz.rs`).
//! A target takes any bytes; it may refuse them, never panic, and what it
//! accepts must save and load back to the same thing.

use std::path::{Path, PathBuf};

use cinet::context_model::ContextModel;
use cinet::dataset::store;
use cinet::IncrementNet;
use cinet_lda::scenes::{read_corpus_from, ReadOptions, SceneReader};
use cinet_lda::{LdaModel, Vocabulary};

/// A target: its name (its corpus folder) and the function that takes the bytes.
pub type Target = (&'static str, fn(&[u8]));

/// Every target: the scene reader, each model loader, the dataset loader, the network loader.
pub const TARGETS: [Target; 5] = [
    ("scenes", scenes),
    ("lda_model", lda_model),
    ("context_model", context_model),
    ("dataset", dataset),
    ("network", network),
];

/// The scene reader, whole-corpus and streamed, strict and with `--skip-bad`.
pub fn scenes(data: &[u8]) {
    for skip in [false, true] {
        let opts = ReadOptions::new("objects").skip_bad(skip);
        if let Ok(r) = read_corpus_from(data, "fuzz", &opts, Vocabulary::new()) {
            let v = r.corpus.vocabulary().len() as u32;
            assert!(r.corpus.scenes().iter().all(|s| s.objects.iter().all(|&o| o < v)));
        }
        let mut reader = SceneReader::new(data, "fuzz", &opts);
        for item in reader.by_ref() {
            if item.is_err() && !skip {
                break;
            }
        }
    }
}

/// `LdaModel::from_json_bytes`; an accepted model round-trips.
pub fn lda_model(data: &[u8]) {
    if let Ok(m) = LdaModel::from_json_bytes(data) {
        let back = LdaModel::from_json(&m.to_json()).expect("an accepted model saves and loads");
        assert_eq!(back, m);
    }
}

/// `ContextModel::from_json_bytes`; an accepted model round-trips.
pub fn context_model(data: &[u8]) {
    if let Ok(m) = ContextModel::from_json_bytes(data) {
        let back =
            ContextModel::from_json(&m.to_json()).expect("an accepted model saves and loads");
        assert_eq!(back, m);
        let _ = m.entropy();
    }
}

/// The dataset loader; an accepted dataset round-trips.
pub fn dataset(data: &[u8]) {
    if let Ok(d) = store::from_bytes(data) {
        assert_eq!(store::from_bytes(&store::to_bytes(&d)).expect("round trip"), d);
    }
}

/// The network loaders (the increment network and the plain weight file).
pub fn network(data: &[u8]) {
    let _ = IncrementNet::from_bytes(data, "fuzz");
    let _ = cinet_nn::weights::from_bytes(data, Path::new("fuzz"));
}

/// The committed corpus of a target: `fuzz/corpus/NAME/*` at the workspace root.
pub fn corpus_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus").join(name)
}

/// The files of a target's corpus, sorted by name.
pub fn corpus(name: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus_dir(name))
        .unwrap_or_else(|e| panic!("{}: {e}", corpus_dir(name).display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files.into_iter().map(|p| (p.clone(), std::fs::read(&p).unwrap())).collect()
}

/// A seeded mutator over a corpus: bit flips, bytes from JSON's alphabet,
/// numbers at the edges (-1, 0, NaN, 2^32, 2^64 - 1, 1e308), insertions,
/// deletions, duplicated runs, truncation, and splices of two inputs. Not
/// coverage-guided: it explores around the seeds the corpus gives.
pub struct Mutator {
    state: u64,
}

const TOKENS: [&[u8]; 14] = [
    b"-1",
    b"0",
    b"NaN",
    b"4294967296",
    b"18446744073709551615",
    b"1e308",
    b"-1e308",
    b"null",
    b"true",
    b"\"\"",
    b"[]",
    b"{}",
    b"\xff\xfe",
    b"\n",
];
const BYTES: &[u8] = b"{}[]\",:0123456789-.e \n\\";

impl Mutator {
    /// A mutator whose choices all follow from `seed`.
    pub fn new(seed: u64) -> Self {
        Mutator { state: seed }
    }

    fn below(&mut self, n: usize) -> usize {
        (cinet_bits::splitmix64(&mut self.state) % n.max(1) as u64) as usize
    }

    /// One to four mutations of `input`, splicing with `other` sometimes.
    pub fn mutate(&mut self, input: &[u8], other: &[u8]) -> Vec<u8> {
        let mut x = input.to_vec();
        for _ in 0..1 + self.below(4) {
            let at = self.below(x.len() + 1);
            match self.below(9) {
                0 if !x.is_empty() => {
                    let i = at.min(x.len() - 1);
                    x[i] ^= 1 << self.below(8);
                }
                1 if !x.is_empty() => {
                    let i = at.min(x.len() - 1);
                    x[i] = BYTES[self.below(BYTES.len())];
                }
                2 => {
                    let t = TOKENS[self.below(TOKENS.len())];
                    x.splice(at..at, t.iter().copied());
                }
                3 => {
                    // A number's digits replaced by an edge value.
                    if let Some(s) = (at..x.len()).find(|&i| x[i].is_ascii_digit()) {
                        let e = (s..x.len()).find(|&i| !x[i].is_ascii_digit()).unwrap_or(x.len());
                        let t = TOKENS[self.below(6)];
                        x.splice(s..e, t.iter().copied());
                    }
                }
                4 => {
                    let end = (at + 1 + self.below(16)).min(x.len());
                    x.drain(at.min(end)..end);
                }
                5 => {
                    let end = (at + 1 + self.below(64)).min(x.len());
                    let run = x[at.min(end)..end].to_vec();
                    x.splice(at..at, run);
                }
                6 => x.truncate(at),
                7 if !other.is_empty() => {
                    let from = self.below(other.len());
                    x.truncate(at);
                    x.extend_from_slice(&other[from..]);
                }
                _ => x.insert(at, self.below(256) as u8),
            }
        }
        x
    }
}
