//! `cinet demo`: the first thing a new user runs. Samples a world with a
//! known number of contexts, fits LDA at that number, and shows how well the
//! true contexts were recovered. (The online loop that also finds the number
//! of contexts joins it when the incremental context model lands.)

use std::time::Instant;

use anyhow::Result;
use cinet_lda::{recovery, synth, LdaModel, LdaParams};
use serde_json::json;

use crate::args::DemoArgs;

pub fn run(a: DemoArgs) -> Result<()> {
    let world = synth::sample_world(&synth::WorldParams {
        seed: a.seed,
        ..synth::WorldParams::new(a.contexts, a.scenes)
    })?;
    let params =
        LdaParams { sweeps: a.sweeps, seed: a.seed, ..LdaParams::new(a.contexts) }.check()?;
    let start = Instant::now();
    let model = LdaModel::fit(&world.corpus, &params);
    let seconds = start.elapsed().as_secs_f64();
    let phi = model.p_object_given_context();
    let r = recovery::recover(&phi, &world.truth.phi_over(model.vocabulary()))?;
    let tps = (a.sweeps * model.tokens()) as f64 / seconds.max(1e-12);
    if a.json {
        crate::print_json(&json!({
            "contexts": a.contexts, "scenes": a.scenes, "tokens": model.tokens(),
            "sweeps": a.sweeps, "seconds": seconds, "tokens_per_second": tps,
            "mean_tv": r.mean_tv, "worst_tv": r.worst_tv,
        }));
        return Ok(());
    }
    println!(
        "sampled a world: {} contexts, {} scenes, {} objects seen ({} tokens)",
        a.contexts,
        a.scenes,
        world
            .corpus
            .scenes
            .iter()
            .flat_map(|s| &s.objects)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        model.tokens()
    );
    println!(
        "fitted LDA with {} contexts: {} sweeps in {seconds:.2} s ({:.1} M tokens/s)",
        a.contexts,
        a.sweeps,
        tps / 1e6
    );
    println!(
        "recovered the true contexts to a mean total variation of {:.3} (worst {:.3}; 0 is exact, 1 disjoint)",
        r.mean_tv, r.worst_tv
    );
    Ok(())
}
