//! A whole-corpus count in the online loop (the held-out criterion, or an
//! HDP's live contexts): the scenes seen so far are re-counted each time
//! their number has doubled, and the policy says "add" while the model has
//! fewer contexts than the last count and "shed" while it has more, one
//! context a decision, as the online schedule allows. At the end of the
//! input it counts every scene once more, and the loop moves the model to
//! that count ([`Policy::settle`]): on curves as flat as real scenes give, a
//! count moves by several contexts with 10% more scenes, so only a count of
//! all of them settles where `estimate --policy NAME` does.

use cinet_lda::hdp::{Hdp, HdpParams};
use cinet_lda::Corpus;

use super::Policy;
use crate::context_model::{ContextModel, ContextModelParams};
use crate::heldout::{count, HeldOut};

/// What a [`RecountPolicy`] counts with.
#[derive(Debug, Clone, PartialEq)]
pub enum Counter {
    /// The held-out criterion (`heldout`; its alphas are replaced by the model's own).
    HeldOut(HeldOut),
    /// A hierarchical Dirichlet process's live contexts (`hdp`; its seed
    /// and eta are the model's seed and beta, as `estimate` sets them).
    Hdp(HdpParams),
}

impl Counter {
    /// The policy's name.
    fn name(&self) -> &'static str {
        match self {
            Counter::HeldOut(_) => "heldout",
            Counter::Hdp(_) => "hdp",
        }
    }

    /// The count of `corpus` with the model's `params`; `None` where none
    /// can be made (fewer scenes than folds).
    fn count(&self, corpus: &Corpus, params: &ContextModelParams) -> Option<usize> {
        match self {
            Counter::HeldOut(h) if corpus.len() >= h.folds => {
                let ho = HeldOut { alphas: vec![params.alpha], ..h.clone() };
                count(corpus, params, &ho, params.max_contexts).ok()
            }
            Counter::HeldOut(_) => None,
            Counter::Hdp(h) => {
                let hp = HdpParams { seed: params.seed, eta: params.beta, ..h.clone() };
                let live = Hdp::fit(corpus, &hp).ok()?.live();
                Some(live.clamp(1, params.max_contexts))
            }
        }
    }
}

/// Adds while the model has fewer contexts than the last count of the scenes seen.
#[derive(Debug, Clone, PartialEq)]
pub struct RecountPolicy {
    /// How each count is made.
    pub counter: Counter,
    /// The last count.
    target: usize,
    /// Count again once the model holds this many scenes.
    next_at: usize,
}

impl RecountPolicy {
    /// A policy that has counted nothing yet.
    pub fn new(counter: Counter) -> Self {
        RecountPolicy { counter, target: 1, next_at: 0 }
    }

    /// The last count (1 before the first).
    pub fn target(&self) -> usize {
        self.target
    }

    /// Counts the model's scenes (with its own alpha) and counts next at
    /// twice as many. A count that cannot be made (fewer scenes than folds)
    /// keeps the last.
    fn recount(&mut self, model: &ContextModel) {
        let lda = model.lda();
        let n = lda.scenes();
        let scenes = (0..n)
            .map(|d| cinet_lda::Scene { objects: lda.scene_objects(d).to_vec(), category: None })
            .collect();
        let corpus = Corpus::from_parts(lda.vocabulary().clone(), scenes)
            .expect("a model's own scenes are over its vocabulary");
        if let Some(k) = self.counter.count(&corpus, model.params()) {
            self.target = k;
        }
        self.next_at = 2 * n;
    }
}

impl Policy for RecountPolicy {
    fn name(&self) -> String {
        self.counter.name().into()
    }

    fn p_increment(&mut self, model: &ContextModel, _scene: Option<usize>) -> f64 {
        let n = model.lda().scenes();
        if n >= self.next_at {
            self.recount(model);
        }
        if model.contexts() < self.target {
            1.0
        } else {
            0.0
        }
    }

    fn shrinks(&mut self, model: &ContextModel) -> bool {
        model.contexts() > self.target
    }

    fn settle(&mut self, model: &ContextModel) -> Option<usize> {
        // Counted already at this many scenes: the count stands.
        if self.next_at != 2 * model.lda().scenes() {
            self.recount(model);
        }
        Some(self.target)
    }

