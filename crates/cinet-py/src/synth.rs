//! `cinet.synth`: a corpus sampled from the LDA generative model, as `cinet synth`.

use std::path::PathBuf;

use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::errors::{refused, IntoPy};

/// Samples `scenes` scenes from `contexts` contexts over `objects` objects
/// (labels `o000`, ...), as `cinet synth` does: each context a
/// Dirichlet(`beta`) draw over the objects, each scene a Dirichlet(`alpha`)
/// mix of contexts and `scene_size` objects (a Poisson draw of that mean
/// with `poisson=True`; each object at most once with `presence_only=True`).
/// Same arguments, same corpus as the CLI's, bit for bit. With `out`, writes
/// the CLI's two files: the scenes (JSON Lines) to `out` and the truth to
/// `out + ".truth.json"`.
///
/// Returns `(scenes, truth)`: the scenes as lists of labels, and the truth
/// as a dict with `k`, `objects`, `alpha`, `beta`, `phi` (k x objects numpy
/// array) and `theta` (scenes x k).
#[pyfunction]
#[pyo3(signature = (contexts, scenes, *, objects = 1000, scene_size = 100.0, poisson = false,
                    presence_only = false, alpha = 0.9, beta = 0.01, seed = 0, out = None))]
#[allow(clippy::too_many_arguments)]
pub fn synth<'py>(
    py: Python<'py>,
    contexts: usize,
    scenes: usize,
    objects: usize,
    scene_size: f64,
    poisson: bool,
    presence_only: bool,
    alpha: f64,
    beta: f64,
    seed: u64,
    out: Option<PathBuf>,
) -> PyResult<(Vec<Vec<String>>, Bound<'py, PyDict>)> {
    let scene_size = if poisson {
        SceneSize::Poisson(scene_size)
    } else if scene_size >= 0.0 && scene_size.fract() == 0.0 {
        SceneSize::Fixed(scene_size as usize)
    } else {
        return Err(refused(format!(
            "invalid parameter scene-size = {scene_size}: must be a whole number unless poisson=True"
        )));
    };
    let params =
        WorldParams { contexts, scenes, objects, scene_size, alpha, beta, presence_only, seed };
    params.check_sizes().py_err(py)?;
    let world = py.detach(|| sample_world(&params)).py_err(py)?;
    if let Some(out) = out {
        py.detach(|| world.save(&out)).py_err(py)?;
    }
    let vocab = world.corpus.vocabulary();
    let labels = world
        .corpus
        .scenes()
        .iter()
        .map(|s| s.objects.iter().map(|&o| vocab.label(o).to_owned()).collect())
        .collect();
    let t = world.truth;
    let truth = PyDict::new(py);
    truth.set_item("k", t.k)?;
    truth.set_item("alpha", t.alpha)?;
    truth.set_item("beta", t.beta)?;
    let width = t.objects.len();
    truth.set_item("objects", t.objects)?;
    truth.set_item("phi", arrays::matrix(py, t.phi, width)?)?;
    truth.set_item("theta", arrays::matrix(py, t.theta, t.k)?)?;
    Ok((labels, truth))
}
