//! Scene reasoning with a fitted context model, its contexts (phi) held
//! fixed: the context distribution of a scene, the objects most likely
//! missing from it ([`missing`]) and the object least explained by the rest
//! ([`outlier`]); the scenes the model learned from, recalled as a second
//! answer about objects ([`memory`], mixed in by [`Ensemble`]), and a network trained on
//! them to complete a scene, a third ([`completion`]).
//!
//! It owns the query side only. Fitting and growing models is `cinet-lda`'s;
//! reading files and printing JSON is the CLI's; the `reproduce reasoning`
//! experiment and the model-free baselines it measures these answers against
//! are `cinet-experiments`'.

pub mod completion;
pub mod ensemble;
pub mod memory;
pub mod missing;
pub mod outlier;

use cinet_lda::incremental::fold_in_ids;
use cinet_lda::{LdaModel, Vocabulary};

pub use completion::Completer;
pub use ensemble::Ensemble;
pub use memory::Memory;
pub use missing::Missing;
pub use outlier::Outlier;

/// How a scene's context distribution theta_s = p(c|s) is estimated with
/// phi = p(o|c) held fixed.
///
/// | variant | deterministic | cost per scene of n tokens |
/// |---|---|---|
/// | `FixedPoint` (default) | yes | about 10-30 iterations of n K |
/// | `Gibbs` | given the seed | 50 sweeps of n K |
///
/// `FixedPoint` iterates
///
/// theta_c <- (alpha + Σ_t r_tc) / (n + K alpha),  r_tc = theta_c phi_{c,o_t} / Σ_c' theta_c' phi_{c',o_t}
///
/// from the uniform theta until no entry moves by more than
/// [`FIXED_POINT_TOLERANCE`] (at most [`FIXED_POINT_MAX_ITERATIONS`]). It is
/// EM for the maximum of Σ_t ln Σ_c theta_c phi_{c,o_t} + alpha Σ_c ln theta_c,
/// a concave function of theta for alpha > 0, so the answer does not depend on
/// the starting point; [`outlier`] uses that to warm-start its leave-one-out
/// fits from the whole scene's theta. The token sum is the same expectation
/// that the collapsed Gibbs fold-in estimates by sampling, without its noise.
///
/// `Gibbs` is `cinet_lda::incremental::fold_in_ids`: 50 sweeps of collapsed
/// Gibbs sampling with theta averaged over the second half, seeded per call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FoldInMethod {
    /// Deterministic fixed-point (EM) iterations; seeds are ignored.
    #[default]
    FixedPoint,
    /// Collapsed Gibbs fold-in, as `LdaModel::fold_in` does it.
    Gibbs,
}

impl FoldInMethod {
    /// The method's name as the CLI spells it: `fixed-point` or `gibbs`.
    pub fn name(self) -> &'static str {
        match self {
            FoldInMethod::FixedPoint => "fixed-point",
            FoldInMethod::Gibbs => "gibbs",
        }
    }
}

/// [`FoldInMethod::FixedPoint`] stops when no entry of theta moves by more.
pub const FIXED_POINT_TOLERANCE: f64 = 1e-6;
/// [`FoldInMethod::FixedPoint`] stops after this many iterations at most.
pub const FIXED_POINT_MAX_ITERATIONS: usize = 200;

/// A scene's labels split into those the model knows (as ids, in input order,
/// repeats kept) and those it does not (labels, in input order, repeats kept).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Resolved {
    /// Ids of the known labels.
    pub ids: Vec<u32>,
    /// Labels the model never saw.
    pub unknown: Vec<String>,
}

/// A scene's context distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneContext {
    /// p(c|s) over the model's K contexts; uniform for a scene with no known label.
    pub theta: Vec<f64>,
    /// Labels left out because the model never saw them.
    pub unknown: Vec<String>,
}

/// The states of a model's chain [`Reasoner::averaged`] averages its
/// contexts over where a caller does not say (the CLI's `--states`).
pub const DEFAULT_STATES: usize = 50;

