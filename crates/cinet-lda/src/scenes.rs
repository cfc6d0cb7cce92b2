//! Reading scenes from JSON Lines: a whole file into a [`Corpus`]
//! ([`read_corpus`], [`read_corpus_from`]) or one scene at a time for the
//! online loop ([`SceneReader`]).
//!
//! This module owns the input format of `../shared/docs/design.md` and its error messages
//! (file, 1-based line, problem). It does not own the [`Corpus`] or
//! [`Vocabulary`] types, nor any writing of files.

mod line;

use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::{Corpus, Error, Result, Vocabulary};

use line::Plan;

/// The objects field read by default.
pub const DEFAULT_OBJECTS_FIELD: &str = "objects";
/// The array of a `vision_msgs/Detection2DArray` message.
pub const VISION_MSGS_FIELD: &str = "detections";

/// What the elements of a scene's objects array are (`--format`).
///
/// | variant | an element is |
/// |---|---|
/// | `Auto` (default) | any of the two below; a line without `objects` but with `detections` reads that |
/// | `Labels` | a label string, or `{"label": l, "score": s}` (`class_id` or `name` for `label`; `score` optional) |
/// | `VisionMsgs` | a `vision_msgs/Detection2D`: `{"results": [{"hypothesis": {"class_id": l, "score": s}}, ...], ...}`; its label is the hypothesis of highest score |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InputFormat {
    /// Labels, scored labels or detections, element by element.
    #[default]
    Auto,
    /// Labels and scored labels only.
    Labels,
    /// `vision_msgs/Detection2D` objects only (objects field `detections` by default).
    VisionMsgs,
}

impl InputFormat {
    /// The name as `--format` spells it.
    pub fn name(self) -> &'static str {
        match self {
            InputFormat::Auto => "auto",
            InputFormat::Labels => "labels",
            InputFormat::VisionMsgs => "vision-msgs",
        }
    }

    /// What one element is, for error messages.
    fn element(self) -> &'static str {
        match self {
            InputFormat::Auto => "a label, a {label, score} object or a detection",
            InputFormat::Labels => "a label or a {label, score} object",
            InputFormat::VisionMsgs => "a vision_msgs Detection2D object",
        }
    }

    /// What the array holds, for error messages.
    fn elements(self) -> &'static str {
        match self {
            InputFormat::Auto => "labels or detections",
            InputFormat::Labels => "labels",
            InputFormat::VisionMsgs => "vision_msgs detections",
        }
    }
}

impl fmt::Display for InputFormat {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for InputFormat {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "auto" => Ok(InputFormat::Auto),
            "labels" => Ok(InputFormat::Labels),
            "vision-msgs" => Ok(InputFormat::VisionMsgs),
            _ => Err(Error::param("format", s, "must be auto, labels or vision-msgs")),
        }
    }
}

/// How to read a scene file.
///
/// | field | default | purpose |
/// |---|---|---|
/// | `objects_field` | `"objects"` | the dotted path of the array of objects (`a.b` is field `b` of object `a`) |
/// | `category_field` | `None` | the dotted path of the scene's category, if wanted |
/// | `id_field` | `None` | the dotted path of the scene's id (any JSON value, passed through) |
/// | `format` | `Auto` | what an element of the array is ([`InputFormat`]) |
/// | `min_score` | `None` | drop objects whose score is below this (unscored objects are kept) |
/// | `skip_bad` | `false` | skip bad lines (counted and listed) instead of failing |
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// The path of the field that holds the scene's objects (`--objects-field`).
    pub objects_field: String,
    /// The path of the field that holds the scene's category (`--category-field`), if any.
    pub category_field: Option<String>,
    /// The path of the field that holds the scene's id or timestamp (`--id-field`), if any.
    pub id_field: Option<String>,
    /// What the elements of the objects array are.
    pub format: InputFormat,
    /// Objects with a score below this are left out of the scene (and counted).
    pub min_score: Option<f64>,
    /// Skip lines that are not valid scenes, listing them in the report,
    /// instead of stopping at the first one.
    pub skip_bad: bool,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions {
            objects_field: DEFAULT_OBJECTS_FIELD.to_owned(),
            category_field: None,
            id_field: None,
            format: InputFormat::Auto,
            min_score: None,
            skip_bad: false,
        }
    }
}

impl ReadOptions {
    /// Options reading `objects_field`, with no category and no skipping.
    pub fn new(objects_field: impl Into<String>) -> Self {
        ReadOptions { objects_field: objects_field.into(), ..Self::default() }
    }

    /// These options, also reading the category from `field`.
    pub fn with_category(mut self, field: impl Into<String>) -> Self {
        self.category_field = Some(field.into());
        self
    }

    /// These options, also reading each scene's id from `field`.
    pub fn with_id(mut self, field: impl Into<String>) -> Self {
        self.id_field = Some(field.into());
        self
    }

