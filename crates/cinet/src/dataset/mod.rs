//! The training-set builder: synthetic worlds with k contexts, each fitted
//! with k0 = 1..k contexts the way the online loop grows a model (fit at
//! k0 = 1, then add a context and keep sampling), one labelled pair per fit:
//! y = 1 iff k0 < k. Worlds are independent units with their own seeds, so a
//! dataset is the same bit for bit whatever the thread count or sharding.
//! Storage is in [`store`]; features in [`crate::features`].

pub mod like;
pub mod store;

pub use like::{Calibrations, Like};

use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::synth::{sample_world, SceneSize, World, WorldParams};
use cinet_lda::{LdaModel, LdaParams};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::ContextSummary;

/// Which part of a dataset a world belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Split {
    /// Trains the network.
    Train,
    /// Carved from the training worlds; early stopping and model choice.
    Validation,
    /// Held-out worlds, never seen in training.
    Test,
}

/// Parameters of a dataset build.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `k_min..=k_max` | 1..=10 | true context counts; world w has k = k_min + w mod (k_max - k_min + 1) |
/// | `train_worlds` | 900 | worlds for training and validation |
/// | `test_worlds` | 100 | held-out worlds (ids 0..test_worlds) |
/// | `validation_fraction` | 0.1 | share of training worlds set aside for validation |
/// | `scenes` | 500 | scenes per world |
/// | `scene_size` | 100 | objects per scene (`Fixed`) |
/// | `objects` | 1000 | vocabulary of the generator, and the object slots of the features |
/// | `alpha`, `beta` | 0.9, 0.01 | the generator's priors, also used by every fit |
/// | `sweeps` | 100 | Gibbs sweeps of the first fit, at k0 = 1 |
/// | `grow_sweeps` | 40 | sweeps after each added context |
/// | `budget` | none | token updates each fit is given instead: both sweep counts become budget / tokens, from 40 up to 1000, as the held-out criterion's fits ([`crate::heldout::budget_sweeps`]) |
/// | `varied` | false | vary each world: scenes uniform in [scenes/4, scenes], Poisson scene sizes with a mean log-uniform in [8, scene_size], presence-only half the time, generator alpha uniform in [0.5, 1.5] (fits keep `alpha`) |
/// | `like` | none | draw a share of the worlds from LDA models of real scenes ([`Like`]) |
/// | `seed` | 0 | everything follows from it |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatasetParams {
    /// Smallest true k.
    pub k_min: usize,
    /// Largest true k.
    pub k_max: usize,
    /// Training and validation worlds.
    pub train_worlds: usize,
    /// Test worlds.
    pub test_worlds: usize,
    /// Share of training worlds used for validation.
    pub validation_fraction: f64,
    /// Scenes per world.
    pub scenes: usize,
    /// Objects per scene.
    pub scene_size: usize,
    /// Draw scene sizes from a Poisson with mean `scene_size`.
    pub poisson: bool,
    /// Each object at most once per scene.
    pub presence_only: bool,
    /// Vocabulary size and feature slots.
    pub objects: usize,
    /// Scene-context prior.
    pub alpha: f64,
    /// Context-object prior.
    pub beta: f64,
    /// Sweeps of the k0 = 1 fit.
    pub sweeps: usize,
    /// Sweeps after each added context.
    pub grow_sweeps: usize,
    /// Token updates per fit, in place of `sweeps` and `grow_sweeps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<usize>,
    /// Vary corpus size, scene size, presence-only and the generator's alpha per world.
    #[serde(default)]
    pub varied: bool,
    /// Worlds calibrated to real scenes; none: every world from the generator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub like: Option<Like>,
    /// Seed.
    pub seed: u64,
}

impl Default for DatasetParams {
    fn default() -> Self {
        DatasetParams {
            k_min: 1,
            k_max: 10,
            train_worlds: 900,
            test_worlds: 100,
            validation_fraction: 0.1,
            scenes: 500,
            scene_size: 100,
            poisson: false,
            presence_only: false,
            objects: 1000,
            alpha: 0.9,
            beta: 0.01,
            sweeps: 100,
            grow_sweeps: 40,
            budget: None,
            varied: false,
            like: None,
            seed: 0,
        }
    }
}

impl DatasetParams {
    /// The paper's scale: 27,005 training pairs (4,910 worlds, 491 at each
    /// k = 1..10, 10% of them for validation) and 3,410 test pairs (620 worlds).
    pub fn paper() -> Self {
        DatasetParams { train_worlds: 4910, test_worlds: 620, ..Self::default() }
    }

    /// All worlds.
    pub fn worlds(&self) -> usize {
        self.train_worlds + self.test_worlds
    }

