//! The `reproduce real` experiment: the number of contexts each policy
//! settles on in real detections, by `estimate` and by `run` over the same
//! scenes, how well its contexts match the data's categories (NMI, purity),
//! and how well a plain fixed-K LDA at that count predicts held-out objects
//! against every fixed K from 1 up (the yardstick that needs no
//! categories). With the paper's Figure 7 (the network's p of adding against
//! k0) and Figure 8 (system entropy as scenes arrive) on each set.
//!
//! With [`RealParams::reasoning`], also each policy's scene reasoning on a
//! held-out fifth of each set ([`reasoning`]).
//!
//! Owns the protocol and its report. Not for: reading the data files (the
//! CLI reads them and hands over labels and categories), nor the reasoning
//! protocol on SUN RGB-D's official split (`reproduce reasoning`).

use std::collections::BTreeMap;
use std::time::Instant;

use cinet::context_model::{ContextModel, ContextModelParams};
use cinet::heldout::{self, HeldOut};
use cinet::policy::{Counter, Decider, FixedPolicy, RecountPolicy};
use cinet::reasoning::{FoldInMethod, DEFAULT_STATES};
use cinet::{online, IncrementNet, PolicySpec, Reasoner, Schedule};
use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{Cleanup, Corpus, LdaModel};

use crate::machines::Machine;
use crate::{Progress, Result};

pub mod reasoning;
mod report;

pub use reasoning::{ReasoningRow, SetReasoning};
pub use report::{csv, figure, markdown, reasoning_csv, seeds_csv};

/// A scene's labels and category.
type LabeledScene = (Vec<String>, Option<String>);

/// One policy's `run`: (scenes seen, system entropy, contexts) after each scene.
pub type RunTrace = Vec<(usize, f64, usize)>;

/// One data set: each scene's labels and category.
#[derive(Debug, Clone, PartialEq)]
pub struct RealSet {
    /// Its name in the report (`ai2`, `sun8`, ...).
    pub name: String,
    /// Where it came from, for the report.
    pub source: String,
    /// Labels and category of each scene, in file order.
    pub scenes: Vec<LabeledScene>,
}

impl RealSet {
    /// The `types` largest categories of `scenes` (ties by name), `each`
    /// scenes of each drawn at random (all of a smaller one; `usize::MAX`:
    /// every scene), shuffled: the paper's kind of subset. Scenes without a
    /// category are left out.
    pub fn subset(name: &str, from: &RealSet, types: usize, each: usize, seed: u64) -> RealSet {
        let mut by: BTreeMap<&str, Vec<&LabeledScene>> = BTreeMap::new();
        for s in &from.scenes {
            if let Some(c) = s.1.as_deref().filter(|c| !c.is_empty()) {
                by.entry(c).or_default().push(s);
            }
        }
        let mut order: Vec<&str> = by.keys().copied().collect();
        order.sort_by_key(|c| (std::cmp::Reverse(by[c].len()), *c));
        let mut rng = Rng::new(derive_seed(seed, (types * 1000).saturating_add(each) as u64));
        let mut picked = vec![];
        for c in order.into_iter().take(types) {
            let mut group = by[c].clone();
            rng.shuffle(&mut group);
            picked.extend(group.into_iter().take(each).cloned());
        }
        rng.shuffle(&mut picked);
        let source = if each == usize::MAX {
            format!(
                "{}: every scene of the {types} largest categories, shuffled with seed {seed}",
                from.source
            )
        } else {
            format!(
                "{}: the {types} largest categories, {each} scenes each drawn with seed {seed}",
                from.source
            )
        };
        RealSet { name: name.into(), source, scenes: picked }
    }
}

