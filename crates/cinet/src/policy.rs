//! Increment policies: what decides, after each update, whether the context
//! model needs one more context. One trait, [`Policy`]; the network
//! ([`CinetPolicy`]), the two rule-based incremental LDA variants of
//! Çelikkanat et al. as `baselines.md` specifies them ([`AmbiguityRule`],
//! [`EntropyRule`]), and [`FixedPolicy`]. The topic-number metrics, which
//! need fits at every K, are not policies but [`Metric`]s, used by
//! `online::estimate`. Growing the model is not a policy's job.

use cinet_lda::metrics::entropy;

use crate::context_model::ContextModel;
use crate::net::IncrementNet;

/// Decides whether to add a context.
pub trait Policy {
    /// The policy's name, as the command line spells it.
    fn name(&self) -> String;
    /// p(add a context) for `model` as it is now; `scene` is the scene just
    /// added in the online loop, `None` when the whole corpus is judged.
    fn p_increment(&mut self, model: &ContextModel, scene: Option<usize>) -> f64;
    /// Add a context when p exceeds this.
    fn threshold(&self) -> f64 {
        0.5
    }
}

/// The trained network (CINet).
#[derive(Debug, Clone)]
pub struct CinetPolicy {
    /// The network.
    pub net: IncrementNet,
    /// Add when p exceeds this (default 0.5).
    pub threshold: f64,
}

impl Policy for CinetPolicy {
    fn name(&self) -> String {
        "cinet".into()
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        self.net.p_increment(&model.summary(self.net.slots)) as f64
    }
    fn threshold(&self) -> f64 {
        self.threshold
    }
}

/// Grow to exactly K contexts.
#[derive(Debug, Clone, Copy)]
pub struct FixedPolicy(pub usize);

impl Policy for FixedPolicy {
    fn name(&self) -> String {
        format!("fixed:{}", self.0)
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        (model.contexts() < self.0) as u8 as f64
    }
}

/// Rule (A) of `baselines.md`: a scene no context explains well asks for a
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
            .map(|&w| {
                theta.iter().zip(&phi[w as usize * k..]).map(|(t, p)| t * p).sum::<f64>().ln()
            })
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

/// Rule (B) of `baselines.md`: grow a copy of the model by one context and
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
        (grown.entropy() < model.entropy() - self.epsilon) as u8 as f64
    }
}

/// A topic-number metric computed on the model at every K up to a limit,
/// the best K winning (formulas in `baselines.md`, from ldatuning).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean pairwise cosine similarity of the contexts; the smallest wins.
    CaoJuan2009,
    /// Mean pairwise symmetric KL divergence of the contexts; the largest wins.
    Deveaud2014,
}

impl Metric {
    /// The metric's name, as `metric:NAME` on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Metric::CaoJuan2009 => "metric:caojuan2009",
            Metric::Deveaud2014 => "metric:deveaud2014",
        }
    }

    /// The metric's value for `model`, oriented so that larger is better.
    pub fn score(self, model: &ContextModel) -> f64 {
        let phi = model.lda().p_object_given_context();
        match self {
            Metric::CaoJuan2009 => -cinet_lda::cao_juan_2009(&phi).unwrap_or(1.0),
            Metric::Deveaud2014 => cinet_lda::deveaud_2014(&phi).unwrap_or(0.0),
        }
    }
}

/// What `estimate` and `run` can be asked to use.
pub enum Decider {
    /// A policy, asked at every step.
    Policy(Box<dyn Policy>),
    /// A metric over fits at every K up to the limit (batch only).
    Metric(Metric),
}

/// Default thresholds of the rules (chosen on synthetic worlds; see the README).
pub const RULE_TAU_H: f64 = 0.8;
/// See [`RULE_TAU_H`].
pub const RULE_TAU_L: f64 = 3.0;
/// See [`RULE_TAU_H`].
pub const RULE_EPSILON: f64 = 0.01;

/// The decider called `name`: `cinet` (needs `net`), `rule-ambiguity`,
/// `rule-entropy`, `fixed:K`, `metric:caojuan2009` or `metric:deveaud2014`.
pub fn parse(name: &str, net: Option<IncrementNet>, threshold: f64) -> Result<Decider, String> {
    let policy: Box<dyn Policy> = match name {
        "cinet" => {
            Box::new(CinetPolicy { net: net.ok_or("the cinet policy needs a network")?, threshold })
        }
        "rule-ambiguity" => Box::new(AmbiguityRule::new(RULE_TAU_H, RULE_TAU_L)),
        "rule-entropy" => Box::new(EntropyRule { epsilon: RULE_EPSILON }),
        "metric:caojuan2009" => return Ok(Decider::Metric(Metric::CaoJuan2009)),
        "metric:deveaud2014" => return Ok(Decider::Metric(Metric::Deveaud2014)),
        _ => match name.strip_prefix("fixed:").map(str::parse::<usize>) {
            Some(Ok(k)) if k >= 1 => Box::new(FixedPolicy(k)),
            _ => {
                return Err(format!(
                    "unknown policy {name:?}: want cinet, rule-ambiguity, rule-entropy, fixed:K, \
                     metric:caojuan2009 or metric:deveaud2014"
                ))
            }
        },
    };
    Ok(Decider::Policy(policy))
}
