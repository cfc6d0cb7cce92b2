//! What each context of a model is: its size, its share of scenes, its top
//! objects, and a short name, automatic or given by a user.
//!
//! Owns the names (automatic ones, user ones and the files that keep them)
//! and the `inspect` summary; the model files themselves are
//! [`crate::context_model`]'s and `cinet_lda::model_file`'s. Printing is
//! the CLI's.
//!
//! # Automatic names
//! A context is named by its two most *distinctive* objects, joined by `+`
//! (`bed+pillow`): objects ranked by
//!
//! d(o, c) = p(o|c) ln(p(o|c) / p(o)),   p(o) = Σ_c' p(c') p(o|c'),
//!
//! the object's term in the Kullback-Leibler divergence of the context
//! from the whole model. The ratio alone (lift) would favour rare objects
//! seen once in the context; weighted by p(o|c), an object must be both
//! frequent in the context and rarer elsewhere. Where two contexts get the
//! same name, both take a third object; if still equal, ` #c` is appended.
//! A context with no tokens is `empty`.

use std::collections::BTreeMap;
use std::path::Path;

use cinet_lda::LdaModel;
use serde_json::json;

use crate::context_model::{ContextModel, CONTEXT_MODEL_FORMAT};
use crate::error::{Error, Result};

/// User-given context names, by context id.
pub type ContextNames = BTreeMap<usize, String>;

/// The `format` of `inspect`'s JSON output (and of `serve`'s `GET /model`).
pub const INSPECT_FORMAT: &str = "cinet.inspect";
/// The version of [`INSPECT_FORMAT`].
pub const INSPECT_VERSION: u32 = 1;

/// Objects per automatic name (before a clash asks for one more).
pub const NAME_OBJECTS: usize = 2;

/// One context, as `inspect` shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct ContextReport {
    /// The context id (column of theta, row of phi).
    pub id: usize,
    /// The user's name if there is one, else the automatic name.
    pub name: String,
    /// Whether `name` was given by a user.
    pub named: bool,
    /// Scenes whose most probable context this is.
    pub scenes: usize,
    /// `scenes` over all scenes of the model (0 for a model without scenes).
    pub share: f64,
    /// p(c): the context's share of all tokens.
    pub p_context: f64,
    /// The `top` objects by p(o|c), largest first (ties to the lower object id).
    pub top: Vec<(String, f64)>,
    /// The `top` objects by distinctiveness d(o, c), with their lift p(o|c)/p(o).
    pub distinctive: Vec<(String, f64)>,
}

/// Every context of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    /// One report per context, in id order.
    pub contexts: Vec<ContextReport>,
    /// Scenes in the model.
    pub scenes: usize,
    /// Objects the model knows.
    pub objects: usize,
    /// Tokens in the model.
    pub tokens: usize,
}

/// Inspects `lda` with the user's `names`, listing `top` objects per context.
pub fn inspect(lda: &LdaModel, names: &ContextNames, top: usize) -> Inspection {
    let phi = lda.p_object_given_context();
    let p_c = lda.p_context();
    let p_o = p_objects(&phi, &p_c);
    let auto = auto_names_from(lda, &phi, &p_o);
    let mut per_context = vec![0usize; lda.contexts()];
    lda.scene_contexts().into_iter().for_each(|c| per_context[c] += 1);
    let label = |o: usize| lda.vocabulary().label(o as u32).to_owned();
    let contexts = (0..lda.contexts())
        .map(|c| {
            let d = distinctiveness(&phi[c], &p_o);
            ContextReport {
                id: c,
                name: names.get(&c).cloned().unwrap_or_else(|| auto[c].clone()),
                named: names.contains_key(&c),
                scenes: per_context[c],
                share: per_context[c] as f64 / lda.scenes().max(1) as f64,
                p_context: p_c[c],
                top: ranked(&phi[c], top).into_iter().map(|o| (label(o), phi[c][o])).collect(),
                distinctive: ranked(&d, top)
                    .into_iter()
                    .map(|o| (label(o), phi[c][o] / p_o[o]))
                    .collect(),
            }
        })
        .collect();
    Inspection {
        contexts,
        scenes: lda.scenes(),
        objects: lda.vocabulary().len(),
        tokens: lda.tokens(),
    }
}

