//! Features of a fitted LDA state for the increment network: one vector per
//! context, contexts in a canonical order. [`ContextSummary`] holds what every
//! input design needs (it is what a training set stores); [`Design`] turns
//! it into the network's input. Fitting and growing models is elsewhere.
//!
//! Context order: by token count n_c, largest first, ties by context id.
//! Contexts are exchangeable, so one fixed order at training and run time
//! is what lets a one-directional network compare them (`../shared/docs/replication.md`: a
//! network trained on one order loses 10-20 points on another).

use cinet_lda::LdaModel;
use serde::{Deserialize, Serialize};

/// The input designs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Design {
    /// The paper's best: p(c_i|o_j) over the object slots; objects no scene
    /// uses get 0. Reveals how many objects the corpus uses.
    Pc,
    /// p(o_j|c_i) over the object slots; objects no scene uses get 0.
    Po,
    /// `Po` then `Pc`, concatenated (the paper's p_o ⊕ p_c).
    Both,
    /// p(c_i|o_j) with objects no scene uses given 1/k0, as seen objects with
    /// no evidence would be: the objects-seen count is hidden.
    PcMasked,
    /// Per-context statistics that depend on neither the vocabulary size nor
    /// the number of objects seen (see [`STATS`]).
    Stats,
}

/// Names of the per-context statistics of [`Design::Stats`], in order.
pub const STATS: [&str; 5] = [
    "split_gain", // nats per token gained by splitting the context in two (cinet_lda::split_test)
    "log_relative_size", // ln(n_c K / N)
    "relative_entropy", // H(phi_c) - mean_c' H(phi_c'), nats
    "max_cosine_to_others", // the largest cosine similarity of phi_c to another context's
    "dominant_share", // K x the share of scenes whose largest context is c
];

impl Design {
    /// Every design, in report order.
    pub const ALL: [Design; 5] =
        [Design::Pc, Design::Po, Design::Both, Design::PcMasked, Design::Stats];

    /// The name used on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Design::Pc => "pc",
            Design::Po => "po",
            Design::Both => "both",
            Design::PcMasked => "pc-masked",
            Design::Stats => "stats",
        }
    }

    /// The design called `name`.
    pub fn from_name(name: &str) -> Option<Design> {
        Design::ALL.into_iter().find(|d| d.name() == name)
    }

    /// Width of one time step's vector for `slots` object slots.
    pub fn width(self, slots: usize) -> usize {
        match self {
            Design::Pc | Design::Po | Design::PcMasked => slots,
            Design::Both => 2 * slots,
            Design::Stats => STATS.len(),
        }
    }
}

/// What the features of one fitted model are made from: the object-context
/// counts of the first `slots` object ids, context totals, and the
/// per-context statistics, contexts already in canonical order. Built by
/// [`ContextSummary::of`] or, checked, from its [`SummaryParts`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContextSummary(SummaryParts);

/// The parts of a [`ContextSummary`], as a dataset file stores them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryParts {
    /// Number of contexts k0.
    pub contexts: usize,
    /// Object slots of the p(c|o) / p(o|c) designs (the paper's 1000).
    pub slots: usize,
    /// The model's beta.
    pub beta: f32,
    /// The model's vocabulary size V (p(o|c) divides by n_c + V beta).
    pub vocabulary: usize,
    /// Object ids below `slots` with at least one token, ascending.
    pub seen: Vec<u32>,
    /// n_wc for each seen object, object-major (seen.len() x contexts).
    pub counts: Vec<u32>,
    /// n_c per context.
    pub totals: Vec<u32>,
    /// [`STATS`] per context, context-major (contexts x STATS.len()).
    pub stats: Vec<f32>,
}

impl TryFrom<SummaryParts> for ContextSummary {
    type Error = String;

    /// Checks that the parts fit together (lengths, ids ascending and below
    /// `slots`, at least one context), so [`ContextSummary::features`] cannot fail.
    fn try_from(p: SummaryParts) -> Result<Self, Self::Error> {
        let k = p.contexts;
        if k == 0 {
            return Err("no contexts".into());
        }
        if p.seen.iter().any(|&w| w as usize >= p.slots) || p.seen.windows(2).any(|w| w[0] >= w[1])
        {
            return Err("object ids out of order or range".into());
        }
        let lengths = [
            (p.counts.len(), p.seen.len().checked_mul(k)),
            (p.totals.len(), Some(k)),
            (p.stats.len(), k.checked_mul(STATS.len())),
        ];
        if lengths.iter().any(|&(got, want)| Some(got) != want) {
            return Err("counts, totals or statistics of the wrong length".into());
        }
        Ok(ContextSummary(p))
    }
}

