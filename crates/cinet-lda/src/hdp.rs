//! A hierarchical Dirichlet process topic model (Teh, Jordan, Beal and Blei
//! 2006, "Hierarchical Dirichlet processes", JASA), the nonparametric
//! alternative a user would reach for to choose the number of contexts:
//! contexts are born and die while sampling, and the answer is the number of
//! live ones, never a truncation level.
//!
//! The sampler is the paper's collapsed Gibbs sampler by direct assignment
//! (section 5.3): each token's context is drawn with the global weights beta
//! held, p(k) ∝ (n_dk + α β_k) f_k(w) for a live context and α β_u / V for a
//! new one, with f_k(w) = (n_kw + η) / (n_k + V η); after each sweep the
//! tables m_dk are drawn (Antoniak: a Chinese restaurant with n_dk customers
//! and concentration α β_k), then beta ~ Dir(m_·1, ..., m_·K, γ). It samples
//! the same posterior as the Chinese-restaurant-franchise sampler, with the
//! exact new-context weight (tomotopy drops Σ_k m_k f_k(w) from its
//! new-table weight; `../shared/docs/baselines.md`). The concentrations α
//! and γ are resampled each sweep with the auxiliary variables of Teh et al.'s
//! appendix A (Escobar and West 1995), under Gamma(1, 1) priors, unless fixed.
//!
//! Not for: the online loop (a policy grows the LDA model there).

use rand_distr::{Beta, Distribution, Gamma};

use crate::rng::Rng;
use crate::{Corpus, Error, LdaModel, LdaParams, Result};

