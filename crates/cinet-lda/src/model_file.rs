//! The model file: an [`LdaModel`]'s whole state as JSON, with a format tag
//! and version, so a robot can stop and resume without losing what it
//! learned. Counts are not stored: they are rebuilt from the assignments on
//! load, and every id is checked, so a damaged file is refused, never
//! half-read.
//!
//! Version 2 ends with a `digest`: FNV-1a 64 of the file's bytes as they
//! would be without it (the text up to `,"digest"`, then `}`), so a flipped
//! bit or a truncated copy is refused before anything is built. Version 1
//! files (no digest) still load. Files are written and read as a stream of
//! typed fields, never built as a `serde_json::Value`.

use std::io::{self, Write};
use std::path::Path;

use serde::{Deserialize, Serialize, Serializer};

use crate::rng::Rng;
use crate::{Error, LdaModel, Result, Vocabulary};

/// The `format` tag of model files.
pub const MODEL_FORMAT: &str = "cinet-lda-model";
/// The model file version this build writes.
pub const MODEL_FORMAT_VERSION: u32 = 2;
/// The oldest model file version this build reads (version 1 has no digest).
pub const MODEL_FORMAT_OLDEST: u32 = 1;

/// What [`write_with_digest`] appends: `,"digest":"` + 16 hex digits + `"}`.
const DIGEST_TAIL: usize = 11 + 16 + 2;

/// A model file as parsed, before it is checked; other file kinds (the
/// context model) embed it and build it with [`ModelFile::build`].
#[derive(Deserialize)]
pub struct ModelFile {
    format: String,
    format_version: u32,
    contexts: usize,
    alpha: f64,
    beta: f64,
    sweeps: usize,
    objects: Vec<String>,
    /// Per scene: object ids.
    scenes: Vec<Vec<u32>>,
    /// Per scene: the context of each token.
    assignments: Vec<Vec<u32>>,
    rng: Rng,
}

/// The model file as written, borrowing the model's arrays.
#[derive(Serialize)]
struct ModelFileRef<'a> {
    format: &'a str,
    format_version: u32,
    contexts: usize,
    alpha: f64,
    beta: f64,
    sweeps: usize,
    objects: &'a [String],
    scenes: PerScene<'a>,
    assignments: PerScene<'a>,
    rng: &'a Rng,
}

/// One flat array written as one JSON array per scene, without copying.
struct PerScene<'a> {
    starts: &'a [usize],
    values: &'a [u32],
}

impl Serialize for PerScene<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_seq(self.starts.windows(2).map(|b| &self.values[b[0]..b[1]]))
    }
}

/// The `format` and `format_version` of a file, read without building the rest.
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    format_version: Option<serde_json::Value>,
}

impl LdaModel {
    /// The model as the JSON text of a model file.
    pub fn to_json(&self) -> String {
        let mut out = vec![];
        self.write_json(&mut out).expect("writing to memory cannot fail");
        String::from_utf8(out).expect("serde_json writes UTF-8")
    }

    /// Streams the model file's JSON (digest included) to `w`.
    ///
    /// # Errors
    /// The writer's error.
    pub fn write_json(&self, w: &mut dyn Write) -> io::Result<()> {
        write_with_digest(w, |w| self.write_body(w))
    }

    /// The model file without its digest, as one JSON object.
    fn write_body(&self, w: &mut dyn Write) -> io::Result<()> {
        let f = ModelFileRef {
            format: MODEL_FORMAT,
            format_version: MODEL_FORMAT_VERSION,
            contexts: self.k,
            alpha: self.alpha,
            beta: self.beta,
            sweeps: self.sweeps,
            objects: self.vocabulary.labels(),
            scenes: PerScene { starts: &self.starts, values: &self.objects },
            assignments: PerScene { starts: &self.starts, values: &self.z },
            rng: &self.rng,
        };
        serde_json::to_writer(w, &f).map_err(io::Error::other)
    }

    /// Writes the model file atomically ([`cinet_bits::save::write_atomic`]):
    /// a crash or a full disk leaves the previous file whole.
    pub fn save(&self, path: &Path) -> Result<()> {
        cinet_bits::save::write_atomic(path, |w| self.write_json(w)).map_err(|e| Error::io(path, e))
    }