    /// These options, reading elements as `format` says. For
    /// [`InputFormat::VisionMsgs`] the default objects field becomes `detections`.
    pub fn with_format(mut self, format: InputFormat) -> Self {
        if format == InputFormat::VisionMsgs && self.objects_field == DEFAULT_OBJECTS_FIELD {
            self.objects_field = VISION_MSGS_FIELD.to_owned();
        }
        self.format = format;
        self
    }

    /// These options, dropping objects scored below `min`.
    pub fn with_min_score(mut self, min: Option<f64>) -> Self {
        self.min_score = min;
        self
    }

    /// These options, with `skip_bad` set to `skip`.
    pub fn skip_bad(mut self, skip: bool) -> Self {
        self.skip_bad = skip;
        self
    }

    /// Checks that the options make sense: every path has no empty segment,
    /// no path equals another or lies inside another, and `min_score` is finite.
    pub fn check(&self) -> Result<()> {
        let paths = [
            ("objects-field", Some(&self.objects_field)),
            ("category-field", self.category_field.as_ref()),
            ("id-field", self.id_field.as_ref()),
        ];
        let paths: Vec<(&'static str, &String)> =
            paths.into_iter().filter_map(|(n, p)| p.map(|p| (n, p))).collect();
        for (name, p) in &paths {
            if p.split('.').any(str::is_empty) {
                return Err(Error::param(name, p, "a field path has no empty segment"));
            }
        }
        for (i, (name, p)) in paths.iter().enumerate() {
            for (other, q) in &paths[..i] {
                let inside = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}."));
                if inside(p, q) || inside(q, p) {
                    let reason = format!("must differ from --{other} and not lie inside it");
                    return Err(Error::param(name, p, reason));
                }
            }
        }
        match self.min_score {
            Some(m) if !m.is_finite() => Err(Error::param("min-score", m, "must be finite")),
            _ => Ok(()),
        }
    }
}

/// A line that was skipped under [`ReadOptions::skip_bad`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SkippedLine {
    /// 1-based line number.
    pub line: usize,
    /// What was wrong with it (the same text the error would have carried).
    pub problem: String,
}

/// One scene as read, before its labels are turned into vocabulary ids.
#[derive(Debug, Clone, PartialEq)]
pub struct RawScene {
    /// 1-based line number in the input.
    pub line: usize,
    /// The object labels, in input order; a label listed twice appears twice.
    /// Objects scored below [`ReadOptions::min_score`] are not among them.
    pub labels: Vec<String>,
    /// The score of each label (`None` where the input gave none), beside `labels`.
    pub scores: Vec<Option<f64>>,
    /// Objects left out for a score below [`ReadOptions::min_score`].
    pub below_min_score: usize,
    /// The category, if a category field was asked for and the line has a
    /// non-empty string there (see [`SceneReader`] for the exact rule).
    pub category: Option<String>,
    /// The value under [`ReadOptions::id_field`], as written (any JSON
    /// value); `None` if no id field was asked for or the line lacks it.
    pub id: Option<serde_json::Value>,
}

/// The result of reading a whole scene file.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadReport {
    /// The scenes read, over the vocabulary given plus every new label.
    pub corpus: Corpus,
    /// Lines skipped under [`ReadOptions::skip_bad`], in line order.
    pub skipped: Vec<SkippedLine>,
    /// The number of lines in the input (a last line without a newline counts).
    pub lines: usize,
    /// The number of blank (whitespace-only) lines, which carry no scene.
    pub blank_lines: usize,
    /// Objects left out for a score below [`ReadOptions::min_score`], over all scenes.
    pub below_min_score: usize,
}

/// Reads a whole scene file; `-` means standard input.
///
/// The vocabulary starts empty. Errors: [`Error::Io`] if the file cannot be
/// opened or read, [`Error::BadScene`] for the first bad line unless
/// `opts.skip_bad`, [`Error::InvalidParam`] if `opts` fail [`ReadOptions::check`].
pub fn read_corpus(path: &Path, opts: &ReadOptions) -> Result<ReadReport> {
    if path == Path::new("-") {
        let stdin = io::stdin();
        return read_corpus_from(stdin.lock(), "-", opts, Vocabulary::new());
    }
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = BufReader::with_capacity(1 << 16, file);
    read_corpus_from(reader, &path.display().to_string(), opts, Vocabulary::new())
}

/// Reads every scene from `reader`, naming it `source` in errors, and adds the
/// labels to `vocabulary` (so that ids of a model's vocabulary are kept).
///
/// The rules for each line are those of [`SceneReader`].
pub fn read_corpus_from(
    reader: impl BufRead,
    source: &str,
    opts: &ReadOptions,
    vocabulary: Vocabulary,
) -> Result<ReadReport> {
    let mut corpus = Corpus { vocabulary, scenes: Vec::new() };
    let mut scenes = SceneReader::new(reader, source, opts);
    let mut below_min_score = 0;
    for item in scenes.by_ref() {
        match item {
            Ok(raw) => {
                below_min_score += raw.below_min_score;
                corpus.push_labels(&raw.labels, raw.category);
            }
            // Already recorded in `scenes.skipped()`.
            Err(Error::BadScene { .. }) if opts.skip_bad => {}
            Err(e) => return Err(e),
        }
    }
    Ok(ReadReport {
        corpus,
        skipped: scenes.take_skipped(),
        lines: scenes.lines(),
        blank_lines: scenes.blank_lines(),
        below_min_score,
    })
}