/// A fitted model frozen for queries: phi laid out object-major, the
/// vocabulary, alpha, and the fold-in method.
///
/// Every query works on the labels the model knows. Unknown labels are
/// never an error: they are left out of the fold-in and returned beside the
/// answer, so a caller can say "never seen" rather than guess.
///
/// ```
/// use cinet::reasoning::{FoldInMethod, Reasoner};
/// use cinet_lda::{synth, LdaModel, LdaParams};
/// let world = synth::sample_world(&synth::WorldParams::new(3, 60)).unwrap();
/// let model = LdaModel::fit(&world.corpus, &LdaParams::new(3).check().unwrap());
/// let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
/// let ctx = r.context(&["o001", "o002", "no such object"], 0);
/// assert_eq!(ctx.theta.len(), 3);
/// assert_eq!(ctx.unknown, ["no such object"]);
/// ```
#[derive(Debug, Clone)]
pub struct Reasoner {
    vocabulary: Vocabulary,
    /// phi, V rows of K: `phi[o * k + c]` = p(o|c).
    phi: Vec<f64>,
    k: usize,
    alpha: f64,
    method: FoldInMethod,
}

impl Reasoner {
    /// A reasoner over `model`'s contexts, folding scenes in by `method`.
    pub fn new(model: &LdaModel, method: FoldInMethod) -> Self {
        Reasoner::with_phi(model, model.phi_by_object(), method)
    }

    /// A reasoner over `model`'s vocabulary and alpha with contexts `phi`
    /// (object-major, V x K, as [`LdaModel::phi_by_object`]) in place of the
    /// model's current state: a posterior mean such as
    /// `cinet_lda::heldout::mean_phi`'s.
    ///
    /// # Panics
    /// If `phi` is not V x K for the model's V and K.
    #[track_caller]
    pub fn with_phi(model: &LdaModel, phi: Vec<f64>, method: FoldInMethod) -> Self {
        assert_eq!(phi.len(), model.vocabulary().len() * model.contexts(), "phi is not V x K");
        Reasoner {
            vocabulary: model.vocabulary().clone(),
            phi,
            k: model.contexts(),
            alpha: model.alpha(),
            method,
        }
    }

    /// A reasoner over `model`'s contexts averaged over `states` states of
    /// its chain: the saved one and `states - 1` more sweeps of a copy
    /// (`cinet_lda::heldout::mean_phi`; the model itself is not changed, and
    /// the copy draws from the model's own generator, so the same model
    /// always gives the same reasoner). One state's counts are a noisy
    /// estimate of p(o|c) where a context holds a few hundred objects, and
    /// the noise falls on rare objects: on SUN RGB-D's test split, 50 states
    /// of the K = 23 model the held-out criterion grows name a uniformly
    /// drawn intruder in 0.873 of trials against the saved state's 0.851
    /// (`docs/results/reasoning-sunrgbd.md`). `states` of 0 or 1 is the
    /// saved state alone.
    pub fn averaged(model: &LdaModel, states: usize, method: FoldInMethod) -> Self {
        Reasoner::averaged_every(model, states, 1, method)
    }

    /// [`Reasoner::averaged`] with the states `every` sweeps apart
    /// (`cinet_lda::heldout::mean_phi_every`): as many states over more of
    /// the posterior, at `every` times the sweeps.
    pub fn averaged_every(
        model: &LdaModel,
        states: usize,
        every: usize,
        method: FoldInMethod,
    ) -> Self {
        if states <= 1 {
            return Reasoner::new(model, method);
        }
        let mut chain = model.clone();
        let phi = cinet_lda::heldout::mean_phi_every(&mut chain, states, every);
        Reasoner::with_phi(model, phi, method)
    }

    /// The number of contexts K.
    pub fn contexts(&self) -> usize {
        self.k
    }

    /// The objects the model knows.
    pub fn vocabulary(&self) -> &Vocabulary {
        &self.vocabulary
    }

    /// The fold-in method.
    pub fn method(&self) -> FoldInMethod {
        self.method
    }

    /// p(o|c) for every context c of object `o`.
    ///
    /// # Panics
    /// If `o` is not an id of the vocabulary.
    #[track_caller]
    pub fn phi_row(&self, o: u32) -> &[f64] {
        &self.phi[o as usize * self.k..(o as usize + 1) * self.k]
    }

