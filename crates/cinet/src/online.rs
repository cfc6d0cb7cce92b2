//! The two loops of the context model: `estimate`, which grows a model of a
//! whole corpus from one context until the decider says stop (or sweeps
//! every K up to a limit), and `step`, the online loop's one scene: update,
//! ask, maybe grow. The command line prints what these return.

use serde::Serialize;

use crate::context_model::{ContextModel, ContextModelParams};
use crate::error::{Error, Result};
use crate::policy::{improves, stops, Decider, Policy};

/// One point of an estimate's trace.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TracePoint {
    /// Contexts of the model.
    pub contexts: usize,
    /// The policy's p(add a context) there; `None` for a metric, which has no p.
    pub p_increment: Option<f64>,
    /// The metric's score there (larger is better); `None` for a policy.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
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
/// k0 and the walk stops where it first stops ([`stops`], as
/// `policy::first_stop` reads a walk); with `sweep = Some(kmax)` it goes on
/// to kmax and still reports the first stop. A metric always walks to kmax
/// (`sweep`, else `params.max_contexts`) and picks its best score
/// ([`improves`], as `policy::best_k`).
/// The held-out criterion walks as `crate::heldout::walk` does (its own
/// sweeps, up to kmax or its patience) and answers by `HeldOut::pick`
/// (`metric:perplexity` is such a walk, on one split, read by its best score).
/// The HDP, the iRBM and the diBM each count once over the whole corpus,
/// and an LDA model at that count is the answer (their one trace point).
/// Where a policy never stops, the last model is the answer.
///
/// # Errors
/// [`Error::InvalidParam`] for `sweep = Some(0)`, parameters out of range,
/// or a corpus without a single object.
pub fn estimate(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    decider: &mut Decider,
    sweep: Option<usize>,
) -> Result<Estimate> {
    estimate_observed(corpus, params, decider, sweep, &mut |_| {})
}

/// [`estimate`], calling `on_point` with each point of the trace as it is
/// measured (for progress reports; the held-out criterion reports every
/// point of every alpha's walk). It cannot change the estimate.
///
/// # Errors
/// As [`estimate`].
pub fn estimate_observed(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    decider: &mut Decider,
    sweep: Option<usize>,
    on_point: &mut dyn FnMut(&TracePoint),
) -> Result<Estimate> {
    if sweep == Some(0) {
        return Err(Error::param("sweep", 0, "must be at least 1"));
    }
    if corpus.tokens() == 0 {
        let reason = "the corpus has no objects to model";
        return Err(Error::param("scenes", corpus.len(), reason));
    }
    let kmax = sweep.unwrap_or(params.max_contexts).min(params.max_contexts);
    if let Decider::HeldOut(ho) = decider {
        return estimate_heldout(corpus, &params, ho, kmax, on_point);
    }
    if let Decider::Hdp(hp) = decider {
        return estimate_hdp(corpus, params, hp, on_point);
    }
    if let Decider::Irbm(rp) = decider {
        let rp = cinet_rbm::IrbmParams { seed: params.seed, ..rp.clone() };
        let count = cinet_rbm::Irbm::fit(corpus, rp)?.hidden();
        return estimate_at_count(corpus, params, count, on_point);
    }
    if let Decider::Dibm(dp) = decider {
        let seed = params.seed;
        let dp = cinet_rbm::DibmParams {
            lower: cinet_rbm::IrbmParams { seed, ..dp.lower.clone() },
            upper: cinet_rbm::IrbmParams { seed, ..dp.upper.clone() },
            ..dp.clone()
        };
        let dibm = cinet_rbm::Dibm::fit(corpus, dp)?;
        let count = dibm.sizes().last().copied().unwrap_or(0);
        return estimate_at_count(corpus, params, count, on_point);
    }
    let params = match decider {
        Decider::Policy(policy) => with_budget(params, policy.fit_budget(), corpus.tokens()),
        _ => params,
    };
    let mut model = ContextModel::fit(corpus, params)?;
    let mut trace = vec![];
    // Only the model that the stop rule picks is kept, not one per k0.
    let (mut chosen, mut best): (Option<ContextModel>, Option<f64>) = (None, None);
    loop {
        let (p, score) = match decider {
            Decider::Policy(policy) => (Some(policy.p_increment(&model, None)), None),
            Decider::Metric(metric) => (None, Some(metric.score(&model))),
            Decider::HeldOut(_) => unreachable!("walked by estimate_heldout"),
            Decider::Hdp(_) => unreachable!("sampled by estimate_hdp"),
            Decider::Irbm(_) | Decider::Dibm(_) => unreachable!("counted by estimate_at_count"),
        };
        let entropy = model.entropy();
        trace.push(TracePoint { contexts: model.contexts(), p_increment: p, score, entropy });
        on_point(&trace[trace.len() - 1]);
        let picked = match (&*decider, p, score) {
            (Decider::Policy(policy), Some(p), _) => {
                chosen.is_none() && stops(p, policy.threshold())
            }
            (_, _, Some(s)) if improves(s, best) => {
                best = Some(s);
                true
            }
            _ => false,
        };
        if picked {
            chosen = Some(model.clone());
        }
        let stopped = matches!(decider, Decider::Policy(_)) && chosen.is_some();
        if (stopped && sweep.is_none()) || model.contexts() >= kmax || !model.grow() {
            break;
        }
    }
    let model = chosen.unwrap_or(model);
    Ok(Estimate { contexts: model.contexts(), trace, model })
}

