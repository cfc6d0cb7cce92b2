//! The incremental context model: an LDA state over a growing vocabulary
//! that takes scenes one at a time (or a whole corpus), keeps the split test
//! of each context up to date, grows by one context when asked, and saves
//! and resumes exactly. *When* to grow is a [`crate::policy::Policy`]'s call;
//! the loops that ask are in [`crate::online`].

use std::collections::BTreeMap;
use std::io::{self, Write};
use std::path::Path;

use cinet_lda::model_file::{check_digest, check_header, write_with_digest, ModelFile};
use cinet_lda::rng::derive_seed;
use cinet_lda::{Corpus, LdaModel, LdaParams, OnlineParams, SplitTest};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::features::ContextSummary;
use crate::scene_cache::SceneCache;

/// How the context model fits and grows.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `alpha`, `beta` | 0.9, 0.01 | LDA priors (the synthetic worlds' values) |
/// | `scene_sweeps`, `rejuvenate_scenes` | 10, 20 | the online update of each new scene |
/// | `fit_sweeps` | 100 | sweeps of a batch fit at one context |
/// | `grow_sweeps` | 40 | sweeps over every scene after a context is added |
/// | `max_contexts` | 60 | never grow past this |
/// | `retest_change` | 0.25 | re-run a context's split test once its token count has changed by this share |
/// | `seed` | 0 | everything follows from it |
/// | `threads` | `None` | threads of the whole-corpus sweeps (not saved) |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextModelParams {
    /// Scene-context prior.
    pub alpha: f64,
    /// Context-object prior.
    pub beta: f64,
    /// The online update.
    pub scene_sweeps: usize,
    /// Earlier scenes resampled after each new one.
    pub rejuvenate_scenes: usize,
    /// Sweeps of a batch fit.
    pub fit_sweeps: usize,
    /// Sweeps after growing.
    pub grow_sweeps: usize,
    /// The largest number of contexts.
    pub max_contexts: usize,
    /// Relative change of a context's size that triggers a new split test.
    pub retest_change: f64,
    /// Seed.
    pub seed: u64,
    /// Threads of every whole-corpus sweep (the batch fit, the sweeps after a
    /// growth or a shed): `None`, the one-thread chain; `Some(n)`, the
    /// partitioned sampler on n threads, the same model at any n
    /// ([`cinet_lda::LdaModel::set_threads`]). A setting of the run, not kept in
    /// the model file.
    #[serde(skip)]
    pub threads: Option<usize>,
    /// Learn symmetric alpha and beta (Minka's fixed point, as `fit
    /// --learn-priors`) after the first fit and after each growth or shed:
    /// [`LEARN_ROUNDS`] rounds of the fixed point, each followed by
    /// [`LEARN_SWEEPS`] sweeps at the new values. `alpha` and `beta` above are
    /// then the start; the model's own ([`LdaModel::alpha`]) are the learned.
    #[serde(default)]
    pub learn_priors: bool,
}

/// Rounds of prior learning after a batch of sweeps ([`ContextModelParams::learn_priors`]).
pub const LEARN_ROUNDS: usize = 5;
/// Sweeps after each round of prior learning, so that the state follows the new priors.
pub const LEARN_SWEEPS: usize = 10;

/// Learns `lda`'s priors, if `learn`, in [`LEARN_ROUNDS`] rounds.
fn learn_priors(lda: &mut LdaModel, learn: bool) {
    if learn && lda.tokens() > 0 {
        for _ in 0..LEARN_ROUNDS {
            lda.learn_priors(5);
            lda.run_sweeps(LEARN_SWEEPS);
        }
    }
}

impl Default for ContextModelParams {
    fn default() -> Self {
        let o = OnlineParams::default();
        ContextModelParams {
            alpha: 0.9,
            beta: 0.01,
            scene_sweeps: o.scene_sweeps,
            rejuvenate_scenes: o.rejuvenate_scenes,
            fit_sweeps: 100,
            grow_sweeps: 40,
            max_contexts: 60,
            retest_change: 0.25,
            seed: 0,
            threads: None,
            learn_priors: false,
        }
    }
}

