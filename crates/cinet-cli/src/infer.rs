//! `cinet infer`: each scene's context distribution (fold-in, the model's
//! contexts held fixed, nothing learned), its most likely context and name.

use anyhow::Result;
use cinet::inspect::{context_names, ModelFile};
use cinet::reasoning::Reasoner;
use serde_json::json;

use crate::query;
use crate::resolve::Infer;

pub fn run(a: Infer) -> Result<()> {
    let q = &a.query;
    let file = ModelFile::load(&q.model)?;
    let names = context_names(file.lda(), file.names());
    let (states, every) = q.states;
    let r = Reasoner::averaged_every(file.lda(), states, every, q.fold_in);
    let (seed, json) = (q.seed, q.json);
    let opts = &q.scenes.options;
    let source = crate::input::name(&q.scenes);
    query::each_scene(q, "infer", |i, raw| {
        let ctx = if a.weigh_scores {
            let w: Vec<f64> = raw.scores.iter().map(|s| s.unwrap_or(1.0)).collect();
            r.context_weighted(&raw.labels, &w).map_err(|at| {
                let score = w.get(at).map_or("missing".into(), |s| s.to_string());
                let line = raw.line;
                anyhow::anyhow!(
                    "{source}:{line}: score {score} (object {at}) is not in [0, 1], which --weigh-scores needs"
                )
            })?
        } else {
            r.context(&raw.labels, query::scene_seed(seed, i))
        };
        let c = cinet_lda::argmax(&ctx.theta);
        let known = raw.labels.len() - ctx.unknown.len();
        if json {
            let fields = json!({
                "context": c, "name": names[c], "p": ctx.theta[c], "theta": ctx.theta,
                "known": known, "unknown": ctx.unknown,
            });
            Ok(query::scene_line(i, raw, opts, fields).to_string())
        } else {
            Ok(format!(
                "{}: context {c} {:?} (p = {:.3}, {known} known objects)",
                query::scene_text(i, raw),
                names[c],
                ctx.theta[c]
            ))
        }
    })
}
