//! `cinet inspect`: what each context of a model is; `--names` stores
//! user names in the model file first.

use anyhow::Result;
use cinet::inspect::{self, ModelFile};
use serde_json::json;

use crate::resolve::Inspect;

pub fn run(a: Inspect) -> Result<()> {
    let mut file = ModelFile::load(&a.model)?;
    if let Some(path) = &a.names {
        let text = std::fs::read_to_string(path).map_err(|e| cinet::Error::io(path, e))?;
        let changes = inspect::parse_names(&text).map_err(|e| e.in_file(path))?;
        let names = inspect::apply_names(file.names(), &changes);
        file.set_names(names).map_err(|e| e.in_file(path))?;
        file.save(&a.model)?;
        eprintln!("cinet: {} name(s) stored in {}", changes.len(), a.model.display());
    }
    let ins = inspect::inspect(file.lda(), file.names(), a.top);
    if a.json {
        let mut v = ins.to_json();
        v["model"] = json!(a.model.display().to_string());
        v["kind"] = json!(file.kind());
        crate::print_json(&v);
        return Ok(());
    }
    println!(
        "{} contexts over {} scenes, {} objects, {} tokens ({} {})",
        ins.contexts.len(),
        ins.scenes,
        ins.objects,
        ins.tokens,
        file.kind(),
        a.model.display()
    );
    for c in &ins.contexts {
        let how = if c.named { "named" } else { "auto" };
        let top: Vec<String> = c.top.iter().map(|(o, p)| format!("{o} {p:.3}")).collect();
        println!(
            "context {} {:?} ({how}): {} scenes ({:.1}%), p(c) = {:.3}; {}",
            c.id,
            c.name,
            c.scenes,
            100.0 * c.share,
            c.p_context,
            top.join(", ")
        );
    }
    Ok(())
}