    /// Splits labels into known ids and unknown labels.
    pub fn resolve<S: AsRef<str>>(&self, labels: &[S]) -> Resolved {
        let (ids, unknown) = self.vocabulary.resolve(labels);
        Resolved { ids, unknown: unknown.iter().map(|&i| labels[i].as_ref().to_owned()).collect() }
    }

    /// theta_s = p(c|s) of the scene of known ids `ids` (repeats count
    /// twice), with phi fixed. An empty scene gets the uniform 1/K. `seed`
    /// only matters for [`FoldInMethod::Gibbs`].
    pub fn theta_ids(&self, ids: &[u32], seed: u64) -> Vec<f64> {
        match self.method {
            FoldInMethod::Gibbs => fold_in_ids(&self.phi, self.k, self.alpha, ids, seed),
            FoldInMethod::FixedPoint => {
                let rows = self.gather(ids);
                let mut theta = vec![1.0 / self.k as f64; self.k];
                fixed_point(&rows, self.k, self.alpha, &mut theta);
                theta
            }
        }
    }

    /// The context distribution of a scene given as labels: see
    /// [`Reasoner::theta_ids`]; unknown labels are left out and listed.
    pub fn context<S: AsRef<str>>(&self, labels: &[S], seed: u64) -> SceneContext {
        let r = self.resolve(labels);
        SceneContext { theta: self.theta_ids(&r.ids, seed), unknown: r.unknown }
    }

    /// The context distribution of a scene whose objects carry weights (a
    /// detector's scores, `weights[i]` for `labels[i]`, each in [0, 1]):
    /// the fixed point of [`FoldInMethod::FixedPoint`] with each token's
    /// responsibilities counted `w` times instead of once,
    ///
    /// theta_c <- (alpha + Σ_t w_t r_tc) / (Σ_t w_t + K alpha),
    ///
    /// so a detection at score 0.5 moves theta half as much as a sure one.
    /// With every weight 1 it is [`Reasoner::context`]'s fixed point. It is
    /// always the fixed point, whatever [`Reasoner::method`] says: the Gibbs
    /// fold-in counts whole tokens. Unknown labels are left out and listed.
    ///
    /// # Errors
    /// The index of the first weight that is not in [0, 1] (or `labels` and
    /// `weights` of different lengths: the index of the first missing one).
    pub fn context_weighted<S: AsRef<str>>(
        &self,
        labels: &[S],
        weights: &[f64],
    ) -> Result<SceneContext, usize> {
        if let Some(i) = weights.iter().position(|w| !(0.0..=1.0).contains(w)) {
            return Err(i);
        }
        if weights.len() != labels.len() {
            return Err(weights.len().min(labels.len()));
        }
        let (ids, unknown) = self.vocabulary.resolve(labels);
        let known: Vec<f64> =
            (0..labels.len()).filter(|i| !unknown.contains(i)).map(|i| weights[i]).collect();
        let rows = self.gather(&ids);
        let mut theta = vec![1.0 / self.k as f64; self.k];
        fixed_point_weighted(&rows, &known, self.k, self.alpha, &mut theta);
        let unknown = unknown.iter().map(|&i| labels[i].as_ref().to_owned()).collect();
        Ok(SceneContext { theta, unknown })
    }

    /// p(o|s) = Σ_c p(o|c) theta_sc for object `o`.
    pub fn p_object(&self, o: u32, theta: &[f64]) -> f64 {
        cinet_lda::p_object(self.phi_row(o), theta)
    }

    /// The phi rows of `ids`, one after another (n x K), for cache-friendly loops.
    fn gather(&self, ids: &[u32]) -> Vec<f64> {
        let mut rows = Vec::with_capacity(ids.len() * self.k);
        for &o in ids {
            rows.extend_from_slice(self.phi_row(o));
        }
        rows
    }
}

/// Runs the fixed-point iterations of [`FoldInMethod::FixedPoint`] on the
/// gathered phi rows `rows` (n x K), starting from and updating `theta`.
/// Returns the iterations run. With no rows theta becomes uniform.
pub(crate) fn fixed_point(rows: &[f64], k: usize, alpha: f64, theta: &mut [f64]) -> usize {
    fixed_point_to(rows, k, alpha, theta, FIXED_POINT_TOLERANCE)
}