impl ContextSummary {
    /// The parts, read-only.
    pub fn parts(&self) -> &SummaryParts {
        &self.0
    }

    /// Summarises `model`, given the split gain of each of its contexts
    /// (`LdaModel::split_tests`; run by the caller, who also grows by them).
    pub fn of(model: &LdaModel, slots: usize, gains: &[f64]) -> ContextSummary {
        Self::of_with_dominant(model, slots, gains, &dominant_counts(model))
    }

    /// [`ContextSummary::of`] with `dominant[c]`, the number of scenes whose
    /// most probable context is c, given (the context model keeps it
    /// current, so a step does not recount every scene).
    pub fn of_with_dominant(
        model: &LdaModel,
        slots: usize,
        gains: &[f64],
        dominant: &[usize],
    ) -> ContextSummary {
        let k = model.contexts();
        let order = canonical_order(model.context_counts());
        let stats_by_id = context_stats(model, gains, dominant);
        let mut seen = vec![];
        let mut counts = vec![];
        for w in 0..model.vocabulary().len().min(slots) {
            let row = model.object_counts(w as u32);
            if row.iter().any(|&n| n > 0) {
                seen.push(w as u32);
                counts.extend(order.iter().map(|&c| row[c]));
            }
        }
        ContextSummary(SummaryParts {
            contexts: k,
            slots,
            beta: model.beta() as f32,
            vocabulary: model.vocabulary().len(),
            seen,
            counts,
            totals: order.iter().map(|&c| model.context_counts()[c]).collect(),
            stats: order.iter().flat_map(|&c| stats_by_id[c]).collect(),
        })
    }

    /// The input sequence for `design`: `contexts` steps of
    /// `design.width(slots)` values, flattened step-major.
    pub fn features(&self, design: Design) -> Vec<f32> {
        let s = &self.0;
        let k = s.contexts;
        let width = design.width(s.slots);
        let mut x = vec![0.0f32; k * width];
        let unseen_pc = if design == Design::PcMasked { 1.0 / k as f32 } else { 0.0 };
        let (pc_at, po_at) = match design {
            Design::Pc | Design::PcMasked => (Some(0), None),
            Design::Po => (None, Some(0)),
            Design::Both => (Some(s.slots), Some(0)),
            Design::Stats => {
                x.copy_from_slice(&s.stats);
                return x;
            }
        };
        if let Some(off) = pc_at {
            for c in 0..k {
                x[c * width + off..c * width + off + s.slots].fill(unseen_pc);
            }
        }
        let vb = s.vocabulary as f32 * s.beta;
        for (i, &w) in s.seen.iter().enumerate() {
            let row = &s.counts[i * k..(i + 1) * k];
            let sum: f32 = row.iter().map(|&n| n as f32 + s.beta).sum();
            for c in 0..k {
                let n = row[c] as f32 + s.beta;
                if let Some(off) = pc_at {
                    x[c * width + off + w as usize] = n / sum;
                }
                if let Some(off) = po_at {
                    x[c * width + off + w as usize] = n / (s.totals[c] as f32 + vb);
                }
            }
        }
        x
    }
}

/// Context ids by n_c descending, ties by id.
pub fn canonical_order(totals: &[u32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..totals.len()).collect();
    order.sort_by(|&a, &b| totals[b].cmp(&totals[a]).then(a.cmp(&b)));
    order
}

/// [`STATS`] for each context, by context id.
/// For each context, the number of scenes whose most probable context it is.
pub fn dominant_counts(model: &LdaModel) -> Vec<usize> {
    let mut dominant = vec![0usize; model.contexts()];
    for c in model.scene_contexts() {
        dominant[c] += 1;
    }
    dominant
}

