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
/// it is exact on the paper's scenes of 100 objects and miscounts scenes of
/// about ten (sparse corpora, SUN RGB-D at 8.4, AI2-THOR), where the
/// held-out policy is the choice (README, "Where it stands").
pub const SPARSE_SCENE_SIZE: f64 = 20.0;

/// What to tell a user whose `tokens` objects in `scenes` scenes are sparse
/// for the network (policy `policy`); `None` for other policies, for scenes
/// of [`SPARSE_SCENE_SIZE`] objects or more on average, and for no objects
/// at all (an error of its own).
pub fn sparse_note(policy: &str, scenes: usize, tokens: usize) -> Option<String> {
    let mean = tokens as f64 / scenes.max(1) as f64;
    (policy == "cinet" && tokens > 0 && mean < SPARSE_SCENE_SIZE).then(|| {
        format!(
            "these {scenes} scenes hold {mean:.1} objects on average; on scenes under \
             {SPARSE_SCENE_SIZE} objects the network policy miscounts, and the heldout policy \
             is the choice (README, \"Where it stands\")"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::sparse_note;

    #[test]
    fn only_the_network_on_sparse_scenes_gets_a_note() {
        assert!(sparse_note("cinet", 100, 840).unwrap().contains("8.4 objects"));
        assert!(sparse_note("cinet", 100, 10_000).is_none());
        assert!(sparse_note("rule-split", 100, 840).is_none());
        assert!(sparse_note("cinet", 0, 0).is_none());
        assert!(sparse_note("cinet", 5, 0).is_none());
    }
}
