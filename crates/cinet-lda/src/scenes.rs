//! Reading scenes from JSON Lines: a whole file into a [`Corpus`]
//! ([`read_corpus`], [`read_corpus_from`]) or one scene at a time for the
//! online loop ([`SceneReader`]).
//!
//! This module owns the input format of `../shared/docs/design.md` and its error messages
//! (file, 1-based line, problem). It does not own the [`Corpus`] or
//! [`Vocabulary`] types, nor any writing of files.

use std::fmt;
use std::fs::File;
use std::io::{self, BufRead, BufReader};
use std::path::{Path, PathBuf};

use serde::de::{self, DeserializeSeed, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};

use crate::{Corpus, Error, Result, Vocabulary};

/// How to read a scene file.
///
/// | field | default | purpose |
/// |---|---|---|
/// | `objects_field` | `"objects"` | the field holding the array of object labels |
/// | `category_field` | `None` | the field holding the scene's category, if wanted |
/// | `skip_bad` | `false` | skip bad lines (counted and listed) instead of failing |
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadOptions {
    /// The field that holds the scene's object labels (`--objects-field`).
    pub objects_field: String,
    /// The field that holds the scene's category (`--category-field`), if any.
    /// It must differ from `objects_field`.
    pub category_field: Option<String>,
    /// Skip lines that are not valid scenes, listing them in the report,
    /// instead of stopping at the first one.
    pub skip_bad: bool,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions { objects_field: "objects".to_owned(), category_field: None, skip_bad: false }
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

    /// These options, with `skip_bad` set to `skip`.
    pub fn skip_bad(mut self, skip: bool) -> Self {
        self.skip_bad = skip;
        self
    }

    /// Checks that the options make sense: the category field, if any, must
    /// differ from the objects field.
    pub fn check(&self) -> Result<()> {
        match &self.category_field {
            Some(c) if *c == self.objects_field => {
                Err(Error::param("category-field", c, "must differ from --objects-field"))
            }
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
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawScene {
    /// 1-based line number in the input.
    pub line: usize,
    /// The object labels, in input order; a label listed twice appears twice.
    pub labels: Vec<String>,
    /// The category, if a category field was asked for and the line has a
    /// non-empty string there (see [`SceneReader`] for the exact rule).
    pub category: Option<String>,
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
    for item in scenes.by_ref() {
        match item {
            Ok(raw) => {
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
///   array of strings under `objects_field`. `[]` is a valid, empty scene and
///   is kept. Labels are kept exactly as written, including the empty string
///   `""` and any Unicode; a label given twice counts twice. Other fields are
///   ignored. A field given twice in one object is an error.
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
    objects_field: String,
    category_field: Option<String>,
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
            objects_field: opts.objects_field.clone(),
            category_field: opts.category_field.clone(),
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
            let fields =
                Fields { objects: &self.objects_field, category: self.category_field.as_deref() };
            return Some(match parse_line(&self.buf, fields) {
                Ok((labels, category)) => Ok(RawScene { line: self.line, labels, category }),
                Err(problem) => Err(self.bad(problem)),
            });
        }
        None
    }
}

/// The field names a line is read with.
#[derive(Clone, Copy)]
struct Fields<'a> {
    objects: &'a str,
    category: Option<&'a str>,
}

/// Parses one non-blank line; the error is the problem, without position.
fn parse_line(bytes: &[u8], fields: Fields<'_>) -> Result<(Vec<String>, Option<String>), String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("invalid UTF-8 at byte {} of the line", e.valid_up_to() + 1))?;
    let mut de = serde_json::Deserializer::from_str(text);
    let scene = SceneSeed(fields).deserialize(&mut de).and_then(|s| de.end().map(|()| s));
    scene.map_err(|e| describe(&e))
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

/// Reads one scene object, keeping only the two wanted fields.
struct SceneSeed<'a>(Fields<'a>);

impl<'de> DeserializeSeed<'de> for SceneSeed<'_> {
    type Value = (Vec<String>, Option<String>);

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_map(self)
    }
}

impl<'de> Visitor<'de> for SceneSeed<'_> {
    type Value = (Vec<String>, Option<String>);

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a JSON object with an array of strings under \"{}\"", self.0.objects)
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut labels: Option<Vec<String>> = None;
        let mut category: Option<Option<String>> = None;
        while let Some(key) = map.next_key_seed(KeySeed(self.0))? {
            match key {
                Key::Objects if labels.is_some() => return Err(twice(self.0.objects)),
                Key::Objects => labels = Some(map.next_value_seed(LabelsSeed(self.0.objects))?),
                Key::Category(name) if category.is_some() => return Err(twice(name)),
                Key::Category(name) => category = Some(map.next_value_seed(CategorySeed(name))?),
                Key::Other => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        let labels = labels
            .ok_or_else(|| de::Error::custom(format_args!("no field \"{}\"", self.0.objects)))?;
        Ok((labels, category.flatten()))
    }
}

