//! `cinet synth`: sample a corpus and its truth.

use std::io::Write;

use anyhow::{Context, Result};
use cinet_lda::synth::sample_world;
use serde_json::json;

use crate::resolve::Synth;

pub fn run(s: Synth) -> Result<()> {
    let world = sample_world(&s.world)?;
    let file = std::fs::File::create(&s.out).with_context(|| s.out.display().to_string())?;
    let mut out = std::io::BufWriter::new(file);
    let vocab = &world.corpus.vocabulary();
    for scene in world.corpus.scenes() {
        let labels: Vec<&str> = scene.objects.iter().map(|&o| vocab.label(o)).collect();
        writeln!(out, "{}", json!({ "objects": labels }))
            .with_context(|| s.out.display().to_string())?;
    }
    out.flush().with_context(|| s.out.display().to_string())?;
    let truth_path = truth_path(&s.out);
    world.truth.save(&truth_path)?;
    let tokens = world.corpus.tokens();
    let (contexts, scenes) = (s.world.contexts, s.world.scenes);
    if s.json {
        crate::print_json(&json!({ "contexts": contexts, "scenes": scenes, "tokens": tokens }));
    } else {
        println!(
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
