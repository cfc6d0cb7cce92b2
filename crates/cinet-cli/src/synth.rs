//! `cinet synth`: sample a corpus and its truth.

use anyhow::Result;
use cinet_lda::synth::sample_world;
use serde_json::json;

use crate::resolve::Synth;

pub fn run(s: Synth) -> Result<()> {
    let world = sample_world(&s.world)?;
    let truth_path = world.save(&s.out)?;
    let tokens = world.corpus.tokens();
    let (contexts, scenes) = (s.world.contexts, s.world.scenes);
    if s.json {
        crate::print_json(&json!({ "contexts": contexts, "scenes": scenes, "tokens": tokens }));
    } else {
        crate::outln!(
            "wrote {scenes} scenes ({tokens} objects, {contexts} contexts) to {}, truth to {}",
            s.out.display(),
            truth_path.display()
        );
    }
    Ok(())
}
