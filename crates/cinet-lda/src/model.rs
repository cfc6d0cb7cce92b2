//! [`LdaModel`]: the collapsed Gibbs LDA state (assignments and counts) over a
//! corpus, its fit, and the estimates read from it. Growing the model (new
//! scenes, new contexts, fold-in) is in [`crate::incremental`]; the model file
//! in [`crate::model_file`].

use crate::gibbs::{self, Counts, Priors, Tokens};
use crate::params::{LdaValidParams, Sampler};
use crate::rng::Rng;
use crate::{Corpus, Vocabulary};

/// An LDA model fitted by collapsed Gibbs sampling (Griffiths & Steyvers 2004).
///
/// The state is one context per token; the counts n_dk (scene x context),
/// n_wk (object x context) and n_k follow from it and are kept in step. Every
/// random draw comes from the model's own generator, seeded by
/// [`crate::LdaParams::seed`], so a fit is the same bit for bit on every run.
///
/// Estimates (with V objects and K contexts):
/// - p(o|c) = phi_cw = (n_wc + beta) / (n_c + V beta)
/// - p(c|s) = theta_sc = (n_sc + alpha) / (n_s + K alpha)
/// - p(c|o) = (n_wc + beta) / sum_l (n_wl + beta)   (Bayes' rule with p(c) ∝ n_c + V beta)
/// - p(c) = (n_c + alpha) / (N + K alpha)
///
/// ```
/// use cinet_lda::{synth, LdaModel, LdaParams};
/// let world = synth::sample_world(&synth::WorldParams::new(3, 50)).unwrap();
/// let params = LdaParams { sweeps: 20, ..LdaParams::new(3) }.check().unwrap();
/// let model = LdaModel::fit(&world.corpus, &params);
/// assert_eq!(model.p_object_given_context().len(), 3);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LdaModel {
    pub(crate) vocabulary: Vocabulary,
    pub(crate) alpha: f64,
    pub(crate) beta: f64,
    pub(crate) k: usize,
    pub(crate) objects: Vec<u32>,
    pub(crate) z: Vec<u32>,
    /// `starts[d]..starts[d + 1]` are scene d's tokens; `starts.len()` = D + 1.
    pub(crate) starts: Vec<usize>,
    pub(crate) nd: Vec<u32>,
    pub(crate) nw: Vec<u32>,
    pub(crate) nk: Vec<u32>,
    pub(crate) rng: Rng,
    pub(crate) sweeps: usize,
    /// With `Some(n)`, [`LdaModel::run_sweeps`] runs partitioned sweeps on n
    /// threads ([`LdaModel::set_threads`]); not saved in the model file.
    pub(crate) threads: Option<usize>,
}

/// Above this Vβ, [`LdaModel::log_likelihood`] sums logs instead of
/// differencing lnΓ: below it the lnΓ difference keeps at least 9 digits.
pub const LARGE_PRIOR: f64 = 1e6;

impl LdaModel {
    /// A model over `corpus` with uniformly random assignments and no sweep.
    pub fn init(corpus: &Corpus, params: &LdaValidParams) -> Self {
        let k = params.contexts;
        let mut m = LdaModel {
            vocabulary: corpus.vocabulary().clone(),
            alpha: params.alpha,
            beta: params.beta,
            k,
            objects: Vec::with_capacity(corpus.tokens()),
            z: Vec::with_capacity(corpus.tokens()),
            starts: vec![0],
            nd: vec![0; corpus.len() * k],
            nw: vec![0; corpus.vocabulary().len() * k],
            nk: vec![0; k],
            rng: Rng::new(params.seed),
            sweeps: 0,
            threads: None,
        };
        for (d, scene) in corpus.scenes().iter().enumerate() {
            for &w in &scene.objects {
                let c = m.rng.below(k);
                m.objects.push(w);
                m.z.push(c as u32);
                m.nd[d * k + c] += 1;
                m.nw[w as usize * k + c] += 1;
                m.nk[c] += 1;
            }
            m.starts.push(m.objects.len());
        }
        m
    }