    /// The true k of world `w`.
    pub fn k_of(&self, w: usize) -> usize {
        self.k_min + w % (self.k_max - self.k_min + 1)
    }

    /// The split of world `w`: ids below `test_worlds` are test worlds; the
    /// others go to validation by a seeded coin.
    pub fn split_of(&self, w: usize) -> Split {
        if w < self.test_worlds {
            return Split::Test;
        }
        let u = Rng::new(derive_seed(self.seed ^ 0x5EED_5011_7000, w as u64)).uniform();
        if u < self.validation_fraction {
            Split::Validation
        } else {
            Split::Train
        }
    }

    /// Checks every parameter; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        let max = cinet_lda::MAX_CONTEXTS;
        if self.k_min == 0 || self.k_min > max {
            return Err(Error::param("k-min", self.k_min, format!("must be 1 to {max}")));
        }
        if self.k_max < self.k_min || self.k_max > max {
            let reason = format!("must be {} to {max}", self.k_min);
            return Err(Error::param("k-max", self.k_max, reason));
        }
        if !(0.0..=1.0).contains(&self.validation_fraction) {
            let (v, reason) = (self.validation_fraction, "must be in [0, 1]");
            return Err(Error::param("validation-fraction", v, reason));
        }
        for (name, n) in [("objects", self.objects), ("scenes", self.scenes)] {
            if n == 0 {
                return Err(Error::param(name, n, "must be at least 1"));
            }
        }
        if self.scene_size == 0 {
            return Err(Error::param("scene-size", 0, "must be at least 1"));
        }
        for (name, x) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(x > 0.0 && x.is_finite()) {
                return Err(Error::param(name, x, "must be a positive finite number"));
            }
        }
        if let Some(like) = &self.like {
            if !(0.0..=1.0).contains(&like.share) {
                return Err(Error::param("like-share", like.share, "must be in [0, 1]"));
            }
            if like.sweeps == 0 {
                return Err(Error::param("like-sweeps", 0, "must be at least 1"));
            }
        }
        Ok(())
    }

    /// The sweeps of the first fit and after each added context, for a
    /// corpus of `tokens` tokens.
    pub fn sweeps_for(&self, tokens: usize) -> (usize, usize) {
        match self.budget {
            Some(b) => {
                let s = crate::heldout::budget_sweeps(b, tokens, crate::heldout::MAX_FIT_SWEEPS);
                (s, s)
            }
            None => (self.sweeps, self.grow_sweeps),
        }
    }

    /// Whether world `w` is drawn from a calibration (a seeded coin with
    /// [`Like::share`]); never without [`DatasetParams::like`].
    pub fn is_calibrated(&self, w: usize) -> bool {
        self.like.as_ref().is_some_and(|like| {
            Rng::new(derive_seed(self.seed ^ 0xCA11_B4A7, w as u64)).uniform() < like.share
        })
    }

    /// World `w`: from its calibration if [`DatasetParams::is_calibrated`]
    /// (as many scenes as the generator's world would have), else from the
    /// generator.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] (`like`) for a calibrated world without
    /// `calibrations`.
    pub fn world(&self, w: usize, calibrations: Option<&Calibrations>) -> Result<World> {
        let wp = self.world_params(w);
        if !self.is_calibrated(w) {
            return Ok(sample_world(&wp)?);
        }
        let Some(c) = calibrations else {
            return Err(Error::param("like", "no calibrations", "the real scenes are needed"));
        };
        Ok(c.at(wp.contexts).sample(wp.scenes, derive_seed(wp.seed, 0x11CE))?)
    }

    fn world_params(&self, w: usize) -> WorldParams {
        let seed = derive_seed(self.seed, w as u64);
        if self.varied {
            let mut r = Rng::new(seed ^ 0x7A21_ED00);
            let top = self.scene_size.max(8) as f64;
            return WorldParams {
                contexts: self.k_of(w),
                scenes: self.scenes / 4 + r.below(self.scenes - self.scenes / 4 + 1),
                objects: self.objects,
                scene_size: SceneSize::Poisson(
                    (8f64.ln() + r.uniform() * (top.ln() - 8f64.ln())).exp(),
                ),
                alpha: 0.5 + r.uniform(),
                beta: self.beta,
                presence_only: r.uniform() < 0.5,
                seed,
            };
        }
        WorldParams {
            contexts: self.k_of(w),
            scenes: self.scenes,
            objects: self.objects,
            scene_size: if self.poisson {
                SceneSize::Poisson(self.scene_size as f64)
            } else {
                SceneSize::Fixed(self.scene_size)
            },
            alpha: self.alpha,
            beta: self.beta,
            presence_only: self.presence_only,
            seed,
        }
    }
}