/// Settings of the experiment.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `policies` | heldout, cinet, rule-split, metric:deveaud2014, hdp, irbm, dibm (the CLI's) | the policies compared (metrics and the Boltzmann machines have no `run`; the machines' one pass is drawn in Figure 8) |
/// | `min_scenes` | 3 | objects kept if seen in at least this many scenes of the set |
/// | `fixed_kmax` | 40 | the yardstick's fixed K = 1..40 |
/// | `fig7_kmax` | 30 | Figure 7's k0 = 1..30 |
/// | `heldout` | `HeldOut::default()` | the held-out criterion's settings, for its policy and the yardstick |
/// | `schedule` | `Schedule::default()` | when `run` asks its policy |
/// | `seed` | 0 | every fit follows from it |
/// | `seeds` | 1 | each policy and fixed K also fitted from seeds `seed + 1 ..`, up to this many in all, for the spread of counts and NMI |
/// | `reasoning` | on (the CLI's) | each policy's scene reasoning on a held-out fifth of each set ([`reasoning`]) |
#[derive(Debug, Clone)]
pub struct RealParams {
    /// The data sets.
    pub sets: Vec<RealSet>,
    /// Policy names, as `--policy` takes them.
    pub policies: Vec<String>,
    /// The network of the `cinet` policy and of Figure 7.
    pub net: IncrementNet,
    /// Objects seen in fewer scenes are removed.
    pub min_scenes: usize,
    /// The yardstick's largest K.
    pub fixed_kmax: usize,
    /// Figure 7's largest k0.
    pub fig7_kmax: usize,
    /// The held-out criterion's settings.
    pub heldout: HeldOut,
    /// `run`'s schedule.
    pub schedule: Schedule,
    /// Seed of every fit.
    pub seed: u64,
    /// Seeds of each policy's fits, from `seed` on (at least 1).
    pub seeds: usize,
    /// Measure each policy's scene reasoning on a held-out fifth of each set.
    pub reasoning: bool,
}

/// One policy (or fixed K) on one set.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The policy, or `fixed:K alpha A`.
    pub policy: String,
    /// The alpha of its model (at the first seed).
    pub alpha: f64,
    /// The fixed-K yardstick's score at the first seed's count.
    pub heldout: f64,
    /// Seconds of `estimate` and of `run` (at the first seed; fixed K: the mean).
    pub seconds: (f64, Option<f64>),
    /// The fits from every seed of [`RealParams::seeds`], from `seed` on:
    /// at least one, the first being the row's own ([`Row::first`]).
    pub seeds: Vec<SeedFit>,
}

impl Row {
    /// The fit from the first seed, the one the main table shows.
    pub fn first(&self) -> &SeedFit {
        &self.seeds[0]
    }
}

/// One policy's (or fixed K's) fits from one seed.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedFit {
    /// The seed of every fit.
    pub seed: u64,
    /// The count `estimate` settled on.
    pub estimate: usize,
    /// The count `run` settled on over the scenes in file order (`None`: a metric, no `run`).
    pub run: Option<usize>,
    /// `run`'s count before the end of its input, where a policy that counts
    /// (the held-out one) counts every scene once more (`online::settle`).
    pub run_stream: Option<usize>,
    /// NMI of the scenes' most probable contexts with the categories, by
    /// the model's state (the argmax of each scene's context counts).
    pub nmi: f64,
    /// Purity of the same.
    pub purity: f64,
    /// NMI of each scene's context as `cinet infer` answers it (fold-in over
    /// the contexts averaged over [`DEFAULT_STATES`] states).
    pub nmi_infer: f64,
}

/// What one set gave.
#[derive(Debug, Clone, PartialEq)]
pub struct SetReport {
    /// The set's name and source.
    pub name: String,
    /// Where it came from.
    pub source: String,
    /// Scenes, categories and objects kept.
    pub scenes: usize,
    /// Distinct categories.
    pub categories: usize,
    /// Objects kept by the clean-up (and removed).
    pub objects: (usize, usize),
    /// One row per policy, then the fixed-K rows.
    pub rows: Vec<Row>,
    /// The yardstick's alpha (the held-out criterion's choice, else 0.1).
    pub yard_alpha: f64,
    /// The yardstick: held-out log-likelihood per object of fixed K = 1..fixed_kmax.
    pub yard: Vec<(usize, f64)>,
    /// Figure 7: the network's p of adding at k0 = 1..fig7_kmax.
    pub fig7: Vec<(usize, f64)>,
    /// Figure 8: each policy's (scene, entropy, contexts) as `run` took the scenes in.
    pub fig8: Vec<(String, RunTrace)>,
    /// Scene reasoning on a held-out fifth of the set, if asked for.
    pub reasoning: Option<SetReasoning>,
}

impl SetReport {
    /// The best fixed K of the yardstick and its score.
    pub fn best_fixed(&self) -> (usize, f64) {
        self.yard.iter().copied().fold((0, f64::NEG_INFINITY), |b, p| if p.1 > b.1 { p } else { b })
    }

    /// How far `score` falls short of the best fixed K's, in percent of its magnitude.
    pub fn gap(&self, score: f64) -> f64 {
        let best = self.best_fixed().1;
        100.0 * (best - score) / best.abs()
    }
}

