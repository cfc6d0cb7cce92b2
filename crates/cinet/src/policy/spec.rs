//! The policy grammar the command line and the bindings share:
//! `cinet`, `rule-ambiguity`, `rule-entropy`, `fixed:K`, `metric:NAME`,
//! `heldout`, `hdp`, `irbm`, `dibm`.

use std::fmt;
use std::str::FromStr;

use super::{AmbiguityRule, CinetPolicy, Decider, EntropyRule, FixedPolicy, Metric, Policy};
use super::{Counter, RecountPolicy, SplitRule, RULE_SPLIT_TAU};
use super::{RULE_EPSILON, RULE_TAU_H, RULE_TAU_L};
use crate::error::{Error, Result};
use crate::heldout::HeldOut;
use crate::net::IncrementNet;

/// A policy or metric named as on the command line, before it is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolicySpec {
    /// The network (`cinet`).
    Cinet,
    /// Rule (A) (`rule-ambiguity`).
    RuleAmbiguity,
    /// Rule (B) (`rule-entropy`).
    RuleEntropy,
    /// The split rule (`rule-split`).
    RuleSplit,
    /// Exactly K contexts (`fixed:K`, K >= 1).
    Fixed(usize),
    /// A topic-number metric (`metric:caojuan2009`, `metric:deveaud2014`); `estimate` only.
    Metric(Metric),
    /// Cross-validated held-out likelihood (`heldout`).
    HeldOut,
    /// The lowest held-out perplexity (`metric:perplexity`, [`crate::heldout::HeldOut::perplexity`]); `estimate` only.
    Perplexity,
    /// A hierarchical Dirichlet process's live contexts (`hdp`); online, re-counted as scenes arrive.
    Hdp,
    /// An incremental RBM's hidden units (`irbm`); `estimate` only.
    Irbm,
    /// A deep incremental Boltzmann machine's top-layer units (`dibm`); `estimate` only.
    Dibm,
}

const KNOWN: &str =
    "cinet, heldout, hdp, irbm, dibm, rule-split, rule-ambiguity, rule-entropy, fixed:K, \
                     metric:caojuan2009, metric:deveaud2014, metric:griffiths2004, \
                     metric:arun2010 or metric:perplexity";

impl FromStr for PolicySpec {
    type Err = Error;

    fn from_str(name: &str) -> Result<PolicySpec> {
        Ok(match name {
            "cinet" => PolicySpec::Cinet,
            "rule-ambiguity" => PolicySpec::RuleAmbiguity,
            "rule-entropy" => PolicySpec::RuleEntropy,
            "rule-split" => PolicySpec::RuleSplit,
            "heldout" => PolicySpec::HeldOut,
            "hdp" => PolicySpec::Hdp,
            "irbm" => PolicySpec::Irbm,
            "dibm" => PolicySpec::Dibm,
            "metric:caojuan2009" => PolicySpec::Metric(Metric::CaoJuan2009),
            "metric:deveaud2014" => PolicySpec::Metric(Metric::Deveaud2014),
            "metric:griffiths2004" => PolicySpec::Metric(Metric::Griffiths2004),
            "metric:arun2010" => PolicySpec::Metric(Metric::Arun2010),
            "metric:perplexity" => PolicySpec::Perplexity,
            _ => match name.strip_prefix("fixed:").map(str::parse::<usize>) {
                Some(Ok(k)) if k >= 1 => PolicySpec::Fixed(k),
                Some(Ok(0)) => {
                    return Err(Error::param("policy", name, "fixed:K needs K from 1 up"));
                }
                _ => {
                    let known = KNOWN.into();
                    return Err(Error::UnknownPolicy { name: name.into(), known });
                }
            },
        })
    }
}

impl fmt::Display for PolicySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolicySpec::Cinet => f.write_str("cinet"),
            PolicySpec::RuleAmbiguity => f.write_str("rule-ambiguity"),
            PolicySpec::RuleEntropy => f.write_str("rule-entropy"),
            PolicySpec::RuleSplit => f.write_str("rule-split"),
            PolicySpec::Fixed(k) => write!(f, "fixed:{k}"),
            PolicySpec::Metric(m) => f.write_str(m.name()),
            PolicySpec::HeldOut => f.write_str("heldout"),
            PolicySpec::Perplexity => f.write_str("metric:perplexity"),
            PolicySpec::Hdp => f.write_str("hdp"),
            PolicySpec::Irbm => f.write_str("irbm"),
            PolicySpec::Dibm => f.write_str("dibm"),
        }
    }
}