impl Inspection {
    /// The JSON object of the command-line contract (`inspect --json`, `GET /model`).
    pub fn to_json(&self) -> serde_json::Value {
        let pairs = |v: &[(String, f64)], key: &str| -> Vec<serde_json::Value> {
            v.iter().map(|(o, p)| json!({ "object": o, key: p })).collect()
        };
        let contexts: Vec<_> = self
            .contexts
            .iter()
            .map(|c| {
                json!({
                    "id": c.id, "name": c.name, "named": c.named, "scenes": c.scenes,
                    "share": c.share, "p_context": c.p_context, "top": pairs(&c.top, "p"),
                    "distinctive": pairs(&c.distinctive, "lift"),
                })
            })
            .collect();
        json!({
            "format": INSPECT_FORMAT, "version": INSPECT_VERSION,
            "scenes": self.scenes, "objects": self.objects, "tokens": self.tokens,
            "contexts": contexts,
        })
    }
}

/// The name of every context: the user's where given, else the automatic one.
pub fn context_names(lda: &LdaModel, names: &ContextNames) -> Vec<String> {
    let mut all = auto_names(lda);
    for (&c, n) in names {
        if let Some(slot) = all.get_mut(c) {
            slot.clone_from(n);
        }
    }
    all
}

/// The automatic name of every context (see the module docs).
pub fn auto_names(lda: &LdaModel) -> Vec<String> {
    let phi = lda.p_object_given_context();
    let p_o = p_objects(&phi, &lda.p_context());
    auto_names_from(lda, &phi, &p_o)
}

fn auto_names_from(lda: &LdaModel, phi: &[Vec<f64>], p_o: &[f64]) -> Vec<String> {
    let counts = lda.context_counts();
    let ranks: Vec<Vec<usize>> =
        phi.iter().map(|row| ranked(&distinctiveness(row, p_o), NAME_OBJECTS + 1)).collect();
    let name = |c: usize, n: usize| -> String {
        if counts[c] == 0 {
            return "empty".into();
        }
        let labels: Vec<&str> =
            ranks[c].iter().take(n).map(|&o| lda.vocabulary().label(o as u32)).collect();
        labels.join("+")
    };
    let mut names: Vec<String> = (0..phi.len()).map(|c| name(c, NAME_OBJECTS)).collect();
    let clashes = |names: &[String], c: usize| names.iter().filter(|n| **n == names[c]).count() > 1;
    let longer: Vec<usize> = (0..names.len()).filter(|&c| clashes(&names, c)).collect();
    for &c in &longer {
        names[c] = name(c, NAME_OBJECTS + 1);
    }
    let still: Vec<usize> = (0..names.len()).filter(|&c| clashes(&names, c)).collect();
    for c in still {
        names[c] = format!("{} #{c}", names[c]);
    }
    names
}

/// p(o) = Σ_c p(c) p(o|c) for every object.
fn p_objects(phi: &[Vec<f64>], p_c: &[f64]) -> Vec<f64> {
    let v = phi.first().map_or(0, Vec::len);
    (0..v).map(|o| phi.iter().zip(p_c).map(|(row, p)| p * row[o]).sum()).collect()
}

/// d(o, c) = p(o|c) ln(p(o|c) / p(o)) over the objects, for one context's row.
fn distinctiveness(row: &[f64], p_o: &[f64]) -> Vec<f64> {
    row.iter()
        .zip(p_o)
        .map(|(&p, &q)| if p > 0.0 && q > 0.0 { p * (p / q).ln() } else { 0.0 })
        .collect()
}

