//! Several chains at one K answering together: each answer is the mean of
//! the chains' p(o|s). Owns the averaging only; each chain's answer is
//! `cinet::reasoning`'s. Not for theta: the chains' contexts are not one
//! another's (context 3 of one chain is no context of another), so only
//! answers about objects can be averaged.

use cinet::reasoning::missing::top_n;
use cinet::reasoning::{FoldInMethod, Reasoner};
use cinet_lda::rng::derive_seed;
use cinet_lda::{Corpus, LdaModel, LdaParams};

/// Chains whose object answers are averaged.
#[derive(Debug, Clone)]
pub struct Ensemble {
    members: Vec<Reasoner>,
}

impl Ensemble {
    /// `model` and `chains - 1` more chains fitted on `corpus` from random
    /// starts at its K, alpha and beta (`sweeps` each, seeds from `seed`),
    /// every one averaged over `states` states (fixed-point fold-in).
    pub fn at(
        model: &LdaModel,
        corpus: &Corpus,
        chains: usize,
        states: usize,
        sweeps: usize,
        seed: u64,
    ) -> Self {
        let mut members = vec![Reasoner::averaged(model, states, FoldInMethod::FixedPoint)];
        for c in 1..chains {
            let params = LdaParams {
                alpha: model.alpha(),
                beta: model.beta(),
                sweeps,
                seed: derive_seed(seed, c as u64),
                ..LdaParams::new(model.contexts())
            };
            let fit = LdaModel::fit(corpus, &params.check().expect("a fitted model's priors"));
            members.push(Reasoner::averaged(&fit, states, FoldInMethod::FixedPoint));
        }
        Ensemble { members }
    }

    /// The `top` objects not in `ids` of largest mean p(o|s), as (id, mean).
    pub fn missing_ids(&self, ids: &[u32], top: usize) -> Vec<(u32, f64)> {
        let v = self.members[0].vocabulary().len();
        let mut mean = vec![0.0; v];
        for r in &self.members {
            let theta = r.theta_ids(ids, 0);
            for (o, m) in mean.iter_mut().enumerate() {
                *m += r.p_object(o as u32, &theta) / self.members.len() as f64;
            }
        }
        let mut present = vec![false; v];
        ids.iter().for_each(|&o| present[o as usize] = true);
        top_n(&mean, top, |o| !present[o as usize])
    }

    /// (id, mean p(o | s∖o)) per distinct id of `ids`, in scene order; empty
    /// with fewer than two distinct ids.
    pub fn outlier_scores_ids(&self, ids: &[u32]) -> Vec<(u32, f64)> {
        let mut mean = self.members[0].outlier_scores_ids(ids, 0);
        for r in &self.members[1..] {
            for (m, (_, s)) in mean.iter_mut().zip(r.outlier_scores_ids(ids, 0)) {
                m.1 += s;
            }
        }
        let n = self.members.len() as f64;
        mean.iter_mut().for_each(|m| m.1 /= n);
        mean
    }
}