impl ContextModelParams {
    /// Checks every parameter; the error names the first one out of range.
    pub fn check(&self) -> Result<()> {
        let positive = |name, x: f64| {
            if x > 0.0 && x.is_finite() {
                Ok(())
            } else {
                Err(Error::param(name, x, "must be a positive finite number"))
            }
        };
        positive("alpha", self.alpha)?;
        positive("beta", self.beta)?;
        if !(1..=cinet_lda::MAX_CONTEXTS).contains(&self.max_contexts) {
            let range = format!("must be 1 to {}", cinet_lda::MAX_CONTEXTS);
            return Err(Error::param("max-contexts", self.max_contexts, range));
        }
        if !(self.retest_change >= 0.0 && self.retest_change.is_finite()) {
            let reason = "must be a finite share >= 0";
            return Err(Error::param("retest-change", self.retest_change, reason));
        }
        if self.threads == Some(0) {
            return Err(Error::param("threads", 0, "must be at least 1"));
        }
        Ok(())
    }
}

/// The `format` tag of context model files.
pub const CONTEXT_MODEL_FORMAT: &str = "cinet-context-model";
/// The context model file version this build reads and writes.
pub const CONTEXT_MODEL_FORMAT_VERSION: u32 = 2;
/// The oldest context model file version this build reads (version 1 has no digest).
pub const CONTEXT_MODEL_FORMAT_OLDEST: u32 = 1;

/// An LDA model that grows, with each context's split test kept current.
#[derive(Debug, Clone, PartialEq)]
pub struct ContextModel {
    lda: LdaModel,
    params: ContextModelParams,
    /// Split gain of each context, and the context's token count when tested.
    gains: Vec<(f64, u32)>,
    /// Split tests run so far: each gets its own seed.
    tests: u64,
    /// Scenes in the model when it last grew or shed a context.
    grown_at: Option<usize>,
    /// The online loop's policy state, saved with the model.
    policy: Option<PolicyState>,
    /// Per-scene entropies and most probable contexts, kept current.
    cache: SceneCache,
    /// Names a user gave contexts (`cinet inspect --names`), by context id.
    /// Growth appends contexts, so an id keeps its context and its name;
    /// shedding one moves the ids above it down, names with them.
    names: BTreeMap<usize, String>,
}

impl ContextModel {
    /// An empty model with one context, for scenes that arrive one by one.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for parameters out of range.
    pub fn new(params: ContextModelParams) -> Result<Self> {
        Self::fit(&Corpus::new(), params)
    }

    /// A model of `corpus` fitted with one context.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for parameters out of range.
    pub fn fit(corpus: &Corpus, params: ContextModelParams) -> Result<Self> {
        params.check()?;
        let lp = LdaParams {
            alpha: params.alpha,
            beta: params.beta,
            sweeps: params.fit_sweeps,
            seed: params.seed,
            threads: params.threads,
            ..LdaParams::new(1)
        };
        let mut lda = LdaModel::fit(corpus, &lp.check()?);
        learn_priors(&mut lda, params.learn_priors);
        Self::from_lda(lda, params)
    }

    /// A model holding `lda` as it is (its contexts, assignments and priors).
    ///
    /// # Errors
    /// [`Error::InvalidParam`] for parameters out of range.
    pub fn from_lda(mut lda: LdaModel, params: ContextModelParams) -> Result<Self> {
        params.check()?;
        lda.set_threads(params.threads);
        let cache = SceneCache::build(&lda);
        let (gains, policy) = (vec![], None);
        let names = BTreeMap::new();
        let mut m =
            ContextModel { lda, params, gains, tests: 0, grown_at: None, policy, cache, names };
        m.retest_all();
        Ok(m)
    }

    /// Runs the whole-corpus sweeps from now on on `threads` threads
    /// ([`ContextModelParams::threads`]), as for a model read from a file.
    pub fn set_threads(&mut self, threads: Option<usize>) {
        self.params.threads = threads;
        self.lda.set_threads(threads);
    }

    /// The LDA state.
    pub fn lda(&self) -> &LdaModel {
        &self.lda
    }

    /// The parameters.
    pub fn params(&self) -> &ContextModelParams {
        &self.params
    }

    /// The number of contexts.
    pub fn contexts(&self) -> usize {
        self.lda.contexts()
    }