/// `params` with every fit given `budget` token updates over `tokens`
/// ([`crate::heldout::budget_sweeps`]), where a budget is asked for.
fn with_budget(
    params: ContextModelParams,
    budget: Option<usize>,
    tokens: usize,
) -> ContextModelParams {
    let Some(b) = budget else { return params };
    let sweeps = crate::heldout::budget_sweeps(b, tokens, crate::heldout::MAX_FIT_SWEEPS);
    ContextModelParams { fit_sweeps: sweeps, grow_sweeps: sweeps, ..params }
}

/// A held-out walk's best score, its points, its trace and its models, by K.
type KeptWalk = (f64, Vec<crate::heldout::HeldOutPoint>, Vec<TracePoint>, Vec<ContextModel>);

/// [`estimate`] by the held-out criterion: one walk of `crate::heldout` per
/// alpha tried, the walk of the best score kept (the first on ties), and its
/// model of the whole corpus at the K `HeldOut::pick` picks.
fn estimate_heldout(
    corpus: &cinet_lda::Corpus,
    params: &ContextModelParams,
    ho: &crate::heldout::HeldOut,
    kmax: usize,
    on_point: &mut dyn FnMut(&TracePoint),
) -> Result<Estimate> {
    let mut kept: Option<KeptWalk> = None;
    // Learned priors make a walk of their own: the start alpha alone.
    let alphas = if params.learn_priors { vec![params.alpha] } else { ho.alphas_or(params.alpha) };
    for alpha in alphas {
        let params = ContextModelParams { alpha, ..params.clone() };
        let (mut trace, mut models) = (vec![], vec![]);
        let points = crate::heldout::walk(corpus, &params, ho, kmax, |model, point| {
            let entropy = model.entropy();
            let score = Some(point.score);
            trace.push(TracePoint {
                contexts: model.contexts(),
                p_increment: None,
                score,
                entropy,
            });
            on_point(&trace[trace.len() - 1]);
            models.push(model.clone());
        })?;
        let top = points.iter().map(|p| p.score).fold(f64::NEG_INFINITY, f64::max);
        // Only the best walk's models so far are kept.
        if kept.as_ref().is_none_or(|k| top > k.0) {
            kept = Some((top, points, trace, models));
        }
    }
    let (_, points, trace, mut models) = kept.expect("HeldOut::alphas_or: one alpha at least");
    let chosen = ho.pick(&points).expect("a walk of one point at least");
    let model = models.swap_remove(chosen);
    Ok(Estimate { contexts: model.contexts(), trace, model })
}

