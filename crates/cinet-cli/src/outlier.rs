//! `cinet outlier`: for each scene, the object least explained by the rest.

use anyhow::Result;
use serde_json::json;

use crate::query;
use crate::resolve::Query;

pub fn run(q: Query) -> Result<()> {
    let r = query::reasoner(&q)?;
    let (seed, json) = (q.seed, q.json);
    let opts = &q.scenes.options;
    query::each_scene(&q, "outlier", |i, raw| {
        let o = r.outlier(&raw.labels, query::scene_seed(seed, i));
        if json {
            let scores: serde_json::Map<String, serde_json::Value> =
                o.scores.iter().map(|(l, s)| (l.clone(), json!(s))).collect();
            let fields = json!({ "outlier": o.outlier, "scores": scores, "unknown": o.unknown });
            Ok(query::scene_line(i, raw, opts, fields).to_string())
        } else {
            let unknown = if o.unknown.is_empty() {
                String::new()
            } else {
                format!(" (never seen: {})", o.unknown.join(", "))
            };
            Ok(match &o.outlier {
                Some(l) => {
                    let s = o.scores.iter().find(|x| &x.0 == l).map_or(0.0, |x| x.1);
                    format!(
                        "{}: {l} (p = {s:.4} given the rest){unknown}",
                        query::scene_text(i, raw)
                    )
                }
                None => format!(
                    "{}: fewer than two known objects, no outlier{unknown}",
                    query::scene_text(i, raw)
                ),
            })
        }
    })
}