fn context_stats(model: &LdaModel, gains: &[f64], dominant: &[usize]) -> Vec<[f32; 5]> {
    let k = model.contexts();
    let entropy = model.context_entropies();
    let mean_h = entropy.iter().sum::<f64>() / k as f64;
    let cosines = model.context_cosines();
    let n = model.tokens().max(1) as f64;
    let d = model.scenes().max(1) as f64;
    (0..k)
        .map(|c| {
            let cos = (0..k).filter(|&o| o != c).map(|o| cosines[c][o]).fold(0.0, f64::max);
            let size = (model.context_counts()[c] as f64 * k as f64 / n).max(1e-6);
            [
                gains[c].clamp(-2.0, 5.0) as f32,
                size.ln() as f32,
                (entropy[c] - mean_h) as f32,
                cos as f32,
                (dominant[c] as f64 * k as f64 / d) as f32,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    pub(super) fn gains(m: &LdaModel, seed: u64) -> Vec<f64> {
        m.split_tests(seed).iter().map(|t| t.gain()).collect()
    }

    use super::*;
    use cinet_lda::{synth, LdaParams};

    fn summary(k0: usize) -> ContextSummary {
        let mut p = synth::WorldParams::new(3, 80);
        p.objects = 40;
        p.scene_size = synth::SceneSize::Fixed(20);
        let w = synth::sample_world(&p).unwrap();
        let m = LdaModel::fit(
            &w.corpus,
            &LdaParams { sweeps: 20, ..LdaParams::new(k0) }.check().unwrap(),
        );
        ContextSummary::of(&m, 50, &gains(&m, 1))
    }

    #[test]
    fn pc_columns_sum_to_one_on_seen_objects_and_unseen_slots_are_0_or_1_over_k() {
        let s = summary(3);
        for design in [Design::Pc, Design::PcMasked] {
            let x = s.features(design);
            assert_eq!(x.len(), 3 * 50);
            for w in 0..50 {
                let col: f32 = (0..3).map(|c| x[c * 50 + w]).sum();
                let seen = s.parts().seen.contains(&(w as u32));
                let want = if seen || design == Design::PcMasked { 1.0 } else { 0.0 };
                assert!((col - want).abs() < 1e-5, "{design:?} object {w}: {col}");
            }
        }
        // At k0 = 1 the masked design is all ones: nothing tells k = 1 from k > 1.
        assert!(summary(1).features(Design::PcMasked).iter().all(|&v| (v - 1.0).abs() < 1e-6));
    }

    #[test]
    fn po_rows_are_distributions_and_both_concatenates() {
        let s = summary(2);
        let po = s.features(Design::Po);
        for c in 0..2 {
            let row: f32 = po[c * 50..(c + 1) * 50].iter().sum();
            // Slots of unseen objects hold 0, not beta's share, so a row sums just below 1.
            assert!(row > 0.99 && row <= 1.0 + 1e-5, "{row}");
        }
        let both = s.features(Design::Both);
        let pc = s.features(Design::Pc);
        assert_eq!(&both[..50], &po[..50]);
        assert_eq!(&both[50..100], &pc[..50]);
        assert_eq!(s.features(Design::Stats).len(), 2 * STATS.len());
    }

    #[test]
    fn contexts_come_largest_first() {
        let s = summary(3);
        assert!(s.parts().totals.windows(2).all(|w| w[0] >= w[1]), "{:?}", s.parts().totals);
        assert_eq!(canonical_order(&[3, 9, 3, 10]), vec![3, 1, 0, 2]);
    }
}

#[cfg(test)]
mod invariance {
    use super::tests::gains;
    use super::*;
    use cinet_lda::{synth, Corpus, LdaParams, Vocabulary};

    /// The stats input (and so the default network) must not rest on how
    /// many objects the corpus uses or how large the vocabulary is: the same
    /// scenes over a vocabulary padded with 4,000 labels no scene uses give
    /// the same features and the same decision.
    #[test]
    fn stats_and_the_default_network_ignore_unused_vocabulary() {
        let w =
            synth::sample_world(&synth::WorldParams { seed: 9, ..synth::WorldParams::new(4, 300) })
                .unwrap();
        let mut padded = Corpus::from_parts(
            Vocabulary::from_labels(w.corpus.vocabulary().labels()),
            w.corpus.scenes().to_vec(),
        )
        .unwrap();
        for i in 0..4000 {
            padded.add_label(&format!("unused-{i}"));
        }
        let net = crate::net::default_net();
        for k0 in [1, 3, 4] {
            let p = LdaParams { sweeps: 60, seed: 2, ..LdaParams::new(k0) }.check().unwrap();
            let (a, b) = (LdaModel::fit(&w.corpus, &p), LdaModel::fit(&padded, &p));
            let (sa, sb) = (
                ContextSummary::of(&a, 1000, &gains(&a, 3)),
                ContextSummary::of(&b, 1000, &gains(&b, 3)),
            );
            let (fa, fb) = (sa.features(Design::Stats), sb.features(Design::Stats));
            // The fits differ a little (V enters n_c + V beta), so compare loosely.
            let gap = fa.iter().zip(&fb).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
            assert!(gap < 0.15, "k0 = {k0}: stats differ by {gap}: {fa:?} vs {fb:?}");
            let (pa, pb) = (net.p_increment(&sa), net.p_increment(&sb));
            assert_eq!(pa > 0.5, pb > 0.5, "k0 = {k0}: p {pa} vs {pb}");
            assert_eq!(pa > 0.5, k0 < 4, "k0 = {k0}: p {pa}");
        }
    }
}