/// One training example: the state of a fit with k0 contexts on a world with k.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pair {
    /// The world's id.
    pub world: u32,
    /// True number of contexts.
    pub k: u16,
    /// Contexts of the fit.
    pub k0: u16,
    /// The world's split.
    pub split: Split,
    /// What the features are made from.
    pub summary: ContextSummary,
}

impl Pair {
    /// The label: add a context (k0 < k).
    pub fn label(&self) -> bool {
        self.k0 < self.k
    }

    /// The largest split gain of the fit's contexts (clamped as the `stats`
    /// input clamps it): what `rule-split` reads.
    pub fn max_split_gain(&self) -> f64 {
        let stats = &self.summary.parts().stats;
        stats.chunks(crate::features::STATS.len()).map(|c| c[0] as f64).fold(f64::MIN, f64::max)
    }
}

/// A built dataset (or one shard of it).
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// How it was built.
    pub params: DatasetParams,
    /// `(i, n)`: built worlds w with w mod n = i; `(0, 1)` for a whole dataset.
    pub shard: (usize, usize),
    /// Pairs, by world, then k0.
    pub pairs: Vec<Pair>,
}

/// Grows a model on `corpus` from one context to `k_to`, calling `visit`
/// with the model and its contexts' split gains at every k0. Growth is
/// [`crate::growth::add_context`], as in the online loop.
pub fn grow<F: FnMut(&LdaModel, &[f64])>(
    corpus: &cinet_lda::Corpus,
    params: &DatasetParams,
    k_to: usize,
    seed: u64,
    mut visit: F,
) {
    let (sweeps, grow_sweeps) = params.sweeps_for(corpus.tokens());
    let fit =
        LdaParams { alpha: params.alpha, beta: params.beta, sweeps, seed, ..LdaParams::new(1) }
            .check()
            .expect("checked dataset parameters");
    let mut model = LdaModel::fit(corpus, &fit);
    loop {
        let tests = model.split_tests(derive_seed(seed, model.contexts() as u64));
        let gains: Vec<f64> = tests.iter().map(|t| t.gain()).collect();
        visit(&model, &gains);
        if model.contexts() >= k_to {
            return;
        }
        let whole_seed = derive_seed(seed, 1_000_000 + model.contexts() as u64);
        let best = &tests[crate::growth::target(&gains)];
        crate::growth::add_context(&mut model, best, grow_sweeps, whole_seed)
            .expect("fresh tests of the model as it is");
    }
}

/// The pairs of world `w` (a world of the generator: not a calibrated one).
pub fn world_pairs(params: &DatasetParams, w: usize) -> Vec<Pair> {
    world_pairs_with(params, w, None).expect("checked dataset parameters")
}

/// The pairs of world `w`, calibrated or not.
///
/// # Errors
/// As [`DatasetParams::world`].
pub fn world_pairs_with(
    params: &DatasetParams,
    w: usize,
    calibrations: Option<&Calibrations>,
) -> Result<Vec<Pair>> {
    let wp = params.world_params(w);
    let world = params.world(w, calibrations)?;
    let k = wp.contexts;
    let mut pairs = Vec::with_capacity(k);
    grow(&world.corpus, params, k, derive_seed(wp.seed, 1), |m, gains| {
        let summary = ContextSummary::of(m, params.objects, gains);
        pairs.push(Pair {
            world: w as u32,
            k: k as u16,
            k0: m.contexts() as u16,
            split: params.split_of(w),
            summary,
        });
    });
    Ok(pairs)
}