/// The ids of the `n` largest `scores`, largest first, ties to the lower id.
fn ranked(scores: &[f64], n: usize) -> Vec<usize> {
    crate::reasoning::missing::top_n(scores, n, |_| true)
        .into_iter()
        .map(|(o, _)| o as usize)
        .collect()
}

/// Checks that every named id is a context of a model of `contexts` contexts
/// and every name is non-empty.
///
/// # Errors
/// [`Error::BadInput`] naming the first bad entry.
pub fn check_names(names: &ContextNames, contexts: usize) -> Result<()> {
    for (&c, n) in names {
        if c >= contexts {
            let problem = format!("context {c} does not exist (the model has {contexts})");
            return Err(Error::bad_input("names file", problem));
        }
        if n.trim().is_empty() {
            return Err(Error::bad_input("names file", format!("context {c} has an empty name")));
        }
    }
    Ok(())
}

/// The problem an [`Error::BadInput`] states, without its file and kind.
pub(crate) fn problem(e: Error) -> String {
    match e {
        Error::BadInput { problem, .. } => problem,
        e => e.to_string(),
    }
}

/// Parses a names file: a JSON object from context id to name,
/// `{"0": "kitchen", "3": "office"}`. A `null` value removes a name.
/// Returns the changes: `Some(name)` to set, `None` to remove.
///
/// # Errors
/// [`Error::BadInput`] for anything else (an id that is not a number, a
/// name that is not a string).
pub fn parse_names(text: &str) -> Result<BTreeMap<usize, Option<String>>> {
    let what = "names file";
    let v: serde_json::Value =
        serde_json::from_str(text).map_err(|e| Error::bad_input(what, format!("not JSON: {e}")))?;
    let obj = v.as_object().ok_or_else(|| {
        Error::bad_input(what, "want a JSON object from context id to name, {\"0\": \"kitchen\"}")
    })?;
    let mut out = BTreeMap::new();
    for (k, n) in obj {
        let c: usize = k
            .parse()
            .map_err(|_| Error::bad_input(what, format!("key {k:?} is not a context id")))?;
        let name = match n {
            serde_json::Value::Null => None,
            serde_json::Value::String(s) => Some(s.clone()),
            other => {
                let problem = format!("the name of context {c} is {other}, not a string or null");
                return Err(Error::bad_input(what, problem));
            }
        };
        out.insert(c, name);
    }
    Ok(out)
}

/// `names` with `changes` applied (see [`parse_names`]).
pub fn apply_names(
    names: &ContextNames,
    changes: &BTreeMap<usize, Option<String>>,
) -> ContextNames {
    let mut out = names.clone();
    for (&c, n) in changes {
        match n {
            Some(n) => out.insert(c, n.clone()),
            None => out.remove(&c),
        };
    }
    out
}

/// A model file of either kind, with the names it keeps.
///
/// A context model keeps names in its own state ([`ContextModel::names`]),
/// so `run --resume` and `serve` carry them on; an LDA model file
/// (`cinet fit --out`) keeps them in a top-level `names` field that the LDA
/// reader ignores.
#[derive(Debug, Clone)]
pub enum ModelFile {
    /// A context model file (`estimate`, `run`, `serve`).
    Context(Box<ContextModel>),
    /// An LDA model file (`fit`) and its names.
    Lda(Box<LdaModel>, ContextNames),
}

