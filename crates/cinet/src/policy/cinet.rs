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
}

/// Scenes that average fewer objects than this are sparse for the network:
/// it is exact on the paper's scenes of 100 counted objects and miscounts
/// scenes of about ten (sparse corpora, SUN RGB-D at 8.4 a scene), where the
/// held-out policy is the choice (README, "Where it stands").
pub const SPARSE_SCENE_SIZE: f64 = 20.0;

/// What to tell a user whose scenes are not the network's kind (policy
/// `policy`): `tokens` objects in `scenes` scenes, `presence_only` if no
/// scene lists an object twice. Real detections are presence-only, and
/// there the network miscounts even at 30 objects a scene (AI2-THOR's 120
/// rooms: 33 contexts for 4 room types, `docs/results/real/real.md`).
/// `None` for other policies, for scenes of [`SPARSE_SCENE_SIZE`] objects
/// or more that count repeats, and for no objects at all (an error of its own).
pub fn sparse_note(
    policy: &str,
    scenes: usize,
    tokens: usize,
    presence_only: bool,
) -> Option<String> {
    let mean = tokens as f64 / scenes.max(1) as f64;
    let sparse = mean < SPARSE_SCENE_SIZE || presence_only;
    (policy == "cinet" && tokens > 0 && sparse).then(|| {
        let once = if presence_only { ", each object at most once" } else { "" };
        format!(
            "these {scenes} scenes hold {mean:.1} objects on average{once}; the network policy \
             is exact on the paper's scenes of 100 counted objects and miscounts scenes like \
             these, where the heldout policy is the choice (README, \"Where it stands\")"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::sparse_note;

    #[test]
    fn only_the_network_on_sparse_or_presence_only_scenes_gets_a_note() {
        assert!(sparse_note("cinet", 100, 840, false).unwrap().contains("8.4 objects"));
        let once = sparse_note("cinet", 120, 3600, true).unwrap();
        assert!(once.contains("30.0 objects on average, each object at most once"), "{once}");
        assert!(sparse_note("cinet", 100, 10_000, false).is_none());
        assert!(sparse_note("rule-split", 100, 840, false).is_none());
        assert!(sparse_note("cinet", 0, 0, true).is_none());
        assert!(sparse_note("cinet", 5, 0, false).is_none());
    }
}