/// Settings of the sampler.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `eta` | 0.01 | the contexts' Dirichlet prior over objects (the LDA's beta) |
/// | `alpha`, `gamma` | 1, 1 | the scene-level and corpus-level concentrations (their start when resampled) |
/// | `resample` | true | resample alpha and gamma every sweep (Gamma(1, 1) priors) |
/// | `sweeps` | 500 | Gibbs sweeps |
/// | `initial` | 1 | contexts at the start (tokens dealt at random) |
/// | `seed` | 0 | the chain follows from it |
#[derive(Debug, Clone, PartialEq)]
pub struct HdpParams {
    /// The contexts' prior over objects.
    pub eta: f64,
    /// Scene-level concentration.
    pub alpha: f64,
    /// Corpus-level concentration.
    pub gamma: f64,
    /// Resample alpha and gamma.
    pub resample: bool,
    /// Sweeps.
    pub sweeps: usize,
    /// Contexts at the start.
    pub initial: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for HdpParams {
    fn default() -> Self {
        HdpParams {
            eta: 0.01,
            alpha: 1.0,
            gamma: 1.0,
            resample: true,
            sweeps: 500,
            initial: 1,
            seed: 0,
        }
    }
}

/// The sampler's state over one corpus.
#[derive(Debug, Clone)]
pub struct Hdp {
    params: HdpParams,
    v: usize,
    /// Tokens, scene by scene, and where each scene starts.
    objects: Vec<u32>,
    starts: Vec<usize>,
    /// Each token's context, as a slot: a context keeps its slot for life,
    /// while its index among the live contexts moves when another dies, so
    /// a death renumbers one slot, not every token.
    z: Vec<u32>,
    /// n_dk: one map per scene, as (slot, count) pairs (scenes are short).
    nd: Vec<Vec<(u32, u32)>>,
    /// The live index of each slot (`u32::MAX` for a free one), the slot of
    /// each live index, and the free slots.
    index: Vec<u32>,
    slot: Vec<u32>,
    free: Vec<u32>,
    /// n_kw by object: object w's counts over the live contexts are
    /// `nw[w * cap..][..live]`, so a token's weights read one row; n_k.
    nw: Vec<u32>,
    cap: usize,
    nk: Vec<u32>,
    /// Global weights of the live contexts, and of the unseen rest (last).
    beta: Vec<f64>,
    alpha: f64,
    gamma: f64,
    rng: Rng,
}

fn add(nd: &mut Vec<(u32, u32)>, k: u32, by: i32) {
    match nd.iter().position(|e| e.0 == k) {
        Some(i) => {
            nd[i].1 = (nd[i].1 as i32 + by) as u32;
            if nd[i].1 == 0 {
                nd.swap_remove(i);
            }
        }
        None => nd.push((k, by as u32)),
    }
}

impl Hdp {
    /// Samples `params.sweeps` sweeps over `corpus`.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a prior or concentration that is not
    /// positive and finite, or no initial context.
    pub fn fit(corpus: &Corpus, params: &HdpParams) -> Result<Hdp> {
        for (name, x) in [("eta", params.eta), ("alpha", params.alpha), ("gamma", params.gamma)] {
            if !(x > 0.0 && x.is_finite()) {
                return Err(Error::param(name, x, "must be a positive number"));
            }
        }
        if params.initial == 0 {
            return Err(Error::param("initial", 0, "must be at least 1"));
        }
        let mut rng = Rng::new(params.seed);
        let v = corpus.vocabulary().len();
        let mut objects = vec![];
        let mut starts = vec![0];
        for s in corpus.scenes() {
            objects.extend_from_slice(&s.objects);
            starts.push(objects.len());
        }
        let k0 = params.initial;
        let mut h = Hdp {
            v,
            z: vec![0; objects.len()],
            nd: vec![vec![]; corpus.len()],
            index: (0..k0 as u32).collect(),
            slot: (0..k0 as u32).collect(),
            free: vec![],
            nw: vec![0; v * k0.max(8)],
            cap: k0.max(8),
            nk: vec![0; k0],
            beta: vec![1.0 / (k0 + 1) as f64; k0 + 1],
            alpha: params.alpha,
            gamma: params.gamma,
            objects,
            starts,
            params: params.clone(),
            rng: Rng::new(0),
        };
        for i in 0..h.objects.len() {
            let k = rng.below(k0) as u32;
            h.z[i] = k;
        }
        for d in 0..corpus.len() {
            for i in h.starts[d]..h.starts[d + 1] {
                let (k, w) = (h.z[i], h.objects[i] as usize);
                add(&mut h.nd[d], k, 1);
                h.nw[w * h.cap + k as usize] += 1;
                h.nk[k as usize] += 1;
            }
        }
        h.rng = rng;
        h.drop_empty();
        for _ in 0..params.sweeps {
            h.sweep();
        }
        Ok(h)
    }

    /// Live contexts: those holding at least one token.
    pub fn live(&self) -> usize {
        self.nk.len()
    }

    /// The scene-level concentration now.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The corpus-level concentration now.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Each token's live context (an index among the live ones), scene by scene.
    pub fn assignments(&self) -> Vec<u32> {
        self.z.iter().map(|&s| self.index[s as usize]).collect()
    }

    /// One Gibbs sweep: every token's context, then the tables, beta and
    /// (if resampled) the concentrations.
    pub fn sweep(&mut self) {
        let v = self.v as f64;
        let eta = self.params.eta;
        let mut weights: Vec<f64> = vec![];
        // The scene's n_dk by live index, dense while its tokens are drawn
        // (kept in step with every death and birth), zero between scenes.
        let mut ndk: Vec<u32> = vec![0; self.nk.len()];
        for d in 0..self.nd.len() {
            for &(s, n) in &self.nd[d] {
                ndk[self.index[s as usize] as usize] = n;
            }
            for i in self.starts[d]..self.starts[d + 1] {
                let (old_slot, w) = (self.z[i], self.objects[i] as usize);
                let old = self.index[old_slot as usize] as usize;
                add(&mut self.nd[d], old_slot, -1);
                ndk[old] -= 1;
                self.nw[w * self.cap + old] -= 1;
                self.nk[old] -= 1;
                if self.nk[old] == 0 {
                    self.remove(old);
                    ndk.swap_remove(old);
                }
                let k = self.nk.len();
                weights.clear();
                let mut total = 0.0;
                let row = &self.nw[w * self.cap..][..k];
                for c in 0..k {
                    let f = (row[c] as f64 + eta) / (self.nk[c] as f64 + v * eta);
                    total += (ndk[c] as f64 + self.alpha * self.beta[c]) * f;
                    weights.push(total);
                }
                total += self.alpha * self.beta[k] / v;
                weights.push(total);
                let u = self.rng.uniform() * total;
                let mut c = weights.partition_point(|&x| x <= u).min(k);
                if c == k {
                    c = self.create();
                    ndk.push(0);
                }
                self.z[i] = self.slot[c];
                add(&mut self.nd[d], self.slot[c], 1);
                ndk[c] += 1;
                self.nw[w * self.cap + c] += 1;
                self.nk[c] += 1;
            }
            for &(s, _) in &self.nd[d] {
                ndk[self.index[s as usize] as usize] = 0;
            }
        }
        self.resample_beta();
    }