    fn state(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "target": self.target, "next_at": self.next_at }))
    }

    fn restore(&mut self, state: &serde_json::Value) -> crate::Result<()> {
        let field = |name: &str| {
            state[name].as_u64().map(|x| x as usize).ok_or_else(|| {
                let what = format!("{}: no whole number {name:?}", self.counter.name());
                crate::Error::damaged("policy state", what)
            })
        };
        self.target = field("target")?;
        self.next_at = field("next_at")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::context_model::ContextModelParams;
    use crate::online::{scheduled_step, Schedule};
    use cinet_lda::synth::{sample_world, SceneSize, World, WorldParams};

    /// A sparse presence-only world of 3 contexts and `scenes` scenes, quick
    /// held-out settings, and the model parameters at the world's alpha.
    fn sparse_world(scenes: usize) -> (World, HeldOut, ContextModelParams) {
        let mut p = WorldParams::new(3, scenes);
        p.seed = 5;
        p.alpha = 0.1;
        p.scene_size = SceneSize::Poisson(10.0);
        p.presence_only = true;
        let ho = HeldOut {
            folds: 3,
            sweeps: 100,
            average: 10,
            patience: 2,
            min_walk: 5,
            ..HeldOut::default()
        };
        let params = ContextModelParams { alpha: 0.1, ..ContextModelParams::default() };
        (sample_world(&p).unwrap(), ho, params)
    }

    /// Scene `d`'s labels.
    fn labels(w: &World, d: usize) -> Vec<String> {
        let s = &w.corpus.scenes()[d];
        s.objects.iter().map(|&o| w.corpus.vocabulary().label(o).to_string()).collect()
    }

    #[test]
    fn the_online_loop_grows_to_the_count_and_resumes_exactly() {
        let (w, ho, params) = sparse_world(260);
        let schedule = Schedule { warmup: 60, ..Schedule::default() };
        let labels = |d: usize| labels(&w, d);
        let mut m = ContextModel::new(params).unwrap();
        let mut policy = RecountPolicy::new(Counter::HeldOut(ho));
        for d in 0..200 {
            scheduled_step(&mut m, &labels(d), &mut policy, &schedule);
        }
        assert_eq!(policy.target(), 3);
        assert_eq!(m.contexts(), 3);
        // Counted at 60 and 120 scenes; next at 240.
        assert_eq!(policy.state().unwrap()["next_at"], 240);
        let mut resumed = RecountPolicy::new(policy.counter.clone());
        resumed.restore(&policy.state().unwrap()).unwrap();
        assert_eq!(resumed, policy);
        assert!(resumed.restore(&serde_json::json!({"target": 2})).is_err());
    }

    #[test]
    fn a_model_with_too_many_contexts_sheds_to_the_count_and_settles_at_the_end() {
        let (w, ho, params) = sparse_world(200);
        let mut first = w.corpus.clone();
        first.truncate(120);
        let mut m = ContextModel::fit(&first, params).unwrap();
        while m.contexts() < 6 {
            assert!(m.grow());
        }
        let names = (0..6).map(|c| (c, format!("c{c}"))).collect();
        m.set_names(names).unwrap();
        let mut policy = RecountPolicy::new(Counter::HeldOut(ho));
        let schedule = Schedule { warmup: 0, ..Schedule::default() };
        let labels = |d: usize| labels(&w, d);
        let steps: Vec<_> = (120..200)
            .map(|d| scheduled_step(&mut m, &labels(d), &mut policy, &schedule))
            .collect();
        assert_eq!(policy.target(), 3);
        // The model grew last at 120 scenes, so the policy is first asked at
        // 132 (counting there); then one context is shed a decision, each once
        // the model has settled from the last (14 scenes, then 15).
        let shed: Vec<usize> = steps.iter().filter(|s| s.shed).map(|s| s.scene + 1).collect();
        assert_eq!(shed, vec![132, 146, 161]);
        assert!(steps.iter().all(|s| !s.grew));
        assert_eq!(m.contexts(), 3);
        // Three names are left, on the ids 0..3 the surviving contexts moved to.
        assert_eq!(m.names().len(), 3);
        assert!(m.names().keys().all(|&c| c < 3));
        // At the end of the input the 200 scenes are counted once more.
        let settled = crate::online::settle(&mut m, &mut policy).unwrap();
        assert_eq!((settled.scenes, settled.from, settled.contexts), (200, 3, 3));
        assert_eq!(policy.state().unwrap()["next_at"], 400);
        // A policy that decides scene by scene leaves the model alone.
        let mut fixed = crate::policy::FixedPolicy(5);
        assert_eq!(crate::online::settle(&mut m, &mut fixed), None);
        assert_eq!(m.contexts(), 3);
    }
}