/// Runs the experiment on every set, in order.
///
/// # Errors
/// A set with fewer scenes than the held-out folds, a policy that does not
/// parse, or settings out of range.
pub fn run(p: &RealParams, progress: Progress) -> Result<Vec<SetReport>> {
    p.sets.iter().map(|set| run_set(set, p, progress)).collect()
}

fn run_set(set: &RealSet, p: &RealParams, progress: Progress) -> Result<SetReport> {
    let mut raw = Corpus::new();
    for (labels, c) in &set.scenes {
        raw.push_labels(labels, c.clone().filter(|c| !c.is_empty()));
    }
    let (corpus, cleanup) = raw.cleaned(&Cleanup { min_scenes: p.min_scenes, drop: vec![] });
    let cats: Vec<Option<String>> = corpus.scenes().iter().map(|s| s.category.clone()).collect();
    let categories = cats.iter().flatten().collect::<std::collections::BTreeSet<_>>().len();
    let labels: Vec<Vec<String>> = corpus
        .scenes()
        .iter()
        .map(|s| s.objects.iter().map(|&o| corpus.vocabulary().label(o).to_owned()).collect())
        .collect();
    let data = SetData { corpus: &corpus, cats: &cats, labels: &labels };
    let base = ContextModelParams { seed: p.seed, ..ContextModelParams::default() };
    let seeds: Vec<u64> = (0..p.seeds.max(1) as u64).map(|i| p.seed.wrapping_add(i)).collect();
    progress(&format!("{}: {} scenes, {categories} categories", set.name, corpus.len()));
    let mut rows = vec![];
    let mut fig8 = vec![];
    let mut yard_alpha = 0.1;
    for name in &p.policies {
        let spec: PolicySpec = name.parse()?;
        let mut fits = vec![];
        let mut first = None;
        for &seed in &seeds {
            let PolicyFit { fit, alpha, seconds, trace, held_out } =
                policy_fit(&data, p, &spec, name, seed)?;
            progress(&format!(
                "{}: {name}, seed {seed}: estimate {} (alpha {alpha}), run {}",
                set.name,
                fit.estimate,
                fit.run.map_or("-".into(), |k| k.to_string())
            ));
            if first.is_none() {
                if let Some(t) = trace {
                    fig8.push((name.clone(), t));
                }
                first = Some((alpha, seconds));
                if held_out {
                    yard_alpha = alpha;
                }
            }
            fits.push(fit);
        }
        let (alpha, seconds) = first.expect("at least one seed");
        rows.push(Row { policy: name.clone(), alpha, heldout: f64::NAN, seconds, seeds: fits });
    }
    let k = categories.max(1);
    for alpha in [0.9, yard_alpha] {
        let mut fits = vec![];
        let t = Instant::now();
        for &seed in &seeds {
            let params = ContextModelParams { alpha, seed, ..base.clone() };
            let mut d = Decider::Policy(Box::new(FixedPolicy(k)));
            let e = online::estimate(&corpus, params, &mut d, None)?;
            let (nmi, purity, nmi_infer) = data.agreement(e.model.lda(), seed);
            let (run, run_stream) = (None, None);
            fits.push(SeedFit { seed, estimate: k, run, run_stream, nmi, purity, nmi_infer });
        }
        let seconds = (t.elapsed().as_secs_f64() / seeds.len() as f64, None);
        let policy = format!("fixed:{k} alpha {alpha}");
        rows.push(Row { policy, alpha, heldout: f64::NAN, seconds, seeds: fits });
        if yard_alpha == 0.9 {
            break;
        }
    }
    // The yardstick at the held-out criterion's alpha, plus any count past its range.
    let yard_params = ContextModelParams { alpha: yard_alpha, ..base.clone() };
    let mut ks: Vec<usize> = (1..=p.fixed_kmax).collect();
    ks.extend(rows.iter().map(|r| r.first().estimate).filter(|&k| k > p.fixed_kmax));
    ks.sort_unstable();
    ks.dedup();
    let t = Instant::now();
    let points = heldout::fixed(&corpus, &yard_params, &p.heldout, &ks)?;
    progress(&format!("{}: the fixed-K yardstick in {:.0} s", set.name, t.elapsed().as_secs_f64()));
    let score: BTreeMap<usize, f64> = points.iter().map(|q| (q.contexts, q.score)).collect();
    for r in &mut rows {
        r.heldout = score[&r.first().estimate];
    }
    let yard = points.iter().filter(|q| q.contexts <= p.fixed_kmax).map(|q| (q.contexts, q.score));
    // Figure 7: the network asked at every k0 of one growing model.
    let mut d = PolicySpec::Cinet.build(Some(p.net.clone()), 0.5)?;
    let e = online::estimate(&corpus, base.clone(), &mut d, Some(p.fig7_kmax))?;
    let fig7 = e.trace.iter().filter_map(|t| Some((t.contexts, t.p_increment?))).collect();
    let mut report = SetReport {
        name: set.name.clone(),
        source: set.source.clone(),
        scenes: corpus.len(),
        categories,
        objects: (cleanup.objects, cleanup.rare_objects),
        rows,
        yard_alpha,
        yard: yard.collect(),
        fig7,
        fig8,
        reasoning: None,
    };
    if p.reasoning {
        let t = Instant::now();
        let best = report.best_fixed().0;
        report.reasoning = Some(reasoning::reasoning(&corpus, p, best, yard_alpha)?);
        progress(&format!("{}: scene reasoning in {:.0} s", set.name, t.elapsed().as_secs_f64()));
    }
    Ok(report)
}

