//! `cinet.ContextModel`: the context model that grows as scenes arrive, its
//! policy, and the scene questions (the library calls of `cinet estimate`,
//! `run`, `inspect`, `missing` and `outlier`, in the same files).

use std::path::PathBuf;
use std::sync::Mutex;

use cinet::context_model::{ContextModelParams, PolicyState};
use cinet::policy::cinet::{SceneShape, StreamNote};
use cinet::policy::{Decider, Policy};
use cinet::reasoning::{Completer, Ensemble, Memory, Reasoner};
use cinet::{online, ContextModel, IncrementNet, PolicySpec, Schedule};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::errors::IntoPy;
use crate::{arrays, scenes};

/// A context model: LDA whose number of contexts grows from 1 when `policy`
/// says so. `estimate(scenes)` grows it over a whole corpus (`cinet
/// estimate`); `step(scene)` learns one scene of the online loop (`cinet
/// run`). Policies: "cinet" (the default network, or the network file
/// `net`), "rule-split", "rule-ambiguity", "rule-entropy", "heldout",
/// "hdp", "fixed:K", and for `estimate` only the metrics ("metric:caojuan2009",
/// "metric:deveaud2014", "metric:griffiths2004", "metric:arun2010",
/// "metric:perplexity") and "irbm", "dibm". `threshold`: the cinet policy adds a context when
/// p(add) exceeds it. `warmup` and `decide_every`: `step` asks the policy
/// after `warmup` scenes, then every `decide_every` scenes. The model
/// settings left at None take the CLI's defaults (alpha 0.9, beta 0.01,
/// max_contexts 60, seed 0); same settings and scenes, same model, bit for bit.
#[pyclass(module = "cinet", name = "ContextModel")]
pub struct PyContextModel {
    model: ContextModel,
    spec: PolicySpec,
    net: Option<IncrementNet>,
    threshold: f64,
    /// Only `alpha` if given: the held-out criterion tries its own otherwise.
    alpha_given: Option<f64>,
    /// The online loop's policy; `None` for a metric, which only `estimate` takes.
    policy: Mutex<Option<Box<dyn Policy>>>,
    schedule: Schedule,
    /// Whether `save` writes the policy's state: after `step` or `load` (as
    /// `cinet run --out`), not straight after `estimate` (as `cinet estimate --out`).
    online: bool,
    /// The queries' fold-in and the states it averages, built on first use
    /// after each change (and again for other `states`, `states_every`).
    reasoner: Option<((usize, usize), Reasoner)>,
    /// `missing` and `outlier`'s answers with remembered scenes mixed in,
    /// built on first use after each change (and again for other arguments).
    answers: Option<(AnswersKey, Ensemble)>,
    /// The one warning on scenes not of the network's kind at `step`'s
    /// first decision, as `cinet run` notes it.
    note: StreamNote,
}

/// A `UserWarning` that the network policy meets scenes not of its kind
/// (`note`: `SceneShape::note`'s), pointing to the heldout policy.
fn warn_towards_heldout(py: Python<'_>, note: &str) -> PyResult<()> {
    let warning = py.get_type::<pyo3::exceptions::PyUserWarning>();
    let note = format!("{note}: ContextModel(policy=\"heldout\")");
    PyErr::warn(py, &warning, &std::ffi::CString::new(note).unwrap_or_default(), 1)
}

/// What `answers` was built for: (states, states_every), neighbours, the share's bits, and
/// the completer file with its share's bits.
type AnswersKey = ((usize, usize), usize, u64, Option<(PathBuf, u64)>);

/// `neighbour_share` or `completer_share`, checked to be in [0, 1].
fn share_in_range(name: &str, share: f64) -> PyResult<f64> {
    if (0.0..=1.0).contains(&share) {
        Ok(share)
    } else {
        let e = format!("{name} must be from 0 to 1, not {share}");
        Err(pyo3::exceptions::PyValueError::new_err(e))
    }
}