fn twice<E: de::Error>(field: &str) -> E {
    E::custom(format_args!("field \"{field}\" appears twice"))
}

/// Which of the wanted fields a key is.
enum Key<'a> {
    Objects,
    Category(&'a str),
    Other,
}

/// Compares a key with the wanted field names without allocating.
struct KeySeed<'a>(Fields<'a>);

impl<'de, 'a> DeserializeSeed<'de> for KeySeed<'a> {
    type Value = Key<'a>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_str(self)
    }
}

impl<'a> Visitor<'_> for KeySeed<'a> {
    type Value = Key<'a>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a field name")
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(if v == self.0.objects {
            Key::Objects
        } else {
            match self.0.category {
                Some(c) if c == v => Key::Category(c),
                _ => Key::Other,
            }
        })
    }
}

/// Reads the array of labels under the objects field.
struct LabelsSeed<'a>(&'a str);

impl<'de> DeserializeSeed<'de> for LabelsSeed<'_> {
    type Value = Vec<String>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for LabelsSeed<'_> {
    type Value = Vec<String>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "an array of strings under \"{}\"", self.0)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut labels = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
        while let Some(label) =
            seq.next_element_seed(LabelSeed { field: self.0, index: labels.len() })?
        {
            labels.push(label);
        }
        Ok(labels)
    }
}

/// Reads one label; its `expecting` names the element, so a non-string
/// element gives "expected a string as element 3 of \"objects\"".
struct LabelSeed<'a> {
    field: &'a str,
    index: usize,
}

impl<'de> DeserializeSeed<'de> for LabelSeed<'_> {
    type Value = String;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_string(self)
    }
}

impl Visitor<'_> for LabelSeed<'_> {
    type Value = String;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a string as element {} (0-based) of \"{}\"", self.index, self.field)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.to_owned())
    }

    fn visit_string<E: de::Error>(self, v: String) -> Result<Self::Value, E> {
        Ok(v)
    }
}

/// Reads the category field: a string, `""` or `null` (both `None`).
struct CategorySeed<'a>(&'a str);

impl<'de> DeserializeSeed<'de> for CategorySeed<'_> {
    type Value = Option<String>;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl Visitor<'_> for CategorySeed<'_> {
    type Value = Option<String>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "a string or null under \"{}\"", self.0)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
        Ok((!v.is_empty()).then(|| v.to_owned()))
    }

    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
    }

    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(None)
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
        assert!(p.contains("invalid type: string \"cup\", expected an array of strings"), "{p}");
    }

    #[test]
    fn non_string_element_names_its_index() {
        let (line, p) = bad(format!("{GOOD}{{\"objects\": [\"cup\", \"mug\", 7]}}\n").as_bytes());
        assert_eq!(line, 2);
        assert!(
            p.contains("integer `7`, expected a string as element 2 (0-based) of \"objects\""),
            "{p}"
        );
        let (_, p) = bad(b"{\"objects\": [[\"cup\"]]}\n");
        assert!(p.contains("sequence, expected a string as element 0"), "{p}");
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
