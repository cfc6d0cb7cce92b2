//! The incremental RBM: one scene at a time, CD-1 on the scene and a replay
//! buffer of recent ones, and a hidden unit added when a scene is explained
//! far worse than usual. Layers are [`crate::dibm`]'s business.

use std::collections::VecDeque;

use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::Corpus;

use crate::rbm::Rbm;
use crate::{Error, Result};

/// Settings of an [`Irbm`]. baselines.md section 3 leaves every number open
/// (\[R/I\]); these defaults are ours, chosen on synthetic worlds.
///
/// | name | default | purpose | range |
/// |---|---|---|---|
/// | `learning_rate` | 0.1 | CD-1 step (the paper's is unknown; 0.01 learns too slowly from one pass a scene) | (0, 10] |
/// | `replay` | 20 | recent scenes trained on with each new one | 0..=100000 |
/// | `epochs` | 1 | CD-1 passes over scene and buffer per scene | 1..=10000 |
/// | `growth_epochs` | 10 | passes after a unit is added, so it settles on its scene | 1..=10000 |
/// | `z` | 1 | after the warm-up, grow only when the error also exceeds mean + z sd of the running errors | finite, >= 0 |
/// | `min_error` | 1 | and exceeds this (about one object wrong), so a well-fit stream with a tiny sd does not grow | finite, >= 0 |
/// | `novelty` | 0.95 | grow only when the units leave more than this share of the biases' error unexplained (see [`Irbm`]) | > 0 (above 1: never) |
/// | `warmup` | 10 | scenes, after the first, before the rule may grow (the running sd needs some) | any |
/// | `stats_rate` | 0.05 | weight of each new error in the running mean and variance (about a 20-scene memory) | (0, 1] |
/// | `max_hidden` | 60 | never more hidden units | 1..=100000 |
/// | `init_scale` | 1 | a new unit's weights are `init_scale` (v - mean v over the buffer) | finite, > 0 |
/// | `init_logit` | 3 | and its bias puts its input at this on the scene that made it (p = 0.95) | finite |
/// | `visible_bias` | -3 | the bias of a newly seen object (p = 0.05: scenes are sparse) | finite |
/// | `max_visible` | 1000000 | refuse inputs wider than this (memory) | 1..=2^32 - 1 |
/// | `seed` | 0 | the CD samples follow from it | |
#[derive(Debug, Clone, PartialEq)]
pub struct IrbmParams {
    /// CD-1 learning rate.
    pub learning_rate: f64,
    /// Replay buffer size.
    pub replay: usize,
    /// CD-1 passes per scene.
    pub epochs: usize,
    /// CD-1 passes after a growth.
    pub growth_epochs: usize,
    /// Standard deviations above the running mean error that make a unit.
    pub z: f64,
    /// The least error that makes a unit.
    pub min_error: f64,
    /// Share of the biases' error left unexplained that makes a unit.
    pub novelty: f64,
    /// Scenes before the rule may grow.
    pub warmup: usize,
    /// Rate of the running mean and variance.
    pub stats_rate: f64,
    /// Most hidden units.
    pub max_hidden: usize,
    /// Scale of a new unit's weights.
    pub init_scale: f64,
    /// A new unit's input on its own scene.
    pub init_logit: f64,
    /// Bias of a new visible unit.
    pub visible_bias: f64,
    /// Widest input taken.
    pub max_visible: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for IrbmParams {
    fn default() -> Self {
        IrbmParams {
            learning_rate: 0.1,
            replay: 20,
            epochs: 1,
            growth_epochs: 10,
            z: 1.0,
            min_error: 1.0,
            novelty: 0.95,
            warmup: 10,
            stats_rate: 0.05,
            max_hidden: 60,
            init_scale: 1.0,
            init_logit: 3.0,
            visible_bias: -3.0,
            max_visible: 1_000_000,
            seed: 0,
        }
    }
}

impl IrbmParams {
    /// Checks every parameter; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        let finite = |name, x: f64, lo: f64, reason: &str| {
            if x.is_finite() && x >= lo {
                Ok(())
            } else {
                Err(Error::param(name, x, reason))
            }
        };
        if !(self.learning_rate > 0.0 && self.learning_rate <= 10.0) {
            return Err(Error::param("learning_rate", self.learning_rate, "must be in (0, 10]"));
        }
        finite("z", self.z, 0.0, "must be a finite number >= 0")?;
        finite("min_error", self.min_error, 0.0, "must be a finite number >= 0")?;
        if self.novelty.is_nan() || self.novelty <= 0.0 {
            return Err(Error::param("novelty", self.novelty, "must be > 0"));
        }
        if !(self.stats_rate > 0.0 && self.stats_rate <= 1.0) {
            return Err(Error::param("stats_rate", self.stats_rate, "must be in (0, 1]"));
        }
        if !(self.init_scale.is_finite() && self.init_scale > 0.0) {
            return Err(Error::param("init_scale", self.init_scale, "must be finite and > 0"));
        }
        finite("init_logit", self.init_logit, f64::MIN, "must be finite")?;
        finite("visible_bias", self.visible_bias, f64::MIN, "must be finite")?;
        let ranges = [
            ("replay", self.replay, 0, 100_000),
            ("epochs", self.epochs, 1, 10_000),
            ("growth_epochs", self.growth_epochs, 1, 10_000),
            ("max_hidden", self.max_hidden, 1, 100_000),
            ("max_visible", self.max_visible, 1, u32::MAX as usize),
        ];
        for (name, x, lo, hi) in ranges {
            if !(lo..=hi).contains(&x) {
                return Err(Error::param(name, x, format!("must be in {lo}..={hi}")));
            }
        }
        Ok(())
    }
}

