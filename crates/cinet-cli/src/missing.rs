//! `cinet missing`: for each scene, the objects most likely missing from it.

use anyhow::Result;
use serde_json::json;

use crate::query;
use crate::resolve::Missing;

pub fn run(a: Missing) -> Result<()> {
    let r = query::reasoner(&a.query)?;
    let (seed, json) = (a.query.seed, a.query.json);
    let opts = &a.query.scenes.options;
    query::each_scene(&a.query, "missing", |i, raw| {
        let m = r.missing(&raw.labels, a.top, query::scene_seed(seed, i));
        if json {
            let missing: Vec<_> =
                m.missing.iter().map(|(o, p)| json!({ "object": o, "p": p })).collect();
            let fields = json!({ "missing": missing, "unknown": m.unknown });
            Ok(query::scene_line(i, raw, opts, fields).to_string())
        } else {
            let top: Vec<String> = m.missing.iter().map(|(o, p)| format!("{o} {p:.3}")).collect();
            let unknown = if m.unknown.is_empty() {
                String::new()
            } else {
                format!(" (never seen: {})", m.unknown.join(", "))
            };
            Ok(format!("{}: {}{unknown}", query::scene_text(i, raw), top.join(", ")))
        }
    })
}