/// A set's cleaned corpus, each scene's category and labels.
struct SetData<'a> {
    corpus: &'a Corpus,
    cats: &'a [Option<String>],
    labels: &'a [Vec<String>],
}

impl SetData<'_> {
    /// NMI and purity of `lda`'s scenes by its state, and NMI by `cinet infer`.
    fn agreement(&self, lda: &LdaModel, seed: u64) -> (f64, f64, f64) {
        let (nmi, purity) = agreement(&lda.scene_contexts(), self.cats);
        let r = Reasoner::averaged(lda, DEFAULT_STATES, FoldInMethod::default());
        let inferred: Vec<usize> = (self.labels.iter().enumerate())
            .map(|(i, l)| cinet_lda::argmax(&r.context(l, derive_seed(seed, i as u64)).theta))
            .collect();
        (nmi, purity, agreement(&inferred, self.cats).0)
    }
}

/// What [`policy_fit`] gave.
struct PolicyFit {
    fit: SeedFit,
    /// The alpha `estimate` chose.
    alpha: f64,
    /// Seconds of `estimate` and of `run`.
    seconds: (f64, Option<f64>),
    /// `run`'s trace (or a Boltzmann machine's pass) for Figure 8.
    trace: Option<RunTrace>,
    /// Whether the policy is the held-out criterion.
    held_out: bool,
}

/// One policy's `estimate` and `run` from `seed`.
fn policy_fit(
    data: &SetData,
    p: &RealParams,
    spec: &PolicySpec,
    name: &str,
    seed: u64,
) -> Result<PolicyFit> {
    let corpus = data.corpus;
    let base = ContextModelParams { seed, ..ContextModelParams::default() };
    let mut decider = spec.build(Some(p.net.clone()), 0.5)?;
    if let Decider::HeldOut(ho) = &mut decider {
        *ho = HeldOut { alphas: ho.alphas.clone(), ..p.heldout.clone() };
    }
    let held_out = matches!(decider, Decider::HeldOut(_));
    let t = Instant::now();
    let e = online::estimate(corpus, base.clone(), &mut decider, None)?;
    let est_seconds = t.elapsed().as_secs_f64();
    let alpha = e.model.params().alpha;
    let (nmi, purity, nmi_infer) = data.agreement(e.model.lda(), seed);
    // `run` over the same scenes from an empty model, with the alpha `estimate` chose.
    let online_policy: Option<Box<dyn cinet::Policy>> =
        match spec.build(Some(p.net.clone()), 0.5)? {
            Decider::Policy(policy) => Some(policy),
            Decider::HeldOut(_) => {
                Some(Box::new(RecountPolicy::new(Counter::HeldOut(p.heldout.clone()))))
            }
            Decider::Hdp(hp) => Some(Box::new(RecountPolicy::new(Counter::Hdp(hp)))),
            Decider::Metric(_) | Decider::Irbm(_) | Decider::Dibm(_) => None,
        };
    let ((run, run_stream), run_seconds, trace) = match online_policy {
        Some(mut policy) => {
            let t = Instant::now();
            let mut m = ContextModel::new(ContextModelParams { alpha, ..base })?;
            let steps: RunTrace = data
                .labels
                .iter()
                .map(|l| {
                    let s = online::scheduled_step(&mut m, l, policy.as_mut(), &p.schedule);
                    (s.scene + 1, s.entropy, s.contexts)
                })
                .collect();
            let stream = m.contexts();
            online::settle(&mut m, policy.as_mut());
            ((Some(m.contexts()), Some(stream)), Some(t.elapsed().as_secs_f64()), Some(steps))
        }
        None => {
            // The Boltzmann machines take the scenes one at a time too:
            // their line joins Figure 8 (their count is estimate's pass).
            let trace = match Machine::named(name) {
                Some(machine) => {
                    let ids: Vec<&[u32]> =
                        corpus.scenes().iter().map(|s| s.objects.as_slice()).collect();
                    let every = (ids.len() / 100).max(10);
                    let line = machine.line(&ids, every, seed)?;
                    Some(line.iter().map(|p| (p.scene + 1, p.entropy, p.contexts)).collect())
                }
                None => None,
            };
            ((None, None), None, trace)
        }
    };
    let fit = SeedFit { seed, estimate: e.contexts, run, run_stream, nmi, purity, nmi_infer };
    Ok(PolicyFit { fit, alpha, seconds: (est_seconds, run_seconds), trace, held_out })
}

