//! The model file: an [`LdaModel`]'s whole state as JSON, with a format tag
//! and version, so a robot can stop and resume without losing what it
//! learned. Counts are not stored: they are rebuilt from the assignments on
//! load, and every id is checked, so a damaged file is refused, never
//! half-read.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::rng::Rng;
use crate::{Error, LdaModel, Result, Vocabulary};

/// The `format` tag of model files.
pub const MODEL_FORMAT: &str = "cinet-lda-model";
/// The model file version this build reads and writes.
pub const MODEL_FORMAT_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct ModelFile {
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

impl LdaModel {
    /// The model as the JSON text of a model file.
    pub fn to_json(&self) -> String {
        let per_scene = |v: &[u32]| -> Vec<Vec<u32>> {
            self.starts.windows(2).map(|b| v[b[0]..b[1]].to_vec()).collect()
        };
        let f = ModelFile {
            format: MODEL_FORMAT.into(),
            format_version: MODEL_FORMAT_VERSION,
            contexts: self.k,
            alpha: self.alpha,
            beta: self.beta,
            sweeps: self.sweeps,
            objects: self.vocabulary.labels().to_vec(),
            scenes: per_scene(&self.objects),
            assignments: per_scene(&self.z),
            rng: self.rng.clone(),
        };
        serde_json::to_string(&f).expect("a model always serialises")
    }

    /// Writes the model file.
    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json()).map_err(|e| Error::io(path, e))
    }

    /// Reads a model file written by [`LdaModel::save`].
    ///
    /// # Errors
    /// [`Error::BadFile`] for a file that is not a cinet model, of another
    /// format version, or inconsistent (an id out of range, lengths that
    /// disagree); [`Error::Io`] if it cannot be read.
    pub fn load(path: &Path) -> Result<LdaModel> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_json(&text).map_err(|e| e.in_file(path))
    }

    /// Parses the JSON text of a model file.
    ///
    /// # Errors
    /// [`Error::BadFile`], naming no file, saying what is wrong.
    pub fn from_json(text: &str) -> Result<LdaModel> {
        let v =
            serde_json::from_str(text).map_err(|e| Error::bad_file(format!("not JSON: {e}")))?;
        Self::from_json_value(v)
    }

    /// Builds the model from the parsed JSON of a model file (as a context
    /// model file embeds it).
    ///
    /// # Errors
    /// As [`LdaModel::from_json`].
    pub fn from_json_value(v: serde_json::Value) -> Result<LdaModel> {
        check_format(&v, MODEL_FORMAT, MODEL_FORMAT_VERSION, "model")?;
        let f: ModelFile = serde_json::from_value(v)
            .map_err(|e| Error::bad_file(format!("damaged model file: {e}")))?;
        build(f)
    }
}

/// Checks the `format` and `format_version` of a JSON file this project
/// writes (`what` names the kind in messages): the one check every JSON
/// file kind goes through.
///
/// # Errors
/// [`Error::BadFile`], naming no file, for a foreign file or another version.
pub fn check_format(v: &serde_json::Value, format: &str, version: u32, what: &str) -> Result<()> {
    let found = v.get("format").and_then(|f| f.as_str());
    if found != Some(format) {
        let found = found.map_or("no format tag".into(), |f| format!("format {f:?}"));
        return Err(Error::bad_file(format!("not a cinet {what} file ({found}, want {format:?})")));
    }
    let found = v.get("format_version").and_then(|f| f.as_u64());
    if found != Some(version as u64) {
        let found = found.map_or("missing".into(), |f| f.to_string());
        return Err(Error::bad_file(format!(
            "{what} format version {found}; this cinet reads version {version}"
        )));
    }
    Ok(())
}

/// The model of a parsed file; the error says what is inconsistent.
fn build(f: ModelFile) -> Result<LdaModel> {
    let bad = |m: String| Err(Error::bad_file(m));
    let (k, v) = (f.contexts, f.objects.len());
    if k == 0 || k > crate::params::MAX_CONTEXTS {
        return bad(format!("contexts = {k} is out of range"));
    }
    if !(f.alpha > 0.0 && f.beta > 0.0 && f.alpha.is_finite() && f.beta.is_finite()) {
        return bad("alpha and beta must be positive".into());
    }
    if f.scenes.len() != f.assignments.len() {
        return bad("scenes and assignments differ in number".into());
    }
    let vocabulary = Vocabulary::from_labels(&f.objects);
    if vocabulary.len() != v {
        return bad("an object label is listed twice".into());
    }
    let d = f.scenes.len();
    let mut m = LdaModel {
        vocabulary,
        alpha: f.alpha,
        beta: f.beta,
        k,
        objects: vec![],
        z: vec![],
        starts: vec![0],
        nd: vec![0; d * k],
        nw: vec![0; v * k],
        nk: vec![0; k],
        rng: f.rng,
        sweeps: f.sweeps,
    };
    for (s, (objs, zs)) in f.scenes.iter().zip(&f.assignments).enumerate() {
        if objs.len() != zs.len() {
            return bad(format!("scene {s}: {} objects but {} assignments", objs.len(), zs.len()));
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