    /// The (alpha, beta) the model learned ([`ContextModelParams::learn_priors`]);
    /// `None` where it keeps the given ones.
    pub fn learned_priors(&self) -> Option<(f64, f64)> {
        self.params.learn_priors.then(|| (self.lda.alpha(), self.lda.beta()))
    }

    /// The number of scenes the model held when it last grew or shed a
    /// context; `None` if it never did.
    pub fn grown_at(&self) -> Option<usize> {
        self.grown_at
    }

    /// The names a user gave contexts, by context id (see [`crate::inspect`]).
    pub fn names(&self) -> &BTreeMap<usize, String> {
        &self.names
    }

    /// Replaces the user-given names.
    ///
    /// # Errors
    /// [`Error::BadInput`] for an id that is not a context of the model, or an empty name.
    pub fn set_names(&mut self, names: BTreeMap<usize, String>) -> Result<()> {
        crate::inspect::check_names(&names, self.contexts())?;
        self.names = names;
        Ok(())
    }

    /// The split gain of each context (`features::split`), as last tested.
    pub fn gains(&self) -> Vec<f64> {
        self.gains.iter().map(|g| g.0).collect()
    }

    /// Adds one scene by the online update, then re-tests at most one
    /// context: the one whose size moved most since its test, if by more
    /// than `retest_change`. Returns the scene's index.
    pub fn observe<S: AsRef<str>>(&mut self, labels: &[S]) -> usize {
        let online = OnlineParams {
            scene_sweeps: self.params.scene_sweeps,
            rejuvenate_scenes: self.params.rejuvenate_scenes,
        };
        let (d, swept) = self.lda.add_scene_traced(labels, &online);
        self.cache.update(&self.lda, d);
        swept.iter().for_each(|&s| self.cache.update(&self.lda, s));
        let counts = self.lda.context_counts();
        let change = |c: usize| {
            let (then, now) = (self.gains[c].1 as f64, counts[c] as f64);
            (now - then).abs() / then.max(1.0)
        };
        if let Some(c) = (0..self.contexts()).max_by(|&a, &b| change(a).total_cmp(&change(b))) {
            if change(c) > self.params.retest_change {
                self.retest(c);
            }
        }
        d
    }

    fn retest(&mut self, c: usize) -> SplitTest {
        self.tests += 1;
        let test = self.lda.split_test(c, derive_seed(self.params.seed, self.tests));
        self.gains[c] = (test.gain(), test.context_tokens());
        test
    }

    /// Re-runs every context's split test; returns the tests.
    pub fn retest_all(&mut self) -> Vec<SplitTest> {
        self.gains = vec![(0.0, 0); self.contexts()];
        (0..self.contexts()).map(|c| self.retest(c)).collect()
    }

    /// Adds one context unless the model is at `max_contexts`; returns
    /// whether it grew. The context split is the one whose split gain, as
    /// the policy last saw it ([`ContextModel::gains`]), is largest; it is
    /// tested afresh and that test's split is applied (`growth::add_context`),
    /// so growth costs one split test before its sweeps, not one per context.
    pub fn grow(&mut self) -> bool {
        if self.contexts() >= self.params.max_contexts {
            return false;
        }
        let test = self.retest(crate::growth::target(&self.gains()));
        // The whole-context test, where growth needs one, has a test id of its own.
        self.tests += 1;
        let seed = derive_seed(self.params.seed, self.tests);
        crate::growth::add_context(&mut self.lda, &test, self.params.grow_sweeps, seed)
            .expect("a fresh test of the model as it is, below max_contexts");
        learn_priors(&mut self.lda, self.params.learn_priors);
        self.cache = SceneCache::build(&self.lda);
        self.retest_all();
        self.grown_at = Some(self.lda.scenes());
        true
    }

    /// Removes one context, the smallest (fewest tokens, the first on ties),
    /// unless only one is left; returns whether it shed one. Its tokens are
    /// redrawn over the rest (`LdaModel::remove_context`) and `grow_sweeps`
    /// sweeps follow, as after a growth. The contexts above it move down one
    /// id, their names with them; its own name goes.
    pub fn shed(&mut self) -> bool {
        if self.contexts() <= 1 {
            return false;
        }
        let counts = self.lda.context_counts();
        let c = (0..counts.len()).min_by_key(|&c| (counts[c], c)).expect("two contexts or more");
        self.tests += 1;
        let seed = derive_seed(self.params.seed, self.tests);
        self.lda.remove_context(c, seed).expect("a context of a model of two or more");
        self.lda.run_sweeps(self.params.grow_sweeps);
        learn_priors(&mut self.lda, self.params.learn_priors);
        self.names = std::mem::take(&mut self.names)
            .into_iter()
            .filter(|&(id, _)| id != c)
            .map(|(id, name)| (if id > c { id - 1 } else { id }, name))
            .collect();
        self.cache = SceneCache::build(&self.lda);
        self.retest_all();
        self.grown_at = Some(self.lda.scenes());
        true
    }

