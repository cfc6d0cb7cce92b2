//! `cinet.LDA`: LDA with K contexts fitted by collapsed Gibbs sampling, the
//! sampler of `cinet fit` (same corpus, seed and sweeps: the same state, bit
//! for bit).

use std::path::PathBuf;

use cinet::reasoning::{missing::top_n, Reasoner};
use cinet_lda::{Corpus, LdaModel, LdaParams, Sampler};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::errors::{refused, IntoPy};
use crate::{arrays, scenes};

/// Sweeps `LDA.fit` runs between two looks for a signal (Ctrl-C).
const FIT_CHUNK: usize = 10;

/// What a query on an unfitted model raises.
const NOT_FITTED: &str = "the model is not fitted yet: call fit() first";

/// LDA with `k` contexts (topics) over object labels, fitted by collapsed
/// Gibbs sampling: the sampler of `cinet fit`. Add scenes with `add_scene`
/// or `add_scenes`, then `fit(sweeps)`; for the same scenes, seed and
/// sweeps the fit is the CLI's, bit for bit. `alpha` is the Dirichlet prior
/// of each scene's context mixture, `beta` that of each context's objects.
/// The model file (`save`, `LDA.load`) is `cinet fit --out`'s. `threads`
/// runs the partitioned sampler of `cinet fit --threads` on that many
/// threads (the same model at any number of them; None, one thread), each
/// cell with the kernel `sampler` names.
#[pyclass(module = "cinet", name = "LDA")]
pub struct Lda {
    params: LdaParams,
    /// The one-thread sampler of `fit` (`cinet fit --sampler`).
    sampler: Sampler,
    /// Scenes added before the first fit.
    corpus: Corpus,
    /// The fitted state, from the first `fit` (or a file) on.
    model: Option<LdaModel>,
    /// The fold-in of `infer` and the states it averages, built on first
    /// use after each change (and again for other `states`, `states_every`).
    reasoner: Option<((usize, usize), Reasoner)>,
}

impl Lda {
    /// An `LDA` holding a fitted state (a context model's, a file's).
    pub fn from_model(model: LdaModel) -> Self {
        let params = LdaParams {
            alpha: model.alpha(),
            beta: model.beta(),
            ..LdaParams::new(model.contexts())
        };
        let sampler = Sampler::Exact;
        Lda { params, sampler, corpus: Corpus::new(), model: Some(model), reasoner: None }
    }

    fn fitted(&self) -> PyResult<&LdaModel> {
        self.model.as_ref().ok_or_else(|| refused(NOT_FITTED))
    }

    fn unfitted_corpus(&mut self) -> PyResult<&mut Corpus> {
        if self.model.is_some() {
            let why = "scenes are added before the first fit(); this model is fitted \
                       (cinet.ContextModel.step learns from scenes one at a time)";
            return Err(refused(why));
        }
        Ok(&mut self.corpus)
    }
}

#[pymethods]
impl Lda {
    #[new]
    #[pyo3(signature = (k, alpha = 0.9, beta = 0.01, seed = 0, threads = None, sampler = "exact"))]
    fn new(
        py: Python<'_>,
        k: usize,
        alpha: f64,
        beta: f64,
        seed: u64,
        threads: Option<usize>,
        sampler: &str,
    ) -> PyResult<Self> {
        let params = LdaParams { alpha, beta, seed, threads, ..LdaParams::new(k) };
        params.clone().check().py_err(py)?;
        let sampler = sampler.parse::<Sampler>().py_err(py)?;
        Ok(Lda { params, sampler, corpus: Corpus::new(), model: None, reasoner: None })
    }

    /// Adds one scene, a sequence of object labels (a label twice counts
    /// twice), before the first fit. Returns the scene's index (its row of `theta`).
    fn add_scene(&mut self, scene: &Bound<'_, PyAny>) -> PyResult<usize> {
        let labels = scenes::labels(scene)?;
        Ok(self.unfitted_corpus()?.push_labels(&labels, None))
    }

    /// Adds scenes before the first fit: an iterable of label sequences, or
    /// the path of a JSON Lines scene file (read as `cinet.read_scenes`
    /// reads it; the keyword arguments are for a file). Returns the number
    /// of scenes added. A bad line raises `cinet.SceneError` and adds nothing.
    #[pyo3(signature = (scenes, objects_field = None, format = "auto", min_score = None))]
    fn add_scenes(
        &mut self,
        py: Python<'_>,
        scenes: &Bound<'_, PyAny>,
        objects_field: Option<String>,
        format: &str,
        min_score: Option<f64>,
    ) -> PyResult<usize> {
        let options = scenes::options(py, objects_field, format, min_score)?;
        let corpus = self.unfitted_corpus()?;
        let mut added = corpus.clone();
        scenes::for_each(py, scenes, &options, |labels| {
            added.push_labels(&labels, None);
        })?;
        let n = added.len() - corpus.len();
        *corpus = added;
        Ok(n)
    }

