//! Held-out likelihood: how well a fitted model predicts scenes it was not
//! fitted on. The yardstick that needs no categories and no truth, and the
//! one signal that finds the number of contexts on sparse scenes, where every
//! metric over the fitted contexts fails (`../shared/docs/sparse-k.md`).
//!
//! For: scoring one model on held-out scenes ([`leave_one_out`]) with a
//! smooth estimate of its contexts ([`mean_phi`]). Not for: choosing folds or
//! walking over K (the `cinet` crate's estimate does that).

use crate::incremental::fold_in_ids;
use crate::model::p_object;
use crate::rng::{derive_seed, Rng};
use crate::LdaModel;

/// The sum of held-out log-predictive values and how many objects it holds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeldOutScore {
    /// Σ ln p(o | the scene's other objects), nats.
    pub log_likelihood: f64,
    /// Objects scored.
    pub objects: usize,
}

impl HeldOutScore {
    /// Nats per scored object (0 when none was scored).
    pub fn per_object(&self) -> f64 {
        if self.objects == 0 {
            0.0
        } else {
            self.log_likelihood / self.objects as f64
        }
    }

    /// The two scores' sums together.
    pub fn add(&mut self, other: HeldOutScore) {
        self.log_likelihood += other.log_likelihood;
        self.objects += other.objects;
    }
}

/// phi (object-major, V x K, as [`LdaModel::phi_by_object`]) averaged over
/// `sweeps` states of the chain: the current one and `sweeps - 1` more
/// sweeps. One state's counts are a noisy estimate of a context when it holds
/// a few hundred tokens; on sparse scenes that noise alone made a model at the
/// true K predict worse than one context.
pub fn mean_phi(model: &mut LdaModel, sweeps: usize) -> Vec<f64> {
    mean_phi_every(model, sweeps, 1)
}

/// phi averaged over `states` states of the chain, the current one and one
/// every `every` sweeps after it. Consecutive states are close to one
/// another, so spacing them averages over more of the posterior for the same
/// number of states.
pub fn mean_phi_every(model: &mut LdaModel, states: usize, every: usize) -> Vec<f64> {
    let mut acc = model.phi_by_object();
    for _ in 1..states {
        model.run_sweeps(every.max(1));
        for (a, p) in acc.iter_mut().zip(model.phi_by_object()) {
            *a += p;
        }
    }
    let n = states.max(1) as f64;
    acc.iter_mut().for_each(|a| *a /= n);
    acc
}

/// Scenes above this many objects are scored by document completion, not
/// leave-one-out: leave-one-out costs a fold-in per object, quadratic in the
/// scene's size, and a scene of 100 objects has evidence enough in half.
pub const LEAVE_ONE_OUT_MAX: usize = 64;