/// [`fixed_point`] stopping at tolerance `tol`.
pub(crate) fn fixed_point_to(
    rows: &[f64],
    k: usize,
    alpha: f64,
    theta: &mut [f64],
    tol: f64,
) -> usize {
    let n = rows.len() / k;
    let norm = n as f64 + k as f64 * alpha;
    let mut acc = vec![0.0; k];
    for it in 1..=FIXED_POINT_MAX_ITERATIONS {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for row in rows.chunks_exact(k) {
            let z: f64 = row.iter().zip(theta.iter()).map(|(p, t)| p * t).sum();
            let inv = 1.0 / z;
            for ((a, p), t) in acc.iter_mut().zip(row).zip(theta.iter()) {
                *a += p * t * inv;
            }
        }
        let mut moved = 0.0f64;
        for (t, a) in theta.iter_mut().zip(&acc) {
            let new = (alpha + a) / norm;
            moved = moved.max((new - *t).abs());
            *t = new;
        }
        if moved <= tol {
            return it;
        }
    }
    FIXED_POINT_MAX_ITERATIONS
}

/// [`fixed_point`] with token `t` counted `weights[t]` times (see
/// [`Reasoner::context_weighted`]); kept apart so the unweighted loop,
/// which every query runs, stays as it is.
fn fixed_point_weighted(rows: &[f64], weights: &[f64], k: usize, alpha: f64, theta: &mut [f64]) {
    let norm = weights.iter().sum::<f64>() + k as f64 * alpha;
    let mut acc = vec![0.0; k];
    for _ in 0..FIXED_POINT_MAX_ITERATIONS {
        acc.iter_mut().for_each(|a| *a = 0.0);
        for (row, &w) in rows.chunks_exact(k).zip(weights) {
            let z: f64 = row.iter().zip(theta.iter()).map(|(p, t)| p * t).sum();
            let scale = w / z;
            for ((a, p), t) in acc.iter_mut().zip(row).zip(theta.iter()) {
                *a += p * t * scale;
            }
        }
        let mut moved = 0.0f64;
        for (t, a) in theta.iter_mut().zip(&acc) {
            let new = (alpha + a) / norm;
            moved = moved.max((new - *t).abs());
            *t = new;
        }
        if moved <= FIXED_POINT_TOLERANCE {
            return;
        }
    }
}

/// Distinct values of `ids` in first-seen order.
pub fn distinct(ids: &[u32]) -> Vec<u32> {
    let mut out: Vec<u32> = Vec::with_capacity(ids.len());
    for &o in ids {
        if !out.contains(&o) {
            out.push(o);
        }
    }
    out
}

#[cfg(test)]
pub(crate) mod test_world {
    //! The well-separated world the reasoning tests share: context c owns the
    //! 8 objects `c{c}o{j}`; each scene takes 5 distinct objects of one
    //! context, and one scene in ten also one object of another context.
    use cinet_lda::rng::Rng;
    use cinet_lda::{Corpus, LdaModel, LdaParams};

    /// The world: its scenes as labels, each with its context.
    pub struct World {
        /// (labels, context) per scene.
        pub scenes: Vec<(Vec<String>, usize)>,
    }

    /// The label of object `j` of context `c`.
    pub fn label(c: usize, j: usize) -> String {
        format!("c{c}o{j}")
    }

    /// A world of `k` contexts and 400 scenes, and LDA fitted with the true k.
    pub fn world_and_model(k: usize, seed: u64) -> (World, LdaModel) {
        let mut rng = Rng::new(seed);
        let mut scenes = vec![];
        for _ in 0..400 {
            let c = rng.below(k);
            let mut js: Vec<usize> = (0..8).collect();
            rng.shuffle(&mut js);
            let mut labels: Vec<String> = js[..5].iter().map(|&j| label(c, j)).collect();
            if rng.below(10) == 0 {
                labels.push(label((c + 1 + rng.below(k - 1)) % k, rng.below(8)));
            }
            scenes.push((labels, c));
        }
        let mut corpus = Corpus::new();
        for c in 0..k {
            (0..8).for_each(|j| {
                corpus.add_label(&label(c, j));
            });
        }
        for (labels, _) in &scenes {
            corpus.push_labels(labels, None);
        }
        let fit = LdaParams { alpha: 0.1, beta: 0.01, sweeps: 200, seed, ..LdaParams::new(k) };
        (World { scenes }, LdaModel::fit(&corpus, &fit.check().unwrap()))
    }

