//! `cinet synth`: sample a corpus and its truth.

use std::io::Write;

use anyhow::{Context, Result};
use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use serde_json::json;

use crate::args::SynthArgs;

pub fn run(a: SynthArgs) -> Result<()> {
    let scene_size = if a.poisson {
        SceneSize::Poisson(a.scene_size)
    } else {
        anyhow::ensure!(
            a.scene_size >= 0.0 && a.scene_size.fract() == 0.0,
            "--scene-size must be a whole number unless --poisson is given"
        );
        SceneSize::Fixed(a.scene_size as usize)
    };
    let params = WorldParams {
        contexts: a.contexts,
        scenes: a.scenes,
        objects: a.objects,
        scene_size,
        alpha: a.alpha,
        beta: a.beta,
        presence_only: a.presence_only,
        seed: a.seed,
    };
    let world = sample_world(&params)?;
    let file = std::fs::File::create(&a.out).with_context(|| a.out.display().to_string())?;
    let mut out = std::io::BufWriter::new(file);
    let vocab = &world.corpus.vocabulary;
    for s in &world.corpus.scenes {
        let labels: Vec<&str> = s.objects.iter().map(|&o| vocab.label(o)).collect();
        writeln!(out, "{}", json!({ "objects": labels }))
            .and_then(|_| Ok(()))
            .with_context(|| a.out.display().to_string())?;
    }
    out.flush().with_context(|| a.out.display().to_string())?;
    let truth_path = truth_path(&a.out);
    world.truth.save(&truth_path)?;
    let tokens = world.corpus.tokens();
    if a.json {
        crate::print_json(&json!({ "contexts": a.contexts, "scenes": a.scenes, "tokens": tokens }));
    } else {
        println!(
            "wrote {} scenes ({tokens} objects, {} contexts) to {}, truth to {}",
            a.scenes,
            a.contexts,
            a.out.display(),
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
