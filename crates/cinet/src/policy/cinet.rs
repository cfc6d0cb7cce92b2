//! The trained network as a policy (CINet): p(add) is the network's answer
//! on the model's context summary.

use super::Policy;
use crate::context_model::ContextModel;
use crate::net::IncrementNet;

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
        self.net.p_increment(&model.summary(self.net.slots())) as f64
    }
    fn threshold(&self) -> f64 {
        self.threshold
    }
    fn fit_budget(&self) -> Option<usize> {
        self.net.fit_budget()
    }
}

/// Scenes that average fewer objects than this are sparse for the network:
/// it is exact on the paper's scenes of 100 counted objects and miscounts
/// scenes of about ten (sparse corpora, SUN RGB-D at 8.4 a scene), where the
/// held-out policy is the choice (README, "Where it stands").
pub const SPARSE_SCENE_SIZE: f64 = 20.0;

/// How many scenes, how many objects, and whether any scene listed an
/// object twice: what decides whether the network is out of its depth
/// ([`SceneShape::note`]). Fed a whole corpus ([`SceneShape::of`]) or the
/// scenes of a stream as they come ([`SceneShape::add`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SceneShape {
    scenes: usize,
    tokens: usize,
    repeats: bool,
}

impl SceneShape {
    /// The shape of every scene of `corpus`.
    pub fn of(corpus: &cinet_lda::Corpus) -> Self {
        let mut shape = SceneShape::default();
        corpus.scenes().iter().for_each(|s| shape.add(&s.objects));
        shape
    }

    /// Takes in one more scene's objects (labels or ids).
    pub fn add<T: PartialEq>(&mut self, objects: &[T]) {
        self.scenes += 1;
        self.tokens += objects.len();
        self.repeats |= (1..objects.len()).any(|i| objects[..i].contains(&objects[i]));
    }

    /// What to tell a user of policy `policy` whose scenes are not the
    /// network's kind: fewer than [`SPARSE_SCENE_SIZE`] objects on average,
    /// or each object at most once. Real detections are presence-only, and
    /// there the network miscounts even at 30 objects a scene (AI2-THOR's 120
    /// rooms: 33 contexts for 4 room types, `docs/results/real/real.md`).
    /// `None` for other policies, for larger scenes that count repeats, and
    /// for no objects at all (an error of its own).
    pub fn note(&self, policy: &str) -> Option<String> {
        let mean = self.tokens as f64 / self.scenes.max(1) as f64;
        let sparse = mean < SPARSE_SCENE_SIZE || !self.repeats;
        (policy == "cinet" && self.tokens > 0 && sparse).then(|| {
            let once = if self.repeats { "" } else { ", each object at most once" };
            format!(
                "these {} scenes hold {mean:.1} objects on average{once}; the network policy \
                 is exact on the paper's scenes of 100 counted objects and miscounts scenes \
                 like these, where the heldout policy is the choice (README, \"Where it \
                 stands\")",
                self.scenes
            )
        })
    }
}

/// The note of a stream of scenes (`run`, `serve`, Python's `step`): the
/// shape of the scenes taken so far, until the policy's first decision,
/// where [`SceneShape::note`] is given once.
#[derive(Debug, Clone)]
pub struct StreamNote(Option<SceneShape>);

impl Default for StreamNote {
    /// A stream yet to see its first scene (not one already noted).
    fn default() -> Self {
        StreamNote(Some(SceneShape::default()))
    }
}

impl StreamNote {
    /// A stream yet to see its first scene.
    pub fn new() -> Self {
        Self::default()
    }

    /// Takes in one more scene's objects; where the policy `policy` has just
    /// decided for the first time (`decided`), its note, if any. Nothing after.
    pub fn step<T: PartialEq>(
        &mut self,
        objects: &[T],
        decided: bool,
        policy: &str,
    ) -> Option<String> {
        let shape = self.0.as_mut()?;
        shape.add(objects);
        if !decided {
            return None;
        }
        self.0.take().and_then(|shape| shape.note(policy))
    }
}

#[cfg(test)]
mod tests {
    use super::SceneShape;

    fn shape(scenes: usize, size: usize, labels: usize) -> SceneShape {
        let mut s = SceneShape::default();
        (0..scenes).for_each(|i| s.add(&(0..size).map(|j| (i + j) % labels).collect::<Vec<_>>()));
        s
    }

    #[test]
    fn only_the_network_on_sparse_or_presence_only_scenes_gets_a_note() {
        assert!(shape(100, 8, 3).note("cinet").unwrap().contains("8.0 objects on average;"));
        let once = shape(120, 30, 100).note("cinet").unwrap();
        assert!(once.contains("30.0 objects on average, each object at most once"), "{once}");
        assert!(shape(100, 100, 40).note("cinet").is_none());
        assert!(shape(100, 8, 3).note("rule-split").is_none());
        assert!(SceneShape::default().note("cinet").is_none());
        assert!(shape(5, 0, 1).note("cinet").is_none());
    }

    #[test]
    fn a_stream_is_noted_once_at_its_first_decision() {
        let mut n = super::StreamNote::new();
        assert_eq!(n.step(&[1, 2], false, "cinet"), None, "no decision yet");
        assert!(n.step(&[3, 4], true, "cinet").unwrap().contains("2 scenes hold 2.0 objects"));
        assert_eq!(n.step(&[5], true, "cinet"), None, "once");
        assert_eq!(super::StreamNote::new().step(&[1], true, "fixed:2"), None);
        // The default is a fresh stream, as new() is.
        let mut d = super::StreamNote::default();
        assert!(d.step(&[1, 2], true, "cinet").is_some(), "noted at its first decision");
    }
}