    /// The model of four well-separated contexts of [`world_and_model`], and its scenes fitted
    /// with one context: one whose contexts answer every scene with the objects popular overall.
    pub fn four_and_one(seed: u64) -> (LdaModel, LdaModel) {
        let (_, four) = world_and_model(4, seed);
        let corpus = super::Ensemble::model_corpus(&four);
        let params = LdaParams { alpha: 0.1, beta: 0.01, sweeps: 50, ..LdaParams::new(1) };
        let one = LdaModel::fit(&corpus, &params.check().unwrap());
        (four, one)
    }

    /// How many of `got`'s objects are context `c`'s.
    fn own(c: usize, got: &[(String, f64)]) -> usize {
        got.iter().filter(|(l, _)| l.starts_with(&format!("c{c}o"))).count()
    }

    /// Asks each of four scenes, the first four objects of one context of [`four_and_one`]'s
    /// world: `none` (a mix at share 0) must answer as `alone` does, and `mixed` must name an
    /// object of the next context put among them as the outlier. Returns how many of the four
    /// missing objects `alone` and `mixed` list are the scene's context's, over the scenes.
    pub fn own_context_hits(
        alone: &super::Ensemble,
        none: &super::Ensemble,
        mixed: &super::Ensemble,
    ) -> (usize, usize) {
        let (mut hits_alone, mut hits_mixed) = (0, 0);
        for c in 0..4 {
            let labels: Vec<String> = (0..4).map(|j| label(c, j)).collect();
            assert_eq!(none.missing(&labels, 4), alone.missing(&labels, 4));
            hits_alone += own(c, &alone.missing(&labels, 4).missing);
            hits_mixed += own(c, &mixed.missing(&labels, 4).missing);
            let mut with = labels.clone();
            with.push(label((c + 1) % 4, 5));
            assert_eq!(mixed.outlier(&with).outlier, Some(label((c + 1) % 4, 5)), "context {c}");
            assert_eq!(none.outlier(&with), alone.outlier(&with));
        }
        (hits_alone, hits_mixed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averaged_contexts_predict_held_out_objects_better_and_leave_the_model_alone() {
        use cinet_lda::heldout::leave_one_out;
        use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
        use cinet_lda::{Corpus, LdaParams};
        // Sparse presence-only scenes, where one state's counts are noisy.
        let wp = WorldParams {
            objects: 2000,
            scene_size: SceneSize::Fixed(8),
            presence_only: true,
            beta: 0.05,
            seed: 4,
            ..WorldParams::new(5, 1000)
        };
        let w = sample_world(&wp).unwrap();
        let label = |o: &u32| w.corpus.vocabulary().label(*o).to_owned();
        let mut train = Corpus::new();
        for s in &w.corpus.scenes()[..800] {
            train.push_labels(s.objects.iter().map(label).collect::<Vec<_>>(), None);
        }
        let fit = LdaParams { alpha: 0.1, beta: 0.01, sweeps: 200, seed: 4, ..LdaParams::new(5) };
        let model = LdaModel::fit(&train, &fit.check().unwrap());
        let before = model.clone();
        let one = Reasoner::averaged(&model, 1, FoldInMethod::FixedPoint);
        let many = Reasoner::averaged(&model, 30, FoldInMethod::FixedPoint);
        assert_eq!(model, before, "the model is not changed");
        assert_eq!(one.phi, Reasoner::new(&model, FoldInMethod::FixedPoint).phi);
        assert_eq!(many.phi, Reasoner::averaged(&model, 30, FoldInMethod::FixedPoint).phi);
        for o in 0..train.vocabulary().len() as u32 {
            assert!(many.phi_row(o).iter().all(|p| *p > 0.0 && *p < 1.0));
        }
        let test: Vec<Vec<u32>> = w.corpus.scenes()[800..]
            .iter()
            .map(|s| train.vocabulary().resolve(&s.objects.iter().map(label).collect::<Vec<_>>()).0)
            .collect();
        let test: Vec<&[u32]> = test.iter().map(|s| s.as_slice()).collect();
        let score = |r: &Reasoner| leave_one_out(&r.phi, 5, 0.1, &test, true, 0).0.per_object();
        let (s1, s30) = (score(&one), score(&many));
        assert!(s30 > s1 + 0.01, "nats an object: one state {s1}, 30 states {s30}");
    }

    #[test]
    fn fixed_point_matches_gibbs_on_average_and_is_deterministic() {
        let (world, model) = test_world::world_and_model(4, 3);
        let fp = Reasoner::new(&model, FoldInMethod::FixedPoint);
        let gb = Reasoner::new(&model, FoldInMethod::Gibbs);
        let mut gap = 0.0;
        for (labels, _) in world.scenes.iter().take(50) {
            let ids = fp.resolve(labels).ids;
            let a = fp.theta_ids(&ids, 0);
            assert_eq!(a, fp.theta_ids(&ids, 99), "fixed point ignores the seed");
            assert!((a.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            let b = gb.theta_ids(&ids, 7);
            gap += a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f64>() / 2.0;
        }
        assert!(gap / 50.0 < 0.1, "mean TV between fold-ins {}", gap / 50.0);
    }

    #[test]
    fn weights_of_one_are_the_plain_fixed_point_and_low_scores_count_less() {
        let (world, model) = test_world::world_and_model(4, 3);
        let r = Reasoner::new(&model, FoldInMethod::FixedPoint);
        for (labels, _) in world.scenes.iter().take(20) {
            let mut with_unknown = labels.clone();
            with_unknown.insert(1, "zebra".into());
            let ones = vec![1.0; with_unknown.len()];
            let w = r.context_weighted(&with_unknown, &ones).unwrap();
            let plain = r.context(&with_unknown, 0);
            assert_eq!(w.unknown, plain.unknown);
            let gap: f64 = w.theta.iter().zip(&plain.theta).map(|(a, b)| (a - b).abs()).sum();
            assert!(gap < 1e-5, "{gap}");
        }
        // An intruder seen at a low score pulls theta less than a sure one.
        let mut scene: Vec<String> = (0..4).map(|j| test_world::label(0, j)).collect();
        scene.push(test_world::label(1, 0));
        let c = cinet_lda::argmax(&r.context(&scene[..4], 0).theta);
        let sure = r.context_weighted(&scene, &[1.0; 5]).unwrap().theta[c];
        let unsure = r.context_weighted(&scene, &[1.0, 1.0, 1.0, 1.0, 0.1]).unwrap().theta[c];
        assert!(unsure > sure, "{unsure} <= {sure}");
        assert_eq!(r.context_weighted(&scene, &[1.0, 2.0, 1.0, 1.0, 1.0]).unwrap_err(), 1);
        assert_eq!(r.context_weighted(&scene, &[1.0, f64::NAN]).unwrap_err(), 1);
        assert_eq!(r.context_weighted(&scene, &[1.0]).unwrap_err(), 1);
    }

    #[test]
    fn empty_and_unknown_scenes_get_the_uniform_prior() {
        let (_, model) = test_world::world_and_model(3, 4);
        for m in [FoldInMethod::FixedPoint, FoldInMethod::Gibbs] {
            let r = Reasoner::new(&model, m);
            let c = r.context::<&str>(&[], 1);
            assert!(c.unknown.is_empty());
            assert!(c.theta.iter().all(|t| (t - 1.0 / 3.0).abs() < 1e-12));
            let c = r.context(&["nope", "nope"], 1);
            assert_eq!(c.unknown, ["nope", "nope"]);
            assert!(c.theta.iter().all(|t| (t - 1.0 / 3.0).abs() < 1e-12));
        }
    }
}
