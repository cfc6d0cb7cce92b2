//! The paper's system entropy for a Boltzmann machine, so that the iRBM and
//! the diBM can sit in Figures 5 and 8 beside the LDA policies:
//! H = 0.9 H(o|c) + 0.1 H(c|s), as `cinet`'s `ContextModel::entropy`.
//!
//! A machine has no p(o|c) of its own; here a context's objects are the
//! visible activations with that unit alone on (for a diBM, passed down the
//! stack from its top layer), normalised over the objects, and p(c|s) the
//! hidden activations normalised over the units (`../shared/docs/baselines.md`,
//! section 3). p(c) is the mean of p(c|s) over the scenes. Not for:
//! deciding anything; the machines' growth rules do not read it.

use crate::{Dibm, Irbm, Rbm};

/// The weight of H(o|c) in the system entropy (the paper's rho).
const RHO: f64 = 0.9;

/// −Σ p log p of a distribution (natural log; zeros add nothing).
fn entropy(p: &[f64]) -> f64 {
    -p.iter().filter(|&&x| x > 0.0).map(|x| x * x.ln()).sum::<f64>()
}

/// `x` normalised to sum to one (uniform where it sums to zero).
fn normalise(x: Vec<f64>) -> Vec<f64> {
    let total: f64 = x.iter().sum();
    if total > 0.0 {
        x.into_iter().map(|v| v / total).collect()
    } else {
        let n = x.len().max(1) as f64;
        vec![1.0 / n; x.len()]
    }
}

/// H from each context's p(o|c) and each scene's p(c|s); 0 with no contexts
/// or no scenes.
fn system(p_objects: &[Vec<f64>], p_contexts: &[Vec<f64>]) -> f64 {
    let k = p_objects.len();
    if k == 0 || p_contexts.is_empty() {
        return 0.0;
    }
    let n = p_contexts.len() as f64;
    let mut pc = vec![0.0; k];
    for s in p_contexts {
        for (a, b) in pc.iter_mut().zip(s) {
            *a += b / n;
        }
    }
    let hoc: f64 = p_objects.iter().zip(&pc).map(|(po, w)| w * entropy(po)).sum();
    let hcs = p_contexts.iter().map(|s| entropy(s)).sum::<f64>() / n;
    RHO * hoc + (1.0 - RHO) * hcs
}

/// Unit `c` of `rbm` alone on.
fn one_hot(rbm: &Rbm, c: usize) -> Vec<f64> {
    let mut h = vec![0.0; rbm.hidden()];
    h[c] = 1.0;
    h
}

impl Irbm {
    /// p(o | c): the visible activations with unit `c` alone on, normalised.
    pub fn p_objects_given_context(&self, c: usize) -> Vec<f64> {
        normalise(self.rbm().visible_probs(&one_hot(self.rbm(), c)))
    }

    /// The system entropy over `scenes` (object ids).
    pub fn system_entropy(&self, scenes: &[&[u32]]) -> f64 {
        let po: Vec<_> = (0..self.hidden()).map(|c| self.p_objects_given_context(c)).collect();
        let pc: Vec<_> = scenes.iter().map(|s| self.p_contexts_scene(s)).collect();
        system(&po, &pc)
    }
}

impl Dibm {
    /// p(o | c) of top-layer unit `c`: its activations passed down the
    /// stack (each layer's visible probabilities given the one above), normalised.
    pub fn p_objects_given_context(&self, c: usize) -> Vec<f64> {
        let layers = self.layers();
        let top = layers.last().expect("one layer at least").rbm();
        let mut h = one_hot(top, c);
        for layer in layers.iter().rev() {
            h = layer.rbm().visible_probs(&h);
        }
        normalise(h)
    }

    /// The system entropy over `scenes` (object ids), with the top layer's contexts.
    pub fn system_entropy(&self, scenes: &[&[u32]]) -> f64 {
        let top = self.sizes().last().copied().unwrap_or(0);
        let po: Vec<_> = (0..top).map(|c| self.p_objects_given_context(c)).collect();
        let pc: Vec<_> = scenes.iter().map(|s| self.p_contexts_scene(s)).collect();
        system(&po, &pc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_system_entropy_weighs_the_contexts_objects_and_the_scenes_mixes() {
        // Two contexts, each even over two objects (ln 2); one scene sure of
        // its context, one split evenly (ln 2): H(c|s) = ln 2 / 2.
        let po = vec![vec![0.5, 0.5, 0.0], vec![0.0, 0.5, 0.5]];
        let pc = vec![vec![1.0, 0.0], vec![0.5, 0.5]];
        let ln2 = 2f64.ln();
        assert!((system(&po, &pc) - (0.9 * ln2 + 0.1 * ln2 / 2.0)).abs() < 1e-12);
        assert_eq!(system(&[], &pc), 0.0);
        assert_eq!(normalise(vec![0.0, 0.0]), vec![0.5, 0.5]);
    }

    #[test]
    fn a_machine_that_grew_has_an_entropy_and_its_contexts_are_distributions() {
        let mut m = Irbm::new(crate::IrbmParams { warmup: 5, ..Default::default() }).unwrap();
        let scenes: Vec<Vec<u32>> =
            (0..60).map(|i| if i % 2 == 0 { vec![0, 1, 2] } else { vec![3, 4, 5] }).collect();
        for s in &scenes {
            m.observe_scene(s).unwrap();
        }
        assert!(m.hidden() >= 1);
        let refs: Vec<&[u32]> = scenes.iter().map(|s| s.as_slice()).collect();
        let h = m.system_entropy(&refs);
        assert!(h > 0.0 && h.is_finite(), "{h}");
        let po = m.p_objects_given_context(0);
        assert_eq!(po.len(), 6);
        assert!((po.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let mut d = Dibm::new(Default::default()).unwrap();
        for s in &scenes {
            d.observe_scene(s).unwrap();
        }
        let hd = d.system_entropy(&refs);
        assert!(hd >= 0.0 && hd.is_finite(), "{hd}");
    }
}