    /// A model over `corpus` with the given assignments (one context per token,
    /// scenes in order) and no sweep: a fit resumed or started from a known state.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParam`] if `z` does not hold one context below
    /// `params.contexts` per token.
    pub fn from_assignments(
        corpus: &Corpus,
        params: &LdaValidParams,
        z: &[u32],
    ) -> crate::Result<Self> {
        if z.len() != corpus.tokens() {
            let what = format!("{} for {} tokens", z.len(), corpus.tokens());
            return Err(crate::Error::param("assignments", what, "one per token"));
        }
        if let Some(&c) = z.iter().find(|&&c| c as usize >= params.contexts) {
            return Err(crate::Error::param("assignments", c, "a context below K"));
        }
        let mut m = Self::init(corpus, params);
        m.nd.fill(0);
        m.nw.fill(0);
        m.nk.fill(0);
        let k = m.k;
        for d in 0..m.scenes() {
            let (a, b) = (m.starts[d], m.starts[d + 1]);
            for (&c, &w) in z[a..b].iter().zip(&m.objects[a..b]) {
                m.nd[d * k + c as usize] += 1;
                m.nw[w as usize * k + c as usize] += 1;
                m.nk[c as usize] += 1;
            }
        }
        m.z.copy_from_slice(z);
        Ok(m)
    }

    /// Fits `params.contexts` contexts to `corpus` with `params.sweeps`
    /// sweeps: serial ones, or with `params.threads` set, partitioned sweeps
    /// ([`LdaModel::run_block_sweeps`]) on that many threads ([`BlockSweeps::run_on`]).
    pub fn fit(corpus: &Corpus, params: &LdaValidParams) -> Self {
        let mut m = Self::init(corpus, params);
        match params.threads {
            None => m.run_sweeps(params.sweeps),
            Some(t) => m.block_sweeps().run_on(&mut m, params.sweeps, t),
        }
        m
    }

    /// Runs `n` partitioned sweeps (Yan, Xu and Qi 2009; tomotopy's
    /// `ParallelScheme.PARTITION`) on as many threads as the current rayon
    /// pool has: one [`LdaModel::block_sweeps`] run. [`LdaModel::fit`] with
    /// [`crate::LdaParams::threads`] set runs them on that many threads.
    ///
    /// Scene d is in group d mod P and the objects are dealt into P groups
    /// of about equal tokens, P fixed by the corpus size alone (2, or 1
    /// below 8,192 tokens). A sweep is P rounds; in each, P cells (a scene
    /// group's tokens of one object group) sample at once, no two sharing a
    /// scene or an object, so n_dk and n_wk are exact and only n_k is the
    /// round's start plus the cell's own changes. Each sweep takes one
    /// number from the model's generator, and each cell of each round draws
    /// from a generator seeded by it and the cell, so the model is the same
    /// bit for bit at any thread count (run it inside any rayon pool, or
    /// with [`BlockSweeps::run_on`]'s count). It is not the chain of
    /// [`LdaModel::run_sweeps`]: a scene's tokens are visited object group
    /// by object group, and n_k is a round stale. Not from inside another
    /// job of the same pool's threads: its threads wait for one another.
    pub fn run_block_sweeps(&mut self, n: usize) {
        if n > 0 {
            self.block_sweeps().run(self, n);
        }
    }

    /// The partition of this model's corpus, to run partitioned sweeps with
    /// ([`BlockSweeps::run`]) without cutting it anew each time; the cells
    /// sampled by the exact kernel.
    pub fn block_sweeps(&self) -> BlockSweeps {
        self.block_sweeps_with(Sampler::Exact)
    }

    /// [`LdaModel::block_sweeps`] with each cell sampled by `sampler`'s
    /// kernel: with [`Sampler::Interleaved`], two scenes of a cell in flight
    /// (the same model at any thread count too).
    pub fn block_sweeps_with(&self, sampler: Sampler) -> BlockSweeps {
        let v = self.vocabulary.len();
        let blocks =
            gibbs::partition::Partition::new(&self.objects, &self.starts, self.k, v, sampler);
        BlockSweeps { blocks, shape: (self.k, self.tokens(), self.scenes(), v) }
    }

    /// Runs `n` Gibbs sweeps over every token (the same chain as `n` calls
    /// of [`LdaModel::sweep`], with the kernel's set-up paid once); after
    /// [`LdaModel::set_threads`] with `Some(t)`, `n` partitioned sweeps on t
    /// threads instead ([`LdaModel::run_block_sweeps`]: the same model at
    /// any t, not the one-thread chain).
    pub fn run_sweeps(&mut self, n: usize) {
        if let Some(t) = self.threads.filter(|_| n > 0) {
            return self.block_sweeps().run_on(self, n, t);
        }
        self.sweep_scenes_n(0..self.scenes(), n);
        self.sweeps += n;
    }

