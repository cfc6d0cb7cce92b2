//! What the split-test probes (`null_split`, `heldout_split`) share.

use cinet_lda::rng::Rng;
use cinet_lda::LdaModel;

/// Context `c`'s tokens, scene by scene (up to 3,000 tokens, whole scenes in
/// a seeded order, as the split test takes them).
pub fn context_scenes(m: &LdaModel, c: usize, seed: u64) -> Vec<Vec<u32>> {
    let mut order: Vec<usize> = (0..m.scenes()).collect();
    Rng::new(seed).shuffle(&mut order);
    let (mut scenes, mut taken) = (vec![], 0);
    for d in order {
        if taken >= 3000 {
            break;
        }
        let objects: Vec<u32> = (m.scene_objects(d).iter().zip(m.assignments(d)))
            .filter(|(_, &z)| z as usize == c)
            .map(|(&o, _)| o)
            .collect();
        if !objects.is_empty() {
            taken += objects.len();
            scenes.push(objects);
        }
    }
    scenes
}