/// What one scene did to an [`Irbm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The scene's reconstruction error before it was learnt.
    pub error: f64,
    /// The error above which it would have grown; `None` while the rule is
    /// off (no unit yet, the warm-up, an empty scene).
    pub threshold: Option<f64>,
    /// Whether a hidden unit was added.
    pub grew: bool,
}

/// An incremental RBM (Doğan, Çelikkanat, Kalkan 2018, as baselines.md
/// section 3 reconstructs it). Each non-empty scene v, in order:
///
/// 1. its reconstruction error e = ‖v - p(v | p(h | v))‖² is measured;
/// 2. a hidden unit is added if there is none yet, or if the units leave
///    it unexplained: e > `novelty` e₀, where e₀ = ‖v - σ(b)‖² is the error
///    of the visible biases alone, and e > `min_error`; after `warmup`
///    scenes it must also be unusual, e > mean + z sd of the running
///    (exponentially weighted) errors of earlier scenes. At most
///    `max_hidden` units. The new unit's weights are `init_scale` (v - m),
///    m the mean of the replay buffer, and its bias puts its input on v at
///    `init_logit`, so it fires on v and little on scenes unlike it;
/// 3. e joins the running statistics (a scene that grew a unit too);
/// 4. v joins the replay buffer (the oldest leaves past `replay`), and CD-1
///    runs over the buffer `epochs` times (`growth_epochs` after a growth).
///
/// Why two tests, where baselines.md names only the second \[I\]: an error is
/// bounded by the scene's size, so while most scenes are unexplained (one
/// unit, several contexts) the running mean sits at the unexplained level
/// and mean + z sd is out of reach: with the z test alone (z = 3) an iRBM
/// stayed at one unit on a k = 3 world of beta 0.05. The novelty test does
/// most of the work; the z test trims a few units. Counts on presence-only
/// worlds of 100 objects, 8 a scene, 600 scenes (alpha 0.1, beta 0.02),
/// seeds 1-3, from `examples/count.rs`: k = 2: 2, 2, 4; k = 3: 3, 3, 3;
/// k = 5: 6, 5, 6; k = 8: 8, 7, 10; k = 10: 9, 11, 9 (the novelty test
/// alone: the same to k = 5, then 7, 7, 9 and 9, 13, 10).
///
/// An empty scene is neither learnt nor counted. The buffer holds recent
/// scenes only, so a context unseen for long can be forgotten.
///
/// ```
/// use cinet_rbm::{Irbm, IrbmParams};
/// let mut m = Irbm::new(IrbmParams::default()).unwrap();
/// m.observe_scene(&[0, 1, 2]).unwrap();
/// assert_eq!(m.hidden(), 1);
/// let p = m.p_contexts_scene(&[0, 1]);
/// assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct Irbm {
    params: IrbmParams,
    rbm: Rbm,
    buffer: VecDeque<Vec<f64>>,
    /// Running mean and variance of the errors.
    mean: f64,
    var: f64,
    /// Non-empty scenes taken.
    seen: usize,
    /// Non-empty scenes since the last growth.
    since_growth: usize,
    rng: Rng,
}