impl PolicySpec {
    /// Whether this is a metric, which only a walk over a whole corpus can use.
    pub fn is_metric(self) -> bool {
        matches!(self, PolicySpec::Metric(_) | PolicySpec::Perplexity)
    }

    /// The policy the online loop asks: [`PolicySpec::build`]'s, but for the
    /// held-out criterion, which online re-counts the scenes seen as their
    /// number doubles, and the HDP, which re-counts the same way ([`super::RecountPolicy`]).
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a metric or a threshold outside [0, 1].
    pub fn build_online(
        self,
        net: Option<IncrementNet>,
        threshold: f64,
    ) -> Result<Box<dyn Policy>> {
        if self == PolicySpec::Perplexity {
            let reason = "a metric needs fits at every K of the whole corpus; use `cinet estimate`";
            return Err(Error::param("policy", self, reason));
        }
        match self.build(net, threshold)? {
            Decider::Policy(p) => Ok(p),
            Decider::HeldOut(ho) => Ok(Box::new(RecountPolicy::new(Counter::HeldOut(ho)))),
            Decider::Hdp(hp) => Ok(Box::new(RecountPolicy::new(Counter::Hdp(hp)))),
            Decider::Metric(_) => {
                let reason =
                    "a metric needs fits at every K of the whole corpus; use `cinet estimate`";
                Err(Error::param("policy", self, reason))
            }
            // The machine's count, not an LDA model, is what grows scene by
            // scene, and the online loop has no place to keep it.
            Decider::Irbm(_) | Decider::Dibm(_) => {
                let reason =
                    "the Boltzmann machine counts over the whole corpus; use `cinet estimate`";
                Err(Error::param("policy", self, reason))
            }
        }
    }

    /// The decider: the network policy with `net` (the default network
    /// where `None`) adding when p exceeds `threshold`; the rules at their
    /// defaults.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a threshold outside [0, 1].
    pub fn build(self, net: Option<IncrementNet>, threshold: f64) -> Result<Decider> {
        if !(0.0..=1.0).contains(&threshold) {
            return Err(Error::param("threshold", threshold, "must be in [0, 1]"));
        }
        let policy: Box<dyn Policy> = match self {
            PolicySpec::Cinet => Box::new(CinetPolicy {
                net: net.unwrap_or_else(crate::net::default_net),
                threshold,
            }),
            PolicySpec::RuleAmbiguity => Box::new(AmbiguityRule::new(RULE_TAU_H, RULE_TAU_L)),
            PolicySpec::RuleEntropy => Box::new(EntropyRule { epsilon: RULE_EPSILON }),
            PolicySpec::RuleSplit => Box::new(SplitRule { tau: RULE_SPLIT_TAU }),
            PolicySpec::Fixed(k) => Box::new(FixedPolicy(k)),
            PolicySpec::Metric(m) => return Ok(Decider::Metric(m)),
            PolicySpec::HeldOut => return Ok(Decider::HeldOut(Default::default())),
            PolicySpec::Perplexity => return Ok(Decider::HeldOut(HeldOut::perplexity())),
            PolicySpec::Hdp => return Ok(Decider::Hdp(Default::default())),
            PolicySpec::Irbm => return Ok(Decider::Irbm(Default::default())),
            PolicySpec::Dibm => return Ok(Decider::Dibm(Default::default())),
        };
        Ok(Decider::Policy(policy))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_ones_are_refused() {
        for name in [
            "cinet",
            "rule-split",
            "rule-ambiguity",
            "rule-entropy",
            "fixed:7",
            "metric:deveaud2014",
            "metric:griffiths2004",
            "metric:arun2010",
            "metric:perplexity",
            "heldout",
            "hdp",
            "irbm",
            "dibm",
        ] {
            assert_eq!(name.parse::<PolicySpec>().unwrap().to_string(), name);
        }
        let e = "fixed:0".parse::<PolicySpec>().unwrap_err().to_string();
        assert!(e.contains("K from 1"), "{e}");
        for bad in ["fixed:x", "", "hdp?"] {
            let e = bad.parse::<PolicySpec>().unwrap_err().to_string();
            assert!(e.contains("unknown policy") && e.contains("fixed:K"), "{e}");
        }
        for t in [-0.5, 2.0, f64::NAN] {
            let e = PolicySpec::Fixed(2).build(None, t).err().unwrap().to_string();
            assert!(e.contains("threshold"), "{e}");
        }
    }
}