impl ModelFile {
    /// Reads a model file of either kind, told apart by its format tag.
    ///
    /// # Errors
    /// As [`crate::context_model::load_lda`].
    pub fn load(path: &Path) -> Result<ModelFile> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        crate::context_model::read_tag(&bytes, path)?;
        Self::from_json_bytes(&bytes).map_err(|e| e.in_file(path))
    }

    /// Builds a model of either kind from its file's bytes.
    ///
    /// # Errors
    /// [`Error::WrongKind`] for a file of neither kind; the kinds' own errors.
    pub fn from_json_bytes(bytes: &[u8]) -> Result<ModelFile> {
        let tag: crate::context_model::Tag = serde_json::from_slice(bytes)
            .map_err(|_| Error::wrong_kind("context or LDA model", "it is not JSON"))?;
        match tag.format.as_ref().and_then(|f| f.as_str()) {
            Some(CONTEXT_MODEL_FORMAT) => {
                ContextModel::from_json_bytes(bytes).map(|m| ModelFile::Context(Box::new(m)))
            }
            Some(cinet_lda::model_file::MODEL_FORMAT) => {
                let lda = LdaModel::from_json_bytes(bytes)?;
                /// The names of an LDA model file, the rest skipped.
                #[derive(serde::Deserialize)]
                struct Names {
                    #[serde(default)]
                    names: ContextNames,
                }
                let names: Names = serde_json::from_slice(bytes)
                    .map_err(|e| Error::damaged("model", format!("names: {e}")))?;
                check_names(&names.names, lda.contexts())
                    .map_err(|e| Error::damaged("model", format!("names: {}", problem(e))))?;
                Ok(ModelFile::Lda(Box::new(lda), names.names))
            }
            other => {
                let found = other.map_or("no format tag".into(), |f| format!("format {f:?}"));
                Err(Error::wrong_kind("context or LDA model", found))
            }
        }
    }

    /// The LDA state.
    pub fn lda(&self) -> &LdaModel {
        match self {
            ModelFile::Context(m) => m.lda(),
            ModelFile::Lda(m, _) => m,
        }
    }

    /// The user-given names.
    pub fn names(&self) -> &ContextNames {
        match self {
            ModelFile::Context(m) => m.names(),
            ModelFile::Lda(_, n) => n,
        }
    }

    /// The kind, as `inspect` reports it: `context-model` or `lda-model`.
    pub fn kind(&self) -> &'static str {
        match self {
            ModelFile::Context(_) => "context-model",
            ModelFile::Lda(..) => "lda-model",
        }
    }

    /// Replaces the user-given names.
    ///
    /// # Errors
    /// [`Error::BadInput`] for an id that is not a context, or an empty name.
    pub fn set_names(&mut self, names: ContextNames) -> Result<()> {
        match self {
            ModelFile::Context(m) => m.set_names(names),
            ModelFile::Lda(m, n) => {
                check_names(&names, m.contexts())?;
                *n = names;
                Ok(())
            }
        }
    }

    /// The file's JSON text. An LDA model file with names is the LDA file
    /// with a `names` field before its digest, the digest taken over both.
    pub fn to_json(&self) -> String {
        match self {
            ModelFile::Context(m) => m.to_json(),
            ModelFile::Lda(m, names) if names.is_empty() => m.to_json(),
            ModelFile::Lda(m, names) => {
                let text = m.to_json();
                // The object without its digest (`,"digest":"..."}`) and closing brace.
                let body =
                    text.rfind(",\"digest\":").map_or(&text[..text.len() - 1], |i| &text[..i]);
                let mut out = vec![];
                cinet_lda::model_file::write_with_digest(&mut out, |w| {
                    w.write_all(body.as_bytes())?;
                    w.write_all(b",\"names\":")?;
                    serde_json::to_writer(&mut *w, names).map_err(std::io::Error::other)?;
                    w.write_all(b"}")
                })
                .expect("writing to memory cannot fail");
                String::from_utf8(out).expect("serde_json writes UTF-8")
            }
        }
    }

    /// Writes the file atomically (`cinet_bits::save`): a crash leaves the
    /// old file or the new one, never half of one.
    pub fn save(&self, path: &Path) -> Result<()> {
        cinet_bits::save::write_bytes_atomic(path, self.to_json().as_bytes())
            .map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reasoning::test_world::world_and_model;

    #[test]
    fn each_context_is_named_and_topped_by_its_own_objects() {
        let (_, model) = world_and_model(4, 3);
        let ins = inspect(&model, &ContextNames::new(), 5);
        assert_eq!(ins.contexts.len(), 4);
        assert_eq!(ins.contexts.iter().map(|c| c.scenes).sum::<usize>(), 400);
        let mut owners = vec![];
        for c in &ins.contexts {
            // Every top object of a context is of one true context.
            let owner = &c.top[0].0[..2];
            assert!(c.top.iter().all(|(o, _)| o.starts_with(owner)), "{c:?}");
            assert!(c.name.split('+').all(|o| o.starts_with(owner)), "{c:?}");
            assert_eq!(c.name.split('+').count(), NAME_OBJECTS);
            assert!(!c.named);
            assert!((c.share - c.scenes as f64 / 400.0).abs() < 1e-12);
            owners.push(owner.to_owned());
        }
        owners.sort();
        assert_eq!(owners, ["c0", "c1", "c2", "c3"], "one inferred context per true one");
    }

    #[test]
    fn user_names_win_and_are_checked() {
        let (_, model) = world_and_model(3, 6);
        let names = ContextNames::from([(1, "kitchen".to_owned())]);
        let ins = inspect(&model, &names, 3);
        assert_eq!((ins.contexts[1].name.as_str(), ins.contexts[1].named), ("kitchen", true));
        assert_eq!(context_names(&model, &names)[1], "kitchen");
        assert!(check_names(&ContextNames::from([(3, "x".to_owned())]), 3).is_err());
        assert!(check_names(&ContextNames::from([(0, " ".to_owned())]), 3).is_err());
    }

    #[test]
    fn names_files_parse_and_apply() {
        let changes = parse_names(r#"{"0": "kitchen", "2": null}"#).unwrap();
        let before = ContextNames::from([(2, "old".to_owned()), (1, "bath".to_owned())]);
        let after = apply_names(&before, &changes);
        assert_eq!(after, ContextNames::from([(0, "kitchen".into()), (1, "bath".into())]));
        for bad in ["[1]", r#"{"x": "a"}"#, r#"{"0": 3}"#, "nope"] {
            let e = parse_names(bad).unwrap_err();
            assert!(e.to_string().starts_with("names file: "), "{bad}: {e}");
        }
    }

    #[test]
    fn names_stay_with_both_kinds_of_model_file() {
        let (world, lda) = world_and_model(3, 7);
        let names = ContextNames::from([(2, "bath".to_owned())]);
        let mut lda_file = ModelFile::Lda(Box::new(lda.clone()), ContextNames::new());
        lda_file.set_names(names.clone()).unwrap();
        let back = ModelFile::from_json_bytes(lda_file.to_json().as_bytes()).unwrap();
        assert_eq!((back.kind(), back.names()), ("lda-model", &names));
        assert_eq!(back.lda(), &lda);

        let mut cm = ContextModel::new(crate::ContextModelParams::default()).unwrap();
        for (labels, _) in world.scenes.iter().take(20) {
            cm.observe(labels);
        }
        let mut file = ModelFile::Context(Box::new(cm));
        assert!(file.set_names(names.clone()).is_err(), "one context only");
        let one = ContextNames::from([(0, "all".to_owned())]);
        file.set_names(one.clone()).unwrap();
        let back = ModelFile::from_json_bytes(file.to_json().as_bytes()).unwrap();
        assert_eq!((back.kind(), back.names()), ("context-model", &one));
    }

    #[test]
    fn clashing_names_grow_and_empty_contexts_say_so() {
        let (_, model) = world_and_model(3, 8);
        let names = auto_names(&model);
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "names are distinct: {names:?}");
        // An empty model: every context empty.
        let p = cinet_lda::LdaParams::new(2).check().unwrap();
        let empty = LdaModel::fit(&cinet_lda::Corpus::new(), &p);
        let names = auto_names(&empty);
        assert_eq!(names, ["empty #0", "empty #1"]);
        let ins = inspect(&empty, &ContextNames::new(), 3);
        assert_eq!(ins.contexts[0].share, 0.0, "no NaN for a model without scenes");
    }
}
