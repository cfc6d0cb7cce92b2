//! Growing and querying a fitted [`LdaModel`]: the online update that adds
//! one scene, and fold-in of a new scene with the contexts held fixed.
//! Adding a context is a split ([`crate::split_test`]). The policy that decides *when* to grow lives in the
//! `cinet` crate.

use crate::gibbs;
use crate::model::argmax;
use crate::rng::Rng;
use crate::LdaModel;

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
        self.add_scene_traced(labels, params).0
    }

    /// [`LdaModel::add_scene`], also returning the earlier scenes it swept
    /// (in order, repeats kept): with the new scene, the only scenes whose
    /// counts the update changed, so a cache of per-scene statistics can be
    /// kept current at a cost that does not grow with the scenes seen.
    pub fn add_scene_traced<S: AsRef<str>>(
        &mut self,
        labels: &[S],
        params: &OnlineParams,
    ) -> (usize, Vec<usize>) {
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
        let mut swept = Vec::with_capacity(params.rejuvenate_scenes.min(d));
        for _ in 0..params.rejuvenate_scenes.min(d) {
            let old = self.rng.below(d);
            self.sweep_scenes(old..old + 1);
            swept.push(old);
        }
        (d, swept)
    }

    /// Folds a scene in with phi fixed: its tokens are sampled against
    /// p(c) ∝ (n_sc + alpha) phi_co for [`FOLD_IN_SWEEPS`] sweeps, and theta
    /// is averaged over the second half. Labels the model does not know are
    /// listed in [`FoldIn::unknown`] and left out. Same seed, same answer.
    pub fn fold_in<S: AsRef<str>>(&self, labels: &[S], seed: u64) -> FoldIn {
        let (ids, unknown) = self.vocabulary.resolve(labels);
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
