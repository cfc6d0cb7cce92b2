//! The two loops of the context model: `estimate`, which grows a model of a
//! whole corpus from one context until the decider says stop (or sweeps
//! every K up to a limit), and `step`, the online loop's one scene: update,
//! ask, maybe grow. The command line prints what these return.

use serde::Serialize;

use crate::context_model::{ContextModel, ContextModelParams};
use crate::policy::{Decider, Policy};

/// One point of an estimate's trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TracePoint {
    /// Contexts of the model.
    pub contexts: usize,
    /// The decider's p(add a context) there.
    pub p_increment: f64,
    /// The system entropy there (nats).
    pub entropy: f64,
}

/// What `estimate` found.
#[derive(Debug, Clone)]
pub struct Estimate {
    /// The number of contexts chosen.
    pub contexts: usize,
    /// The trace, k0 = 1 upwards.
    pub trace: Vec<TracePoint>,
    /// The model with the chosen number of contexts.
    pub model: ContextModel,
}

/// Grows a model of `corpus` from one context. A policy is asked at every
/// k0 and the walk stops at the first p <= its threshold; with
/// `sweep = Some(kmax)` it goes on to kmax and reports the first stop. A
/// metric always sweeps to kmax (`sweep`, else `params.max_contexts`) and
/// picks its best K; its trace's p is 1 below that K and 0 from it on.
pub fn estimate(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    decider: &mut Decider,
    sweep: Option<usize>,
) -> Estimate {
    let kmax = sweep.unwrap_or(params.max_contexts).min(params.max_contexts).max(1);
    let mut model = ContextModel::fit(corpus, params);
    let mut trace = vec![];
    let mut chosen: Option<ContextModel> = None;
    let mut best = f64::NEG_INFINITY;
    loop {
        let entropy = model.entropy();
        let p = match decider {
            Decider::Policy(policy) => {
                let p = policy.p_increment(&model, None);
                if p <= policy.threshold() && chosen.is_none() {
                    chosen = Some(model.clone());
                }
                p
            }
            Decider::Metric(metric) => {
                let s = metric.score(&model);
                if s > best {
                    best = s;
                    chosen = Some(model.clone());
                }
                f64::NAN
            }
        };
        trace.push(TracePoint { contexts: model.contexts(), p_increment: p, entropy });
        let stop = matches!(decider, Decider::Policy(_)) && chosen.is_some() && sweep.is_none();
        if stop || model.contexts() >= kmax || !model.grow() {
            break;
        }
    }
    let model = chosen.unwrap_or(model);
    let contexts = model.contexts();
    if matches!(decider, Decider::Metric(_)) {
        for t in &mut trace {
            t.p_increment = (t.contexts < contexts) as u8 as f64;
        }
    }
    Estimate { contexts, trace, model }
}

/// What one scene of the online loop did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The scene's index in arrival order.
    pub scene: usize,
    /// Contexts after the decision.
    pub contexts: usize,
    /// The policy's p(add a context) after the update (NaN when not asked).
    pub p_increment: f64,
    /// The scene's most probable context after the decision.
    pub context: usize,
    /// System entropy after the decision (nats).
    pub entropy: f64,
    /// The scene's context distribution p(c|s) after the decision.
    pub theta: Vec<f64>,
    /// Whether a context was added at this scene.
    pub grew: bool,
}

/// The online loop's step: add the scene, ask the policy (if `ask`), grow
/// when it says so.
pub fn step<S: AsRef<str>>(
    model: &mut ContextModel,
    labels: &[S],
    policy: &mut dyn Policy,
    ask: bool,
) -> Step {
    let d = model.observe(labels);
    let p = if ask { policy.p_increment(model, Some(d)) } else { f64::NAN };
    let grew = ask && p > policy.threshold() && model.grow();
    let theta = model.lda().theta(d);
    let context = theta.iter().enumerate().fold(0, |b, (i, t)| if *t > theta[b] { i } else { b });
    Step {
        scene: d,
        contexts: model.contexts(),
        p_increment: p,
        context,
        entropy: model.entropy(),
        theta,
        grew,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{FixedPolicy, Metric};
    use cinet_lda::synth;

    fn world(k: usize, seed: u64) -> synth::World {
        synth::sample_world(&synth::WorldParams { seed, ..synth::WorldParams::new(k, 300) })
            .unwrap()
    }

    #[test]
    fn estimate_with_a_fixed_policy_stops_at_k_and_sweeps_on_request() {
        let w = world(3, 1);
        let mut d = Decider::Policy(Box::new(FixedPolicy(3)));
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, None);
        assert_eq!(e.contexts, 3);
        assert_eq!(e.trace.iter().map(|t| t.p_increment).collect::<Vec<_>>(), vec![1.0, 1.0, 0.0]);
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, Some(5));
        assert_eq!((e.contexts, e.trace.len(), e.model.contexts()), (3, 5, 3));
        // Entropy falls as the true contexts are found.
        assert!(e.trace[2].entropy < e.trace[0].entropy);
    }

    #[test]
    fn the_deveaud_metric_finds_k_on_a_clean_world() {
        let w = world(4, 2);
        let mut d = Decider::Metric(Metric::Deveaud2014);
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, Some(7));
        assert_eq!(e.contexts, 4, "{:?}", e.trace);
    }

    #[test]
    fn the_online_loop_adds_scenes_and_grows_on_demand() {
        let w = world(2, 3);
        let mut m = ContextModel::new(ContextModelParams::default());
        let mut policy = FixedPolicy(2);
        let labels = |s: &cinet_lda::Scene| -> Vec<String> {
            s.objects.iter().map(|&o| w.corpus.vocabulary.label(o).to_string()).collect()
        };
        let steps: Vec<Step> = w.corpus.scenes[..30]
            .iter()
            .map(|s| step(&mut m, &labels(s), &mut policy, true))
            .collect();
        assert!(steps[0].grew && !steps[1].grew);
        assert!(steps
            .iter()
            .all(|s| s.contexts == 2 && (s.theta.iter().sum::<f64>() - 1.0).abs() < 1e-9));
        assert_eq!(steps[29].scene, 29);
        // Saved and loaded, the model continues exactly as the original.
        let mut resumed = ContextModel::from_json(&m.to_json()).unwrap();
        assert_eq!(resumed, m);
        let next = labels(&w.corpus.scenes[30]);
        assert_eq!(
            step(&mut resumed, &next, &mut policy, true),
            step(&mut m, &next, &mut policy, true)
        );
    }
}