    /// What the increment network reads, over `slots` object slots.
    pub fn summary(&self, slots: usize) -> ContextSummary {
        ContextSummary::of_with_dominant(&self.lda, slots, &self.gains(), self.cache.dominant())
    }

    /// The paper's system entropy of the model now (nats, rho = 0.9,
    /// contexts weighted by p(c)): `LdaModel::system_entropy(0.9)`, with
    /// the mean scene entropy kept current scene by scene rather than summed
    /// over every scene at every step (equal within 1e-12; see `scene_cache`).
    pub fn entropy(&self) -> f64 {
        let rho = 0.9;
        let pc = self.lda.p_context();
        let hoc: f64 = self.lda.context_entropies().iter().zip(&pc).map(|(h, p)| h * p).sum();
        rho * hoc + (1.0 - rho) * self.cache.mean_entropy()
    }

    /// The policy state saved with the model (see [`PolicyState`]), if any.
    pub fn policy_state(&self) -> Option<&PolicyState> {
        self.policy.as_ref()
    }

    /// Sets the policy state saved with the model: the online loop's policy
    /// (its name and [`crate::policy::Policy::state`]) before each save.
    pub fn set_policy_state(&mut self, state: Option<PolicyState>) {
        self.policy = state;
    }

    /// The model as the JSON text of a context model file.
    pub fn to_json(&self) -> String {
        let mut out = vec![];
        self.write_json(&mut out).expect("writing to memory cannot fail");
        String::from_utf8(out).expect("serde_json writes UTF-8")
    }

    /// Streams the context model file (digest included) to `w`: the fields,
    /// then the LDA state as its own model file object, never a `Value` of the whole.
    ///
    /// # Errors
    /// The writer's error.
    pub fn write_json(&self, w: &mut dyn Write) -> io::Result<()> {
        write_with_digest(w, |w| {
            let field = |w: &mut dyn Write, name: &str, v: &dyn erased::Json| {
                write!(w, ",\"{name}\":")?;
                v.write_to(w)
            };
            write!(w, "{{\"format\":\"{CONTEXT_MODEL_FORMAT}\"")?;
            write!(w, ",\"format_version\":{CONTEXT_MODEL_FORMAT_VERSION}")?;
            field(w, "params", &self.params)?;
            field(w, "gains", &self.gains)?;
            field(w, "tests", &self.tests)?;
            field(w, "grown_at", &self.grown_at)?;
            field(w, "policy", &self.policy)?;
            field(w, "names", &self.names)?;
            w.write_all(b",\"lda\":")?;
            self.lda.write_json(w)?;
            w.write_all(b"}")
        })
    }

    /// Writes the context model file atomically
    /// ([`cinet_bits::save::write_atomic`]): a crash, `kill -9` or a full
    /// disk during the save leaves the previous file whole.
    pub fn save(&self, path: &Path) -> Result<()> {
        cinet_bits::save::write_atomic(path, |w| self.write_json(w)).map_err(|e| Error::io(path, e))
    }

