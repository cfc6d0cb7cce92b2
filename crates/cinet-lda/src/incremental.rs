//! Growing and querying a fitted [`LdaModel`]: the online update that adds
//! one scene, adding one context, and fold-in of a new scene with the
//! contexts held fixed. The policy that decides *when* to grow lives in the
//! `cinet` crate.

use crate::gibbs;
use crate::model::argmax;
use crate::rng::Rng;
use crate::{Corpus, LdaModel, LdaParams, Scene};

/// How [`LdaModel::add_scene`] fits a new scene in.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `scene_sweeps` | 10 | Gibbs sweeps over the new scene's tokens |
/// | `rejuvenate_scenes` | 20 | earlier scenes, drawn at random, swept once each afterwards (o-LDA rejuvenation, Canini et al. 2009) |
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineParams {
    /// Sweeps over the new scene.
    pub scene_sweeps: usize,
    /// Earlier scenes resampled once after each new one.
    pub rejuvenate_scenes: usize,
}

impl Default for OnlineParams {
    fn default() -> Self {
        OnlineParams { scene_sweeps: 10, rejuvenate_scenes: 20 }
    }
}

/// How [`LdaModel::add_context`] seeds the new context.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NewContext {
    /// Empty: sampling fills it from the prior's share of the mass.
    Empty,
    /// The tokens the current model explains worst (lowest
    /// p(o|s) = Σ_c theta_sc phi_co), this share of all tokens, move to the
    /// new context. `1 / (K + 1)` gives it an average context's size.
    WorstExplained {
        /// Share of tokens to move, in [0, 1].
        share: f64,
    },
    /// Split an existing context: fit two contexts to its tokens alone
    /// (scenes kept apart) for `sweeps` sweeps and move the smaller half to
    /// the new context. Targets the context that hides two; unlike moving
    /// the worst-explained tokens, it does not start the new context from
    /// whole objects (rare ones), a state Gibbs sampling is slow to leave.
    Split {
        /// The context to split.
        context: usize,
        /// Sweeps of the two-context sub-fit.
        sweeps: usize,
    },
}

/// A scene folded into a model with its contexts held fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldIn {
    /// p(c|s), averaged over the post-burn-in samples.
    pub theta: Vec<f64>,
    /// Positions in the given scene of labels the model does not know;
    /// they are left out of the fold-in.
    pub unknown: Vec<usize>,
}

/// Fold-in settings: `sweeps` in all, the first half burn-in.
pub const FOLD_IN_SWEEPS: usize = 50;

impl LdaModel {
    /// Adds one scene (labels; new ones grow the vocabulary) and fits it in
    /// online: its tokens are drawn one by one from the conditional given
    /// everything so far, swept `scene_sweeps` times, and then
    /// `rejuvenate_scenes` earlier scenes are swept once. Returns the scene's index.
    pub fn add_scene<S: AsRef<str>>(&mut self, labels: &[S], params: &OnlineParams) -> usize {
        let k = self.k;
        let d = self.scenes();
        self.nd.extend(std::iter::repeat_n(0, k));
        let mut cdf = vec![0.0f32; k];
        for label in labels {
            let before = self.vocabulary.len();
            let w = self.vocabulary.insert(label.as_ref());
            if self.vocabulary.len() > before {
                self.nw.extend(std::iter::repeat_n(0, k));
            }
            // Enter the token on context 0, then draw it from the conditional,
            // which removes it first: the same step as a sweep.
            let pr = self.priors();
            let (nd, nw) = (&mut self.nd[d * k..], &mut self.nw[w as usize * k..][..k]);
            nd[0] += 1;
            nw[0] += 1;
            self.nk[0] += 1;
            let c = gibbs::resample_plain(&mut self.rng, pr, nd, nw, &mut self.nk, 0, &mut cdf);
            self.objects.push(w);
            self.z.push(c as u32);
        }
        self.starts.push(self.objects.len());
        for _ in 0..params.scene_sweeps {
            self.sweep_scenes(d..d + 1);
        }
        for _ in 0..params.rejuvenate_scenes.min(d) {
            let old = self.rng.below(d);
            self.sweep_scenes(old..old + 1);
        }
        d
    }

    /// Adds one context, seeded as `init` says, and returns its id (the old
    /// K: ids of existing contexts do not change). Run sweeps afterwards to
    /// let the new context settle.
    pub fn add_context(&mut self, init: NewContext) -> usize {
        let (k, new) = (self.k, self.k);
        let moved = match init {
            NewContext::Empty => vec![],
            NewContext::WorstExplained { share } => self.worst_explained_tokens(share),
            NewContext::Split { context, sweeps } if context < k => {
                self.split_tokens(context, sweeps)
            }
            NewContext::Split { .. } => vec![],
        };
        self.nd = widen(&self.nd, k);
        self.nw = widen(&self.nw, k);
        self.nk.push(0);
        self.k = k + 1;
        for t in moved {
            let d = self.starts.partition_point(|&s| s <= t) - 1;
            let (w, old) = (self.objects[t] as usize, self.z[t] as usize);
            self.nd[d * (k + 1) + old] -= 1;
            self.nw[w * (k + 1) + old] -= 1;
            self.nk[old] -= 1;
            self.nd[d * (k + 1) + new] += 1;
            self.nw[w * (k + 1) + new] += 1;
            self.nk[new] += 1;
            self.z[t] = new as u32;
        }
        new
    }