    /// Reads a model file written by [`LdaModel::save`].
    ///
    /// # Errors
    /// [`Error::BadFile`] for a file that is not a cinet model, of another
    /// format version, whose digest does not match, or inconsistent (an id
    /// out of range, lengths that disagree); [`Error::Io`] if it cannot be read.
    pub fn load(path: &Path) -> Result<LdaModel> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_json_bytes(&bytes).map_err(|e| e.in_file(path))
    }

    /// Parses the JSON text of a model file.
    ///
    /// # Errors
    /// [`Error::BadFile`], naming no file, saying what is wrong.
    pub fn from_json(text: &str) -> Result<LdaModel> {
        Self::from_json_bytes(text.as_bytes())
    }

    /// Parses the bytes of a model file: format and version, then the digest, then every field.
    ///
    /// # Errors
    /// As [`LdaModel::from_json`].
    pub fn from_json_bytes(bytes: &[u8]) -> Result<LdaModel> {
        let version =
            check_header(bytes, MODEL_FORMAT, MODEL_FORMAT_OLDEST..=MODEL_FORMAT_VERSION, "model")?;
        check_digest(bytes, version >= 2)?;
        let f: ModelFile = serde_json::from_slice(bytes)
            .map_err(|e| Error::bad_file(format!("damaged model file: {e}")))?;
        f.build()
    }
}

/// Writes the JSON object that `body` writes, followed by its digest: the
/// object's closing `}` is held back, `,"digest":"HEX"}` takes its place.
/// The one writer of every digested file kind.
///
/// # Errors
/// The writer's error, or `InvalidData` if `body` wrote no JSON object.
pub fn write_with_digest(
    w: &mut dyn Write,
    body: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let mut d = DigestWriter { inner: w, hash: 0xcbf2_9ce4_8422_2325, held: None };
    body(&mut d)?;
    if d.held != Some(b'}') {
        return Err(io::Error::new(io::ErrorKind::InvalidData, "the body is not a JSON object"));
    }
    let hash = fnv_step(d.hash, b'}');
    write!(d.inner, ",\"digest\":\"{hash:016x}\"}}")
}

/// Checks the digest that [`write_with_digest`] appended; `required` says
/// whether a file without one is refused.
///
/// # Errors
/// [`Error::BadFile`] for a digest that does not match the bytes.
pub fn check_digest(bytes: &[u8], required: bool) -> Result<()> {
    let end = bytes.iter().rposition(|b| !b.is_ascii_whitespace()).map_or(0, |i| i + 1);
    let text = &bytes[..end];
    let tail = text.len().checked_sub(DIGEST_TAIL).map(|i| &text[i..]);
    let stored = tail.filter(|t| t.starts_with(b",\"digest\":\"") && t.ends_with(b"\"}"));
    let Some(tail) = stored else {
        if required {
            return Err(Error::bad_file("no digest at the end: the file is damaged or truncated"));
        }
        return Ok(());
    };
    let hex = std::str::from_utf8(&tail[11..27]).ok();
    let stored = hex.and_then(|h| u64::from_str_radix(h, 16).ok());
    let body = &text[..text.len() - DIGEST_TAIL];
    let actual = fnv_step(cinet_bits::fnv1a(body), b'}');
    if stored != Some(actual) {
        return Err(Error::bad_file(format!(
            "digest mismatch (stored {}, content {actual:016x}): the file is damaged",
            hex.unwrap_or("unreadable")
        )));
    }
    Ok(())
}

/// One FNV-1a step.
fn fnv_step(h: u64, b: u8) -> u64 {
    (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
}

/// Hashes what passes through, holding back the last byte.
struct DigestWriter<'a> {
    inner: &'a mut dyn Write,
    hash: u64,
    held: Option<u8>,
}

impl Write for DigestWriter<'_> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let Some((&last, rest)) = buf.split_last() else { return Ok(0) };
        if let Some(h) = self.held.take() {
            self.hash = fnv_step(self.hash, h);
            self.inner.write_all(&[h])?;
        }
        self.hash = rest.iter().fold(self.hash, |h, &b| fnv_step(h, b));
        self.inner.write_all(rest)?;
        self.held = Some(last);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

/// Checks the `format` and `format_version` of a JSON file this project
/// writes (`what` names the kind in messages) without building the rest;
/// returns the version.
///
/// # Errors
/// [`Error::BadFile`], naming no file, for a file that is not JSON, a
/// foreign file or a version outside `versions`.
pub fn check_header(
    bytes: &[u8],
    format: &str,
    versions: std::ops::RangeInclusive<u32>,
    what: &str,
) -> Result<u32> {
    let h: Header = serde_json::from_slice(bytes)
        .map_err(|e| Error::bad_file(format!("not a cinet {what} file (not JSON: {e})")))?;
    let v = serde_json::json!({"format": h.format, "format_version": h.format_version});
    check_format_in(&v, format, versions, what)
}

