//! The deep incremental Boltzmann machine: a stack of [`Irbm`]s, each over
//! the hidden probabilities of the one below, with a layer added on top
//! once the top one has stopped growing. Greedy and DBN-style, as
//! baselines.md section 3 advises: a layer never feeds back to the ones
//! below (a true DBM would need mean-field inference and persistent CD).

use cinet_lda::rng::derive_seed;
use cinet_lda::Corpus;

use crate::irbm::{normalised, Irbm, IrbmParams};
use crate::{Error, Result};

/// Settings of a [`Dibm`].
///
/// | name | default | purpose | range |
/// |---|---|---|---|
/// | `lower` | [`IrbmParams::default`] | the first layer, over object presence | as there |
/// | `upper` | `lower` with `min_error` 0.1, `visible_bias` 0 | every layer above, over probabilities (errors are smaller there, and its inputs are not sparse) | as there |
/// | `window` | 100 | add a layer once the top one has not grown for this many scenes | >= 1 |
/// | `layer_cap` | 30 | or once it has this many units (it then stops growing) | >= 1 |
/// | `max_layers` | 2 | never more layers (the spec's target: categories above sub-categories) | 1..=16 |
///
/// \[I\] The top layer needs two units at least before a layer goes over it
/// (a layer over one unit could only copy it), and a layer never has more
/// units than the one below, since it is to group them: uncapped, the
/// second layer over 3 well-separated units of a k = 3 world grew to 7. Each layer's seed is derived
/// from its own `seed` and its depth.
#[derive(Debug, Clone, PartialEq)]
pub struct DibmParams {
    /// The first layer's settings.
    pub lower: IrbmParams,
    /// The settings of every layer above the first.
    pub upper: IrbmParams,
    /// Scenes without growth before a layer is added.
    pub window: usize,
    /// Units at which a layer stops growing and a layer is added.
    pub layer_cap: usize,
    /// Most layers.
    pub max_layers: usize,
}

impl Default for DibmParams {
    fn default() -> Self {
        let lower = IrbmParams::default();
        let upper = IrbmParams { min_error: 0.1, visible_bias: 0.0, ..lower.clone() };
        DibmParams { lower, upper, window: 100, layer_cap: 30, max_layers: 2 }
    }
}

impl DibmParams {
    /// Checks every parameter; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        self.lower.check()?;
        self.upper.check()?;
        if self.window == 0 {
            return Err(Error::param("window", 0, "must be at least 1"));
        }
        if self.layer_cap == 0 {
            return Err(Error::param("layer_cap", 0, "must be at least 1"));
        }
        if !(1..=16).contains(&self.max_layers) {
            return Err(Error::param("max_layers", self.max_layers, "must be in 1..=16"));
        }
        Ok(())
    }

    /// The settings of layer `depth` (0 the lowest): capped at `layer_cap`
    /// units, seeded by depth.
    fn layer(&self, depth: usize) -> IrbmParams {
        let p = if depth == 0 { &self.lower } else { &self.upper };
        IrbmParams {
            max_hidden: p.max_hidden.min(self.layer_cap),
            seed: derive_seed(p.seed, depth as u64),
            ..p.clone()
        }
    }
}

/// What one scene did to a [`Dibm`].
#[derive(Debug, Clone, PartialEq)]
pub struct DibmStep {
    /// Whether each layer that took the scene grew (lowest first).
    pub grew: Vec<bool>,
    /// Whether a layer was added on top after it.
    pub layer_added: bool,
}

/// A deep incremental Boltzmann machine (Doğan, Çelikkanat, Kalkan 2018,
/// as baselines.md section 3 reconstructs it). Each scene goes up the
/// stack: layer 0 takes its presence vector, layer l + 1 takes
/// p(h^l = 1 | input of l) as layer l has just learnt it, and every layer
/// learns and grows by the [`Irbm`] rule, up to as many units as the
/// layer below has. After the scene, a layer is added
/// on top when there is room (`max_layers`), the top has two units at
/// least, and it has either not grown for `window` scenes or reached
/// `layer_cap` units. The new layer takes the same scene at once, which
/// gives it its first unit.
///
/// Its contexts are the top layer's units ([`Dibm::p_contexts_scene`]);
/// layer 0 on its own is exactly an [`Irbm`] with `lower`, since no layer
/// feeds back.
#[derive(Debug, Clone)]
pub struct Dibm {
    params: DibmParams,
    layers: Vec<Irbm>,
}

impl Dibm {
    /// A diBM of one empty layer.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for a parameter out of range.
    pub fn new(params: DibmParams) -> Result<Self> {
        params.check()?;
        let first = Irbm::new(params.layer(0))?;
        Ok(Dibm { params, layers: vec![first] })
    }

    /// A diBM that has taken every scene of `corpus` in order.
    ///
    /// # Errors
    /// As [`Dibm::new`] and [`Dibm::observe_scene`].
    pub fn fit(corpus: &Corpus, params: DibmParams) -> Result<Self> {
        let mut m = Dibm::new(params)?;
        for s in corpus.scenes() {
            m.observe_scene(&s.objects)?;
        }
        Ok(m)
    }

    /// The layers, lowest first.
    pub fn layers(&self) -> &[Irbm] {
        &self.layers
    }

    /// Hidden units of each layer, lowest first.
    pub fn sizes(&self) -> Vec<usize> {
        self.layers.iter().map(Irbm::hidden).collect()
    }

