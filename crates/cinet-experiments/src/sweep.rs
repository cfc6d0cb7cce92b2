//! A sweep: one model of a corpus grown from one context to KMAX, with every
//! decider's evidence recorded at each k0. Since every decider reads the
//! same sequence of models, one sweep per corpus answers for all of them
//! (the network, both rules, both metrics), and the comparison is like for
//! like.
//!
//! For: the experiments that compare deciders on whole corpora (`estimate`,
//! `fig4`). Not for: deciding online as scenes arrive (that is
//! `cinet::online` with a `cinet::policy`).

use serde::Serialize;

use cinet::context_model::{ContextModel, ContextModelParams};
use cinet::net::IncrementNet;
use cinet::policy::{ambiguous_shares, best_k, first_stop, Metric, RULE_EPSILON, RULE_TAU_H};
use cinet::policy::{AmbiguityRule, EntropyRule, Policy, SplitRule, RULE_SPLIT_TAU};

/// The evidence at one k0 of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// Contexts of the model.
    pub contexts: usize,
    /// Each network's p(add a context), in the order given to [`sweep`].
    pub p_cinet: Vec<f64>,
    /// System entropy (nats).
    pub entropy: f64,
    /// Cao Juan 2009 (smaller is better).
    pub cao_juan: f64,
    /// Deveaud 2014 (larger is better).
    pub deveaud: f64,
    /// Griffiths 2004 (larger is better).
    pub griffiths: f64,
    /// Arun 2010 (smaller is better).
    pub arun: f64,
    /// Rule (A) on the whole corpus: the share of ambiguous scenes at each
    /// threshold of [`TAU_H_GRID`] (the default is on the grid).
    pub ambiguity_shares: Vec<f64>,
    /// The largest split gain of the model's contexts (what `rule-split` reads).
    pub split_gain: f64,
}

/// Thresholds of rule (A) tried when tuning it.
pub const TAU_H_GRID: [f64; 10] = [0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.93, 0.95, 0.97, 0.99];
/// Entropy drops (nats) of rule (B) tried when tuning it.
pub const EPSILON_GRID: [f64; 10] = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.2];
/// Split-gain thresholds (nats per token) of `rule-split` tried when tuning it.
pub const SPLIT_GRID: [f64; 14] =
    [-1.0, -0.8, -0.6, -0.5, -0.4, -0.35, -0.3, -0.25, -0.2, -0.15, -0.1, -0.05, 0.0, 0.1];

/// Grows a model of `corpus` from 1 to `kmax` contexts and records the
/// evidence, asking each of `nets` (the growth does not depend on them).
pub fn sweep(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    nets: &[IncrementNet],
    kmax: usize,
) -> crate::Result<Vec<SweepPoint>> {
    let params = ContextModelParams { max_contexts: kmax.max(1), ..params };
    let mut model = ContextModel::fit(corpus, params)?;
    let mut points = vec![];
    loop {
        points.push(SweepPoint {
            contexts: model.contexts(),
            p_cinet: nets.iter().map(|n| n.p_increment(&model.summary(n.slots())) as f64).collect(),
            entropy: model.entropy(),
            cao_juan: -Metric::CaoJuan2009.score(&model),
            deveaud: Metric::Deveaud2014.score(&model),
            griffiths: Metric::Griffiths2004.score(&model),
            arun: -Metric::Arun2010.score(&model),
            ambiguity_shares: ambiguous_shares(&model, &TAU_H_GRID),
            split_gain: model.gains().into_iter().fold(f64::NEG_INFINITY, f64::max),
        });
        if !model.grow() {
            return Ok(points);
        }
    }
}

/// The number of contexts each decider picks from a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Choices {
    /// For each network, the first k0 where its p <= `threshold`; the sweep's last k0 if none.
    pub cinet: Vec<usize>,
    /// The k0 of the smallest Cao Juan 2009 (first on ties).
    pub cao_juan: usize,
    /// The k0 of the largest Deveaud 2014 (first on ties).
    pub deveaud: usize,
    /// The k0 of the largest Griffiths 2004 (first on ties).
    pub griffiths: usize,
    /// The k0 of the smallest Arun 2010 (first on ties).
    pub arun: usize,
    /// Rule (A): the first k0 whose ambiguous share is <= 0.5.
    pub rule_ambiguity: usize,
    /// Rule (B): the first k0 whose next model does not lower the entropy by more than epsilon.
    pub rule_entropy: usize,
    /// `rule-split`: the first k0 whose largest split gain is at most its threshold.
    pub rule_split: usize,
}