    /// Runs `sweeps` Gibbs sweeps over every token, with the GIL released.
    /// The first call starts the chain from the seed's random assignments;
    /// later calls continue it (`fit(100); fit(100)` is `fit(200)`, and is
    /// `cinet fit --sweeps 200`). Ctrl-C (KeyboardInterrupt) stops it after
    /// the current ten sweeps, the model whole; `fit` again goes on from there.
    /// While it runs, the model's other methods called from another thread
    /// raise RuntimeError (already borrowed) rather than wait.
    #[pyo3(signature = (sweeps = 200))]
    fn fit(&mut self, py: Python<'_>, sweeps: usize) -> PyResult<()> {
        self.reasoner = None;
        if self.model.is_none() {
            if self.corpus.tokens() == 0 {
                let why = format!(
                    "no objects in the {} scene(s) added: nothing to model",
                    self.corpus.len()
                );
                return Err(refused(why));
            }
            let params = self.params.clone().check().py_err(py)?;
            let corpus = std::mem::take(&mut self.corpus);
            self.model = Some(py.detach(|| LdaModel::init(&corpus, &params)));
        }
        let model = self.model.as_mut().expect("initialised above");
        // Ten sweeps at a time, as `cinet fit` runs them (the same chain as
        // one run of all of them), so that a signal is answered between.
        // With `threads`, the partitioned sampler of `cinet fit --threads`,
        // its corpus cut once.
        let (threads, sampler) = (self.params.threads, self.sampler);
        let mut blocks = threads.map(|t| (model.block_sweeps_with(sampler), t));
        for done in (0..sweeps).step_by(FIT_CHUNK) {
            let n = FIT_CHUNK.min(sweeps - done);
            py.detach(|| match &mut blocks {
                Some((b, t)) => b.run_on(model, n, *t),
                None => model.run_sweeps_with(sampler, n),
            });
            py.check_signals()?;
        }
        Ok(())
    }

    /// The number of contexts K.
    #[getter]
    fn k(&self) -> usize {
        self.params.contexts
    }

    /// The scene-context prior.
    #[getter]
    fn alpha(&self) -> f64 {
        self.model.as_ref().map_or(self.params.alpha, LdaModel::alpha)
    }

    /// The context-object prior.
    #[getter]
    fn beta(&self) -> f64 {
        self.model.as_ref().map_or(self.params.beta, LdaModel::beta)
    }

    /// The object labels, in the column order of `phi`.
    #[getter]
    fn objects(&self) -> Vec<String> {
        match &self.model {
            Some(m) => m.vocabulary().labels().to_vec(),
            None => self.corpus.vocabulary().labels().to_vec(),
        }
    }

    /// The number of scenes.
    #[getter]
    fn scenes(&self) -> usize {
        self.model.as_ref().map_or(self.corpus.len(), LdaModel::scenes)
    }

    /// The number of tokens (object occurrences) over all scenes.
    #[getter]
    fn tokens(&self) -> usize {
        self.model.as_ref().map_or(self.corpus.tokens(), LdaModel::tokens)
    }

    /// The Gibbs sweeps run so far.
    #[getter]
    fn sweeps(&self) -> usize {
        self.model.as_ref().map_or(0, LdaModel::sweeps_done)
    }

    /// p(object | context): a K x objects float64 array, rows summing to 1.
    #[getter]
    fn phi<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.fitted()?;
        arrays::matrix(py, m.p_object_given_context(), m.vocabulary().len())
    }

    /// p(context | scene): a scenes x K float64 array, rows summing to 1.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.fitted()?;
        arrays::matrix(py, m.p_context_given_scene(), m.contexts())
    }

    /// log p(objects | assignments), as `cinet fit --json` reports it.
    #[getter]
    fn log_likelihood(&self) -> PyResult<f64> {
        Ok(self.fitted()?.log_likelihood())
    }

    /// The `n` most probable objects of context `c`, as (label, p(object |
    /// c)) pairs, largest first (ties to the earlier column).
    #[pyo3(signature = (c, n = 10))]
    fn top_objects(&self, c: usize, n: usize) -> PyResult<Vec<(String, f64)>> {
        let m = self.fitted()?;
        if c >= m.contexts() {
            let why = format!("context {c} of a model of {} contexts", m.contexts());
            return Err(pyo3::exceptions::PyIndexError::new_err(why));
        }
        let phi = m.p_object_given_context();
        let top = top_n(&phi[c], n, |_| true);
        Ok(top.into_iter().map(|(o, p)| (m.vocabulary().label(o).to_owned(), p)).collect())
    }

    /// The context distribution p(context | scene) of a new scene (a
    /// sequence of labels), with the contexts held fixed: the deterministic
    /// fold-in of `cinet infer`. Labels the model never saw are left out; a
    /// scene of none it knows gets the uniform 1/K. The contexts are averaged
    /// over `states` states of the chain `states_every` sweeps apart, as
    /// `--states` and `--states-every` do.
    #[pyo3(signature = (scene, states = 50, states_every = 1))]
    fn infer<'py>(
        &mut self,
        py: Python<'py>,
        scene: &Bound<'py, PyAny>,
        states: usize,
        states_every: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let labels = scenes::labels(scene)?;
        let model = self.model.as_ref().ok_or_else(|| refused(NOT_FITTED))?;
        let reasoner = crate::averaged(&mut self.reasoner, model, (states, states_every))?;
        Ok(arrays::vector(py, reasoner.context(&labels, 0).theta))
    }

    /// Writes the model file (`cinet fit --out`'s format: the state, the
    /// vocabulary and the priors; `cinet missing --model` reads it), atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let m = self.fitted()?;
        py.detach(|| m.save(&path)).py_err(py)
    }

    /// Reads a model file: an LDA model (`cinet fit --out`, `LDA.save`) or
    /// the LDA state of a context model (`cinet estimate --out`, `cinet run
    /// --out`, `ContextModel.save`). `fit` continues its chain.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let model = py.detach(|| cinet::context_model::load_lda(&path)).py_err(py)?;
        Ok(Lda::from_model(model))
    }

    fn __repr__(&self) -> String {
        let state = match &self.model {
            Some(m) => format!("{} sweeps", m.sweeps_done()),
            None => "not fitted".into(),
        };
        format!(
            "cinet.LDA(k={}, alpha={}, beta={}, scenes={}, tokens={}, {state})",
            self.k(),
            self.alpha(),
            self.beta(),
            self.scenes(),
            self.tokens()
        )
    }
}
