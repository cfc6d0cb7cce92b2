//! Several chains at one K answering together, and with them the scenes
//! they learned from: each answer about objects is the mean of the chains'
//! p(o|s), mixed with a [`Memory`]'s and a completer's where they are given. Owns the chains, the
//! averaging and the mixing; each chain's answer is [`Reasoner`]'s, the
//! memory's is [`Memory`]'s. Not for theta or `infer`: the chains' contexts
//! are not one another's (context 3 of one chain is no context of another),
//! so only answers about objects can be averaged.

use cinet_lda::rng::derive_seed;
use cinet_lda::{Corpus, LdaModel, LdaParams};

use super::completion::Aligned;
use super::memory::Memory;
use super::missing::top_n;
use super::outlier::argmin;
use super::{FoldInMethod, Missing, Outlier, Reasoner};

/// Chains whose object answers are averaged, and a memory and a completer mixed in.
///
/// With m(o | q) the chains' mean p(o|q) and a memory of share w,
///
/// p(o | q) = (1 - w) m(o | q) + w p_mem(o | q),
///
/// where the memory has an answer for q (it shares an object with some
/// remembered scene), m(o | q) alone where not. A completer (a network trained to complete scenes) of share
/// w_c is mixed into that the same way, p ← (1 - w_c) p + w_c p_net(o | q), where it
/// knows an object of q. `missing` ranks by it;
/// `outlier` scores o by it with q = s∖o.
#[derive(Debug, Clone)]
pub struct Ensemble {
    members: Vec<Reasoner>,
    memory: Option<(Memory, f64)>,
    completer: Option<(Aligned, f64)>,
}

impl Ensemble {
    /// One reasoner alone: its answers, fixed-point fold-in or not, with the
    /// seed 0 for a Gibbs fold-in.
    pub fn of(reasoner: Reasoner) -> Self {
        Ensemble { members: vec![reasoner], memory: None, completer: None }
    }

    /// The same chains with `memory` mixed in at share `share` (in [0, 1]).
    pub fn with_memory(mut self, memory: Memory, share: f64) -> Self {
        self.memory = Some((memory, share));
        self
    }

    /// The same chains and memory with a completer mixed in at share `share` (in
    /// [0, 1]): p = (1 - share) p_before + share p_net, where the network knows some object
    /// of the query.
    pub fn with_completer(mut self, completer: Aligned, share: f64) -> Self {
        self.completer = Some((completer, share));
        self
    }

    /// The memory and its share, if one is mixed in.
    pub fn memory(&self) -> Option<(&Memory, f64)> {
        self.memory.as_ref().map(|(m, w)| (m, *w))
    }

    /// `model` and `chains - 1` more chains fitted on `corpus` from random
    /// starts at its K, alpha and beta (`sweeps` each, seeds from `seed`),
    /// every one averaged over `states` states `every` sweeps apart
    /// ([`Reasoner::averaged_every`], fixed-point fold-in). `corpus` is the one the model was fitted on
    /// ([`Ensemble::model_corpus`] rebuilds it from a model).
    pub fn fit(
        model: &LdaModel,
        corpus: &Corpus,
        chains: usize,
        (states, every): (usize, usize),
        sweeps: usize,
        seed: u64,
    ) -> Self {
        let averaged =
            |m: &LdaModel| Reasoner::averaged_every(m, states, every, FoldInMethod::FixedPoint);
        let mut members = vec![averaged(model)];
        for c in 1..chains {
            let params = LdaParams {
                alpha: model.alpha(),
                beta: model.beta(),
                sweeps,
                seed: derive_seed(seed, c as u64),
                ..LdaParams::new(model.contexts())
            };
            let fit = LdaModel::fit(corpus, &params.check().expect("a fitted model's priors"));
            members.push(averaged(&fit));
        }
        Ensemble { members, memory: None, completer: None }
    }

    /// The scenes a model holds, over its vocabulary in its id order: the
    /// corpus it was fitted on, as [`Ensemble::fit`] takes it.
    pub fn model_corpus(model: &LdaModel) -> Corpus {
        let mut corpus = Corpus::new();
        let v = model.vocabulary();
        (0..v.len() as u32).for_each(|o| {
            corpus.add_label(v.label(o));
        });
        for d in 0..model.scenes() {
            corpus.push_labels(model.scene_objects(d).iter().map(|&o| v.label(o)), None);
        }
        corpus
    }

    /// The number of chains.
    pub fn chains(&self) -> usize {
        self.members.len()
    }

    /// [`Reasoner::missing`] with p(o|s) the chains' mean.
    pub fn missing<S: AsRef<str>>(&self, labels: &[S], top: usize) -> Missing {
        let r = self.members[0].resolve(labels);
        let v = self.members[0].vocabulary();
        let missing = self.missing_ids(&r.ids, top);
        Missing {
            missing: missing.into_iter().map(|(o, p)| (v.label(o).to_owned(), p)).collect(),
            unknown: r.unknown,
        }
    }