/// [`estimate`] by a hierarchical Dirichlet process: one chain over the
/// corpus (`cinet_lda::hdp`, seeded by `params.seed`, eta = `params.beta`), its live contexts the
/// count, and its assignments the model handed on (at `params.alpha`).
/// The trace is the one point of the live count.
fn estimate_hdp(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    hp: &cinet_lda::hdp::HdpParams,
    on_point: &mut dyn FnMut(&TracePoint),
) -> Result<Estimate> {
    let hp = cinet_lda::hdp::HdpParams { seed: params.seed, eta: params.beta, ..hp.clone() };
    let hdp = cinet_lda::hdp::Hdp::fit(corpus, &hp)?;
    let lda = hdp.to_lda(corpus, params.alpha, params.seed)?;
    one_point(ContextModel::from_lda(lda, params)?, on_point)
}

/// The estimate of a batch decider that answers with one count: `model`,
/// and a trace of its one point.
fn one_point(model: ContextModel, on_point: &mut dyn FnMut(&TracePoint)) -> Result<Estimate> {
    let point = TracePoint {
        contexts: model.contexts(),
        p_increment: None,
        score: None,
        entropy: model.entropy(),
    };
    on_point(&point);
    Ok(Estimate { contexts: model.contexts(), trace: vec![point], model })
}

/// [`estimate`] by a count found elsewhere (an iRBM's hidden units, a
/// diBM's top layer, one pass over the scenes in order, seeded by
/// `params.seed`): the model handed on is an LDA fit at that many contexts
/// (`params.fit_sweeps` sweeps at `params.alpha`, `params.beta`), the count
/// held to 1..=`params.max_contexts`. The trace is its one point.
fn estimate_at_count(
    corpus: &cinet_lda::Corpus,
    params: ContextModelParams,
    count: usize,
    on_point: &mut dyn FnMut(&TracePoint),
) -> Result<Estimate> {
    params.check()?;
    let lp = cinet_lda::LdaParams {
        alpha: params.alpha,
        beta: params.beta,
        sweeps: params.fit_sweeps,
        seed: params.seed,
        threads: params.threads,
        ..cinet_lda::LdaParams::new(count.clamp(1, params.max_contexts))
    };
    let lda = cinet_lda::LdaModel::fit(corpus, &lp.check()?);
    one_point(ContextModel::from_lda(lda, params)?, on_point)
}

/// When the online loop asks its policy: after `warmup` scenes, at every
/// `every`-th scene, and, once the model has grown, only when it has taken
/// in `settle` (a share of the scenes it held when it grew, at least
/// `settle_min` scenes) since: the evidence for each new context is then
/// measured on a model that has absorbed the last one, and the loop cannot
/// add contexts on consecutive scenes off one piece of evidence.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `warmup` | 100 | no decision has evidence behind it on a handful of scenes |
/// | `every` | 1 | ask after every N-th scene |
/// | `settle` | 0.1 | after growing at n scenes, wait for 0.1 n more |
/// | `settle_min` | 10 | and for at least this many |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Scenes before the policy is first asked.
    pub warmup: usize,
    /// Ask after every N-th scene (N >= 1).
    pub every: usize,
    /// Share of the scenes held at the last growth to wait for after it.
    pub settle: f64,
    /// The least number of scenes to wait after a growth.
    pub settle_min: usize,
}

impl Default for Schedule {
    fn default() -> Self {
        Schedule { warmup: 100, every: 1, settle: 0.1, settle_min: 10 }
    }
}

impl Schedule {
    /// Checks the settings; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        if self.every == 0 {
            return Err(Error::param("decide-every", 0, "must be at least 1"));
        }
        if !(self.settle >= 0.0 && self.settle.is_finite()) {
            return Err(Error::param("settle", self.settle, "must be a finite share >= 0"));
        }
        Ok(())
    }

    /// Whether to ask the policy now that `model` holds its latest scene.
    pub fn asks(&self, model: &ContextModel) -> bool {
        let n = model.lda().scenes();
        let settled = model.grown_at().is_none_or(|g| {
            let wait = ((self.settle * g as f64).ceil() as usize).max(self.settle_min);
            n >= g + wait
        });
        n >= self.warmup && n.is_multiple_of(self.every.max(1)) && settled
    }
}