/// Scenes read one line at a time, as they arrive (a detector, a pipe).
///
/// # The format, exactly
/// - Lines end at `\n`; a `\r` before it is dropped (CRLF files read as LF).
///   A lone `\r` does not end a line. A last line without `\n` is read.
/// - A UTF-8 byte-order mark at the very start is skipped.
/// - Blank lines (only spaces, tabs, `\r`) carry no scene and are ignored,
///   but counted ([`SceneReader::blank_lines`]); line numbers still count them.
/// - Every other line must be valid UTF-8 holding one JSON object with an
///   array under `objects_field`, a dotted path (`perception.objects` is the
///   field `objects` of the object under `perception`; a `null` on the way
///   counts as the field missing). `[]` is a valid, empty scene and is kept.
/// - Each element is a label string, a `{"label": l, "score": s}` object
///   (`class_id` or `name` may stand for `label`, an integer class id reads
///   as its decimal, `score` is optional), or a `vision_msgs/Detection2D`
///   object whose label is its hypothesis of highest score (`results[]` of
///   `{"hypothesis": {"class_id", "score"}}`, or of `{"class_id" | "id",
///   "score"}` as older releases wrote it); [`InputFormat`] narrows this. In
///   `Auto` with the default objects field, a line without `objects` but with
///   `detections` (a `Detection2DArray`) reads that array. A detection with
///   an empty `results` is an error, not a silent drop.
/// - With `min_score`, an element scored below it is left out and counted
///   ([`RawScene::below_min_score`]); an unscored element is always kept.
///   Scores are not weights: a kept object counts once, like a label.
/// - Labels are kept exactly as written, including the empty string
///   `""` and any Unicode; a label given twice counts twice. Other fields are
///   ignored. A wanted field given twice in one object is an error.
/// - With an `id_field`, the value there (any JSON) is passed through as
///   [`RawScene::id`].
/// - With a `category_field`: a string there is the category, except the
///   empty string, which means "no category" (SUN RGB-D leaves some blank);
///   a missing field or `null` also gives `None`. Any other JSON type (a
///   number, an array) is an error: it most likely means the wrong field.
///
/// # Errors and skipping
/// A bad line yields `Err(`[`Error::BadScene`]`)` naming the source, the
/// line and the problem. Without `skip_bad` that is the last item. With
/// `skip_bad` the reader yields the error, records it in
/// [`SceneReader::skipped`], and goes on with the next line, so a caller
/// may ignore such items and still learn of every skipped line. A read error
/// yields `Err(`[`Error::Io`]`)` and ends the iteration either way.
#[derive(Debug)]
pub struct SceneReader<R: BufRead> {
    reader: R,
    source: String,
    plan: Plan,
    skip_bad: bool,
    options_error: Option<Error>,
    buf: Vec<u8>,
    line: usize,
    blank_lines: usize,
    skipped: Vec<SkippedLine>,
    done: bool,
}

impl<R: BufRead> SceneReader<R> {
    /// A reader of scenes from `reader`, named `source` in errors (`-` for
    /// standard input). If `opts` fail [`ReadOptions::check`], the first item
    /// is that error and the last.
    pub fn new(reader: R, source: &str, opts: &ReadOptions) -> Self {
        SceneReader {
            reader,
            source: source.to_owned(),
            plan: Plan::new(opts),
            skip_bad: opts.skip_bad,
            options_error: opts.check().err(),
            buf: Vec::new(),
            line: 0,
            blank_lines: 0,
            skipped: Vec::new(),
            done: false,
        }
    }

    /// Lines skipped so far under `skip_bad`.
    pub fn skipped(&self) -> &[SkippedLine] {
        &self.skipped
    }

    /// Takes the lines skipped so far, leaving the list empty (for a
    /// long-running loop that reports them as it goes).
    pub fn take_skipped(&mut self) -> Vec<SkippedLine> {
        std::mem::take(&mut self.skipped)
    }

    /// Lines read so far, blank ones included.
    pub fn lines(&self) -> usize {
        self.line
    }

    /// Blank lines seen so far.
    pub fn blank_lines(&self) -> usize {
        self.blank_lines
    }

    /// Reads the next line into `self.buf` without its line ending; `false`
    /// at end of input.
    fn read_line(&mut self) -> io::Result<bool> {
        self.buf.clear();
        if self.reader.read_until(b'\n', &mut self.buf)? == 0 {
            return Ok(false);
        }
        self.line += 1;
        if self.buf.last() == Some(&b'\n') {
            self.buf.pop();
            if self.buf.last() == Some(&b'\r') {
                self.buf.pop();
            }
        }
        if self.line == 1 && self.buf.starts_with(b"\xEF\xBB\xBF") {
            self.buf.drain(..3);
        }
        Ok(true)
    }