impl PyContextModel {
    fn reasoner(&mut self, states: (usize, usize)) -> PyResult<&Reasoner> {
        crate::averaged(&mut self.reasoner, self.model.lda(), states)
    }

    /// The contexts averaged over `states`, with `neighbours` remembered
    /// scenes (if any) mixed in at `share` (as `cinet missing --neighbours`)
    /// and the completer file (if any) at its share (`--completer`).
    fn answers(
        &mut self,
        py: Python<'_>,
        states: (usize, usize),
        (neighbours, share): (usize, f64),
        completer: Option<(PathBuf, f64)>,
    ) -> PyResult<&Ensemble> {
        let share = share_in_range("neighbour_share", share)?;
        let key = (
            states,
            neighbours,
            share.to_bits(),
            completer.as_ref().map(|(f, w)| (f.clone(), w.to_bits())),
        );
        if self.answers.as_ref().is_none_or(|a| a.0 != key) {
            let mut e = Ensemble::of(self.reasoner(states)?.clone());
            if neighbours > 0 {
                e = e.with_memory(Memory::from_model(self.model.lda(), neighbours), share);
            }
            if let Some((file, w)) = completer {
                let w = share_in_range("completer_share", w)?;
                let c = Completer::load(&file).py_err(py)?;
                e = e.with_completer(c.align(self.model.lda().vocabulary()), w);
            }
            self.answers = Some((key, e));
        }
        Ok(&self.answers.as_ref().expect("built above").1)
    }

    fn online_policy(
        py: Python<'_>,
        spec: PolicySpec,
        net: &Option<IncrementNet>,
        threshold: f64,
    ) -> PyResult<Option<Box<dyn Policy>>> {
        if spec.is_metric() {
            spec.build(None, threshold).py_err(py)?;
            return Ok(None);
        }
        Ok(Some(spec.build_online(net.clone(), threshold).py_err(py)?))
    }
}

/// (label, score) per object, in scene order.
type Scores = Vec<(String, f64)>;

/// The network of `net`, or the default one.
fn load_net(py: Python<'_>, net: Option<PathBuf>) -> PyResult<Option<IncrementNet>> {
    net.map(|path| py.detach(|| IncrementNet::load(&path)).py_err(py)).transpose()
}