impl Irbm {
    /// An iRBM with no units.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a parameter out of range.
    pub fn new(params: IrbmParams) -> Result<Self> {
        params.check()?;
        let rng = Rng::new(derive_seed(params.seed, 0));
        Ok(Irbm {
            params,
            rbm: Rbm::new(),
            buffer: VecDeque::new(),
            mean: 0.0,
            var: 0.0,
            seen: 0,
            since_growth: 0,
            rng,
        })
    }

    /// An iRBM that has taken every scene of `corpus` in order, as presence.
    ///
    /// # Errors
    /// As [`Irbm::new`] and [`Irbm::observe_scene`].
    pub fn fit(corpus: &Corpus, params: IrbmParams) -> Result<Self> {
        let mut m = Irbm::new(params)?;
        for s in corpus.scenes() {
            m.observe_scene(&s.objects)?;
        }
        Ok(m)
    }

    /// The settings.
    pub fn params(&self) -> &IrbmParams {
        &self.params
    }

    /// The machine.
    pub fn rbm(&self) -> &Rbm {
        &self.rbm
    }

    /// Hidden units: the contexts.
    pub fn hidden(&self) -> usize {
        self.rbm.hidden()
    }

    /// Non-empty scenes taken.
    pub fn seen(&self) -> usize {
        self.seen
    }

    /// Non-empty scenes taken since the last unit was added.
    pub fn scenes_since_growth(&self) -> usize {
        self.since_growth
    }

    /// Takes one scene given as object ids (repeats count once).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an id at or past `max_visible`.
    pub fn observe_scene(&mut self, objects: &[u32]) -> Result<Step> {
        self.check_width(objects.iter().map(|&o| o as usize + 1).max().unwrap_or(0))?;
        self.observe(&crate::presence(objects, self.rbm.visible()))
    }

    /// Takes one input vector (presence, or a lower layer's probabilities),
    /// each value in [0, 1]; a vector narrower than the visible layer is
    /// padded with zeros, a wider one widens it.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a value outside [0, 1] or a vector wider
    /// than `max_visible`.
    pub fn observe(&mut self, v: &[f64]) -> Result<Step> {
        self.observe_capped(v, self.params.max_hidden)
    }

