//! The split rule (`rule-split`): add a context when the largest split gain
//! of the model's contexts exceeds a threshold. The network's strongest
//! input on its own, so the yardstick a learned decision has to beat.

use super::Policy;
use crate::context_model::ContextModel;

/// The default threshold, nats per token: fitted on the training pairs of the
/// default network's training set (`cargo run --release -p cinet --example
/// split_threshold -- DATASET`, as `bench/default_network.sh` runs it).
pub const RULE_SPLIT_TAU: f64 = -0.2754;

/// Adds a context when some context's split gain exceeds `tau`.
#[derive(Debug, Clone, Copy)]
pub struct SplitRule {
    /// The gain threshold, in nats per token.
    pub tau: f64,
}

impl SplitRule {
    /// The rule's decision on the gains of a model's contexts.
    pub fn adds(&self, gains: impl IntoIterator<Item = f64>) -> bool {
        gains.into_iter().fold(f64::NEG_INFINITY, f64::max) > self.tau
    }

    /// The threshold between training examples (largest gain, label "add")
    /// that classifies most of them right with both labels weighted alike
    /// (balanced accuracy), a midpoint between neighbouring gains; ties to
    /// the lowest. `None` without an example of each label.
    pub fn fit(examples: &[(f64, bool)]) -> Option<f64> {
        let mut xs: Vec<(f64, bool)> =
            examples.iter().copied().filter(|x| x.0.is_finite()).collect();
        xs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pos = xs.iter().filter(|x| x.1).count();
        let neg = xs.len() - pos;
        if pos == 0 || neg == 0 {
            return None;
        }
        // Threshold below xs[i]: predict "add" for xs[i..].
        let (mut tp, mut tn) = (pos, 0usize);
        let mut best = (f64::NEG_INFINITY, xs[0].0 - 1.0);
        for i in 0..=xs.len() {
            let score = tp as f64 / pos as f64 + tn as f64 / neg as f64;
            let at_boundary = i == 0 || i == xs.len() || xs[i].0 > xs[i - 1].0;
            if at_boundary && score > best.0 {
                let t = match i {
                    0 => xs[0].0 - 1e-9,
                    i if i == xs.len() => xs[i - 1].0,
                    i => (xs[i - 1].0 + xs[i].0) / 2.0,
                };
                best = (score, t);
            }
            if i < xs.len() {
                if xs[i].1 {
                    tp -= 1;
                } else {
                    tn += 1;
                }
            }
        }
        Some(best.1)
    }
}

impl Policy for SplitRule {
    fn name(&self) -> String {
        "rule-split".into()
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        self.adds(model.gains()) as u8 as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitted_threshold_separates_the_labels() {
        let ex = [(-0.6, false), (-0.5, false), (-0.1, true), (0.3, true), (-0.55, true)];
        let t = SplitRule::fit(&ex).unwrap();
        assert!((t - (-0.3)).abs() < 1e-12, "{t}");
        assert!(SplitRule { tau: t }.adds([-0.5, -0.1]));
        assert!(!SplitRule { tau: t }.adds([-0.5, -0.6]));
        assert_eq!(SplitRule::fit(&[(0.1, true)]), None);
    }
}