/// Checks the `format` and `format_version` of a parsed JSON file this
/// project writes (`what` names the kind in messages): the one check every
/// JSON file kind goes through.
///
/// # Errors
/// [`Error::BadFile`], naming no file, for a foreign file or another version.
pub fn check_format(v: &serde_json::Value, format: &str, version: u32, what: &str) -> Result<()> {
    check_format_in(v, format, version..=version, what).map(drop)
}

/// [`check_format`] for a range of readable versions; returns the version found.
fn check_format_in(
    v: &serde_json::Value,
    format: &str,
    versions: std::ops::RangeInclusive<u32>,
    what: &str,
) -> Result<u32> {
    let found = v.get("format").and_then(|f| f.as_str());
    if found != Some(format) {
        let found = found.map_or("no format tag".into(), |f| format!("format {f:?}"));
        return Err(Error::bad_file(format!("not a cinet {what} file ({found}, want {format:?})")));
    }
    let found = v.get("format_version").and_then(|f| f.as_u64());
    match found.and_then(|f| u32::try_from(f).ok()) {
        Some(f) if versions.contains(&f) => Ok(f),
        _ => {
            let found = found.map_or("missing".into(), |f| f.to_string());
            let reads = if versions.start() == versions.end() {
                format!("version {}", versions.start())
            } else {
                format!("versions {} to {}", versions.start(), versions.end())
            };
            Err(Error::bad_file(format!("{what} format version {found}; this cinet reads {reads}")))
        }
    }
}

impl ModelFile {
    /// The model of a parsed file; the error says what is inconsistent.
    ///
    /// # Errors
    /// [`Error::BadFile`], naming no file.
    pub fn build(self) -> Result<LdaModel> {
        let f = self;
        let bad = |m: String| Err(Error::bad_file(m));
        if f.format != MODEL_FORMAT
            || !(MODEL_FORMAT_OLDEST..=MODEL_FORMAT_VERSION).contains(&f.format_version)
        {
            return bad(format!("not a {MODEL_FORMAT} version 1 or 2 object"));
        }
        let (k, v) = (f.contexts, f.objects.len());
        if k == 0 || k > crate::params::MAX_CONTEXTS {
            return bad(format!("contexts = {k} is out of range"));
        }
        if !(f.alpha > 0.0 && f.beta > 0.0 && f.alpha.is_finite() && f.beta.is_finite()) {
            return bad("alpha and beta must be positive".into());
        }
        if !f.rng.is_valid() {
            return bad("the random generator's state is all zeros".into());
        }
        if f.scenes.len() != f.assignments.len() {
            return bad("scenes and assignments differ in number".into());
        }
        let vocabulary = Vocabulary::from_labels(&f.objects);
        if vocabulary.len() != v {
            return bad("an object label is listed twice".into());
        }
        let d = f.scenes.len();
        let tokens = f.scenes.iter().map(Vec::len).sum();
        let mut m = LdaModel {
            vocabulary,
            alpha: f.alpha,
            beta: f.beta,
            k,
            objects: Vec::with_capacity(tokens),
            z: Vec::with_capacity(tokens),
            starts: Vec::with_capacity(d + 1),
            nd: vec![0; d * k],
            nw: vec![0; v * k],
            nk: vec![0; k],
            rng: f.rng,
            sweeps: f.sweeps,
            threads: None,
        };
        m.starts.push(0);
        for (s, (objs, zs)) in f.scenes.iter().zip(&f.assignments).enumerate() {
            if objs.len() != zs.len() {
                return bad(format!(
                    "scene {s}: {} objects but {} assignments",
                    objs.len(),
                    zs.len()
                ));
            }
            for (&w, &c) in objs.iter().zip(zs) {
                if w as usize >= v || c as usize >= k {
                    return bad(format!("scene {s}: object {w} or context {c} out of range"));
                }
                m.objects.push(w);
                m.z.push(c);
                m.nd[s * k + c as usize] += 1;
                m.nw[w as usize * k + c as usize] += 1;
                m.nk[c as usize] += 1;
            }
            m.starts.push(m.objects.len());
        }
        Ok(m)
    }
}