/// NMI (arithmetic normalisation) and purity of `assigned` against the
/// categories, over the scenes that have one; (0, 0) without any.
pub fn agreement(assigned: &[usize], categories: &[Option<String>]) -> (f64, f64) {
    let pairs: Vec<(usize, &str)> =
        assigned.iter().zip(categories).filter_map(|(&a, c)| Some((a, c.as_deref()?))).collect();
    let n = pairs.len() as f64;
    if pairs.is_empty() {
        return (0.0, 0.0);
    }
    let mut joint: BTreeMap<(usize, &str), f64> = BTreeMap::new();
    let (mut a, mut b): (BTreeMap<usize, f64>, BTreeMap<&str, f64>) = Default::default();
    for &(x, c) in &pairs {
        *joint.entry((x, c)).or_default() += 1.0;
        *a.entry(x).or_default() += 1.0;
        *b.entry(c).or_default() += 1.0;
    }
    let mi: f64 = joint.iter().map(|(&(x, c), &m)| m / n * (m * n / (a[&x] * b[c])).ln()).sum();
    let h = |m: &dyn Fn() -> Vec<f64>| -> f64 {
        -m().iter().map(|&v| v / n * (v / n).ln()).sum::<f64>()
    };
    let (ha, hb) = (h(&|| a.values().copied().collect()), h(&|| b.values().copied().collect()));
    let nmi = if ha + hb > 0.0 { 2.0 * mi / (ha + hb) } else { 0.0 };
    let mut best: BTreeMap<usize, f64> = BTreeMap::new();
    for (&(x, _), &m) in &joint {
        let e = best.entry(x).or_default();
        *e = e.max(m);
    }
    (nmi, best.values().sum::<f64>() / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nmi_and_purity_of_a_perfect_and_of_a_useless_partition() {
        let cats: Vec<Option<String>> =
            ["a", "a", "b", "b"].iter().map(|c| Some(c.to_string())).collect();
        let (nmi, purity) = agreement(&[3, 3, 1, 1], &cats);
        assert!((nmi - 1.0).abs() < 1e-12 && (purity - 1.0).abs() < 1e-12);
        let (nmi, purity) = agreement(&[0, 0, 0, 0], &cats);
        assert_eq!((nmi, purity), (0.0, 0.5));
        // Scenes without a category are left out.
        let mut some = cats.clone();
        some.push(None);
        assert_eq!(agreement(&[3, 3, 1, 1, 3], &some), agreement(&[3, 3, 1, 1], &cats));
    }

    #[test]
    fn a_subset_takes_the_largest_categories_evenly() {
        let s = |c: &str| (vec!["x".to_string()], Some(c.to_string()));
        let mut scenes: Vec<_> = (0..10).map(|_| s("big")).collect();
        scenes.extend((0..6).map(|_| s("mid")));
        scenes.extend((0..2).map(|_| s("small")));
        scenes.push((vec!["y".into()], None));
        let all = RealSet { name: "all".into(), source: "test".into(), scenes };
        let sub = RealSet::subset("two", &all, 2, 4, 7);
        assert_eq!(sub.scenes.len(), 8);
        let big = sub.scenes.iter().filter(|s| s.1.as_deref() == Some("big")).count();
        assert_eq!(big, 4);
        assert_eq!(sub, RealSet::subset("two", &all, 2, 4, 7));
        // Every scene of the two largest, none of the third or uncategorised.
        let every = RealSet::subset("two", &all, 2, usize::MAX, 7);
        assert_eq!(every.scenes.len(), 16);
        assert!(every.scenes.iter().all(|s| matches!(s.1.as_deref(), Some("big" | "mid"))));
        assert!(every.source.contains("every scene of the 2 largest"), "{}", every.source);
    }
}
