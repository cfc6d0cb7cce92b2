//! Worlds calibrated to real scenes (`cinet synth --like FILE`): an LDA
//! model is fitted to the real scenes, and new scenes are sampled from it the
//! way detections look: a scene's size drawn from the real sizes, each object
//! present once, objects from the fitted contexts (so an object that belongs
//! to many contexts, wall or chair, stays in many), a scene's context mix
//! from a Dirichlet with the fitted concentration (low: one dominant context
//! a scene), and false detections, uniform over the objects, at the rate the
//! fit finds objects that it explains worse than a uniform guess.
//!
//! Not for: choosing the number of contexts (the caller gives it), nor the
//! paper's generator (`crate::synth::sample_world`).

use serde::{Deserialize, Serialize};

use crate::rng::{derive_seed, Rng};
use crate::synth::{cumulative, dirichlet, draw, Truth, World};
use crate::{Corpus, Error, LdaModel, LdaParams, Result, Scene, Vocabulary};

/// What [`calibrate`] fitted: enough to sample as many scenes as wanted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Contexts of the fitted model.
    pub contexts: usize,
    /// The fitted symmetric scene-context concentration (Minka's fixed point).
    pub alpha: f64,
    /// The fitted symmetric context-object concentration.
    pub beta: f64,
    /// Object labels, in the column order of `phi`.
    pub objects: Vec<String>,
    /// p(object | context) of the fit, smoothed by `beta`.
    pub phi: Vec<Vec<f64>>,
    /// `sizes[n]`: real scenes with n distinct objects.
    pub sizes: Vec<usize>,
    /// The share of a scene's objects that are false detections.
    pub false_share: f64,
}

/// Sweeps of the fit, and when the priors start being learned (every 10 sweeps after).
const LEARN_AFTER: usize = 50;

/// Fits `contexts` contexts to `corpus` (presence only: a repeated label
/// counts once) with `sweeps` Gibbs sweeps, alpha and beta learned every 10
/// sweeps after the first 50 from a start of 0.1 and 0.01.
///
/// # Errors
/// [`Error::InvalidParam`] for no contexts, no sweeps, or a corpus without objects.
pub fn calibrate(
    corpus: &Corpus,
    contexts: usize,
    sweeps: usize,
    seed: u64,
) -> Result<Calibration> {
    if sweeps == 0 {
        return Err(Error::param("sweeps", 0, "must be at least 1"));
    }
    let scenes: Vec<Scene> = corpus
        .scenes()
        .iter()
        .map(|s| {
            let mut objects = s.objects.clone();
            objects.sort_unstable();
            objects.dedup();
            Scene { objects, category: None }
        })
        .collect();
    let present = Corpus::from_parts(corpus.vocabulary().clone(), scenes)?;
    if present.tokens() == 0 {
        return Err(Error::param("scenes", present.len(), "no objects to calibrate on"));
    }
    let lp = LdaParams { alpha: 0.1, beta: 0.01, sweeps: 0, seed, ..LdaParams::new(contexts) };
    let mut model = LdaModel::fit(&present, &lp.check()?);
    let mut done = 0;
    while done < sweeps {
        let n = 10.min(sweeps - done);
        model.run_sweeps(n);
        done += n;
        if done >= LEARN_AFTER {
            model.learn_priors(5);
        }
    }
    let mut sizes = vec![];
    for s in present.scenes() {
        if sizes.len() <= s.objects.len() {
            sizes.resize(s.objects.len() + 1, 0);
        }
        sizes[s.objects.len()] += 1;
    }
    Ok(Calibration {
        contexts,
        alpha: model.alpha(),
        beta: model.beta(),
        objects: (0..present.vocabulary().len() as u32)
            .map(|o| present.vocabulary().label(o).to_owned())
            .collect(),
        phi: model.p_object_given_context(),
        sizes,
        false_share: false_share(&model),
    })
}

/// The share of tokens that the fit predicts worse than a uniform guess from
/// the rest of their scene: p(o | the scene's other assignments) < 1 / V.
fn false_share(model: &LdaModel) -> f64 {
    let (k, v) = (model.contexts(), model.vocabulary().len());
    let phi = model.p_object_given_context();
    let (mut low, mut all) = (0usize, 0usize);
    for d in 0..model.scenes() {
        let counts = model.scene_counts(d);
        let n = model.scene_objects(d).len();
        for (&o, &z) in model.scene_objects(d).iter().zip(model.assignments(d)) {
            // The scene's context mix without this object's own assignment.
            let denom = (n - 1) as f64 + k as f64 * model.alpha();
            let p: f64 = (0..k)
                .map(|c| {
                    let own = u32::from(c as u32 == z);
                    (f64::from(counts[c] - own) + model.alpha()) / denom * phi[c][o as usize]
                })
                .sum();
            low += usize::from(p < 1.0 / v as f64);
            all += 1;
        }
    }
    if all == 0 {
        0.0
    } else {
        low as f64 / all as f64
    }
}