/// What one scene of the online loop did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Step {
    /// The scene's index in arrival order.
    pub scene: usize,
    /// Contexts after the decision.
    pub contexts: usize,
    /// The policy's p(add a context) after the update; `None` when not asked.
    pub p_increment: Option<f64>,
    /// The scene's most probable context after the decision.
    pub context: usize,
    /// System entropy after the decision (nats).
    pub entropy: f64,
    /// The scene's context distribution p(c|s) after the decision.
    pub theta: Vec<f64>,
    /// Whether a context was added at this scene.
    pub grew: bool,
    /// Whether a context was removed at this scene (a policy whose count fell).
    pub shed: bool,
}

/// The online loop's step with a [`Schedule`]: add the scene, ask the
/// policy if the schedule says so, grow when the policy says so.
pub fn scheduled_step<S: AsRef<str>>(
    model: &mut ContextModel,
    labels: &[S],
    policy: &mut dyn Policy,
    schedule: &Schedule,
) -> Step {
    let d = model.observe(labels);
    let ask = schedule.asks(model);
    decide(model, d, policy, ask)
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
    decide(model, d, policy, ask)
}

/// Asks the policy about scene `d` just added (if `ask`) and grows, or
/// sheds, on its word.
fn decide(model: &mut ContextModel, d: usize, policy: &mut dyn Policy, ask: bool) -> Step {
    let p = ask.then(|| policy.p_increment(model, Some(d)));
    let add = p.is_some_and(|p| !stops(p, policy.threshold()));
    let grew = add && model.grow();
    let shed = ask && !add && policy.shrinks(model) && model.shed();
    let theta = model.lda().theta(d);
    let context = cinet_lda::argmax(&theta);
    Step {
        scene: d,
        contexts: model.contexts(),
        p_increment: p,
        context,
        entropy: model.entropy(),
        theta,
        grew,
        shed,
    }
}

/// What [`settle`] did at the end of the online loop's input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settled {
    /// The scenes the last count was made on.
    pub scenes: usize,
    /// Contexts before.
    pub from: usize,
    /// Contexts after: the policy's count, within 1 and `max_contexts`.
    pub contexts: usize,
}

