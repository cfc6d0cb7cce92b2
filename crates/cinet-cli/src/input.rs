//! Reading scenes for a command: the one place a path becomes a reader
//! (`-` is standard input), and telling the user what was skipped.

use std::fs::File;
use std::io::{self, BufRead, BufReader};
use std::path::Path;

use anyhow::Result;
use cinet_lda::scenes::{read_corpus_from, ReadReport, SceneReader, SkippedLine};
use cinet_lda::{Cleanup, CleanupReport, Vocabulary};

use crate::resolve::Scenes;

/// A reader of the file at `path`, or of standard input for `-`.
pub fn open(path: &Path) -> Result<Box<dyn BufRead>> {
    if path.as_os_str() == "-" {
        return Ok(Box::new(io::stdin().lock()));
    }
    let file = File::open(path).map_err(|e| cinet_lda::Error::io(path, e))?;
    Ok(Box::new(BufReader::with_capacity(1 << 16, file)))
}

/// The scenes of `s` one at a time, as they arrive (a live stream on standard input).
pub fn scenes(s: &Scenes) -> Result<SceneReader<Box<dyn BufRead>>> {
    Ok(SceneReader::new(open(&s.path)?, &name(s), &s.options))
}

/// Reads the whole corpus of `s` and cleans it as `s.cleanup` says;
/// skipped lines and what the clean-up removed are listed on standard error.
pub fn read(s: &Scenes) -> Result<(ReadReport, Option<CleanupReport>)> {
    let mut report = read_corpus_from(open(&s.path)?, &name(s), &s.options, Vocabulary::new())?;
    report_skipped(&name(s), &report.skipped);
    if s.cleanup == Cleanup::default() {
        return Ok((report, None));
    }
    let (corpus, cleaned) = report.corpus.cleaned(&s.cleanup);
    report.corpus = corpus;
    for (label, n) in &cleaned.dropped_labels {
        eprintln!("cinet: dropped {label:?} ({n} occurrences)");
    }
    if cleaned.rare_objects > 0 {
        eprintln!(
            "cinet: dropped {} objects seen in fewer than {} scenes ({} occurrences); {} objects kept",
            cleaned.rare_objects, s.cleanup.min_scenes, cleaned.rare_tokens, cleaned.objects
        );
    }
    Ok((report, Some(cleaned)))
}

/// Refuses a corpus without a single object (an empty file, blank lines,
/// scenes with empty lists, or everything dropped): there is nothing to model.
pub fn require_objects(s: &Scenes, report: &ReadReport) -> Result<()> {
    if report.corpus.tokens() > 0 {
        return Ok(());
    }
    let scenes = match report.corpus.len() {
        0 => "no scenes".to_string(),
        1 => "1 scene, empty".to_string(),
        n => format!("{n} scenes, all empty"),
    };
    anyhow::bail!("{}: no objects in the input ({scenes}): nothing to model", name(s))
}

/// Drops the labels `cleanup` names from one streamed scene.
pub fn drop_labels(labels: &mut Vec<String>, cleanup: &Cleanup) {
    if !cleanup.drop.is_empty() {
        labels.retain(|l| !cleanup.drop.contains(l));
    }
}

/// Lists lines skipped under `--skip-bad` on standard error.
pub fn report_skipped(source: &str, skipped: &[SkippedLine]) {
    if skipped.is_empty() {
        return;
    }
    eprintln!("cinet: skipped {} bad line(s) of {source}:", skipped.len());
    for s in skipped {
        eprintln!("  line {}: {}", s.line, s.problem);
    }
}

/// The name of the scenes' source in messages: the path, or `-`.
pub fn name(s: &Scenes) -> String {
    s.path.display().to_string()
}

/// Tells the user, on standard error, that the network policy meets scenes
/// not of its kind (`note`: `cinet::policy::cinet::SceneShape::note`'s).
pub fn note_sparse(note: &str) {
    eprintln!("cinet: note: {note}: --policy heldout");
}