    /// A new context: beta_u split by a Beta(1, gamma) stick.
    fn create(&mut self) -> usize {
        let b = Beta::new(1.0, self.gamma).expect("gamma > 0").sample(&mut self.rng);
        let u = self.beta.pop().expect("beta holds the rest");
        self.beta.push(b * u);
        self.beta.push((1.0 - b) * u);
        self.nk.push(0);
        let k = self.nk.len() - 1;
        if k == self.cap {
            // Twice the room: each object's row moves to its new place.
            let cap = 2 * self.cap;
            let mut nw = vec![0; self.v * cap];
            for w in 0..self.v {
                nw[w * cap..][..k].copy_from_slice(&self.nw[w * self.cap..][..k]);
            }
            (self.nw, self.cap) = (nw, cap);
        }
        let s = self.free.pop().unwrap_or(self.index.len() as u32);
        if s as usize == self.index.len() {
            self.index.push(0);
        }
        self.index[s as usize] = k as u32;
        self.slot.push(s);
        k
    }

    /// Removes the empty context of live index `k`: the last live one takes
    /// its index (its slot, and so its tokens' labels, stay as they are).
    fn remove(&mut self, k: usize) {
        let last = self.nk.len() - 1;
        let freed = self.beta[k];
        self.nk.swap_remove(k);
        for w in 0..self.v {
            let row = &mut self.nw[w * self.cap..][..=last];
            row[k] = row[last];
            row[last] = 0;
        }
        let rest = self.beta.pop().expect("beta holds the rest") + freed;
        self.beta.swap_remove(k);
        self.beta.push(rest);
        let dead = self.slot.swap_remove(k);
        self.index[dead as usize] = u32::MAX;
        self.free.push(dead);
        if k != last {
            self.index[self.slot[k] as usize] = k as u32;
        }
        debug_assert_eq!(self.beta.len(), last + 1);
    }

    fn drop_empty(&mut self) {
        while let Some(k) = self.nk.iter().position(|&n| n == 0) {
            self.remove(k);
        }
    }

    /// Tables by Antoniak draws, beta ~ Dir(m_·k, gamma), then the concentrations.
    fn resample_beta(&mut self) {
        let k = self.nk.len();
        let mut m = vec![0.0f64; k];
        let mut tables_per_scene = vec![0.0f64; self.nd.len()];
        for (d, nd) in self.nd.iter().enumerate() {
            for &(s, n) in nd {
                let c = self.index[s as usize] as usize;
                let a = self.alpha * self.beta[c];
                let t: usize = (0..n).filter(|&l| self.rng.uniform() < a / (a + l as f64)).count();
                m[c] += t as f64;
                tables_per_scene[d] += t as f64;
            }
        }
        let mut draws: Vec<f64> =
            m.iter().map(|&x| gamma_draw(&mut self.rng, x.max(1e-12))).collect();
        draws.push(gamma_draw(&mut self.rng, self.gamma));
        let s: f64 = draws.iter().sum();
        self.beta = draws.into_iter().map(|x| x / s).collect();
        if self.params.resample {
            let tables: f64 = m.iter().sum();
            self.resample_concentrations(tables);
        }
    }