    /// Makes every later [`LdaModel::run_sweeps`] (the sweeps of a growth,
    /// of a shed context, of a refit) partitioned sweeps on `threads`
    /// threads, or, with `None`, the one-thread chain again. A setting of
    /// this run, not of the model: the model file does not keep it.
    pub fn set_threads(&mut self, threads: Option<usize>) {
        self.threads = threads.map(|t| t.max(1));
    }

    /// What [`LdaModel::set_threads`] set.
    pub fn threads(&self) -> Option<usize> {
        self.threads
    }

    /// Runs `n` sweeps of `sampler` over every token: with
    /// [`Sampler::Exact`], [`LdaModel::run_sweeps`]. Either way the model is
    /// the same bit for bit for a seed and state.
    pub fn run_sweeps_with(&mut self, sampler: Sampler, n: usize) {
        match sampler {
            Sampler::Exact => self.run_sweeps(n),
            Sampler::Interleaved => {
                if n == 0 {
                    return;
                }
                let pr = self.priors();
                let c = Counts { k: self.k, nd: &mut self.nd, nw: &mut self.nw, nk: &mut self.nk };
                let t = Tokens { objects: &self.objects, z: &mut self.z, starts: &self.starts };
                gibbs::interleaved::sweeps(n, &mut self.rng, pr, c, t, 0);
                self.sweeps += n;
            }
        }
    }

    /// One Gibbs sweep over every token, scenes in order.
    pub fn sweep(&mut self) {
        self.run_sweeps(1);
    }

    /// One Gibbs sweep over the tokens of scenes `range` only.
    pub(crate) fn sweep_scenes(&mut self, range: std::ops::Range<usize>) {
        self.sweep_scenes_n(range, 1);
    }

    /// `n` Gibbs sweeps over the tokens of scenes `range` only.
    fn sweep_scenes_n(&mut self, range: std::ops::Range<usize>, n: usize) {
        if n == 0 {
            return;
        }
        let pr = self.priors();
        let c = Counts { k: self.k, nd: &mut self.nd, nw: &mut self.nw, nk: &mut self.nk };
        let (a, b) = (self.starts[range.start], self.starts[range.end]);
        // Scene boundaries made relative to the slice of tokens passed in.
        let starts: Vec<usize> =
            self.starts[range.start..=range.end].iter().map(|s| s - a).collect();
        let t = Tokens { objects: &self.objects[a..b], z: &mut self.z[a..b], starts: &starts };
        gibbs::sweeps_fast(n, &mut self.rng, pr, c, t, range.start);
    }

    pub(crate) fn priors(&self) -> Priors {
        Priors {
            alpha: self.alpha as f32,
            beta: self.beta as f32,
            vbeta: (self.vocabulary.len() as f64 * self.beta) as f32,
        }
    }

    /// The number of contexts K.
    pub fn contexts(&self) -> usize {
        self.k
    }

    /// The number of scenes D.
    pub fn scenes(&self) -> usize {
        self.starts.len() - 1
    }

    /// The number of tokens N.
    pub fn tokens(&self) -> usize {
        self.objects.len()
    }

    /// The objects the model knows, in column order.
    pub fn vocabulary(&self) -> &Vocabulary {
        &self.vocabulary
    }

    /// The scene-context prior.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The context-object prior.
    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Sweeps run so far over the whole corpus.
    pub fn sweeps_done(&self) -> usize {
        self.sweeps
    }

    /// The context of each token of scene `d`, in the scene's order.
    ///
    /// # Panics
    /// If `d >= self.scenes()`.
    #[track_caller]
    pub fn assignments(&self, d: usize) -> &[u32] {
        &self.z[self.starts[d]..self.starts[d + 1]]
    }

    /// The object ids of scene `d`.
    ///
    /// # Panics
    /// If `d >= self.scenes()`.
    #[track_caller]
    pub fn scene_objects(&self, d: usize) -> &[u32] {
        &self.objects[self.starts[d]..self.starts[d + 1]]
    }

    /// n_k: tokens assigned to each context.
    pub fn context_counts(&self) -> &[u32] {
        &self.nk
    }

    /// n_wk for object `w`: its tokens in each context.
    ///
    /// # Panics
    /// If `w` is not an object id of the model.
    #[track_caller]
    pub fn object_counts(&self, w: u32) -> &[u32] {
        &self.nw[w as usize * self.k..(w as usize + 1) * self.k]
    }

    /// n_dk for scene `d`: its tokens in each context.
    ///
    /// # Panics
    /// If `d >= self.scenes()`.
    #[track_caller]
    pub fn scene_counts(&self, d: usize) -> &[u32] {
        &self.nd[d * self.k..(d + 1) * self.k]
    }

