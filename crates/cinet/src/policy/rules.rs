//! The rule-based incremental LDA of Çelikkanat et al., as
//! `../shared/docs/baselines.md` specifies it: rule (A), a scene no context
//! explains asks for a context ([`AmbiguityRule`]), and rule (B), a context
//! is kept if it lowers the system entropy ([`EntropyRule`]).

use cinet_lda::metrics::entropy;

use super::Policy;
use crate::context_model::ContextModel;

/// Default thresholds of the rules (chosen on synthetic worlds; see the README).
pub const RULE_TAU_H: f64 = 0.8;
/// See [`RULE_TAU_H`].
pub const RULE_TAU_L: f64 = 3.0;
/// See [`RULE_TAU_H`].
pub const RULE_EPSILON: f64 = 0.01;

/// Rule (A) of `../shared/docs/baselines.md`: a scene no context explains well asks for a
/// new context. Online, the new scene s fires the rule if its normalised
/// context entropy H(theta_s) / ln K exceeds `tau_h` (no dominant context;
/// needs K >= 2), or if its per-token log-likelihood is below the running
/// mean of earlier scenes minus `tau_l` standard deviations (after 10
/// scenes); p is 1 when it fires, else 0. On a whole corpus, p is the share
/// of scenes whose normalised entropy exceeds `tau_h`, and 1 at one context,
/// where no scene can be ambiguous and the rule has nothing to judge by.
#[derive(Debug, Clone)]
pub struct AmbiguityRule {
    /// Normalised-entropy threshold.
    pub tau_h: f64,
    /// Log-likelihood threshold, in standard deviations.
    pub tau_l: f64,
    /// Running count, mean and sum of squares (Welford) of per-token scene log-likelihoods.
    stats: (f64, f64, f64),
}

impl AmbiguityRule {
    /// The rule with these thresholds.
    pub fn new(tau_h: f64, tau_l: f64) -> Self {
        AmbiguityRule { tau_h, tau_l, stats: (0.0, 0.0, 0.0) }
    }

    fn ambiguous(theta: &[f64], tau_h: f64) -> bool {
        theta.len() >= 2 && entropy(theta) / (theta.len() as f64).ln() > tau_h
    }
}

impl Policy for AmbiguityRule {
    fn name(&self) -> String {
        "rule-ambiguity".into()
    }
    fn p_increment(&mut self, model: &ContextModel, scene: Option<usize>) -> f64 {
        let lda = model.lda();
        let Some(d) = scene else {
            return ambiguous_shares(model, &[self.tau_h])[0];
        };
        let theta = lda.theta(d);
        let objects = lda.scene_objects(d);
        if objects.is_empty() {
            return 0.0;
        }
        let phi = lda.phi_by_object();
        let k = lda.contexts();
        let ll = objects
            .iter()
            .map(|&w| cinet_lda::p_object(&phi[w as usize * k..][..k], &theta).ln())
            .sum::<f64>()
            / objects.len() as f64;
        let (n, mean, m2) = self.stats;
        let sd = if n > 1.0 { (m2 / (n - 1.0)).sqrt() } else { 0.0 };
        let unlikely = n >= 10.0 && ll < mean - self.tau_l * sd;
        let delta = ll - mean;
        let mean2 = mean + delta / (n + 1.0);
        self.stats = (n + 1.0, mean2, m2 + delta * (ll - mean2));
        (Self::ambiguous(&theta, self.tau_h) || unlikely) as u8 as f64
    }
    fn state(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!(self.stats))
    }
    fn restore(&mut self, state: &serde_json::Value) -> crate::Result<()> {
        let damaged = |problem: String| crate::Error::damaged("policy state", problem);
        let stats: (f64, f64, f64) = serde_json::from_value(state.clone())
            .map_err(|e| damaged(format!("rule-ambiguity's statistics: {e}")))?;
        if !(stats.0 >= 0.0 && stats.0.is_finite() && stats.1.is_finite() && stats.2 >= 0.0) {
            return Err(damaged("rule-ambiguity's statistics are out of range".into()));
        }
        self.stats = stats;
        Ok(())
    }
}

/// For each threshold in `taus`, the share of scenes whose normalised
/// context entropy H(theta_s) / ln K exceeds it: rule (A) on a whole corpus.
/// At one context no scene can be ambiguous and the rule has nothing to
/// judge by, so every share is 1 there.
pub fn ambiguous_shares(model: &ContextModel, taus: &[f64]) -> Vec<f64> {
    let lda = model.lda();
    let k = lda.contexts();
    if k < 2 {
        return vec![1.0; taus.len()];
    }
    let h: Vec<f64> = (0..lda.scenes()).map(|d| entropy(&lda.theta(d)) / (k as f64).ln()).collect();
    let n = lda.scenes().max(1) as f64;
    taus.iter().map(|&t| h.iter().filter(|&&x| x > t).count() as f64 / n).collect()
}

/// Rule (B) of `../shared/docs/baselines.md`: grow a copy of the model by one context and
/// keep the extra context if the system entropy falls by more than
/// `epsilon` nats. p is 1 when it does, else 0. It costs a growth per decision.
#[derive(Debug, Clone, Copy)]
pub struct EntropyRule {
    /// The entropy drop that justifies a context, in nats.
    pub epsilon: f64,
}

impl Policy for EntropyRule {
    fn name(&self) -> String {
        "rule-entropy".into()
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        let mut grown = model.clone();
        if !grown.grow() {
            return 0.0;
        }
        self.adds(model.entropy(), grown.entropy()) as u8 as f64
    }
}

impl EntropyRule {
    /// Rule (B)'s decision: keep the extra context when the system entropy
    /// falls from `before` to `after` by more than epsilon. The one
    /// definition, for the policy and for sweeps that read entropies.
    pub fn adds(&self, before: f64, after: f64) -> bool {
        after < before - self.epsilon
    }
}
