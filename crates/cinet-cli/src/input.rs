//! Reading scenes for a command, and telling the user what was skipped.

use anyhow::Result;
use cinet_lda::scenes::{read_corpus, ReadOptions, ReadReport};

use crate::args::ScenesArgs;

/// Reads the corpus that `a` names; skipped lines are listed on standard error.
pub fn read(a: &ScenesArgs) -> Result<ReadReport> {
    let opts = ReadOptions { skip_bad: a.skip_bad, ..ReadOptions::new(a.objects_field.clone()) };
    let report = read_corpus(&a.scenes, &opts)?;
    if !report.skipped.is_empty() {
        eprintln!("cinet: skipped {} bad line(s) of {}:", report.skipped.len(), a.scenes.display());
        for s in &report.skipped {
            eprintln!("  line {}: {}", s.line, s.problem);
        }
    }
    Ok(report)
}
