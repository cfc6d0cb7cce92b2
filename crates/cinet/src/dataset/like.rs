//! Worlds calibrated to real scenes for the training set (`cinet dataset
//! --like FILE`): which file, and the LDA models of it, one per k, that the
//! calibrated worlds are drawn from. Which worlds are calibrated, and the
//! drawing itself, are [`super::DatasetParams`]'s.

use cinet_lda::calibrate::{calibrate, Calibration};
use cinet_lda::rng::derive_seed;
use cinet_lda::Corpus;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::DatasetParams;
use crate::error::{Error, Result};

/// Worlds that look like real detections (`cinet dataset --like FILE`): a
/// share of the worlds, chosen by a seeded coin, is drawn from an LDA model
/// of the real scenes with the world's k contexts, alpha and beta learned
/// ([`cinet_lda::calibrate`], as `cinet synth --like` draws): the real scene
/// sizes, each object once, false detections at the fitted share. The
/// others come from the generator as without it. The file itself is not
/// kept, only its name and digest, so shards built from different files do
/// not merge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Like {
    /// The real scenes' file, as given.
    pub file: String,
    /// FNV-1a 64 of the file's bytes, in hex.
    pub digest: String,
    /// The share of worlds drawn from the calibrations, in [0, 1].
    pub share: f64,
    /// Gibbs sweeps of each calibration fit.
    pub sweeps: usize,
}

impl Like {
    /// FNV-1a 64 of `bytes`, in hex: [`Like::digest`].
    pub fn digest_of(bytes: &[u8]) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in bytes {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

/// One calibration of the real scenes per k of a build with [`Like`].
#[derive(Debug, Clone)]
pub struct Calibrations {
    k_min: usize,
    by_k: Vec<Calibration>,
}

impl Calibrations {
    /// Fits `params.k_min..=params.k_max` contexts to `real`, each with
    /// `params.like`'s sweeps and a seed of its own, on the current rayon
    /// pool (the same fits at any thread count).
    ///
    /// # Errors
    /// [`Error::InvalidParam`] (`like`) if `params` has no [`Like`]; a
    /// calibration's error for a corpus without objects.
    pub fn fit(params: &DatasetParams, real: &Corpus) -> Result<Calibrations> {
        let Some(like) = &params.like else {
            return Err(Error::param("like", "none", "the build draws no calibrated worlds"));
        };
        let by_k = (params.k_min..=params.k_max)
            .into_par_iter()
            .map(|k| calibrate(real, k, like.sweeps, derive_seed(params.seed ^ 0xCA1B, k as u64)))
            .collect::<cinet_lda::Result<Vec<_>>>()?;
        Ok(Calibrations { k_min: params.k_min, by_k })
    }

    /// The calibration with `k` contexts.
    pub(crate) fn at(&self, k: usize) -> &Calibration {
        &self.by_k[k - self.k_min]
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::tiny;
    use super::super::{build, build_with};
    use super::*;

    /// 80 "real" scenes of 3 to 6 labels from two rooms, each label once.
    fn real() -> Corpus {
        let rooms = [
            ["cup", "plate", "fridge", "sink", "oven", "kettle"],
            ["bed", "lamp", "pillow", "desk", "chair", "book"],
        ];
        let mut c = Corpus::new();
        for i in 0..80 {
            let room = &rooms[i % 2];
            let n = 3 + i % 4;
            c.push_labels((0..n).map(|j| room[(i + j) % 6]), None);
        }
        c
    }

    #[test]
    fn calibrated_worlds_take_the_real_scene_sizes_and_build_alike_on_any_thread_count() {
        let like = Like { file: "real.jsonl".into(), digest: "0".into(), share: 0.5, sweeps: 30 };
        let p = DatasetParams { like: Some(like), ..tiny() };
        // Without the calibrations a build with `like` is refused.
        let err = build(&p, (0, 1), &|_, _| {}).unwrap_err().to_string();
        assert!(err.contains("like"), "{err}");
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let c = Calibrations::fit(&p, &real()).unwrap();
                (build_with(&p, (0, 1), Some(&c), &|_, _| {}).unwrap(), c)
            })
        };
        let ((a, c), (b, _)) = (on(1), on(2));
        assert_eq!(a, b);
        assert_eq!(a.pairs.len(), (0..7).map(|w| p.k_of(w)).sum::<usize>());
        let calibrated: Vec<usize> = (0..7).filter(|&w| p.is_calibrated(w)).collect();
        assert!(!calibrated.is_empty() && calibrated.len() < 7, "{calibrated:?}");
        for w in 0..7 {
            let world = p.world(w, Some(&c)).unwrap();
            let sizes: Vec<usize> = world.corpus.scenes().iter().map(|s| s.objects.len()).collect();
            if p.is_calibrated(w) {
                // The real sizes (3 to 6), the real labels, each once a scene.
                assert!(sizes.iter().all(|n| (3..=6).contains(n)), "world {w}: {sizes:?}");
                assert!(world.corpus.vocabulary().len() <= 12);
                for s in world.corpus.scenes() {
                    let mut o = s.objects.clone();
                    o.dedup();
                    o.sort_unstable();
                    o.dedup();
                    assert_eq!(o.len(), s.objects.len(), "world {w}: a label twice");
                }
            } else {
                assert!(sizes.iter().all(|&n| n == 20), "world {w}: the generator's size");
            }
        }
        // The header keeps `like`; a build without it writes none (old files read alike).
        let json = serde_json::to_string(&p).unwrap();
        assert!(json.contains("\"like\""), "{json}");
        assert!(!serde_json::to_string(&tiny()).unwrap().contains("like"));
        let bad =
            DatasetParams { like: Some(Like { share: 1.5, ..p.like.clone().unwrap() }), ..tiny() };
        assert!(bad.check().unwrap_err().to_string().contains("like-share"));
    }
}