    /// Reads a context model file.
    pub fn load(path: &Path) -> Result<ContextModel> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_json_bytes(&bytes).map_err(|e| e.in_file(path))
    }

    /// Parses a context model file's text.
    pub fn from_json(text: &str) -> Result<ContextModel> {
        Self::from_json_bytes(text.as_bytes())
    }

    /// Parses a context model file's bytes: format and version, the digest
    /// (required from version 2), then every field, the parameters and the
    /// LDA state checked as a new model's are.
    pub fn from_json_bytes(bytes: &[u8]) -> Result<ContextModel> {
        let what = "context model";
        let versions = CONTEXT_MODEL_FORMAT_OLDEST..=CONTEXT_MODEL_FORMAT_VERSION;
        let version = check_header(bytes, CONTEXT_MODEL_FORMAT, versions, what)?;
        check_digest(bytes, version >= 2)?;
        let f: ContextFile =
            serde_json::from_slice(bytes).map_err(|e| Error::damaged(what, e.to_string()))?;
        f.params.check().map_err(|e| Error::damaged(what, e.to_string()))?;
        let lda = f.lda.build()?;
        if f.gains.len() != lda.contexts() {
            return Err(Error::damaged(what, "one split gain per context expected"));
        }
        if lda.contexts() > f.params.max_contexts {
            return Err(Error::damaged(what, "more contexts than max_contexts"));
        }
        crate::inspect::check_names(&f.names, lda.contexts())
            .map_err(|e| Error::damaged(what, format!("names: {}", crate::inspect::problem(e))))?;
        let (params, gains, tests, grown_at, policy, names) =
            (f.params, f.gains, f.tests, f.grown_at, f.policy, f.names);
        let cache = SceneCache::build(&lda);
        Ok(ContextModel { lda, params, gains, tests, grown_at, policy, cache, names })
    }
}

/// A policy's state, saved in the context model file so that `run
/// --resume` goes on exactly where the run stopped (rule-ambiguity's running
/// log-likelihood statistics, for one). Only the policy of the same name reads it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyState {
    /// The policy's name ([`crate::policy::Policy::name`]).
    pub name: String,
    /// What [`crate::policy::Policy::state`] returned.
    pub state: serde_json::Value,
}

/// A context model file as parsed, before it is checked.
#[derive(Deserialize)]
struct ContextFile {
    params: ContextModelParams,
    gains: Vec<(f64, u32)>,
    tests: u64,
    grown_at: Option<usize>,
    #[serde(default)]
    policy: Option<PolicyState>,
    /// Absent in files written before names existed.
    #[serde(default)]
    names: BTreeMap<usize, String>,
    lda: ModelFile,
}

/// Writing one serialisable field through `&mut dyn Write`.
mod erased {
    use std::io::{self, Write};

    /// A value serde can write as JSON.
    pub trait Json {
        /// Writes the value as JSON.
        fn write_to(&self, w: &mut dyn Write) -> io::Result<()>;
    }

    impl<T: serde::Serialize> Json for T {
        fn write_to(&self, w: &mut dyn Write) -> io::Result<()> {
            serde_json::to_writer(w, self).map_err(io::Error::other)
        }
    }
}

/// Reads the LDA state of either kind of model file: a context model
/// (`estimate`/`run --out`) or an LDA model (`fit --out`), told apart by
/// the file's format tag.
///
/// # Errors
/// [`Error::WrongKind`] for any other file (a network file among them).
pub fn load_lda(path: &Path) -> Result<LdaModel> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let tag = read_tag(&bytes, path)?;
    let lda = match tag.format.as_ref().and_then(|f| f.as_str()) {
        Some(CONTEXT_MODEL_FORMAT) => ContextModel::from_json_bytes(&bytes).map(|m| m.lda),
        Some(cinet_lda::model_file::MODEL_FORMAT) => Ok(LdaModel::from_json_bytes(&bytes)?),
        other => {
            let found = other.map_or("no format tag".into(), |f| format!("format {f:?}"));
            Err(Error::wrong_kind("context or LDA model", found))
        }
    };
    lda.map_err(|e| e.in_file(path))
}

/// A model file's `format` field, read without building the rest.
#[derive(Deserialize)]
pub(crate) struct Tag {
    /// The format tag, if any.
    pub(crate) format: Option<serde_json::Value>,
}

/// The format tag of the model file `bytes` (read from `path`); a file that
/// is not JSON is named for what it is (a network file, or not JSON).
pub(crate) fn read_tag(bytes: &[u8], path: &Path) -> Result<Tag> {
    serde_json::from_slice(bytes).map_err(|_| {
        // Only a file that is not JSON is worth checking for a network.
        let found = if crate::net::IncrementNet::from_bytes(bytes, "").is_ok() {
            "it is a network file: those go to --net"
        } else {
            "it is not JSON"
        };
        Error::wrong_kind("context or LDA model", found).in_file(path)
    })
}
