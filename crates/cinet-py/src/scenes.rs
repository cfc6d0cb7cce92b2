//! Scenes from Python: a JSON Lines file read by `cinet_lda::scenes` (the
//! shapes the CLI reads: label strings, `{label, score}` objects,
//! vision_msgs detections), or Python sequences of labels.

use std::fs::File;
use std::io::BufReader;
use std::path::PathBuf;

use cinet_lda::scenes::{InputFormat, ReadOptions, SceneReader, DEFAULT_OBJECTS_FIELD};
use cinet_lda::Corpus;
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::IntoPy;

/// The read options of `objects_field`, `format` and `min_score`, checked.
pub fn options(
    py: Python<'_>,
    objects_field: Option<String>,
    format: &str,
    min_score: Option<f64>,
) -> PyResult<ReadOptions> {
    let format = format.parse::<InputFormat>().py_err(py)?;
    let field = objects_field.unwrap_or_else(|| DEFAULT_OBJECTS_FIELD.to_owned());
    let options = ReadOptions::new(field).with_format(format).with_min_score(min_score);
    options.check().py_err(py)?;
    Ok(options)
}

/// Whether `scenes` names a file (a `str` or an `os.PathLike`) rather than holding scenes.
fn path_of(scenes: &Bound<'_, PyAny>) -> PyResult<Option<PathBuf>> {
    if scenes.is_instance_of::<PyString>() || scenes.hasattr("__fspath__")? {
        return Ok(Some(scenes.extract()?));
    }
    Ok(None)
}

/// Calls `each` with the labels of every scene of `scenes`, in order: the
/// lines of a file (read with the GIL released), or the items of an
/// iterable, each a sequence of label strings. The first bad line or item
/// stops with its error.
pub fn for_each(
    py: Python<'_>,
    scenes: &Bound<'_, PyAny>,
    options: &ReadOptions,
    mut each: impl FnMut(Vec<String>) + Send,
) -> PyResult<()> {
    let Some(path) = path_of(scenes)? else {
        for item in scenes.try_iter()? {
            each(labels(&item?)?);
        }
        return Ok(());
    };
    let read = py.detach(|| -> cinet_lda::Result<()> {
        let file = File::open(&path).map_err(|e| cinet_lda::Error::io(&path, e))?;
        let reader = BufReader::with_capacity(1 << 16, file);
        for raw in SceneReader::new(reader, &path.display().to_string(), options) {
            each(raw?.labels);
        }
        Ok(())
    });
    read.py_err(py)
}

/// A scene's labels from a Python sequence of strings (a lone string is refused).
pub fn labels(scene: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    scene.extract().map_err(|_| {
        let found = scene.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string());
        pyo3::exceptions::PyTypeError::new_err(format!(
            "a scene is a sequence of label strings, not {found}"
        ))
    })
}

/// The corpus of `scenes` (see [`for_each`]), vocabulary in first-seen order
/// as the CLI reads a file.
pub fn corpus(
    py: Python<'_>,
    scenes: &Bound<'_, PyAny>,
    options: &ReadOptions,
) -> PyResult<Corpus> {
    let mut corpus = Corpus::new();
    for_each(py, scenes, options, |labels| {
        corpus.push_labels(&labels, None);
    })?;
    Ok(corpus)
}

/// The scenes of a JSON Lines file, each a list of labels, as `cinet` reads
/// them: one JSON object per line with an array under `objects_field`
/// (default `objects`; `detections` for `format="vision-msgs"`; a dotted path
/// reads a nested field). An element is a label, a `{"label": l, "score": s}`
/// object or a vision_msgs Detection2D (`format` "auto", "labels" or
/// "vision-msgs"); with `min_score`, elements scored below it are left out.
/// Blank lines carry no scene. A bad line raises `cinet.SceneError` naming
/// the file and the line.
#[pyfunction]
#[pyo3(signature = (path, objects_field = None, format = "auto", min_score = None))]
pub fn read_scenes(
    py: Python<'_>,
    path: PathBuf,
    objects_field: Option<String>,
    format: &str,
    min_score: Option<f64>,
) -> PyResult<Vec<Vec<String>>> {
    let options = options(py, objects_field, format, min_score)?;
    let mut scenes = vec![];
    let path = path.into_pyobject(py)?;
    for_each(py, path.as_any(), &options, |labels| scenes.push(labels))?;
    Ok(scenes)
}