/// The end of the online loop's input: a policy that counts contexts (the
/// held-out one, [`Policy::settle`]) counts every scene the model holds,
/// and the model grows or sheds to that count there and then, each change
/// with its sweeps (the count's walk measured every context it adds after
/// the one before, in its own fold models). `None` for a policy that
/// decides scene by scene: the model is left as it is.
pub fn settle(model: &mut ContextModel, policy: &mut dyn Policy) -> Option<Settled> {
    let target = policy.settle(model)?;
    let from = model.contexts();
    while model.contexts() < target && model.grow() {}
    while model.contexts() > target.max(1) && model.shed() {}
    Some(Settled { scenes: model.lda().scenes(), from, contexts: model.contexts() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{FixedPolicy, Metric, Policy};
    use cinet_lda::synth;

    fn world(k: usize, seed: u64) -> synth::World {
        synth::sample_world(&synth::WorldParams { seed, ..synth::WorldParams::new(k, 300) })
            .unwrap()
    }

    #[test]
    fn estimate_with_a_fixed_policy_stops_at_k_and_sweeps_on_request() {
        let w = world(3, 1);
        let mut d = Decider::Policy(Box::new(FixedPolicy(3)));
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, None).unwrap();
        assert_eq!(e.contexts, 3);
        assert_eq!(
            e.trace.iter().map(|t| t.p_increment).collect::<Vec<_>>(),
            vec![Some(1.0), Some(1.0), Some(0.0)]
        );
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, Some(5)).unwrap();
        assert_eq!((e.contexts, e.trace.len(), e.model.contexts()), (3, 5, 3));
        // Entropy falls as the true contexts are found.
        assert!(e.trace[2].entropy < e.trace[0].entropy);
    }

    /// A fixed count that asks for budgeted fits, as a network trained on them does.
    struct Budgeted(usize);

    impl Policy for Budgeted {
        fn name(&self) -> String {
            "budgeted".into()
        }
        fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
            (model.contexts() < 2) as u8 as f64
        }
        fn fit_budget(&self) -> Option<usize> {
            Some(self.0)
        }
    }

    #[test]
    fn a_policy_that_asks_for_a_fit_budget_gets_fits_of_that_budget() {
        let w = world(2, 3);
        let tokens = w.corpus.tokens();
        let budget = 150 * tokens;
        let mut d = Decider::Policy(Box::new(Budgeted(budget)));
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, None).unwrap();
        assert_eq!(e.contexts, 2);
        let p = e.model.params();
        assert_eq!((p.fit_sweeps, p.grow_sweeps), (150, 150));
        // Without one, the model's own sweeps.
        let mut d = Decider::Policy(Box::new(FixedPolicy(2)));
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, None).unwrap();
        let (own, p) = (ContextModelParams::default(), e.model.params());
        assert_eq!((p.fit_sweeps, p.grow_sweeps), (own.fit_sweeps, own.grow_sweeps));
    }

    #[test]
    fn a_metric_walks_to_kmax_and_picks_its_best_score() {
        let w = world(4, 2);
        let mut d = Decider::Metric(Metric::Deveaud2014);
        let e = estimate(&w.corpus, ContextModelParams::default(), &mut d, Some(7)).unwrap();
        assert_eq!(e.trace.len(), 7);
        assert!(e.trace.iter().all(|t| t.p_increment.is_none() && t.score.is_some()));
        let scores: Vec<f64> = e.trace.iter().map(|t| t.score.unwrap()).collect();
        assert_eq!(e.contexts, cinet_lda::argmax(&scores) + 1);
        assert_eq!(e.model.contexts(), e.contexts);
        // Deveaud's answer on this world is 3 or 4 depending on the fits; the
        // count it finds on many worlds is measured by `cinet reproduce estimate`.
        assert!(e.contexts.abs_diff(4) <= 1, "{:?}", e.trace);
    }

    #[test]
    fn the_online_loop_adds_scenes_and_grows_on_demand() {
        let w = world(2, 3);
        let mut m = ContextModel::new(ContextModelParams::default()).unwrap();
        let mut policy = FixedPolicy(2);
        let labels = |s: &cinet_lda::Scene| -> Vec<String> {
            s.objects.iter().map(|&o| w.corpus.vocabulary().label(o).to_string()).collect()
        };
        let steps: Vec<Step> = w.corpus.scenes()[..30]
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
        let next = labels(&w.corpus.scenes()[30]);
        assert_eq!(
            step(&mut resumed, &next, &mut policy, true),
            step(&mut m, &next, &mut policy, true)
        );
    }

    #[test]
    fn the_schedule_waits_for_the_model_to_settle_after_each_growth() {
        let w = world(3, 4);
        let mut m = ContextModel::new(ContextModelParams::default()).unwrap();
        let mut policy = FixedPolicy(3);
        let schedule = Schedule { warmup: 5, every: 1, settle: 0.5, settle_min: 3 };
        let grew: Vec<usize> = w.corpus.scenes()[..20]
            .iter()
            .map(|s| {
                let labels: Vec<&str> =
                    s.objects.iter().map(|&o| w.corpus.vocabulary().label(o)).collect();
                scheduled_step(&mut m, &labels, &mut policy, &schedule)
            })
            .filter(|s| s.grew)
            .map(|s| s.scene + 1)
            .collect();
        // First at the warm-up (5 scenes), then 5 + max(3, 2.5) = 8.
        assert_eq!(grew, vec![5, 8]);
        assert_eq!(m.grown_at(), Some(8));
        let back = ContextModel::from_json(&m.to_json()).unwrap();
        assert_eq!(back.grown_at(), Some(8));
        assert!(Schedule { every: 0, ..schedule }.check().is_err());
    }
}
