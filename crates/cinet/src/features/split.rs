//! The split test: does a fitted context hide two? For the tokens assigned
//! to context c, compare the collapsed evidence of one context against a
//! two-context LDA fitted to those tokens alone (scenes kept apart).
//!
//! gain = [ln p(w, z₂ | α, β) − ln p(w | one context, β)] / n_c, in nats per token,
//! where ln p(w, z) = ln p(w | z, β) + ln p(z | α) (Griffiths & Steyvers 2004,
//! both Dirichlet-multinomial marginals). The Dirichlet marginals carry their
//! own Occam penalty, so a context of one true kind scores near or below
//! zero and a merge of two kinds scores clearly above. It depends on neither
//! the vocabulary size nor the number of contexts: it is a per-context,
//! per-token quantity, meant to carry over from synthetic to real scenes.

use cinet_lda::rng::{derive_seed, Rng};
use cinet_lda::{Corpus, LdaModel, LdaParams, Scene, Vocabulary};

/// Sweeps of the two-context sub-fit.
pub const SPLIT_SWEEPS: usize = 30;

/// At most this many of the context's tokens enter the test, taken scene by
/// scene in a seeded random order. The cap keeps the test's cost flat as a
/// corpus grows (the online loop runs it every step), and makes the gain a
/// quantity of one sample size, whatever the corpus size, in training and
/// at run time alike.
pub const SPLIT_MAX_TOKENS: usize = 3000;

/// The split gain of every context of `model`, in context-id order.
pub fn split_gains(model: &LdaModel, seed: u64) -> Vec<f64> {
    (0..model.contexts()).map(|c| split_gain(model, c, derive_seed(seed, c as u64))).collect()
}

/// The split gain of context `c` (see the module docs). A context with
/// fewer than two tokens gains nothing: 0.
pub fn split_gain(model: &LdaModel, c: usize, seed: u64) -> f64 {
    let sub = tokens_of(model, c, SPLIT_MAX_TOKENS, seed);
    let n = sub.tokens();
    if n < 2 {
        return 0.0;
    }
    let (alpha, beta) = (model.alpha(), model.beta());
    let params = LdaParams { alpha, beta, sweeps: SPLIT_SWEEPS, seed, ..LdaParams::new(2) }
        .check()
        .expect("valid: copied from a fitted model");
    let one =
        LdaModel::init(&sub, &LdaParams { contexts: 1, ..(*params).clone() }.check().unwrap());
    let two = LdaModel::fit(&sub, &params);
    let gain = two.log_likelihood() + log_p_z(&two) - one.log_likelihood();
    gain / n as f64
}

/// The scenes' tokens assigned to context `c`, as a corpus over the objects
/// they use (scenes with none dropped; they carry no evidence): whole scenes
/// in a seeded random order until `cap` tokens are in.
fn tokens_of(model: &LdaModel, c: usize, cap: usize, seed: u64) -> Corpus {
    let mut remap = vec![u32::MAX; model.vocabulary().len()];
    let mut vocabulary = Vocabulary::new();
    let mut scenes = vec![];
    let mut order: Vec<usize> = (0..model.scenes()).collect();
    let mut rng = Rng::new(seed ^ 0xC0FF_EE00);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let mut taken = 0;
    for d in order {
        if taken >= cap {
            break;
        }
        let objects: Vec<u32> = model
            .scene_objects(d)
            .iter()
            .zip(model.assignments(d))
            .filter(|&(_, &z)| z as usize == c)
            .map(|(&w, _)| {
                if remap[w as usize] == u32::MAX {
                    remap[w as usize] = vocabulary.insert(model.vocabulary().label(w));
                }
                remap[w as usize]
            })
            .collect();
        if !objects.is_empty() {
            taken += objects.len();
            scenes.push(Scene { objects, category: None });
        }
    }
    Corpus { vocabulary, scenes }
}

/// ln p(z | α): Σ_d [lnΓ(Kα) − K lnΓ(α) + Σ_k lnΓ(n_dk + α) − lnΓ(n_d + Kα)].
fn log_p_z(m: &LdaModel) -> f64 {
    let (k, a) = (m.contexts() as f64, m.alpha());
    let lg = libm::lgamma;
    let mut s = 0.0;
    for d in 0..m.scenes() {
        let row = m.scene_counts(d);
        let n: u32 = row.iter().sum();
        s += lg(k * a) - k * lg(a) - lg(n as f64 + k * a);
        s += row.iter().map(|&x| lg(x as f64 + a)).sum::<f64>();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::{synth, NewContext};

    #[test]
    fn a_merged_context_gains_from_a_split_and_a_pure_one_does_not() {
        let world =
            synth::sample_world(&synth::WorldParams { seed: 2, ..synth::WorldParams::new(3, 300) })
                .unwrap();
        let fit = |k: usize| {
            let p = LdaParams { sweeps: 100, seed: 1, ..LdaParams::new(k) }.check().unwrap();
            LdaModel::fit(&world.corpus, &p)
        };
        let right = split_gains(&fit(3), 5);
        let under = split_gains(&fit(2), 5);
        let max = |g: &[f64]| g.iter().copied().fold(f64::MIN, f64::max);
        eprintln!("right {right:?} under {under:?}");
        assert!(max(&under) > max(&right) + 0.2, "merged {under:?} vs pure {right:?}");
        assert!(max(&under) > 0.0, "a merge of two contexts gains: {under:?}");
        // Growing the two-context model by one makes every context pure again.
        let mut grown = fit(2);
        grown.add_context(NewContext::WorstExplained { share: 1.0 / 3.0 });
        grown.run_sweeps(50);
        let after = split_gains(&grown, 5);
        eprintln!("after {after:?}");
        assert!(max(&after) < max(&under) - 0.2, "{after:?}");
    }
}