    /// [`Irbm::observe`] with at most `max_hidden` units (below the
    /// params' own cap: a diBM layer's cap follows the layer below).
    pub(crate) fn observe_capped(&mut self, v: &[f64], max_hidden: usize) -> Result<Step> {
        self.check_width(v.len())?;
        if let Some(x) = v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return Err(Error::InvalidInput(format!("value {x} outside [0, 1]")));
        }
        self.rbm.grow_visible(v.len(), self.params.visible_bias);
        let mut v = v.to_vec();
        v.resize(self.rbm.visible(), 0.0);
        if v.iter().all(|&x| x == 0.0) {
            return Ok(Step { error: 0.0, threshold: None, grew: false });
        }
        let error = self.rbm.reconstruction_error(&v);
        let threshold = self.threshold();
        let novel =
            error > self.params.min_error && error > self.params.novelty * self.rbm.bias_error(&v);
        let full = self.hidden() >= max_hidden.min(self.params.max_hidden);
        let unusual = threshold.is_none_or(|t| error > t);
        let grew = !full && (self.hidden() == 0 || (novel && unusual));
        self.record(error);
        if grew {
            self.add_unit(&v);
        }
        self.train(v, if grew { self.params.growth_epochs } else { self.params.epochs });
        self.seen += 1;
        self.since_growth = if grew { 0 } else { self.since_growth + 1 };
        Ok(Step { error, threshold, grew })
    }

    /// The error above which the next scene adds a unit; `None` while the
    /// rule is off (no unit yet, or within the warm-up).
    pub fn threshold(&self) -> Option<f64> {
        if self.hidden() == 0 || self.seen <= self.params.warmup {
            return None;
        }
        Some((self.mean + self.params.z * self.var.sqrt()).max(self.params.min_error))
    }

    /// p(c | v): the hidden activations p(h_j = 1 | v) normalised over j;
    /// uniform where they sum to zero, empty with no units.
    pub fn p_contexts(&self, v: &[f64]) -> Vec<f64> {
        normalised(self.rbm.hidden_probs(v))
    }

    /// [`Irbm::p_contexts`] of a scene given as object ids (ids past the
    /// visible layer are objects never seen, and read as absent).
    pub fn p_contexts_scene(&self, objects: &[u32]) -> Vec<f64> {
        let known: Vec<u32> =
            objects.iter().copied().filter(|&o| (o as usize) < self.rbm.visible()).collect();
        self.p_contexts(&crate::presence(&known, self.rbm.visible()))
    }

    fn check_width(&self, n: usize) -> Result<()> {
        if n > self.params.max_visible {
            let max = self.params.max_visible;
            return Err(Error::InvalidInput(format!("{n} visible units, more than {max}")));
        }
        Ok(())
    }

    /// Exponentially weighted mean and variance (West 1979's incremental form).
    fn record(&mut self, error: f64) {
        if self.seen == 0 {
            (self.mean, self.var) = (error, 0.0);
            return;
        }
        let r = self.params.stats_rate;
        let d = error - self.mean;
        self.mean += r * d;
        self.var = (1.0 - r) * (self.var + r * d * d);
    }

    fn add_unit(&mut self, v: &[f64]) {
        let n = self.buffer.len().max(1) as f64;
        let mut w: Vec<f64> = v.to_vec();
        for old in &self.buffer {
            for (wi, oi) in w.iter_mut().zip(old) {
                *wi -= oi / n;
            }
        }
        w.iter_mut().for_each(|x| *x *= self.params.init_scale);
        let input: f64 = w.iter().zip(v).map(|(a, b)| a * b).sum();
        self.rbm.add_hidden(w, self.params.init_logit - input);
    }

    fn train(&mut self, v: Vec<f64>, epochs: usize) {
        self.buffer.push_back(v);
        while self.buffer.len() > self.params.replay + 1 {
            self.buffer.pop_front();
        }
        let width = self.rbm.visible();
        // Older entries are narrower when objects arrived since.
        for b in &mut self.buffer {
            b.resize(width, 0.0);
        }
        let batch: Vec<&[f64]> = self.buffer.iter().map(Vec::as_slice).collect();
        for _ in 0..epochs {
            self.rbm.cd1(&batch, self.params.learning_rate, &mut self.rng);
        }
    }
}

