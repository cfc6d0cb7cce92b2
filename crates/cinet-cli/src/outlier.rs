//! `cinet outlier`: for each scene, the object least explained by the rest.

use anyhow::Result;
use serde_json::json;

use crate::args::OutlierArgs;
use crate::query;

pub fn run(a: OutlierArgs) -> Result<()> {
    let r = query::reasoner(&a.query)?;
    let (seed, json) = (a.query.seed, a.query.json);
    query::each_scene(&a.query, |i, line, labels| {
        let o = r.outlier(labels, query::scene_seed(seed, i));
        if json {
            let scores: serde_json::Map<String, serde_json::Value> =
                o.scores.iter().map(|(l, s)| (l.clone(), json!(s))).collect();
            json!({ "scene": i, "line": line, "outlier": o.outlier, "scores": scores,
                    "unknown": o.unknown })
            .to_string()
        } else {
            let unknown = if o.unknown.is_empty() {
                String::new()
            } else {
                format!(" (never seen: {})", o.unknown.join(", "))
            };
            match &o.outlier {
                Some(l) => {
                    let s = o.scores.iter().find(|x| &x.0 == l).map_or(0.0, |x| x.1);
                    format!("scene {i}: {l} (p = {s:.4} given the rest){unknown}")
                }
                None => format!("scene {i}: fewer than two known objects, no outlier{unknown}"),
            }
        }
    })
}