#[pymethods]
impl PyContextModel {
    #[new]
    #[pyo3(signature = (policy = "cinet", *, alpha = None, beta = None, max_contexts = None,
                        seed = None, threshold = 0.5, net = None, warmup = 100, decide_every = 1,
                        learn_priors = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        policy: &str,
        alpha: Option<f64>,
        beta: Option<f64>,
        max_contexts: Option<usize>,
        seed: Option<u64>,
        threshold: f64,
        net: Option<PathBuf>,
        warmup: usize,
        decide_every: usize,
        learn_priors: bool,
    ) -> PyResult<Self> {
        let spec = policy.parse::<PolicySpec>().py_err(py)?;
        let d = ContextModelParams::default();
        let params = ContextModelParams {
            alpha: alpha.unwrap_or(d.alpha),
            beta: beta.unwrap_or(d.beta),
            max_contexts: max_contexts.unwrap_or(d.max_contexts),
            seed: seed.unwrap_or(d.seed),
            learn_priors,
            ..d
        };
        params.check().py_err(py)?;
        let schedule = Schedule { warmup, every: decide_every, ..Schedule::default() };
        schedule.check().py_err(py)?;
        let net = load_net(py, net)?;
        let policy = Self::online_policy(py, spec, &net, threshold)?;
        let model = ContextModel::new(params).py_err(py)?;
        Ok(PyContextModel {
            model,
            spec,
            net,
            threshold,
            alpha_given: alpha,
            policy: Mutex::new(policy),
            schedule,
            online: false,
            reasoner: None,
            answers: None,
            note: StreamNote::new(),
        })
    }

    /// Grows a model over a whole corpus, from 1 context until the policy
    /// says stop (`cinet estimate`), with the GIL released; the model becomes
    /// the one chosen. `scenes`: an iterable of label sequences or the path
    /// of a JSON Lines file (read with the keyword arguments of `cinet.read_scenes`).
    /// `sweep=KMAX` evaluates every k0 up to KMAX without stopping. Returns
    /// `estimate --json`'s fields: `contexts`, `alpha`, `trace` (one
    /// `{"contexts", "p_increment", "entropy"}` per k0, a `score` for a
    /// metric) and `assignments` (each scene's most probable context). The
    /// network policy on scenes of under 20 objects on average, or that list
    /// each object at most once, warns (`UserWarning`) that the heldout policy
    /// is the choice there.
    #[pyo3(signature = (scenes, sweep = None, objects_field = None, format = "auto",
                        min_score = None))]
    fn estimate<'py>(
        &mut self,
        py: Python<'py>,
        scenes: &Bound<'py, PyAny>,
        sweep: Option<usize>,
        objects_field: Option<String>,
        format: &str,
        min_score: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let options = scenes::options(py, objects_field, format, min_score)?;
        let corpus = scenes::corpus(py, scenes, &options)?;
        let mut decider = self.spec.build(self.net.clone(), self.threshold).py_err(py)?;
        if let (Decider::HeldOut(ho), Some(alpha)) = (&mut decider, self.alpha_given) {
            ho.alphas = vec![alpha];
        }
        let params = self.model.params().clone();
        let e = py.detach(|| online::estimate(&corpus, params, &mut decider, sweep)).py_err(py)?;
        // Said once the estimate stands, so a call that fails only fails.
        if let Some(note) = SceneShape::of(&corpus).note(&self.spec.to_string()) {
            warn_towards_heldout(py, &note)?;
        }
        let v = serde_json::json!({
            "contexts": e.contexts,
            "alpha": e.model.params().alpha,
            "beta": e.model.params().beta,
            "learned_priors": e.model.learned_priors().map(|(a, b)| {
                serde_json::json!({"alpha": a, "beta": b})
            }),
            "trace": e.trace,
            "assignments": e.model.lda().scene_contexts(),
        });
        self.model = e.model;
        self.reasoner = None;
        self.answers = None;
        self.online = false;
        *self.policy.get_mut().expect("never poisoned: no panic holds it") =
            Self::online_policy(py, self.spec, &self.net, self.threshold)?;
        crate::json_to_py(py, &v)
    }

    /// Learns one scene (a sequence of labels) of the online loop, as `cinet
    /// run` does, with the GIL released: the scene is added, and once the
    /// schedule says so the policy is asked whether to add a context.
    /// Returns `(added, p, theta)`: whether a context was added, the
    /// policy's p(add) (None where it was not asked), and the scene's
    /// context distribution (after any growth).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        scene: &Bound<'py, PyAny>,
    ) -> PyResult<(bool, Option<f64>, Bound<'py, PyArray1<f64>>)> {
        let labels = scenes::labels(scene)?;
        let policy = self.policy.get_mut().expect("never poisoned: no panic holds it");
        let Some(policy) = policy.as_mut() else {
            let refused = self.spec.build_online(self.net.clone(), self.threshold).err();
            let refused = refused.unwrap_or_else(|| cinet::Error::param("policy", self.spec, "?"));
            return Err(crate::errors::core(py, refused));
        };
        let (model, schedule) = (&mut self.model, &self.schedule);
        let s = py.detach(|| online::scheduled_step(model, &labels, policy.as_mut(), schedule));
        self.reasoner = None;
        self.answers = None;
        self.online = true;
        if let Some(note) = self.note.step(&labels, s.p_increment.is_some(), &self.spec.to_string())
        {
            warn_towards_heldout(py, &note)?;
        }
        Ok((s.grew, s.p_increment, arrays::vector(py, s.theta)))
    }

    /// Ends the online loop's input, as `cinet run` does when its scenes
    /// end, with the GIL released: a policy that counts contexts
    /// (`heldout`) counts every scene learned, and the model grows or sheds
    /// to that count. Returns `(before, after)`, the contexts before and
    /// after, or None for a policy that decides scene by scene (the model is
    /// left as it is).
    fn settle(&mut self, py: Python<'_>) -> Option<(usize, usize)> {
        let policy = self.policy.get_mut().expect("never poisoned: no panic holds it");
        let policy = policy.as_mut()?;
        let model = &mut self.model;
        let settled = py.detach(|| online::settle(model, policy.as_mut()))?;
        self.reasoner = None;
        self.answers = None;
        Some((settled.from, settled.contexts))
    }

    /// The number of contexts.
    #[getter]
    fn contexts(&self) -> usize {
        self.model.contexts()
    }

    /// The number of scenes learned.
    #[getter]
    fn scenes(&self) -> usize {
        self.model.lda().scenes()
    }

    /// The policy's name.
    #[getter]
    fn policy(&self) -> String {
        self.spec.to_string()
    }

    /// The model's LDA state, as a `cinet.LDA` (a copy): `phi`, `theta`, `top_objects`.
    #[getter]
    fn lda(&self) -> crate::lda::Lda {
        crate::lda::Lda::from_model(self.model.lda().clone())
    }

    /// What each context is: `cinet inspect --json`'s object (`contexts`,
    /// each with `id`, `name`, `scenes`, `share`, `p_context`, the `top`
    /// objects by p(o|c) and the most `distinctive` ones).
    #[pyo3(signature = (top = 10))]
    fn inspect<'py>(&self, py: Python<'py>, top: usize) -> PyResult<Bound<'py, PyAny>> {
        let v = cinet::inspect::inspect(self.model.lda(), self.model.names(), top).to_json();
        crate::json_to_py(py, &v)
    }

    /// The context distribution of a scene, contexts held fixed (`cinet
    /// infer`), averaged over `states` states of the chain `states_every`
    /// sweeps apart, as `--states` and `--states-every` do (1 state: the
    /// current state alone, cheaper after each `step`).
    #[pyo3(signature = (scene, states = 50, states_every = 1))]
    fn infer<'py>(
        &mut self,
        py: Python<'py>,
        scene: &Bound<'py, PyAny>,
        states: usize,
        states_every: usize,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let labels = scenes::labels(scene)?;
        let r = self.reasoner((states, states_every))?;
        Ok(arrays::vector(py, r.context(&labels, 0).theta))
    }

    /// The `top` objects most likely missing from a scene, as (label, p)
    /// pairs, most likely first (`cinet missing`; `states` and
    /// `states_every` as in `infer`). Labels the model never saw are left
    /// out of the fold-in and never listed. `neighbours` > 0 mixes in the
    /// answer of that many remembered scenes most like this one, at share
    /// `neighbour_share` (`--neighbours`, `--neighbour-share`; its default is
    /// `cinet::reasoning::memory::DEFAULT_SHARE`, written out so that Python
    /// shows it). `completer`, a file of `cinet train-completer`, mixes in
    /// its answer at `completer_share` (`--completer`, `--completer-share`;
    /// `cinet::reasoning::completion::DEFAULT_SHARE`).
    #[pyo3(signature = (scene, top = 10, states = 50, states_every = 1, neighbours = 0,
                        neighbour_share = 0.8, completer = None, completer_share = 0.35))]
    #[allow(clippy::too_many_arguments)]
    fn missing(
        &mut self,
        py: Python<'_>,
        scene: &Bound<'_, PyAny>,
        top: usize,
        states: usize,
        states_every: usize,
        neighbours: usize,
        neighbour_share: f64,
        completer: Option<PathBuf>,
        completer_share: f64,
    ) -> PyResult<Vec<(String, f64)>> {
        let labels = scenes::labels(scene)?;
        if neighbours > 0 || completer.is_some() {
            let c = completer.map(|f| (f, completer_share));
            let e = self.answers(py, (states, states_every), (neighbours, neighbour_share), c)?;
            return Ok(e.missing(&labels, top).missing);
        }
        Ok(self.reasoner((states, states_every))?.missing(&labels, top, 0).missing)
    }

    /// The object of a scene least explained by the rest (`cinet outlier`;
    /// `states`, `states_every` as in `infer`, `neighbours` and
    /// `neighbour_share`, `completer` and `completer_share` as in `missing`):
    /// `(label, scores)`, with `scores` p(o | the rest) for each distinct
    /// known object; the label is None with fewer than two known objects.
    #[pyo3(signature = (scene, states = 50, states_every = 1, neighbours = 0,
                        neighbour_share = 0.8, completer = None, completer_share = 0.35))]
    #[allow(clippy::too_many_arguments)]
    fn outlier(
        &mut self,
        py: Python<'_>,
        scene: &Bound<'_, PyAny>,
        states: usize,
        states_every: usize,
        neighbours: usize,
        neighbour_share: f64,
        completer: Option<PathBuf>,
        completer_share: f64,
    ) -> PyResult<(Option<String>, Scores)> {
        let labels = scenes::labels(scene)?;
        let o = if neighbours > 0 || completer.is_some() {
            let c = completer.map(|f| (f, completer_share));
            self.answers(py, (states, states_every), (neighbours, neighbour_share), c)?
                .outlier(&labels)
        } else {
            self.reasoner((states, states_every))?.outlier(&labels, 0)
        };
        Ok((o.outlier, o.scores))
    }

    /// Writes the context model file (`cinet estimate --out`, `cinet run
    /// --out`; `cinet run --resume` and `cinet missing --model` read it),
    /// atomically. After `step`, the policy's state goes with it, as `run` saves it.
    fn save(&mut self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        if self.online {
            let policy = self.policy.get_mut().expect("never poisoned: no panic holds it");
            if let Some(p) = policy.as_ref() {
                let state = p.state().map(|state| PolicyState { name: p.name(), state });
                self.model.set_policy_state(state);
            }
        }
        let model = &self.model;
        py.detach(|| model.save(&path)).py_err(py)
    }

    /// Reads a context model file and goes on from it, as `cinet run
    /// --resume` does: the model keeps its own settings; the policy's saved
    /// state is taken back if it is the same policy (else it starts afresh,
    /// with a warning).
    #[staticmethod]
    #[pyo3(signature = (path, policy = "cinet", *, threshold = 0.5, net = None, warmup = 100,
                        decide_every = 1))]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        policy: &str,
        threshold: f64,
        net: Option<PathBuf>,
        warmup: usize,
        decide_every: usize,
    ) -> PyResult<Self> {
        let spec = policy.parse::<PolicySpec>().py_err(py)?;
        let schedule = Schedule { warmup, every: decide_every, ..Schedule::default() };
        schedule.check().py_err(py)?;
        let net = load_net(py, net)?;
        let mut online = Self::online_policy(py, spec, &net, threshold)?;
        let model = py.detach(|| ContextModel::load(&path)).py_err(py)?;
        if let (Some(saved), Some(p)) = (model.policy_state(), online.as_mut()) {
            if saved.name == p.name() {
                p.restore(&saved.state).map_err(|e| e.in_file(&path)).py_err(py)?;
            } else {
                let note = format!(
                    "{} holds the state of policy {}; {} starts afresh",
                    path.display(),
                    saved.name,
                    p.name()
                );
                let warning = py.get_type::<pyo3::exceptions::PyUserWarning>();
                let note = std::ffi::CString::new(note).unwrap_or_default();
                PyErr::warn(py, &warning, &note, 1)?;
            }
        }
        Ok(PyContextModel {
            model,
            spec,
            net,
            threshold,
            alpha_given: None,
            policy: Mutex::new(online),
            schedule,
            online: true,
            reasoner: None,
            answers: None,
            note: StreamNote::new(),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "cinet.ContextModel(policy={:?}, contexts={}, scenes={})",
            self.spec.to_string(),
            self.contexts(),
            self.scenes()
        )
    }
}
