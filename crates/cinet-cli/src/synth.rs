//! `cinet synth`: sample a corpus and its truth, from the LDA generative
//! model or from a model calibrated to real scenes (`--like`).

use anyhow::Result;
use cinet_lda::calibrate::calibrate;
use cinet_lda::synth::sample_world;
use serde_json::json;

use crate::resolve::{Synth, SynthWorld};

pub fn run(s: Synth) -> Result<()> {
    let (world, fitted) = match &s.world {
        SynthWorld::Params(p) => (sample_world(p)?, None),
        SynthWorld::Like { scenes, contexts, count, sweeps, seed } => {
            let (report, _) = crate::input::read(scenes)?;
            crate::input::require_objects(scenes, &report)?;
            let c = calibrate(&report.corpus, *contexts, *sweeps, *seed)?;
            let world = c.sample(count.unwrap_or(report.corpus.len()), *seed)?;
            let fitted = json!({
                "like": scenes.path, "alpha": c.alpha, "beta": c.beta,
                "false_share": c.false_share, "objects": c.objects.len(),
            });
            (world, Some(fitted))
        }
    };
    let truth_path = world.save(&s.out)?;
    let tokens = world.corpus.tokens();
    let (contexts, scenes) = (world.truth.k, world.corpus.len());
    if s.json {
        let mut v = json!({ "contexts": contexts, "scenes": scenes, "tokens": tokens });
        if let Some(f) = fitted {
            v["calibration"] = f;
        }
        crate::print_json(&v);
    } else {
        if let Some(f) = &fitted {
            crate::outln!(
                "calibrated to {}: alpha {:.4}, beta {:.4}, false detections {:.1}% of objects",
                f["like"].as_str().unwrap_or("?"),
                f["alpha"].as_f64().unwrap_or(f64::NAN),
                f["beta"].as_f64().unwrap_or(f64::NAN),
                100.0 * f["false_share"].as_f64().unwrap_or(f64::NAN)
            );
        }
        crate::outln!(
            "wrote {scenes} scenes ({tokens} objects, {contexts} contexts) to {}, truth to {}",
            s.out.display(),
            truth_path.display()
        );
    }
    Ok(())
}