    /// Token positions of context `c` that a two-context fit of its tokens
    /// puts in its smaller part.
    fn split_tokens(&mut self, c: usize, sweeps: usize) -> Vec<usize> {
        let mut positions = vec![];
        let mut sub = Corpus { vocabulary: self.vocabulary.clone(), scenes: vec![] };
        for d in 0..self.scenes() {
            let mut objects = vec![];
            for t in self.starts[d]..self.starts[d + 1] {
                if self.z[t] as usize == c {
                    positions.push(t);
                    objects.push(self.objects[t]);
                }
            }
            sub.scenes.push(Scene { objects, category: None });
        }
        let params = LdaParams {
            alpha: self.alpha,
            beta: self.beta,
            sweeps,
            seed: self.rng.next_u64(),
            ..LdaParams::new(2)
        };
        let fit = LdaModel::fit(&sub, &params.check().expect("copied from a valid model"));
        let smaller = (fit.nk[1] < fit.nk[0]) as u32;
        positions.into_iter().zip(&fit.z).filter(|&(_, &z)| z == smaller).map(|(t, _)| t).collect()
    }

    /// Token positions with the lowest p(o|s), `share` of all, ties by position.
    fn worst_explained_tokens(&self, share: f64) -> Vec<usize> {
        let phi = self.p_object_given_context();
        let mut scored = Vec::with_capacity(self.tokens());
        for d in 0..self.scenes() {
            let th = self.theta(d);
            for t in self.starts[d]..self.starts[d + 1] {
                let w = self.objects[t] as usize;
                let p: f64 = th.iter().zip(&phi).map(|(a, row)| a * row[w]).sum();
                scored.push((p, t));
            }
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let n = (share.clamp(0.0, 1.0) * self.tokens() as f64).round() as usize;
        let mut ts: Vec<usize> = scored[..n].iter().map(|&(_, t)| t).collect();
        ts.sort_unstable();
        ts
    }

    /// Folds a scene in with phi fixed: its tokens are sampled against
    /// p(c) ∝ (n_sc + alpha) phi_co for [`FOLD_IN_SWEEPS`] sweeps, and theta
    /// is averaged over the second half. Labels the model does not know are
    /// listed in [`FoldIn::unknown`] and left out. Same seed, same answer.
    pub fn fold_in<S: AsRef<str>>(&self, labels: &[S], seed: u64) -> FoldIn {
        let mut ids = Vec::with_capacity(labels.len());
        let mut unknown = vec![];
        for (i, l) in labels.iter().enumerate() {
            match self.vocabulary.id(l.as_ref()) {
                Some(w) => ids.push(w),
                None => unknown.push(i),
            }
        }
        let phi = self.phi_by_object();
        FoldIn { theta: fold_in_ids(&phi, self.k, self.alpha, &ids, seed), unknown }
    }

    /// phi laid out object-major (V x K), as fold-in reads it.
    pub fn phi_by_object(&self) -> Vec<f64> {
        let k = self.k;
        let vb = self.vocabulary.len() as f64 * self.beta;
        let mut out = Vec::with_capacity(self.nw.len());
        for row in self.nw.chunks(k) {
            out.extend(
                row.iter().zip(&self.nk).map(|(&n, &t)| (n as f64 + self.beta) / (t as f64 + vb)),
            );
        }
        out
    }

    /// The most probable context of a new scene under fold-in.
    pub fn scene_context<S: AsRef<str>>(&self, labels: &[S], seed: u64) -> usize {
        argmax(&self.fold_in(labels, seed).theta)
    }
}

/// Fold-in of object ids against an object-major phi (V x K). An empty
/// scene gets the prior, the uniform 1/K.
pub fn fold_in_ids(phi: &[f64], k: usize, alpha: f64, ids: &[u32], seed: u64) -> Vec<f64> {
    let mut rng = Rng::new(seed);
    let mut nd = vec![0u32; k];
    let mut z = vec![0usize; ids.len()];
    let mut cdf = vec![0.0f64; k];
    let mut draw = |nd: &[u32], w: u32, rng: &mut Rng| {
        let row = &phi[w as usize * k..(w as usize + 1) * k];
        let mut total = 0.0;
        for c in 0..k {
            total += (nd[c] as f64 + alpha) * row[c];
            cdf[c] = total;
        }
        let u = rng.uniform() * total;
        cdf.iter().filter(|&&x| x <= u).count().min(k - 1)
    };
    for (i, &w) in ids.iter().enumerate() {
        z[i] = draw(&nd, w, &mut rng);
        nd[z[i]] += 1;
    }
    let mut theta = vec![0.0; k];
    let burn = FOLD_IN_SWEEPS / 2;
    let norm = ids.len() as f64 + k as f64 * alpha;
    for sweep in 0..FOLD_IN_SWEEPS {
        for (i, &w) in ids.iter().enumerate() {
            nd[z[i]] -= 1;
            z[i] = draw(&nd, w, &mut rng);
            nd[z[i]] += 1;
        }
        if sweep >= burn {
            for (t, &n) in theta.iter_mut().zip(&nd) {
                *t += (n as f64 + alpha) / norm;
            }
        }
    }
    let samples = (FOLD_IN_SWEEPS - burn) as f64;
    theta.iter_mut().for_each(|t| *t /= samples);
    theta
}

/// Rows of width k widened to k + 1 with a zero column at the end.
fn widen(m: &[u32], k: usize) -> Vec<u32> {
    let mut out = Vec::with_capacity(m.len() / k * (k + 1));
    for row in m.chunks(k) {
        out.extend_from_slice(row);
        out.push(0);
    }
    out
}