/// `x` scaled to sum to 1; uniform where it sums to 0 or is not finite.
pub(crate) fn normalised(x: Vec<f64>) -> Vec<f64> {
    let s: f64 = x.iter().sum();
    if s > 0.0 && s.is_finite() {
        x.into_iter().map(|a| a / s).collect()
    } else {
        let n = x.len() as f64;
        vec![1.0 / n; x.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::synth::{sample_world, SceneSize, WorldParams};

    /// Scenes drawn from two object groups that never meet, in turn.
    fn two_kinds(n: usize) -> Vec<Vec<u32>> {
        (0..n)
            .map(|i| {
                let base = if i % 2 == 0 { 0 } else { 8 };
                (0..8).filter(|o| (o + i) % 4 != 0).map(|o| base + o as u32).collect()
            })
            .collect()
    }

    #[test]
    fn a_new_kind_of_scene_adds_a_unit_and_its_repeats_do_not() {
        let mut m = Irbm::new(IrbmParams::default()).unwrap();
        for s in two_kinds(60) {
            m.observe_scene(&s).unwrap();
        }
        let before = m.hidden();
        // Objects 20..28 were never seen, let alone with the others.
        let novel: Vec<u32> = (20..28).collect();
        let first = m.observe_scene(&novel).unwrap();
        assert!(first.grew, "{first:?}");
        assert_eq!(m.hidden(), before + 1);
        for _ in 0..20 {
            let s = m.observe_scene(&novel).unwrap();
            assert!(!s.grew, "a repeat grew: {s:?}");
        }
        assert_eq!(m.hidden(), before + 1);
        // The new unit is the one that explains it.
        let p = m.p_contexts_scene(&novel);
        let top = (0..p.len()).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap();
        assert_eq!(top, before, "{p:?}");
    }

    #[test]
    fn the_unit_count_of_a_well_separated_world_is_near_its_k() {
        for (k, seed) in [(3, 1), (5, 2), (5, 3)] {
            let wp = WorldParams {
                objects: 100,
                scene_size: SceneSize::Fixed(8),
                alpha: 0.1,
                beta: 0.02,
                presence_only: true,
                seed,
                ..WorldParams::new(k, 600)
            };
            let world = sample_world(&wp).unwrap();
            let m = Irbm::fit(&world.corpus, IrbmParams::default()).unwrap();
            let h = m.hidden();
            // Measured: 3, 5, 6 (examples/count.rs has more).
            assert!((k - 1..=k + 2).contains(&h), "{h} units for k = {k}, seed {seed}");
        }
    }

    #[test]
    fn same_seed_same_machine_and_empty_input_is_harmless() {
        let run = |seed| {
            let mut m = Irbm::new(IrbmParams { seed, ..Default::default() }).unwrap();
            for s in two_kinds(40) {
                m.observe_scene(&s).unwrap();
            }
            m
        };
        assert_eq!(run(7).rbm(), run(7).rbm());
        assert_ne!(run(7).rbm(), run(8).rbm());
        let mut m = Irbm::fit(&Corpus::new(), IrbmParams::default()).unwrap();
        let s = m.observe_scene(&[]).unwrap();
        assert!(!s.grew && m.hidden() == 0 && m.seen() == 0);
        assert!(m.p_contexts_scene(&[3]).is_empty());
        assert!(m.observe(&[0.5, 2.0]).is_err() && m.observe(&[f64::NAN]).is_err());
        assert!(m.observe_scene(&[u32::MAX]).is_err());
    }

    #[test]
    fn bad_params_are_named() {
        let bad = [
            IrbmParams { learning_rate: 0.0, ..Default::default() },
            IrbmParams { z: f64::NAN, ..Default::default() },
            IrbmParams { stats_rate: 1.5, ..Default::default() },
            IrbmParams { max_hidden: 0, ..Default::default() },
            IrbmParams { epochs: 0, ..Default::default() },
            IrbmParams { init_scale: -1.0, ..Default::default() },
        ];
        let names = ["learning_rate", "z", "stats_rate", "max_hidden", "epochs", "init_scale"];
        for (p, name) in bad.iter().zip(names) {
            let e = Irbm::new(p.clone()).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}