    fn bad(&mut self, problem: String) -> Error {
        if self.skip_bad {
            self.skipped.push(SkippedLine { line: self.line, problem: problem.clone() });
        } else {
            self.done = true;
        }
        Error::BadScene { file: self.source.clone(), line: self.line, problem }
    }
}

impl<R: BufRead> Iterator for SceneReader<R> {
    type Item = Result<RawScene>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(e) = self.options_error.take() {
            self.done = true;
            return Some(Err(e));
        }
        while !self.done {
            match self.read_line() {
                Ok(true) => {}
                Ok(false) => self.done = true,
                Err(e) => {
                    self.done = true;
                    return Some(Err(Error::io(PathBuf::from(&self.source), e)));
                }
            }
            if self.done {
                break;
            }
            if self.buf.iter().all(|b| matches!(b, b' ' | b'\t' | b'\r')) {
                self.blank_lines += 1;
                continue;
            }
            return Some(match parse_line(&self.buf, &self.plan) {
                Ok(p) => Ok(RawScene {
                    line: self.line,
                    labels: p.labels,
                    scores: p.scores,
                    below_min_score: p.below_min_score,
                    category: p.category,
                    id: p.id,
                }),
                Err(problem) => Err(self.bad(problem)),
            });
        }
        None
    }
}

/// Parses one non-blank line; the error is the problem, without position.
fn parse_line(bytes: &[u8], plan: &Plan) -> Result<line::Parsed, String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("invalid UTF-8 at byte {} of the line", e.valid_up_to() + 1))?;
    plan.parse(text).map_err(|e| describe(&e))
}