    /// p(o|c): K rows of V (phi).
    pub fn p_object_given_context(&self) -> Vec<Vec<f64>> {
        let (k, v) = (self.k, self.vocabulary.len());
        let vb = v as f64 * self.beta;
        (0..k)
            .map(|c| {
                let denom = self.nk[c] as f64 + vb;
                (0..v).map(|w| (self.nw[w * k + c] as f64 + self.beta) / denom).collect()
            })
            .collect()
    }

    /// p(c|o): V rows of K. An object with no token gets the uniform 1/K.
    pub fn p_context_given_object(&self) -> Vec<Vec<f64>> {
        let k = self.k;
        self.nw
            .chunks(k)
            .map(|row| {
                let s: f64 = row.iter().map(|&n| n as f64 + self.beta).sum();
                row.iter().map(|&n| (n as f64 + self.beta) / s).collect()
            })
            .collect()
    }

    /// p(c|s): D rows of K (theta).
    pub fn p_context_given_scene(&self) -> Vec<Vec<f64>> {
        (0..self.scenes()).map(|d| self.theta(d)).collect()
    }

    /// p(c|s) of scene `d`.
    ///
    /// # Panics
    /// If `d >= self.scenes()`.
    #[track_caller]
    pub fn theta(&self, d: usize) -> Vec<f64> {
        let row = self.scene_counts(d);
        let n: f64 = row.iter().map(|&x| x as f64).sum::<f64>() + self.k as f64 * self.alpha;
        row.iter().map(|&x| (x as f64 + self.alpha) / n).collect()
    }

    /// p(c): the share of tokens in each context, smoothed by alpha.
    pub fn p_context(&self) -> Vec<f64> {
        let n = self.tokens() as f64 + self.k as f64 * self.alpha;
        self.nk.iter().map(|&x| (x as f64 + self.alpha) / n).collect()
    }

    /// The most probable context of each scene (ties to the lower id).
    pub fn scene_contexts(&self) -> Vec<usize> {
        (0..self.scenes()).map(|d| argmax(self.scene_counts(d))).collect()
    }

    /// log p(w | z), the collapsed likelihood of the objects given the
    /// assignments (Griffiths & Steyvers 2004, eq. 2), in nats:
    /// K [lnΓ(Vβ) − V lnΓ(β)] + Σ_k [Σ_w lnΓ(n_kw + β) − lnΓ(n_k + Vβ)].
    pub fn log_likelihood(&self) -> f64 {
        let (k, v, b) = (self.k as f64, self.vocabulary.len() as f64, self.beta);
        if self.tokens() == 0 {
            return 0.0;
        }
        if v * b > LARGE_PRIOR {
            return self.log_likelihood_large_prior();
        }
        let lg = libm::lgamma;
        // The K V lnΓ(β) of the prior cancels against the objects' zero counts,
        // so only non-zero counts are visited.
        let mut ll = k * lg(v * b);
        for &n in &self.nw {
            if n > 0 {
                ll += lg(n as f64 + b) - lg(b);
            }
        }
        for &n in &self.nk {
            ll -= lg(n as f64 + v * b);
        }
        ll
    }

    /// [`LdaModel::log_likelihood`] where Vβ exceeds [`LARGE_PRIOR`]: there
    /// lnΓ(n + β) − lnΓ(β) is a difference of two numbers near β ln β, which
    /// loses every digit (β = 1e20 gave −16,777,216 for about −17,578), so
    /// each ratio is summed as Σ_{i<n} ln(β + i) instead: one term per token.
    fn log_likelihood_large_prior(&self) -> f64 {
        let (v, b) = (self.vocabulary.len() as f64, self.beta);
        let rising = |x: f64, n: u32| (0..n).map(|i| (x + i as f64).ln()).sum::<f64>();
        let words: f64 = self.nw.iter().map(|&n| rising(b, n)).sum();
        let contexts: f64 = self.nk.iter().map(|&n| rising(v * b, n)).sum();
        words - contexts
    }

    /// Σ over tokens of ln Σ_c theta_dc phi_cw: the log-likelihood of the
    /// corpus under the point estimates, the numerator of perplexity.
    pub fn point_log_likelihood(&self) -> f64 {
        let (phi, k) = (self.phi_by_object(), self.k);
        let mut ll = 0.0;
        for d in 0..self.scenes() {
            let th = self.theta(d);
            for &w in self.scene_objects(d) {
                ll += p_object(&phi[w as usize * k..][..k], &th).ln();
            }
        }
        ll
    }
}

