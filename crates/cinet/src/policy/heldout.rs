//! The held-out criterion in the online loop: the scenes seen so far are
//! re-counted (`crate::heldout::count`) each time their number has doubled,
//! and the policy says "add" while the model has fewer contexts than the
//! last count. So `run` settles where `estimate --policy heldout` does on the
//! same scenes, one context a decision, as the online schedule allows.

use cinet_lda::Corpus;

use super::Policy;
use crate::context_model::ContextModel;
use crate::heldout::{count, HeldOut};

/// Adds while the model has fewer contexts than the held-out criterion's
/// last count of the scenes seen.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldOutPolicy {
    /// How each count is made (its alphas are replaced by the model's own).
    pub heldout: HeldOut,
    /// The last count.
    target: usize,
    /// Count again once the model holds this many scenes.
    next_at: usize,
}

impl HeldOutPolicy {
    /// A policy that has counted nothing yet.
    pub fn new(heldout: HeldOut) -> Self {
        HeldOutPolicy { heldout, target: 1, next_at: 0 }
    }

    /// The last count (1 before the first).
    pub fn target(&self) -> usize {
        self.target
    }
}

impl Policy for HeldOutPolicy {
    fn name(&self) -> String {
        "heldout".into()
    }

    fn p_increment(&mut self, model: &ContextModel, _scene: Option<usize>) -> f64 {
        let lda = model.lda();
        let n = lda.scenes();
        if n >= self.next_at && n >= self.heldout.folds {
            let scenes = (0..n)
                .map(|d| cinet_lda::Scene {
                    objects: lda.scene_objects(d).to_vec(),
                    category: None,
                })
                .collect();
            let corpus = Corpus::from_parts(lda.vocabulary().clone(), scenes)
                .expect("a model's own scenes are over its vocabulary");
            let ho = HeldOut { alphas: vec![model.params().alpha], ..self.heldout.clone() };
            let params = model.params();
            // A count that cannot be made (too few scenes for the folds) keeps the last.
            if let Ok(k) = count(&corpus, params, &ho, params.max_contexts) {
                self.target = k;
            }
            self.next_at = 2 * n;
        }
        if model.contexts() < self.target {
            1.0
        } else {
            0.0
        }
    }

    fn state(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "target": self.target, "next_at": self.next_at }))
    }

    fn restore(&mut self, state: &serde_json::Value) -> crate::Result<()> {
        let field = |name: &str| {
            state[name].as_u64().map(|x| x as usize).ok_or_else(|| {
                crate::Error::damaged("policy state", format!("heldout: no whole number {name:?}"))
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
    use cinet_lda::synth::{sample_world, SceneSize, WorldParams};

    #[test]
    fn the_online_loop_grows_to_the_count_and_resumes_exactly() {
        let mut p = WorldParams::new(3, 260);
        p.seed = 5;
        p.alpha = 0.1;
        p.scene_size = SceneSize::Poisson(10.0);
        p.presence_only = true;
        let w = sample_world(&p).unwrap();
        let ho = HeldOut {
            folds: 3,
            sweeps: 100,
            average: 10,
            patience: 2,
            min_walk: 5,
            ..HeldOut::default()
        };
        let params = ContextModelParams { alpha: 0.1, ..ContextModelParams::default() };
        let schedule = Schedule { warmup: 60, ..Schedule::default() };
        let labels = |d: usize| -> Vec<String> {
            let s = &w.corpus.scenes()[d];
            s.objects.iter().map(|&o| w.corpus.vocabulary().label(o).to_string()).collect()
        };
        let mut m = ContextModel::new(params).unwrap();
        let mut policy = HeldOutPolicy::new(ho);
        for d in 0..200 {
            scheduled_step(&mut m, &labels(d), &mut policy, &schedule);
        }
        assert_eq!(policy.target(), 3);
        assert_eq!(m.contexts(), 3);
        // Counted at 60 and 120 scenes; next at 240.
        assert_eq!(policy.state().unwrap()["next_at"], 240);
        let mut resumed = HeldOutPolicy::new(policy.heldout.clone());
        resumed.restore(&policy.state().unwrap()).unwrap();
        assert_eq!(resumed, policy);
        assert!(resumed.restore(&serde_json::json!({"target": 2})).is_err());
    }
}