    /// [`Reasoner::outlier`] with p(o | s∖o) the chains' mean.
    pub fn outlier<S: AsRef<str>>(&self, labels: &[S]) -> Outlier {
        let r = self.members[0].resolve(labels);
        let v = self.members[0].vocabulary();
        let scores = self.outlier_scores_ids(&r.ids);
        Outlier {
            outlier: argmin(&scores).map(|o| v.label(o).to_owned()),
            scores: scores.into_iter().map(|(o, s)| (v.label(o).to_owned(), s)).collect(),
            unknown: r.unknown,
        }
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
        if let Some((memory, w)) = &self.memory {
            if let Some(mem) = memory.p_objects(ids) {
                mean.iter_mut().zip(&mem).for_each(|(x, y)| *x = (1.0 - w) * *x + w * y);
            }
        }
        if let Some((net, w)) = &self.completer {
            if let Some(p) = net.p_objects(ids) {
                mean.iter_mut().zip(&p).for_each(|(x, y)| *x = (1.0 - w) * *x + w * y);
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
        // The scored ids are the scene's distinct objects, in order.
        let objects: Vec<u32> = mean.iter().map(|m| m.0).collect();
        for (o, s) in mean.iter_mut() {
            let rest: Vec<u32> = objects.iter().copied().filter(|x| x != o).collect();
            if let Some((memory, w)) = &self.memory {
                if let Some(p) = memory.p_objects(&rest) {
                    *s = (1.0 - w) * *s + w * p[*o as usize];
                }
            }
            if let Some((net, w)) = &self.completer {
                if let Some(p) = net.p_objects(&rest) {
                    *s = (1.0 - w) * *s + w * p[*o as usize];
                }
            }
        }
        mean
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_world;
    use super::*;

    #[test]
    fn one_chain_is_the_averaged_reasoner_and_more_chains_answer_alike() {
        let (world, model) = test_world::world_and_model(4, 31);
        let corpus = Ensemble::model_corpus(&model);
        assert_eq!(corpus.vocabulary(), model.vocabulary());
        assert_eq!(corpus.tokens(), model.tokens());
        let one = Ensemble::fit(&model, &corpus, 1, (5, 1), 50, 0);
        let alone = Reasoner::averaged(&model, 5, FoldInMethod::FixedPoint);
        let three = Ensemble::fit(&model, &corpus, 3, (5, 1), 50, 0);
        assert_eq!(three.chains(), 3);
        for (labels, _) in world.scenes.iter().take(30) {
            assert_eq!(one.missing(labels, 3), alone.missing(labels, 3, 0));
            assert_eq!(one.outlier(labels), alone.outlier(labels, 0));
        }
        // A well-separated world: every chain finds the same contexts, so the
        // mean names what each names: the missing objects of the scene's
        // context, and the object from another context.
        for c in 0..4 {
            let mut labels: Vec<String> = (0..4).map(|j| test_world::label(c, j)).collect();
            let missing = three.missing(&labels, 4);
            let want: Vec<String> = (4..8).map(|j| test_world::label(c, j)).collect();
            let mut got: Vec<String> = missing.missing.into_iter().map(|m| m.0).collect();
            got.sort();
            assert_eq!(got, want, "context {c}");
            labels.push(test_world::label((c + 1) % 4, 0));
            assert_eq!(three.outlier(&labels).outlier, Some(test_world::label((c + 1) % 4, 0)));
        }
        let none = three.outlier(&["c0o1", "zebra"]);
        assert_eq!((none.outlier, none.scores.len()), (None, 0));
        assert_eq!(none.unknown, ["zebra"]);
    }

    #[test]
    fn memory_tells_what_too_few_contexts_cannot_and_share_zero_changes_nothing() {
        // Four well-separated contexts, fitted with one: the contexts alone
        // answer every scene with the objects popular overall.
        let (four, one) = test_world::four_and_one(32);
        let alone = Ensemble::of(Reasoner::new(&one, FoldInMethod::FixedPoint));
        let memory = || Memory::from_model(&one, 20);
        let none = alone.clone().with_memory(memory(), 0.0);
        let mixed = alone.clone().with_memory(memory(), 0.8);
        assert_eq!(mixed.memory().map(|(m, w)| (m.scenes(), w)), Some((400, 0.8)));
        let (hits_alone, hits_mixed) = test_world::own_context_hits(&alone, &none, &mixed);
        for c in 0..4 {
            let labels: Vec<String> = (0..4).map(|j| test_world::label(c, j)).collect();
            let m = mixed.missing(&labels, 4).missing;
            assert!(m.iter().all(|(_, p)| *p > 0.0 && *p < 1.0));
        }
        assert_eq!(hits_mixed, 16, "the memory names each scene's own missing objects");
        assert!(hits_alone <= 8, "one context cannot: {hits_alone} of 16");
        // A scene the memory knows nothing of gets the contexts' answer.
        let far = four.vocabulary().id(&test_world::label(3, 7)).unwrap();
        let plain = Ensemble::of(Reasoner::new(&four, FoldInMethod::FixedPoint));
        let blind = plain.clone().with_memory(Memory::from_scenes(&[vec![far]], 32, 5), 0.8);
        let scene: Vec<String> = (0..4).map(|j| test_world::label(0, j)).collect();
        assert_eq!(blind.missing(&scene, 3), plain.missing(&scene, 3));
    }
}