    /// Teh et al. 2006, appendix A: gamma given the tables and contexts, alpha
    /// given the tables and the scenes' sizes, each under a Gamma(1, 1) prior.
    fn resample_concentrations(&mut self, tables: f64) {
        let (a, b) = (1.0, 1.0);
        let k = self.nk.len() as f64;
        if tables > 0.0 {
            let eta = Beta::new(self.gamma + 1.0, tables).expect("positive").sample(&mut self.rng);
            let odds = (a + k - 1.0) / (tables * (b - eta.ln()));
            let shape = if self.rng.uniform() < odds / (1.0 + odds) { a + k } else { a + k - 1.0 };
            self.gamma = gamma_draw(&mut self.rng, shape.max(1e-12)) / (b - eta.ln());
        }
        let mut rate = b;
        let mut shape = a + tables;
        for d in 0..self.nd.len() {
            let n = (self.starts[d + 1] - self.starts[d]) as f64;
            if n == 0.0 {
                continue;
            }
            let w = Beta::new(self.alpha + 1.0, n).expect("positive").sample(&mut self.rng);
            rate -= w.ln();
            if self.rng.uniform() < n / (n + self.alpha) {
                shape -= 1.0;
            }
        }
        self.alpha = gamma_draw(&mut self.rng, shape.max(1e-12)) / rate;
        self.alpha = self.alpha.clamp(1e-6, 1e6);
        self.gamma = self.gamma.clamp(1e-6, 1e6);
    }

    /// An LDA model of `corpus` with the live contexts as its contexts and
    /// the sampler's assignments, `alpha` its scene-context prior and eta its
    /// beta: the state `estimate --policy hdp` hands on.
    ///
    /// # Errors
    /// As [`LdaModel::from_assignments`].
    pub fn to_lda(&self, corpus: &Corpus, alpha: f64, seed: u64) -> Result<LdaModel> {
        let lp = LdaParams {
            alpha,
            beta: self.params.eta,
            sweeps: 0,
            seed,
            ..LdaParams::new(self.live().max(1))
        };
        LdaModel::from_assignments(corpus, &lp.check()?, &self.assignments())
    }
}

/// A Gamma(shape, 1) draw.
fn gamma_draw(rng: &mut Rng, shape: f64) -> f64 {
    Gamma::new(shape, 1.0).expect("shape > 0").sample(rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{sample_world, WorldParams};

    #[test]
    fn the_live_contexts_of_well_separated_worlds_are_their_contexts() {
        for (k, seed) in [(3, 1), (6, 2)] {
            let mut p = WorldParams::new(k, 300);
            p.seed = seed;
            p.objects = 200;
            p.scene_size = crate::synth::SceneSize::Fixed(40);
            p.alpha = 0.2;
            let w = sample_world(&p).unwrap();
            let h = Hdp::fit(&w.corpus, &HdpParams { sweeps: 200, seed, ..HdpParams::default() })
                .unwrap();
            assert!(h.live().abs_diff(k) <= 1, "k = {k}: {} live", h.live());
            assert!(h.alpha() > 0.0 && h.gamma() > 0.0);
            let lda = h.to_lda(&w.corpus, 0.1, 0).unwrap();
            assert_eq!(lda.contexts(), h.live());
            assert_eq!(
                lda.context_counts().iter().map(|&n| n as usize).sum::<usize>(),
                w.corpus.tokens()
            );
        }
        // Same seed, same chain.
        let w = sample_world(&WorldParams { seed: 4, ..WorldParams::new(2, 50) }).unwrap();
        let p = HdpParams { sweeps: 20, seed: 9, ..HdpParams::default() };
        assert_eq!(
            Hdp::fit(&w.corpus, &p).unwrap().assignments(),
            Hdp::fit(&w.corpus, &p).unwrap().assignments()
        );
        assert!(Hdp::fit(&w.corpus, &HdpParams { eta: 0.0, ..p }).is_err());
    }
}