/// Each held-out scene's objects predicted from the rest of the scene.
/// Every object of every scene of 2 to [`LEAVE_ONE_OUT_MAX`] objects is
/// scored by p(o | s minus o) = Σ_c theta_c phi_co, theta folded in from
/// the scene's other objects with phi held fixed (leave-one-out); a larger
/// scene's objects are dealt in a seeded order, the first half folded in and
/// the second half scored (document completion). Object ids must be below
/// phi's vocabulary. The score of each scene is also returned, so two models
/// can be compared scene by scene.
///
/// With `presence_only` (scenes list each object at most once, as real
/// detections do) the prediction is renormalised over the objects not
/// already in the scene: LDA draws with replacement, so it would otherwise
/// spend its mass on objects that cannot come again, and spend most where the
/// contexts are sharpest, which is where the truth is.
pub fn leave_one_out(
    phi: &[f64],
    k: usize,
    alpha: f64,
    scenes: &[&[u32]],
    presence_only: bool,
    seed: u64,
) -> (HeldOutScore, Vec<f64>) {
    let mut total = HeldOutScore::default();
    let mut by_scene = Vec::with_capacity(scenes.len());
    let mut rest = Vec::new();
    // ln p(o | theta), renormalised over the objects not in `given` if presence-only.
    let score = |theta: &[f64], o: u32, given: &[u32]| {
        let p = |o: u32| p_object(&phi[o as usize * k..][..k], theta);
        let mut ll = p(o).ln();
        if presence_only {
            let taken: f64 = given.iter().map(|&o| p(o)).sum();
            ll -= (1.0 - taken).max(f64::MIN_POSITIVE).ln();
        }
        ll
    };
    for (i, s) in scenes.iter().enumerate() {
        let mut ll = 0.0;
        if s.len() > LEAVE_ONE_OUT_MAX {
            let mut order = s.to_vec();
            Rng::new(derive_seed(seed, i as u64)).shuffle(&mut order);
            let (given, scored) = order.split_at(order.len() / 2);
            let theta = fold_in_ids(phi, k, alpha, given, derive_seed(seed, (i * 4096) as u64));
            ll = scored.iter().map(|&o| score(&theta, o, given)).sum();
            total.objects += scored.len();
        } else if s.len() >= 2 {
            for j in 0..s.len() {
                rest.clear();
                rest.extend(s.iter().enumerate().filter(|&(x, _)| x != j).map(|(_, &o)| o));
                let seed = derive_seed(seed, (i * 4096 + j) as u64);
                let theta = fold_in_ids(phi, k, alpha, &rest, seed);
                ll += score(&theta, s[j], &rest);
            }
            total.objects += s.len();
        }
        total.log_likelihood += ll;
        by_scene.push(ll);
    }
    (total, by_scene)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{sample_world, SceneSize, WorldParams};
    use crate::{LdaParams, Scene};

    #[test]
    fn the_true_number_of_contexts_predicts_held_out_scenes_best() {
        let mut p = WorldParams::new(4, 500);
        p.seed = 11;
        p.scene_size = SceneSize::Poisson(12.0);
        p.presence_only = true;
        let w = sample_world(&p).unwrap();
        let train: Vec<Scene> = w
            .corpus
            .scenes()
            .iter()
            .enumerate()
            .filter(|(d, _)| d % 5 != 0)
            .map(|(_, s)| s.clone())
            .collect();
        let held: Vec<&[u32]> = w
            .corpus
            .scenes()
            .iter()
            .enumerate()
            .filter(|(d, _)| d % 5 == 0)
            .map(|(_, s)| s.objects.as_slice())
            .collect();
        let train = crate::Corpus::from_parts(w.corpus.vocabulary().clone(), train).unwrap();
        let score = |k: usize| {
            let lp = LdaParams { sweeps: 300, seed: 2, ..LdaParams::new(k) }.check().unwrap();
            let mut m = LdaModel::fit(&train, &lp);
            let phi = mean_phi(&mut m, 30);
            leave_one_out(&phi, k, m.alpha(), &held, true, 5).0
        };
        let (one, four) = (score(1), score(4));
        assert_eq!(one.objects, four.objects);
        assert!(one.objects > 1000);
        // Four contexts predict better than one by a margin no fit noise explains.
        assert!(four.per_object() > one.per_object() + 0.05, "{one:?} {four:?}");
        assert!(one.per_object() < 0.0);
    }

    #[test]
    fn one_object_scenes_are_not_scored_and_the_mean_of_one_state_is_that_state() {
        let w = sample_world(&WorldParams { seed: 1, ..WorldParams::new(2, 20) }).unwrap();
        let lp = LdaParams { sweeps: 5, ..LdaParams::new(2) }.check().unwrap();
        let mut m = LdaModel::fit(&w.corpus, &lp);
        let phi = m.phi_by_object();
        assert_eq!(mean_phi(&mut m.clone(), 1), phi);
        let (s, by) = leave_one_out(&phi, 2, 0.9, &[&[3], &[1, 2]], false, 0);
        assert_eq!((s.objects, by.len(), by[0]), (2, 2, 0.0));
        assert!(by[1] < 0.0 && (s.log_likelihood - by[1]).abs() < 1e-12);
        // A scene above the leave-one-out limit is scored by completion: half its objects.
        let big: Vec<u32> = (0..70).map(|i| i % w.corpus.vocabulary().len() as u32).collect();
        let (s, by) = leave_one_out(&phi, 2, 0.9, &[&big], false, 0);
        assert_eq!(s.objects, 35);
        assert!(by[0] < 0.0 && by[0].is_finite());
        let _ = mean_phi(&mut m, 3);
        assert_eq!(m.sweeps_done(), 7);
    }
}