impl Calibration {
    /// Samples `scenes` scenes: a size from the real sizes, a context mix from
    /// Dirichlet(alpha), each of the size's objects a false detection (uniform
    /// over the objects) with probability `false_share`, the others drawn from
    /// the mix, every object present once. The truth's theta is each scene's mix.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a calibration without sizes or objects.
    pub fn sample(&self, scenes: usize, seed: u64) -> Result<World> {
        let (k, v) = (self.contexts, self.objects.len());
        if v == 0 || self.sizes.iter().sum::<usize>() == 0 || self.phi.len() != k {
            let value = format!("{k} contexts, {v} objects");
            return Err(Error::param("calibration", value, "not a fitted calibration"));
        }
        let mut rng = Rng::new(derive_seed(seed, 0x11CE));
        let size_cdf = cumulative(&self.sizes.iter().map(|&n| n as f64).collect::<Vec<_>>());
        let phi_cdf: Vec<Vec<f64>> = self.phi.iter().map(|r| cumulative(r)).collect();
        let (mut theta, mut out) = (Vec::with_capacity(scenes), Vec::with_capacity(scenes));
        for _ in 0..scenes {
            // A scene cannot hold more distinct objects than there are.
            let size = draw(&mut rng, &size_cdf).min(v);
            let th = dirichlet(&mut rng, self.alpha, k);
            let th_cdf = cumulative(&th);
            let mut objects: Vec<u32> = Vec::with_capacity(size);
            let mut draws = 0usize;
            while objects.len() < size && draws < 50 * size.max(1) {
                draws += 1;
                let o = if rng.uniform() < self.false_share {
                    (rng.uniform() * v as f64) as usize % v
                } else {
                    let c = draw(&mut rng, &th_cdf);
                    draw(&mut rng, &phi_cdf[c])
                } as u32;
                if !objects.contains(&o) {
                    objects.push(o);
                }
            }
            theta.push(th);
            out.push(Scene { objects, category: None });
        }
        let corpus = Corpus::from_parts(Vocabulary::from_labels(&self.objects), out)?;
        let truth = Truth {
            format: Truth::FORMAT.into(),
            format_version: Truth::FORMAT_VERSION,
            k,
            objects: self.objects.clone(),
            alpha: self.alpha,
            beta: self.beta,
            phi: self.phi.clone(),
            theta,
        };
        Ok(World { truth, corpus })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{sample_world, SceneSize, WorldParams};

    fn sparse_world() -> World {
        let mut p = WorldParams::new(4, 600);
        p.seed = 9;
        p.objects = 120;
        p.alpha = 0.1;
        p.scene_size = SceneSize::Poisson(8.0);
        p.presence_only = true;
        sample_world(&p).unwrap()
    }

    #[test]
    fn a_calibrated_world_has_the_real_sizes_presence_and_concentration() {
        let real = sparse_world();
        let c = calibrate(&real.corpus, 4, 300, 1).unwrap();
        assert_eq!((c.contexts, c.objects.len(), c.phi.len()), (4, 120, 4));
        assert_eq!(c.sizes.iter().sum::<usize>(), 600);
        // The fitted concentration finds the generator's low alpha, not 0.9.
        assert!(c.alpha > 0.02 && c.alpha < 0.4, "alpha {}", c.alpha);
        assert!(c.false_share < 0.2, "false share {}", c.false_share);
        let w = c.sample(2000, 3).unwrap();
        assert!(w.corpus.scenes().iter().all(|s| {
            let mut o = s.objects.clone();
            o.sort_unstable();
            o.windows(2).all(|p| p[0] != p[1])
        }));
        let mean = |corpus: &Corpus| corpus.tokens() as f64 / corpus.len() as f64;
        assert!(
            (mean(&w.corpus) - mean(&real.corpus)).abs() < 0.3,
            "{} {}",
            mean(&w.corpus),
            mean(&real.corpus)
        );
        assert_eq!(w.truth.theta.len(), 2000);
        // Same seed, same world.
        assert_eq!(c.sample(50, 3).unwrap().corpus, c.sample(50, 3).unwrap().corpus);
        assert!(calibrate(&real.corpus, 4, 0, 1).is_err());
    }
}