    /// Takes one scene given as object ids. An empty scene changes nothing.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an id at or past `lower.max_visible`.
    pub fn observe_scene(&mut self, objects: &[u32]) -> Result<DibmStep> {
        let first = &mut self.layers[0];
        if objects.is_empty() || objects.iter().any(|&o| o as usize >= first.params().max_visible) {
            // The first layer refuses the wide scene and ignores the empty one.
            let step = first.observe_scene(objects)?;
            return Ok(DibmStep { grew: vec![step.grew], layer_added: false });
        }
        let v = crate::presence(objects, first.rbm().visible());
        let mut grew = Vec::with_capacity(self.layers.len());
        let mut input = v;
        let mut below = usize::MAX;
        for layer in &mut self.layers {
            grew.push(layer.observe_capped(&input, below)?.grew);
            below = layer.hidden();
            input = layer.rbm().hidden_probs(&input);
        }
        let layer_added = self.top_is_done();
        if layer_added {
            let mut layer = Irbm::new(self.params.layer(self.layers.len()))?;
            grew.push(layer.observe(&input)?.grew);
            self.layers.push(layer);
        }
        Ok(DibmStep { grew, layer_added })
    }

    /// Whether the rule adds a layer over the top one now.
    fn top_is_done(&self) -> bool {
        let top = self.layers.last().expect("one layer at least");
        self.layers.len() < self.params.max_layers
            && top.hidden() >= 2
            && (top.scenes_since_growth() >= self.params.window
                || top.hidden() >= self.params.layer_cap)
    }

    /// p(c | s) of the top layer: its hidden activations, the scene passed
    /// up the stack, normalised over its units (ids never seen read as absent).
    pub fn p_contexts_scene(&self, objects: &[u32]) -> Vec<f64> {
        self.p_layer_scene(objects, self.layers.len() - 1)
    }

    /// p(c | s) of layer `depth` (0 the lowest; past the top, the top's).
    pub fn p_layer_scene(&self, objects: &[u32], depth: usize) -> Vec<f64> {
        let first = self.layers[0].rbm();
        let known: Vec<u32> =
            objects.iter().copied().filter(|&o| (o as usize) < first.visible()).collect();
        let mut input = crate::presence(&known, first.visible());
        for layer in &self.layers[..=depth.min(self.layers.len() - 1)] {
            input = layer.rbm().hidden_probs(&input);
        }
        normalised(input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three kinds of scene over disjoint objects, in turn.
    fn kind(i: usize) -> Vec<u32> {
        let base = 10 * (i % 3) as u32;
        (base..base + 6).collect()
    }

    #[test]
    fn a_layer_is_added_after_the_window_without_growth_and_not_before() {
        let params = DibmParams { window: 30, ..Default::default() };
        let mut m = Dibm::new(params).unwrap();
        let mut added_at = None;
        for i in 0..200 {
            let before = m.layers()[0].clone();
            let step = m.observe_scene(&kind(i)).unwrap();
            // The rule, restated: checked at every scene, not only where it fires.
            let l0 = &m.layers()[0];
            let due = l0.hidden() >= 2 && l0.scenes_since_growth() >= 30;
            if added_at.is_none() {
                assert_eq!(step.layer_added, due, "scene {i}: {step:?}, {}", before.hidden());
                if step.layer_added {
                    added_at = Some(i);
                }
            } else {
                assert!(!step.layer_added, "a third layer at {i}");
            }
        }
        let at = added_at.expect("a second layer");
        assert!(at >= 30, "added at {at}");
        assert_eq!(m.layers().len(), 2);
        // Three kinds below; the layer over them never outgrows them.
        assert_eq!(m.sizes()[0], 3);
        assert!((1..=3).contains(&m.sizes()[1]), "{:?}", m.sizes());
        let p = m.p_contexts_scene(&kind(0));
        assert_eq!(p.len(), m.sizes()[1]);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn no_layer_over_a_single_unit_and_the_cap_adds_one() {
        let mut m = Dibm::new(DibmParams { window: 5, ..Default::default() }).unwrap();
        for _ in 0..50 {
            assert!(!m.observe_scene(&[1, 2, 3]).unwrap().layer_added);
        }
        assert_eq!(m.sizes(), vec![1]);
        let capped = DibmParams { window: 1000, layer_cap: 2, ..Default::default() };
        let mut m = Dibm::new(capped).unwrap();
        let mut i = 0;
        while m.layers().len() == 1 && i < 100 {
            m.observe_scene(&kind(i)).unwrap();
            i += 1;
        }
        assert_eq!(m.sizes()[0], 2, "stopped at the cap");
        assert_eq!(m.layers().len(), 2);
    }

    #[test]
    fn same_seed_same_stack() {
        let run = || {
            let mut m = Dibm::new(DibmParams { window: 20, ..Default::default() }).unwrap();
            for i in 0..120 {
                m.observe_scene(&kind(i)).unwrap();
            }
            m
        };
        let (a, b) = (run(), run());
        assert_eq!(a.sizes(), b.sizes());
        for (x, y) in a.layers().iter().zip(b.layers()) {
            assert_eq!(x.rbm(), y.rbm());
        }
        assert!(Dibm::new(DibmParams { window: 0, ..Default::default() }).is_err());
        assert!(Dibm::new(DibmParams { max_layers: 0, ..Default::default() }).is_err());
        let mut e = Dibm::fit(&Corpus::new(), DibmParams::default()).unwrap();
        assert!(!e.observe_scene(&[]).unwrap().layer_added);
        assert!(e.observe_scene(&[u32::MAX]).is_err());
    }
}