/// Builds shard `(i, n)` of the dataset on the current rayon pool, calling
/// `progress(done, total)` after each world. Same parameters, same pairs,
/// whatever the thread count.
pub fn build(
    params: &DatasetParams,
    shard: (usize, usize),
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Dataset> {
    build_with(params, shard, None, progress)
}

/// [`build`] with the calibrations a build with [`Like`] draws from
/// ([`Calibrations::fit`] of the real scenes).
///
/// # Errors
/// As [`build`], and [`Error::InvalidParam`] (`like`) for a build with
/// [`Like`] and no calibrations.
pub fn build_with(
    params: &DatasetParams,
    shard: (usize, usize),
    calibrations: Option<&Calibrations>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Dataset> {
    params.check()?;
    if params.like.is_some() && calibrations.is_none() {
        return Err(Error::param("like", "no calibrations", "the real scenes are needed"));
    }
    let (i, n) = shard;
    if n == 0 || i >= n {
        return Err(Error::param("shard", format!("{i}/{n}"), "want I/N with 0 <= I < N"));
    }
    let worlds: Vec<usize> = (i..params.worlds()).step_by(n).collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // Larger k costs more: start those first so the last worlds to finish are small.
    let mut order = worlds.clone();
    order.sort_by_key(|&w| std::cmp::Reverse(params.k_of(w)));
    let mut per_world: Vec<(usize, Vec<Pair>)> = order
        .par_iter()
        .map(|&w| {
            let p = world_pairs_with(params, w, calibrations)?;
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, worlds.len());
            Ok((w, p))
        })
        .collect::<Result<_>>()?;
    per_world.sort_by_key(|(w, _)| *w);
    Ok(Dataset {
        params: params.clone(),
        shard,
        pairs: per_world.into_iter().flat_map(|(_, p)| p).collect(),
    })
}

/// Joins shards of one build into the whole dataset.
///
/// # Errors
/// [`Error::InvalidParam`] (`shards`) if none is given, one is missing or
/// given twice, or they were built with different parameters.
pub fn merge(shards: Vec<Dataset>) -> Result<Dataset> {
    let bad = |v: String, reason: &str| Err(Error::param("shards", v, reason));
    let Some(first) = shards.first() else { return bad("none".into(), "no shards to merge") };
    let (params, n) = (first.params.clone(), first.shard.1);
    let mut seen = vec![false; n];
    let mut pairs = vec![];
    for s in shards {
        let name = format!("{}/{}", s.shard.0, s.shard.1);
        if s.params != params || s.shard.1 != n || s.shard.0 >= n {
            return bad(name, "built with other parameters than the first shard");
        }
        if std::mem::replace(&mut seen[s.shard.0], true) {
            return bad(name, "given twice");
        }
        pairs.extend(s.pairs);
    }
    if let Some(missing) = seen.iter().position(|&b| !b) {
        return bad(format!("{missing}/{n}"), "missing");
    }
    pairs.sort_by_key(|p| (p.world, p.k0));
    Ok(Dataset { params, shard: (0, 1), pairs })
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn tiny() -> DatasetParams {
        DatasetParams {
            k_min: 1,
            k_max: 3,
            train_worlds: 5,
            test_worlds: 2,
            scenes: 40,
            scene_size: 20,
            objects: 60,
            sweeps: 10,
            grow_sweeps: 5,
            seed: 3,
            ..DatasetParams::default()
        }
    }

    #[test]
    fn a_budget_sets_both_sweep_counts_from_the_tokens() {
        let p = DatasetParams { budget: Some(1_000_000), ..DatasetParams::default() };
        assert_eq!(p.sweeps_for(10_000), (100, 100));
        assert_eq!(p.sweeps_for(100), (1000, 1000), "at most the held-out fits' 1000");
        assert_eq!(p.sweeps_for(1_000_000), (40, 40), "at least 40");
        assert_eq!(
            DatasetParams::default().sweeps_for(10_000),
            (100, 40),
            "no budget: --sweeps, --grow-sweeps"
        );
    }

    #[test]
    fn a_world_gives_one_pair_per_k0_with_the_right_labels() {
        let p = tiny();
        let pairs = world_pairs(&p, 2);
        assert_eq!(p.k_of(2), 3);
        let k0: Vec<u16> = pairs.iter().map(|x| x.k0).collect();
        assert_eq!(k0, vec![1, 2, 3]);
        let y: Vec<bool> = pairs.iter().map(Pair::label).collect();
        assert_eq!(y, vec![true, true, false]);
        assert_ne!(p.split_of(2), Split::Test);
        assert!(pairs.iter().all(|x| x.split == p.split_of(2)));
        assert_eq!(p.split_of(1), Split::Test);
    }

    #[test]
    fn the_same_dataset_on_one_and_two_threads_and_from_shards() {
        let p = tiny();
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| build(&p, (0, 1), &|_, _| {}).unwrap())
        };
        let (a, b) = (on(1), on(2));
        assert_eq!(a, b);
        assert_eq!(a.pairs.len(), (0..7).map(|w| p.k_of(w)).sum::<usize>());
        let shards =
            vec![build(&p, (1, 2), &|_, _| {}).unwrap(), build(&p, (0, 2), &|_, _| {}).unwrap()];
        assert_eq!(merge(shards).unwrap(), a);
        assert!(merge(vec![build(&p, (0, 2), &|_, _| {}).unwrap()])
            .unwrap_err()
            .to_string()
            .contains("missing"));
    }

    #[test]
    fn splits_keep_test_worlds_apart() {
        let p = DatasetParams { train_worlds: 1000, test_worlds: 50, ..DatasetParams::default() };
        let splits: Vec<Split> = (0..p.worlds()).map(|w| p.split_of(w)).collect();
        assert!(splits[..50].iter().all(|&s| s == Split::Test));
        let val = splits[50..].iter().filter(|&&s| s == Split::Validation).count();
        assert!((70..130).contains(&val), "{val}");
        assert!(!splits[50..].contains(&Split::Test));
    }
}