/// What each decider picks from `points` (one sweep), the network stopping
/// at p <= `threshold`, the rules at their defaults.
///
/// # Panics
/// If `points` is empty.
#[track_caller]
pub fn choose(points: &[SweepPoint], threshold: f64) -> Choices {
    let tau = TAU_H_GRID
        .iter()
        .position(|&t| (t - RULE_TAU_H).abs() < 1e-9)
        .expect("the default is on the grid");
    choose_with(points, threshold, tau, RULE_EPSILON, RULE_SPLIT_TAU)
}

/// [`choose`] with rule (A) at `TAU_H_GRID[tau]`, rule (B) at `epsilon` and
/// `rule-split` at `split_tau`.
///
/// # Panics
/// If `points` is empty.
#[track_caller]
pub fn choose_with(
    points: &[SweepPoint],
    threshold: f64,
    tau: usize,
    epsilon: f64,
    split_tau: f64,
) -> Choices {
    let last = points.last().expect("a sweep has at least one point").contexts;
    // Each decider's stop rule is the one the online loop and `estimate`
    // use (`cinet::policy`), read off the recorded walk.
    let stop =
        |walk: &mut dyn Iterator<Item = (usize, f64)>, t: f64| first_stop(walk, t).unwrap_or(last);
    let best = |key: &dyn Fn(&SweepPoint) -> f64| {
        best_k(points.iter().map(|p| (p.contexts, key(p)))).expect("a sweep has at least one point")
    };
    let rule_b = EntropyRule { epsilon };
    let split = SplitRule { tau: split_tau };
    Choices {
        cinet: (0..points[0].p_cinet.len())
            .map(|n| stop(&mut points.iter().map(|p| (p.contexts, p.p_cinet[n])), threshold))
            .collect(),
        cao_juan: best(&|p| -p.cao_juan),
        deveaud: best(&|p| p.deveaud),
        griffiths: best(&|p| p.griffiths),
        arun: best(&|p| -p.arun),
        rule_ambiguity: stop(
            &mut points
                .iter()
                .map(|p| (p.contexts, p.ambiguity_shares.get(tau).copied().unwrap_or(0.0))),
            AmbiguityRule::new(TAU_H_GRID[tau.min(TAU_H_GRID.len() - 1)], 0.0).threshold(),
        ),
        rule_entropy: stop(
            &mut points
                .windows(2)
                .map(|w| (w[0].contexts, rule_b.adds(w[0].entropy, w[1].entropy) as u8 as f64)),
            rule_b.threshold(),
        ),
        rule_split: stop(
            &mut points.iter().map(|p| (p.contexts, split.adds([p.split_gain]) as u8 as f64)),
            split.threshold(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(contexts: usize, p: f64, entropy: f64, deveaud: f64) -> SweepPoint {
        SweepPoint {
            contexts,
            p_cinet: vec![p],
            entropy,
            cao_juan: -deveaud,
            deveaud,
            griffiths: deveaud,
            arun: -deveaud,
            ambiguity_shares: vec![p; 10],
            split_gain: p - 0.5,
        }
    }

    #[test]
    fn choices_read_the_sweep() {
        let pts = vec![
            point(1, 0.9, 5.0, 0.0),
            point(2, 0.8, 4.0, 2.0),
            point(3, 0.2, 3.0, 3.0),
            point(4, 0.1, 2.995, 1.0),
        ];
        let c = choose(&pts, 0.5);
        assert_eq!(
            c,
            Choices {
                cinet: vec![3],
                cao_juan: 3,
                deveaud: 3,
                griffiths: 3,
                arun: 3,
                rule_ambiguity: 3,
                rule_entropy: 3,
                rule_split: 3
            }
        );
        let never = vec![point(1, 0.9, 5.0, 0.0), point(2, 0.9, 4.0, 0.0)];
        assert_eq!(choose(&never, 0.5).cinet, vec![2]);
    }

    #[test]
    fn the_default_network_finds_k_on_a_clean_world() {
        let w = cinet_lda::synth::sample_world(&cinet_lda::synth::WorldParams {
            seed: 77,
            ..cinet_lda::synth::WorldParams::new(4, 400)
        })
        .unwrap();
        let pts = sweep(&w.corpus, ContextModelParams::default(), &[cinet::net::default_net()], 6)
            .unwrap();
        assert_eq!(pts.len(), 6);
        let c = choose(&pts, 0.5);
        assert_eq!(c.cinet, vec![4], "{pts:?}");
    }
}
