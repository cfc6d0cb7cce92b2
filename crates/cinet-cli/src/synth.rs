//! `cinet synth`: sample a corpus and its truth.

use anyhow::{Context, Result};
use cinet_lda::synth::sample_world;
use serde_json::json;

use crate::resolve::Synth;

pub fn run(s: Synth) -> Result<()> {
    let world = sample_world(&s.world)?;
    let vocab = &world.corpus.vocabulary();
    cinet_bits::save::write_atomic(&s.out, |out| {
        for scene in world.corpus.scenes() {
            let labels: Vec<&str> = scene.objects.iter().map(|&o| vocab.label(o)).collect();
            writeln!(out, "{}", json!({ "objects": labels }))?;
        }
        Ok(())
    })
    .with_context(|| s.out.display().to_string())?;
    let truth_path = truth_path(&s.out);
    world.truth.save(&truth_path)?;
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

/// `FILE.truth.json` beside `FILE`.
pub fn truth_path(out: &std::path::Path) -> std::path::PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".truth.json");
    s.into()
}
