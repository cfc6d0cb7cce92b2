//! `cinet train-completer`: trains a completer on the scenes a model holds and saves it.

use anyhow::Result;
use cinet::reasoning::Completer;
use serde_json::json;

use crate::resolve::TrainCompleter;

pub fn run(a: TrainCompleter) -> Result<()> {
    let model = cinet::context_model::load_lda(&a.model)?;
    let start = std::time::Instant::now();
    let completer = Completer::train(&model, &a.config)?;
    let seconds = start.elapsed().as_secs_f64();
    completer.save(&a.out)?;
    let c = &a.config;
    if a.json {
        crate::print_json(&json!({
            "model": a.model.display().to_string(),
            "out": a.out.display().to_string(),
            "scenes": model.scenes(),
            "objects": completer.objects().len(),
            "hidden": c.hidden,
            "epochs": c.epochs,
            "drop": c.drop,
            "seed": c.seed,
            "seconds": seconds,
        }));
    } else {
        println!(
            "a completer of {} objects ({} hidden units, {} epochs) trained on {} scenes in {:.1} s: {}",
            completer.objects().len(),
            c.hidden,
            c.epochs,
            model.scenes(),
            seconds,
            a.out.display()
        );
    }
    Ok(())
}