/// A model's corpus cut into the partitioned sampler's cells
/// ([`LdaModel::block_sweeps`]), with their counts.
#[derive(Debug)]
pub struct BlockSweeps {
    blocks: gibbs::partition::Partition,
    /// K, tokens, scenes and objects of the model it was cut from.
    shape: (usize, usize, usize, usize),
}

impl BlockSweeps {
    /// Runs `n` partitioned sweeps ([`LdaModel::run_block_sweeps`]) on `model`,
    /// the model this was cut from (or one over the same corpus).
    ///
    /// # Panics
    /// If `model` has another number of contexts, tokens, scenes or objects.
    #[track_caller]
    pub fn run(&mut self, model: &mut LdaModel, n: usize) {
        self.run_on(model, n, rayon::current_num_threads());
    }

    /// [`BlockSweeps::run`] on `threads` threads (the calling one and
    /// scoped others), whatever the current rayon pool.
    ///
    /// # Panics
    /// As [`BlockSweeps::run`].
    #[track_caller]
    pub fn run_on(&mut self, model: &mut LdaModel, n: usize, threads: usize) {
        let m = &mut *model;
        let shape = (m.k, m.tokens(), m.scenes(), m.vocabulary.len());
        assert_eq!(shape, self.shape, "a partition cut from another model");
        if n == 0 {
            return;
        }
        self.blocks.load(&m.nw, &m.nd, &m.z);
        let seeds: Vec<u64> = (0..n).map(|_| m.rng.next_u64()).collect();
        self.blocks.sweeps(&seeds, m.priors(), &mut m.nk, threads);
        self.blocks.store(&mut m.nw, &mut m.nd, &mut m.z);
        m.sweeps += n;
    }
}

/// p(o|s) = Σ_c theta_sc phi_co, from the object's row of phi over the
/// contexts (object-major, as [`LdaModel::phi_by_object`] lays it out).
pub fn p_object(phi_o: &[f64], theta: &[f64]) -> f64 {
    phi_o.iter().zip(theta).map(|(p, t)| p * t).sum()
}

/// The index of the largest value, the first one on ties.
pub fn argmax<T: PartialOrd + Copy>(xs: &[T]) -> usize {
    let mut best = 0;
    for (i, &x) in xs.iter().enumerate() {
        if x > xs[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LdaParams;

    #[test]
    fn a_model_rebuilt_from_its_assignments_is_the_same_state() {
        let w = crate::synth::sample_world(&crate::synth::WorldParams::new(3, 40)).unwrap();
        let p = LdaParams { sweeps: 5, seed: 4, ..LdaParams::new(3) }.check().unwrap();
        let m = LdaModel::fit(&w.corpus, &p);
        let z: Vec<u32> = (0..m.scenes()).flat_map(|d| m.assignments(d).to_vec()).collect();
        let back = LdaModel::from_assignments(&w.corpus, &p, &z).unwrap();
        assert_eq!((back.nd.clone(), back.nw.clone(), back.nk.clone()), (m.nd, m.nw, m.nk));
        assert_eq!(back.z, z);
        assert!(LdaModel::from_assignments(&w.corpus, &p, &z[1..]).is_err());
        let mut bad = z.clone();
        bad[0] = 3;
        assert!(LdaModel::from_assignments(&w.corpus, &p, &bad).is_err());
    }

    #[test]
    fn log_likelihood_matches_hand_computed_cases() {
        // K = 1, V = 2, beta = 1, the Dirichlet-multinomial predictive:
        // tokens a, b give p(a) p(b | a) = 1/2 * 1/3.
        let mut c = Corpus::new();
        c.push_labels(["a", "b"], None);
        c.push_labels::<&str>([], None);
        let p = LdaParams { beta: 1.0, ..LdaParams::new(1) }.check().unwrap();
        let mut m = LdaModel::init(&c, &p);
        assert!((m.log_likelihood() - (1.0f64 / 6.0).ln()).abs() < 1e-12);
        m = LdaModel::init(&Corpus { scenes: vec![], ..c.clone() }, &p);
        assert_eq!(m.log_likelihood(), 0.0);
        c.scenes[1].objects = vec![0];
        let m = LdaModel::init(&c, &p);
        // Tokens a, b, a: 1/2 * 1/3 * 2/4.
        let want = (1.0f64 / 12.0).ln();
        assert!((m.log_likelihood() - want).abs() < 1e-12, "{} vs {want}", m.log_likelihood());
    }
}