/// serde_json's message, with "at line 1 column C" (each line is parsed on
/// its own, so the line is always 1) turned into "(column C)".
fn describe(e: &serde_json::Error) -> String {
    let full = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    let msg = full.strip_suffix(&suffix).unwrap_or(&full);
    let kind = match e.classify() {
        serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
            "not valid JSON: "
        }
        _ => "",
    };
    if e.column() > 0 {
        format!("{kind}{msg} (column {})", e.column())
    } else {
        format!("{kind}{msg}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn read(text: &[u8], opts: &ReadOptions) -> Result<ReadReport> {
        read_corpus_from(Cursor::new(text.to_vec()), "t.jsonl", opts, Vocabulary::new())
    }

    fn ok(text: &str) -> ReadReport {
        read(text.as_bytes(), &ReadOptions::default()).unwrap()
    }

    /// The (line, problem) of the error reading `text`, or a panic.
    fn bad(text: &[u8]) -> (usize, String) {
        match read(text, &ReadOptions::default()) {
            Err(Error::BadScene { file, line, problem }) => {
                assert_eq!(file, "t.jsonl");
                (line, problem)
            }
            other => panic!("expected BadScene, got {other:?}"),
        }
    }

    fn labels(r: &ReadReport, scene: usize) -> Vec<&str> {
        let c = &r.corpus;
        c.scenes()[scene].objects.iter().map(|&id| c.vocabulary().label(id)).collect()
    }

    const GOOD: &str = "{\"objects\": [\"cup\"]}\n";

    #[test]
    fn reads_scenes_and_grows_the_vocabulary() {
        let r = ok("{\"objects\": [\"cup\", \"plate\"], \"x\": {\"y\": [1]}}\n{\"objects\": [\"fork\", \"cup\"]}\n");
        assert_eq!(r.corpus.len(), 2);
        assert_eq!(r.corpus.vocabulary().labels(), ["cup", "plate", "fork"]);
        assert_eq!(r.corpus.scenes()[1].objects, [2, 0]);
        assert_eq!((r.lines, r.blank_lines, r.skipped.len()), (2, 0, 0));
    }

    #[test]
    fn keeps_a_given_vocabulary() {
        let v = Vocabulary::from_labels(["fork", "knife"]);
        let r = read_corpus_from(Cursor::new(GOOD), "-", &ReadOptions::default(), v).unwrap();
        assert_eq!(r.corpus.vocabulary().labels(), ["fork", "knife", "cup"]);
        assert_eq!(r.corpus.scenes()[0].objects, [2]);
    }

    #[test]
    fn not_json_names_the_line() {
        let (line, p) = bad(format!("{GOOD}{GOOD}{{\"objects\": [\"cup\"\n").as_bytes());
        assert_eq!(line, 3);
        assert!(p.starts_with("not valid JSON"), "{p}");
        let (line, p) = bad(format!("{GOOD}hello\n").as_bytes());
        assert_eq!(line, 2);
        assert!(p.contains("column 1"), "{p}");
    }

    #[test]
    fn trailing_garbage_is_an_error() {
        let (line, p) = bad(b"{\"objects\": []} {\"objects\": []}\n");
        assert_eq!(line, 1);
        assert!(p.contains("trailing characters"), "{p}");
    }

    #[test]
    fn not_an_object_names_the_line() {
        for text in ["[\"cup\"]", "3", "\"cup\"", "null"] {
            let (line, p) = bad(format!("{GOOD}\n{text}\n").as_bytes());
            assert_eq!(line, 3, "{text}");
            assert!(p.contains("expected a JSON object"), "{text}: {p}");
        }
    }

    #[test]
    fn missing_field_names_the_line_and_field() {
        let (line, p) = bad(format!("{GOOD}{{\"objets\": [\"cup\"]}}\n").as_bytes());
        assert_eq!((line, p.as_str()), (2, "no field \"objects\" (column 19)"));
    }

    #[test]
    fn field_not_an_array() {
        let (line, p) = bad(format!("{GOOD}{GOOD}{GOOD}{{\"objects\": \"cup\"}}\n").as_bytes());
        assert_eq!(line, 4);
        assert!(
            p.contains("invalid type: string \"cup\", expected an array of labels or detections"),
            "{p}"
        );
    }

    #[test]
    fn non_string_element_names_its_index() {
        let (line, p) = bad(format!("{GOOD}{{\"objects\": [\"cup\", \"mug\", 7]}}\n").as_bytes());
        assert_eq!(line, 2);
        assert!(
            p.contains("integer `7`, expected a label, a {label, score} object or a detection as element 2 (0-based) of \"objects\""),
            "{p}"
        );
        let (_, p) = bad(b"{\"objects\": [[\"cup\"]]}\n");
        assert!(
            p.contains(
                "sequence, expected a label, a {label, score} object or a detection as element 0"
            ),
            "{p}"
        );
        let (_, p) = bad(b"{\"objects\": [null]}\n");
        assert!(p.contains("element 0"), "{p}");
    }

    #[test]
    fn field_given_twice_is_an_error() {
        let (line, p) = bad(b"{\"objects\": [\"a\"], \"objects\": [\"b\"]}\n");
        assert_eq!(line, 1);
        assert!(p.contains("field \"objects\" appears twice"), "{p}");
    }

    #[test]
    fn invalid_utf8_names_the_line_and_byte() {
        let mut text = format!("{GOOD}{GOOD}").into_bytes();
        text.extend_from_slice(b"{\"objects\": [\"caf\xE9\"]}\n");
        let (line, p) = bad(&text);
        assert_eq!((line, p.as_str()), (3, "invalid UTF-8 at byte 18 of the line"));
    }

    #[test]
    fn skip_bad_counts_and_lists() {
        let text = format!("{GOOD}oops\n{GOOD}{{\"objects\": [1]}}\n\n{GOOD}[]\n");
        let r = read(text.as_bytes(), &ReadOptions::default().skip_bad(true)).unwrap();
        assert_eq!(r.corpus.len(), 3);
        assert_eq!(r.skipped.iter().map(|s| s.line).collect::<Vec<_>>(), [2, 4, 7]);
        assert!(r.skipped[1].problem.contains("element 0"));
        assert_eq!((r.lines, r.blank_lines), (7, 1));
    }

    #[test]
    fn streaming_yields_skipped_lines_as_errors_and_records_them() {
        let text = format!("{GOOD}oops\n{GOOD}");
        let opts = ReadOptions::default().skip_bad(true);
        let mut reader = SceneReader::new(Cursor::new(text), "det", &opts);
        assert_eq!(reader.next().unwrap().unwrap().line, 1);
        let e = reader.next().unwrap().unwrap_err();
        assert!(e.to_string().starts_with("det:2: not valid JSON"), "{e}");
        assert_eq!(reader.skipped().len(), 1);
        assert_eq!(reader.next().unwrap().unwrap().line, 3);
        assert!(reader.next().is_none());
        assert_eq!(reader.take_skipped()[0].line, 2);
        assert!(reader.skipped().is_empty());
    }

    #[test]
    fn without_skip_bad_the_first_error_ends_the_stream() {
        let text = format!("oops\n{GOOD}");
        let mut reader = SceneReader::new(Cursor::new(text), "det", &ReadOptions::default());
        assert!(reader.next().unwrap().is_err());
        assert!(reader.next().is_none());
        assert!(reader.skipped().is_empty());
    }

    #[test]
    fn bom_is_skipped() {
        let text = format!("\u{FEFF}{GOOD}{GOOD}");
        let r = ok(&text);
        assert_eq!(r.corpus.len(), 2);
        assert_eq!(r.corpus.vocabulary().labels(), ["cup"]);
        // A BOM anywhere else is not whitespace to JSON.
        let (line, _) = bad(format!("{GOOD}\u{FEFF}{GOOD}").as_bytes());
        assert_eq!(line, 2);
    }

    #[test]
    fn crlf_line_endings() {
        let r = ok("{\"objects\": [\"cup\"]}\r\n{\"objects\": [\"mug\"]}\r\n\r\n");
        assert_eq!(r.corpus.vocabulary().labels(), ["cup", "mug"]);
        assert_eq!((r.lines, r.blank_lines), (3, 1));
        let (line, _) = bad(b"{\"objects\": []}\r\n\r\n{\r\n");
        assert_eq!(line, 3);
    }

    #[test]
    fn blank_lines_are_ignored_but_counted() {
        let r = ok(&format!("\n  \t\n{GOOD}\n{GOOD}\n"));
        assert_eq!(r.corpus.len(), 2);
        assert_eq!((r.lines, r.blank_lines), (6, 4));
        let (line, _) = bad(format!("\n\n{GOOD}x").as_bytes());
        assert_eq!(line, 4);
    }

    #[test]
    fn last_line_without_newline_is_read() {
        let r = ok("{\"objects\": [\"cup\"]}\n{\"objects\": [\"mug\"]}");
        assert_eq!((r.corpus.len(), r.lines), (2, 2));
    }

    #[test]
    fn empty_input_is_an_empty_corpus() {
        let r = ok("");
        assert_eq!((r.corpus.len(), r.lines), (0, 0));
    }

    #[test]
    fn empty_scenes_are_kept() {
        let r = ok(&format!("{{\"objects\": []}}\n{GOOD}"));
        assert_eq!(r.corpus.len(), 2);
        assert!(r.corpus.scenes()[0].objects.is_empty());
    }

    #[test]
    fn duplicates_count_twice() {
        let r = ok("{\"objects\": [\"cup\", \"cup\", \"plate\", \"cup\"]}\n");
        assert_eq!(r.corpus.scenes()[0].objects, [0, 0, 1, 0]);
        assert_eq!(r.corpus.tokens(), 4);
    }

    #[test]
    fn unicode_and_empty_labels_are_kept_exactly() {
        let r = ok("{\"objects\": [\"tasse à café\", \"茶杯\", \"\\u00e9\", \"é\", \"\", \"a\\nb\", \"🦀\"]}\n");
        assert_eq!(labels(&r, 0), ["tasse à café", "茶杯", "é", "é", "", "a\nb", "🦀"]);
        assert_eq!(r.corpus.vocabulary().len(), 6);
    }

    #[test]
    fn category_rules() {
        let opts = ReadOptions::default().with_category("room_type");
        let text = concat!(
            "{\"objects\": [], \"room_type\": \"kitchen\"}\n",
            "{\"objects\": [], \"room_type\": \"\"}\n",
            "{\"objects\": [], \"room_type\": null}\n",
            "{\"objects\": []}\n",
            "{\"room_type\": \"bath\\u0072oom\", \"objects\": [\"x\"]}\n",
        );
        let r = read(text.as_bytes(), &opts).unwrap();
        let cats: Vec<_> = r.corpus.scenes().iter().map(|s| s.category.as_deref()).collect();
        assert_eq!(cats, [Some("kitchen"), None, None, None, Some("bathroom")]);
        // Without a category field, categories are not read.
        let r = ok(text);
        assert!(r.corpus.scenes().iter().all(|s| s.category.is_none()));
    }

    #[test]
    fn non_string_category_is_an_error() {
        let opts = ReadOptions::default().with_category("room_type");
        let text = "{\"objects\": []}\n{\"objects\": [], \"room_type\": 4}\n";
        match read(text.as_bytes(), &opts) {
            Err(Error::BadScene { line: 2, problem, .. }) => {
                assert!(
                    problem.contains("expected a string or null under \"room_type\""),
                    "{problem}"
                )
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn other_field_names() {
        let opts = ReadOptions::new("labels").with_category("scene_type");
        let text = "{\"objects\": 5, \"labels\": [\"a\"], \"scene_type\": \"lab\"}\n";
        let r = read(text.as_bytes(), &opts).unwrap();
        assert_eq!(labels(&r, 0), ["a"]);
        assert_eq!(r.corpus.scenes()[0].category.as_deref(), Some("lab"));
    }

    #[test]
    fn same_field_for_objects_and_category_is_refused() {
        let opts = ReadOptions::default().with_category("objects");
        assert!(matches!(read(GOOD.as_bytes(), &opts), Err(Error::InvalidParam { .. })));
    }

    #[test]
    fn huge_label_and_huge_line() {
        let label = "x".repeat(1 << 20);
        let many: Vec<String> = (0..100_000).map(|i| format!("\"o{}\"", i % 5000)).collect();
        let text =
            format!("{{\"objects\": [\"{label}\"]}}\n{{\"objects\": [{}]}}\n", many.join(","));
        let r = ok(&text);
        assert_eq!(r.corpus.vocabulary().label(0).len(), 1 << 20);
        assert_eq!(r.corpus.scenes()[1].objects.len(), 100_000);
        assert_eq!(r.corpus.vocabulary().len(), 5001);
    }

    #[test]
    fn deep_nesting_does_not_overflow_the_stack() {
        let (open, close) = ("[".repeat(100_000), "]".repeat(100_000));
        // Ignored fields are skipped without recursion.
        let r = ok(&format!("{{\"objects\": [], \"x\": {open}{close}}}\n"));
        assert_eq!(r.corpus.len(), 1);
        // A nested element is refused at its first bracket.
        let (line, p) = bad(format!("{{\"objects\": {open}{close}}}\n").as_bytes());
        assert_eq!(line, 1);
        assert!(p.contains("element 0"), "{p}");
    }

    /// The scenes of `text` read with `opts`, or a panic.
    fn scenes_of(text: &str, opts: &ReadOptions) -> Vec<RawScene> {
        SceneReader::new(Cursor::new(text.to_owned()), "t.jsonl", opts)
            .collect::<Result<Vec<_>>>()
            .unwrap()
    }

    /// The problem reading the one line `text` with `opts`.
    fn problem(text: &str, opts: &ReadOptions) -> String {
        match SceneReader::new(Cursor::new(text.to_owned()), "t.jsonl", opts).next() {
            Some(Err(Error::BadScene { problem, .. })) => problem,
            other => panic!("expected BadScene, got {other:?}"),
        }
    }

    /// A `vision_msgs/Detection2DArray` as a ROS 2 bridge writes it.
    const DETECTION_ARRAY: &str = concat!(
        "{\"header\": {\"stamp\": {\"sec\": 17, \"nanosec\": 5}, \"frame_id\": \"cam\"},",
        " \"detections\": [",
        "{\"id\": \"track-1\", \"bbox\": {\"size_x\": 3.0}, \"results\": [",
        "{\"hypothesis\": {\"class_id\": \"cup\", \"score\": 0.4}, \"pose\": {}},",
        "{\"hypothesis\": {\"class_id\": \"mug\", \"score\": 0.7}, \"pose\": {}}]},",
        "{\"results\": [{\"hypothesis\": {\"class_id\": \"plate\", \"score\": 0.2}}]},",
        "{\"results\": [{\"id\": \"fork\", \"score\": 0.9}]}]}\n"
    );

    #[test]
    fn scored_objects_are_read_with_their_scores() {
        let text =
            "{\"objects\": [\"cup\", {\"label\": \"mug\", \"score\": 0.25}, {\"class_id\": 7}]}\n";
        let s = &scenes_of(text, &ReadOptions::default())[0];
        assert_eq!(s.labels, ["cup", "mug", "7"]);
        assert_eq!(s.scores, [None, Some(0.25), None]);
        let s = &scenes_of(text, &ReadOptions::default().with_min_score(Some(0.5)))[0];
        assert_eq!((&s.labels, s.below_min_score), (&vec!["cup".to_owned(), "7".into()], 1));
    }

    #[test]
    fn vision_msgs_detections_take_their_best_hypothesis() {
        for opts in
            [ReadOptions::default(), ReadOptions::default().with_format(InputFormat::VisionMsgs)]
        {
            let s = &scenes_of(DETECTION_ARRAY, &opts)[0];
            assert_eq!(s.labels, ["mug", "plate", "fork"], "{opts:?}");
            assert_eq!(s.scores, [Some(0.7), Some(0.2), Some(0.9)]);
        }
        let opts = ReadOptions::default().with_min_score(Some(0.3)).with_id("header.stamp");
        let s = &scenes_of(DETECTION_ARRAY, &opts)[0];
        assert_eq!((&s.labels, s.below_min_score), (&vec!["mug".to_owned(), "fork".into()], 1));
        assert_eq!(s.id, Some(serde_json::json!({"sec": 17, "nanosec": 5})));
        let r = read(DETECTION_ARRAY.as_bytes(), &opts).unwrap();
        assert_eq!((r.corpus.tokens(), r.below_min_score), (2, 1));
    }

    #[test]
    fn formats_narrow_what_an_element_may_be() {
        let labels = ReadOptions::default().with_format(InputFormat::Labels);
        let p = problem(DETECTION_ARRAY, &labels);
        assert_eq!(p, "no field \"objects\" (column 376)");
        let p = problem(&DETECTION_ARRAY.replace("detections", "objects"), &labels);
        assert!(p.contains("element 0 (0-based) of \"objects\" has no label"), "{p}");
        let vm = ReadOptions::default().with_format(InputFormat::VisionMsgs);
        let p = problem("{\"detections\": [\"cup\"]}", &vm);
        assert!(p.contains("expected a vision_msgs Detection2D object as element 0"), "{p}");
        let p = problem("{\"detections\": [{\"results\": []}]}", &vm);
        assert!(
            p.contains("element 0 (0-based) of \"detections\" has an empty \"results\""),
            "{p}"
        );
        let p = problem("{\"objects\": [{\"label\": \"a\", \"name\": \"b\"}]}", &labels);
        assert!(p.contains("more than one label field"), "{p}");
        let p = problem("{\"objects\": [{\"label\": \"a\", \"score\": \"high\"}]}", &labels);
        assert!(p.contains("invalid type: string \"high\""), "{p}");
    }

    #[test]
    fn objects_present_win_over_detections() {
        let text = "{\"detections\": [{\"results\": [{\"id\": \"x\"}]}], \"objects\": [\"a\"]}\n";
        assert_eq!(scenes_of(text, &ReadOptions::default())[0].labels, ["a"]);
    }

    #[test]
    fn nested_paths_are_followed() {
        let opts =
            ReadOptions::new("perception.objects").with_category("meta.room").with_id("meta.seq");
        let text = concat!(
            "{\"meta\": {\"seq\": 4, \"room\": \"lab\"}, \"perception\": {\"objects\": [\"a\"], \"x\": 1}}\n",
            "{\"perception\": {\"objects\": []}, \"meta\": null}\n",
        );
        let s = scenes_of(text, &opts);
        assert_eq!(s[0].labels, ["a"]);
        assert_eq!(s[0].category.as_deref(), Some("lab"));
        assert_eq!(s[0].id, Some(serde_json::json!(4)));
        assert_eq!((s[1].id.as_ref(), s[1].category.as_ref()), (None, None));
        let p = problem("{\"perception\": null}", &opts);
        assert!(p.starts_with("no field \"perception.objects\""), "{p}");
        let p = problem("{\"perception\": 3}", &opts);
        assert!(p.contains("expected an object or null under \"perception\""), "{p}");
        let p = problem("{\"perception\": {\"objects\": [], \"objects\": []}}", &opts);
        assert!(p.contains("field \"perception.objects\" appears twice"), "{p}");
    }

    #[test]
    fn clashing_or_empty_paths_are_refused() {
        for opts in [
            ReadOptions::new("a.b").with_id("a"),
            ReadOptions::new("a").with_id("a.b"),
            ReadOptions::new("a").with_category("a"),
            ReadOptions::new("a..b"),
            ReadOptions::default().with_min_score(Some(f64::NAN)),
        ] {
            assert!(matches!(opts.check(), Err(Error::InvalidParam { .. })), "{opts:?}");
        }
        assert!(ReadOptions::new("a.b").with_id("a.c").check().is_ok());
    }

    #[test]
    fn missing_file_is_an_io_error() {
        let e = read_corpus(Path::new("/no/such/dir/scenes.jsonl"), &ReadOptions::default());
        match e {
            Err(Error::Io { path, .. }) => assert_eq!(path, Path::new("/no/such/dir/scenes.jsonl")),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn read_errors_are_io_errors() {
        struct Failing;
        impl io::Read for Failing {
            fn read(&mut self, _: &mut [u8]) -> io::Result<usize> {
                Err(io::Error::other("disk on fire"))
            }
        }
        let e = read_corpus_from(
            BufReader::new(Failing),
            "f",
            &ReadOptions::default(),
            Vocabulary::new(),
        );
        assert!(matches!(e, Err(Error::Io { .. })), "{e:?}");
    }

    #[test]
    fn reads_a_file_from_disk() {
        let path = std::env::temp_dir().join(format!("cinet-scenes-{}.jsonl", std::process::id()));
        std::fs::write(&path, format!("{GOOD}bad\n")).unwrap();
        let e = read_corpus(&path, &ReadOptions::default()).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}:2: not valid JSON: expected value (column 1)", path.display())
        );
        let r = read_corpus(&path, &ReadOptions::default().skip_bad(true)).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!((r.corpus.len(), r.skipped.len()), (1, 1));
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..400), skip: bool) {
            let opts = ReadOptions::default().with_category("c").skip_bad(skip);
            if let Ok(r) = read(&bytes, &opts) {
                proptest::prop_assert_eq!(r.corpus.len() + r.skipped.len() + r.blank_lines, r.lines);
            }
        }

        #[test]
        fn jsonish_lines_never_panic(lines in proptest::collection::vec("[{}\\[\\]\",: a-z0-9\\\\nul]{0,40}", 0..8)) {
            let text = lines.iter().map(|l| format!("{{\"objects\": [{l}\n")).collect::<String>();
            let opts = ReadOptions::default().skip_bad(true);
            let r = read(text.as_bytes(), &opts).unwrap();
            proptest::prop_assert_eq!(r.corpus.len() + r.skipped.len() + r.blank_lines, r.lines);
        }

        #[test]
        fn any_labels_round_trip(scenes in proptest::collection::vec(proptest::collection::vec(".{0,6}", 0..5), 0..5)) {
            let text: String = scenes
                .iter()
                .map(|s| serde_json::json!({ "objects": s }).to_string() + "\n")
                .collect();
            let r = read(text.as_bytes(), &ReadOptions::default()).unwrap();
            proptest::prop_assert_eq!(r.corpus.len(), scenes.len());
            for (i, s) in scenes.iter().enumerate() {
                proptest::prop_assert_eq!(&labels(&r, i), s);
            }
        }
    }
}
