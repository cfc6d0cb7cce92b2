//! Increment policies: what decides, after each update, whether the context
//! model needs one more context. One trait, [`Policy`], one module a family:
//! the network ([`cinet`]), the rule-based incremental LDA of Çelikkanat et
//! al. ([`rules`]), a threshold on the split test ([`split`]), the
//! held-out criterion or an HDP re-counted as scenes arrive ([`recount`]), a fixed
//! count ([`fixed`]); the topic-number metrics,
//! which need a fit at every K and so are not policies, are in [`metric`].
//! The names the command line and the Python bindings take are parsed by
//! [`PolicySpec`]'s `FromStr`. The stop rules that read a walk over K are
//! here too ([`first_stop`], [`best_k`]), so the online loop, `estimate` and
//! every experiment stop by the same definition. Growing the model is not a
//! policy's job.

pub mod cinet;
pub mod fixed;
pub mod metric;
pub mod recount;
pub mod rules;
mod spec;
pub mod split;

pub use self::cinet::CinetPolicy;
pub use fixed::FixedPolicy;
pub use metric::Metric;
pub use recount::{Counter, RecountPolicy};
pub use rules::{
    ambiguous_shares, AmbiguityRule, EntropyRule, RULE_EPSILON, RULE_TAU_H, RULE_TAU_L,
};
pub use spec::PolicySpec;
pub use split::{SplitRule, RULE_SPLIT_TAU};

use crate::context_model::ContextModel;

/// Decides whether to add a context. `Send`, so that a model and its policy
/// can move to another thread (the Python bindings run them with the GIL
/// released).
pub trait Policy: Send {
    /// The policy's name, as the command line spells it.
    fn name(&self) -> String;
    /// p(add a context) for `model` as it is now; `scene` is the scene just
    /// added in the online loop, `None` when the whole corpus is judged.
    fn p_increment(&mut self, model: &ContextModel, scene: Option<usize>) -> f64;
    /// Whether to remove a context now; asked, with the model as it is,
    /// each time [`Policy::p_increment`] was asked and did not say add. Only
    /// a policy whose count can fall as scenes arrive says yes (the held-out
    /// one); the others never do.
    fn shrinks(&mut self, model: &ContextModel) -> bool {
        let _ = model;
        false
    }
    /// The number of contexts `model` should end with, once its input has
    /// ended, measured on every scene it holds; `None` for a policy that
    /// decides scene by scene (the online loop then leaves the model as it is).
    fn settle(&mut self, model: &ContextModel) -> Option<usize> {
        let _ = model;
        None
    }
    /// Add a context when p exceeds this.
    fn threshold(&self) -> f64 {
        0.5
    }
    /// The token updates each fit of a batch estimate should be given for
    /// this policy to read it as it was made to (a network trained on
    /// budgeted fits: [`crate::IncrementNet::fit_budget`]); `None`: the
    /// model's own sweeps.
    fn fit_budget(&self) -> Option<usize> {
        None
    }
    /// The running state a resumed online loop needs to go on exactly
    /// (saved in the context model file); `None` for a policy that keeps none.
    fn state(&self) -> Option<serde_json::Value> {
        None
    }
    /// Takes back what [`Policy::state`] returned.
    ///
    /// # Errors
    /// [`crate::Error::Damaged`] saying what is wrong with `state`.
    fn restore(&mut self, state: &serde_json::Value) -> crate::Result<()> {
        let _ = state;
        Ok(())
    }
}

/// What `estimate` and `run` can be asked to use.
pub enum Decider {
    /// A policy, asked at every step.
    Policy(Box<dyn Policy>),
    /// A metric over fits at every K up to the limit (batch only).
    Metric(Metric),
    /// Cross-validated held-out likelihood at every K (batch only).
    HeldOut(crate::heldout::HeldOut),
    /// A hierarchical Dirichlet process's live contexts (batch only).
    Hdp(cinet_lda::hdp::HdpParams),
    /// An incremental RBM's hidden units after one pass over the scenes (batch only).
    Irbm(cinet_rbm::IrbmParams),
    /// A deep incremental Boltzmann machine's top-layer units after one
    /// pass over the scenes (batch only).
    Dibm(cinet_rbm::DibmParams),
}

/// The stop rule of every policy: add a context only when p exceeds
/// `threshold`; a p that is not a number never adds.
pub fn stops(p: f64, threshold: f64) -> bool {
    p <= threshold || p.is_nan()
}

/// [`stops`] on a walk over K: the first number of contexts where the
/// policy stops, or `None` if it never does. `walk` gives (contexts, p) in
/// walk order.
pub fn first_stop(walk: impl IntoIterator<Item = (usize, f64)>, threshold: f64) -> Option<usize> {
    walk.into_iter().find(|&(_, p)| stops(p, threshold)).map(|(k, _)| k)
}

/// The stop rule of every metric: the number of contexts of the largest
/// score (scores oriented so that larger is better), the first on ties;
/// `None` for an empty walk.
pub fn best_k(walk: impl IntoIterator<Item = (usize, f64)>) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (k, s) in walk {
        if improves(s, best.map(|b| b.1)) {
            best = Some((k, s));
        }
    }
    best.map(|(k, _)| k)
}

/// Whether a metric's `score` beats the best so far (`None`: nothing yet):
/// strictly, so the first of equal scores wins.
pub fn improves(score: f64, best: Option<f64>) -> bool {
    best.is_none_or(|b| score > b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stop_rules_read_a_walk() {
        let walk = [(1, 0.9), (2, 0.6), (3, 0.5), (4, 0.1)];
        assert_eq!(first_stop(walk, 0.5), Some(3));
        assert_eq!(first_stop(walk, 0.05), None);
        assert!(stops(f64::NAN, 0.5) && stops(0.5, 0.5) && !stops(0.51, 0.5));
        assert_eq!(best_k([(1, 0.0), (2, 3.0), (3, 3.0), (4, 1.0)]), Some(2));
        assert_eq!(best_k([]), None);
    }
}
