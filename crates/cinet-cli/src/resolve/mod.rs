//! The resolve step: each command's raw flags (`crate::args`) become, in one
//! function per command, the checked parameters of the library calls the
//! command makes (`ContextModelParams`, `LdaParams`, `DatasetParams`, the
//! experiments' parameter structs), calling their `check()` where they have
//! one. Command modules read these settings, never a raw flag.
//!
//! Out-of-range values are the library's `InvalidParam` (exit 2). The only
//! files read here are networks, which are part of a policy's or an
//! experiment's parameters; scenes, models and datasets are the commands' own.

mod net;
mod query;
mod reproduce;

use std::path::{Path, PathBuf};

use anyhow::Result;
use cinet::context_model::ContextModelParams;
use cinet::policy::{Decider, Policy};
use cinet::reasoning::FoldInMethod;
use cinet::{IncrementNet, PolicySpec};
use cinet_lda::scenes::ReadOptions;
use cinet_lda::synth::{SceneSize, WorldParams};
use cinet_lda::{LdaParams, LdaValidParams};

pub use net::{dataset, evaluate, train, Dataset, DatasetJob, Evaluate, Train};
use query::{completer, memory};
pub use query::{infer, missing, outlier, train_completer, Infer, Missing, Query, TrainCompleter};
pub use reproduce::{
    reproduce, EstimateExperiment, Fig4, Fig5, Krecovery, Real, Reasoning, Reproduce, Table1,
};

use crate::args::{
    DemoArgs, EstimateArgs, FitArgs, InspectArgs, ModelArgs, PolicyArgs, RunArgs, SceneFormatArgs,
    ScenesArgs, ServeArgs, SynthArgs,
};

/// Where scenes come from and how to read them.
#[derive(Debug, Clone)]
pub struct Scenes {
    /// The file; `-` is standard input.
    pub path: PathBuf,
    /// The field names and whether to skip bad lines.
    pub options: ReadOptions,
    /// Labels and rare objects to remove.
    pub cleanup: cinet_lda::Cleanup,
}

fn scenes(a: ScenesArgs) -> Result<Scenes> {
    let (options, drop) = read_options(a.format)?;
    let options = options.skip_bad(a.skip_bad);
    let cleanup = cinet_lda::Cleanup { min_scenes: a.min_scenes, drop };
    Ok(Scenes { path: a.scenes, options, cleanup })
}

/// The read options and dropped labels of the line format flags.
fn read_options(a: SceneFormatArgs) -> Result<(ReadOptions, Vec<String>)> {
    let options =
        ReadOptions::new(a.objects_field).with_format(a.format).with_min_score(a.min_score);
    let options = match a.id_field {
        Some(f) => options.with_id(f),
        None => options,
    };
    options.check()?;
    Ok((options, a.drop))
}

/// [`scenes`] for a stream, where objects cannot be counted over the whole corpus first.
fn stream(a: ScenesArgs) -> Result<Scenes> {
    if a.min_scenes > 1 {
        let reason = "needs the whole corpus; a stream is learned from as it arrives";
        return Err(cinet::Error::param("min-scenes", a.min_scenes, reason).into());
    }
    scenes(a)
}

/// Loads a network file; a model file given in its place is named as such.
fn load_net(path: &Path) -> Result<IncrementNet> {
    IncrementNet::load(path).map_err(|e| {
        if cinet::context_model::load_lda(path).is_err() {
            return e.into();
        }
        let found = "it is a context or LDA model: those go to --model (missing, outlier) \
                     or --resume (run)";
        cinet::Error::wrong_kind("network", found).in_file(path).into()
    })
}

/// The network that `path` names, or the default one.
fn net_or_default(path: Option<&Path>) -> Result<IncrementNet> {
    path.map_or_else(|| Ok(cinet::default_net()), load_net)
}

/// The decider `--policy` names, with the network of `--net`.
fn decider(p: PolicyArgs) -> Result<Decider> {
    if let Some(never) = p.model {
        match never {}
    }
    let net = p.net.as_deref().map(load_net).transpose()?;
    Ok(p.policy.build(net, p.threshold)?)
}

/// The settings of a new context model.
fn context_model(m: &ModelArgs) -> Result<ContextModelParams> {
    let d = ContextModelParams::default();
    let p = ContextModelParams {
        alpha: m.alpha.unwrap_or(d.alpha),
        beta: m.beta.unwrap_or(d.beta),
        max_contexts: m.max_contexts.unwrap_or(d.max_contexts),
        seed: m.seed.unwrap_or(d.seed),
        threads: m.threads,
        learn_priors: m.learn_priors,
        ..d
    };
    p.check()?;
    Ok(p)
}

/// The model flags given with `--resume`: a resumed model keeps its own
/// settings, so each flag given must agree with the file's (else exit 2).
#[derive(Debug, Clone, Default)]
pub struct GivenParams {
    alpha: Option<f64>,
    beta: Option<f64>,
    max_contexts: Option<usize>,
    seed: Option<u64>,
    /// `--learn-priors` given.
    learn_priors: bool,
    /// `--threads`: a setting of the run, applied to the resumed model, never checked.
    pub threads: Option<usize>,
}

impl GivenParams {
    /// Refuses a flag that disagrees with the resumed model's setting.
    ///
    /// # Errors
    /// [`cinet::Error::InvalidParam`] naming the flag, its value, the file's.
    pub fn check_against(&self, p: &ContextModelParams, path: &Path) -> Result<()> {
        let clash = |name: &'static str, given: String, saved: String| -> Result<()> {
            let reason = format!(
                "{} was saved with {name} = {saved}; a resumed model keeps its own settings \
                 (leave the flag out, or start a new model without --resume)",
                path.display()
            );
            Err(cinet::Error::param(name, given, reason).into())
        };
        if let Some(a) = self.alpha.filter(|&a| a != p.alpha) {
            clash("alpha", a.to_string(), p.alpha.to_string())?;
        }
        if let Some(b) = self.beta.filter(|&b| b != p.beta) {
            clash("beta", b.to_string(), p.beta.to_string())?;
        }
        if let Some(k) = self.max_contexts.filter(|&k| k != p.max_contexts) {
            clash("max-contexts", k.to_string(), p.max_contexts.to_string())?;
        }
        if let Some(s) = self.seed.filter(|&s| s != p.seed) {
            clash("seed", s.to_string(), p.seed.to_string())?;
        }
        if self.learn_priors && !p.learn_priors {
            clash("learn-priors", "true".into(), "false".into())?;
        }
        Ok(())
    }
}

/// When `run` saves its model besides the end of the input and a signal.
#[derive(Debug, Clone, Copy, Default)]
pub struct Checkpoints {
    /// Every this many scenes.
    pub scenes: Option<usize>,
    /// Every this many seconds.
    pub seconds: Option<f64>,
}

/// `cinet synth`, resolved.
pub struct Synth {
    /// The world to sample.
    pub world: SynthWorld,
    /// The corpus file; the truth goes beside it.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

/// What `synth` samples from.
pub enum SynthWorld {
    /// The LDA generative model with these parameters.
    Params(WorldParams),
    /// A model calibrated to the real scenes of a file (`--like`).
    Like {
        /// The real scenes.
        scenes: Scenes,
        /// Contexts to fit.
        contexts: usize,
        /// Scenes to sample; `None`: as many as the file has.
        count: Option<usize>,
        /// Sweeps of the fit.
        sweeps: usize,
        /// Seed of the fit and of the sample.
        seed: u64,
    },
}

/// Contexts `synth --like` fits when `--contexts` is not given: about where
/// the held-out yardstick of `cinet reproduce real` is best on SUN RGB-D.
pub const LIKE_CONTEXTS: usize = 25;

/// Resolves `cinet synth`.
pub fn synth(a: SynthArgs) -> Result<Synth> {
    if let Some(path) = a.like {
        check_out(&a.out)?;
        check_out(&cinet_lda::synth::truth_path(&a.out))?;
        let scenes =
            Scenes { path, options: ReadOptions::new("objects"), cleanup: Default::default() };
        let world = SynthWorld::Like {
            scenes,
            contexts: a.contexts.unwrap_or(LIKE_CONTEXTS),
            count: a.scenes,
            sweeps: a.like_sweeps,
            seed: a.seed,
        };
        return Ok(Synth { world, out: a.out, json: a.json });
    }
    // clap requires both without --like.
    let (Some(contexts), Some(scenes)) = (a.contexts, a.scenes) else {
        anyhow::bail!("--contexts and --scenes are required (or --like FILE)");
    };
    let scene_size = if a.poisson {
        SceneSize::Poisson(a.scene_size)
    } else if a.scene_size >= 0.0 && a.scene_size.fract() == 0.0 {
        SceneSize::Fixed(a.scene_size as usize)
    } else {
        let reason = "must be a whole number unless --poisson is given";
        return Err(cinet_lda::Error::param("scene-size", a.scene_size, reason).into());
    };
    let world = WorldParams {
        contexts,
        scenes,
        objects: a.objects,
        scene_size,
        alpha: a.alpha,
        beta: a.beta,
        presence_only: a.presence_only,
        seed: a.seed,
    };
    world.check_sizes()?;
    check_out(&a.out)?;
    check_out(&cinet_lda::synth::truth_path(&a.out))?;
    Ok(Synth { world: SynthWorld::Params(world), out: a.out, json: a.json })
}

/// `cinet fit`, resolved.
pub struct Fit {
    /// The corpus.
    pub scenes: Scenes,
    /// The fit.
    pub lda: LdaValidParams,
    /// A truth file to report recovery against.
    pub truth: Option<PathBuf>,
    /// Learn alpha and beta while sampling.
    pub learn_priors: bool,
    /// The one-thread sampler (`--sampler`).
    pub sampler: cinet_lda::Sampler,
    /// Where the LDA model goes.
    pub out: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet fit`.
pub fn fit(a: FitArgs) -> Result<Fit> {
    let lda = LdaParams {
        alpha: a.alpha,
        beta: a.beta,
        sweeps: a.sweeps,
        seed: a.seed,
        threads: a.threads,
        ..LdaParams::new(a.contexts)
    }
    .check()?;
    if let Some(out) = &a.out {
        check_out(out)?;
    }
    Ok(Fit {
        scenes: scenes(a.input)?,
        lda,
        truth: a.truth,
        learn_priors: a.learn_priors,
        sampler: a.sampler,
        out: a.out,
        json: a.json,
    })
}

/// `cinet demo`, resolved.
pub struct Demo {
    /// The world sampled.
    pub world: WorldParams,
    /// The context model grown over it.
    pub model: ContextModelParams,
    /// Scenes before the network is first asked.
    pub warmup: usize,
    /// The plot's directory.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet demo`.
pub fn demo(a: DemoArgs) -> Result<Demo> {
    let world = WorldParams { seed: a.seed, ..WorldParams::new(a.contexts, a.scenes) };
    let model = ContextModelParams { seed: a.seed, ..ContextModelParams::default() };
    model.check()?;
    Ok(Demo { world, model, warmup: a.warmup, out: a.out, json: a.json })
}

/// `cinet estimate`, resolved.
pub struct Estimate {
    /// The corpus.
    pub scenes: Scenes,
    /// The policy or metric.
    pub decider: Decider,
    /// The context model grown.
    pub model: ContextModelParams,
    /// `--sweep KMAX`.
    pub sweep: Option<usize>,
    /// Where the final context model goes.
    pub out: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet estimate`.
pub fn estimate(a: EstimateArgs) -> Result<Estimate> {
    if let Some(out) = &a.out {
        check_out(out)?;
    }
    let mut decider = decider(a.policy)?;
    // The held-out criterion tries its own alphas unless --alpha names one.
    if let (Decider::HeldOut(ho), Some(alpha)) = (&mut decider, a.context_model.alpha) {
        ho.alphas = vec![alpha];
    }
    Ok(Estimate {
        decider,
        model: context_model(&a.context_model)?,
        scenes: scenes(a.input)?,
        sweep: a.sweep,
        out: a.out,
        json: a.json,
    })
}

/// Where the online loop starts.
pub enum Start {
    /// An empty model with these settings.
    New(ContextModelParams),
    /// The context model saved in `path`; `given` are the model flags given beside it.
    Resume {
        /// The context model file.
        path: PathBuf,
        /// The model flags given on the command line.
        given: GivenParams,
    },
}

impl Start {
    /// Whether the loop starts from an empty model.
    pub fn is_new(&self) -> bool {
        matches!(self, Start::New(_))
    }
}

/// `cinet run`, resolved.
pub struct Run {
    /// The stream of scenes.
    pub scenes: Scenes,
    /// The policy (never a metric).
    pub policy: Box<dyn Policy>,
    /// The model the loop starts from.
    pub start: Start,
    /// When the policy is asked.
    pub schedule: cinet::Schedule,
    /// Where the context model goes at the end.
    pub out: Option<PathBuf>,
    /// When it is saved on the way.
    pub checkpoints: Checkpoints,
    /// `--json`.
    pub json: bool,
}

/// The online loop's schedule: `warmup` and `every` from the flags, the
/// settling after each growth at its default.
pub fn schedule(warmup: usize, every: usize) -> Result<cinet::Schedule> {
    let s = cinet::Schedule { warmup, every, ..cinet::Schedule::default() };
    s.check()?;
    Ok(s)
}

/// Where `run` and `serve` start: a new model with the flags' settings, or
/// the file `--resume` names, checked against the flags given.
fn start(m: &ModelArgs, resume: Option<PathBuf>) -> Result<Start> {
    let model = context_model(m)?;
    Ok(match resume {
        None => Start::New(model),
        Some(path) => {
            let given = GivenParams {
                alpha: m.alpha,
                beta: m.beta,
                max_contexts: m.max_contexts,
                seed: m.seed,
                learn_priors: m.learn_priors,
                threads: m.threads,
            };
            Start::Resume { path, given }
        }
    })
}

/// Resolves `cinet run`.
pub fn run(a: RunArgs) -> Result<Run> {
    let p = &a.policy;
    let net = p.net.as_deref().map(load_net).transpose()?;
    let policy = p.policy.build_online(net, p.threshold)?;
    let start = start(&a.context_model, a.resume)?;
    let checkpoints = checkpoints(a.checkpoint_every, a.checkpoint_secs, a.out.as_deref())?;
    if let Some(out) = &a.out {
        check_out(out)?;
    }
    Ok(Run {
        scenes: stream(a.input)?,
        policy,
        start,
        schedule: schedule(a.warmup, a.decide_every)?,
        out: a.out,
        checkpoints,
        json: a.json,
    })
}

/// `run --out` saves at least this often (seconds) unless `--checkpoint-secs` says otherwise.
pub const DEFAULT_CHECKPOINT_SECS: f64 = 300.0;

/// `--checkpoint-every` and `--checkpoint-secs`, which need `--out`.
fn checkpoints(every: Option<usize>, secs: Option<f64>, out: Option<&Path>) -> Result<Checkpoints> {
    if let Some(t) = secs {
        if !(t > 0.0 && t.is_finite()) {
            let reason = "must be a positive number of seconds";
            return Err(cinet::Error::param("checkpoint-secs", t, reason).into());
        }
    }
    if out.is_none() && (every.is_some() || secs.is_some()) {
        let reason = "a checkpoint is a save of the model: give --out";
        let flag = if every.is_some() { "checkpoint-every" } else { "checkpoint-secs" };
        return Err(cinet::Error::param(flag, "given", reason).into());
    }
    // With --out, a save at least every five minutes unless told otherwise:
    // a kill -9 or a power cut then costs minutes of learning, not the run.
    let secs = secs.or(out.map(|_| DEFAULT_CHECKPOINT_SECS));
    Ok(Checkpoints { scenes: every, seconds: secs })
}

/// Checks, before any work starts, that an output file can be written:
/// its directory exists and takes a new file. The error names the file.
pub fn check_out(path: &Path) -> Result<()> {
    cinet_bits::save::check_writable(path)
        .map_err(|e| cinet_lda::Error::io(path, e))
        .map_err(|e| anyhow::Error::new(e).context("the output file cannot be written"))
}

/// `cinet inspect`, resolved.
pub struct Inspect {
    /// The model file.
    pub model: PathBuf,
    /// Objects per context (>= 1).
    pub top: usize,
    /// A names file to store in the model first.
    pub names: Option<PathBuf>,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet inspect`.
pub fn inspect(a: InspectArgs) -> Result<Inspect> {
    Ok(Inspect { model: a.model, top: a.top, names: a.names, json: a.json })
}

/// `cinet serve`, resolved.
pub struct Serve {
    /// The address to listen on.
    pub listen: std::net::SocketAddr,
    /// Where the model starts.
    pub start: Start,
    /// Where snapshots go (checked writable).
    pub out: PathBuf,
    /// Between snapshots.
    pub snapshot_every: std::time::Duration,
    /// The policy's name, network and threshold: the policy is built on the
    /// learning thread; it was built once here to check them.
    pub policy: (PolicySpec, Option<IncrementNet>, f64),
    /// When the policy is asked.
    pub schedule: cinet::Schedule,
    /// How a POSTed scene is read (`skip_bad` off: a bad request is answered 400).
    pub options: ReadOptions,
    /// Labels dropped from every scene.
    pub cleanup: cinet_lda::Cleanup,
    /// The queries' fold-in.
    pub fold_in: FoldInMethod,
    /// The states the queries average the contexts over and the sweeps between two
    /// (`--states`, `--states-every`).
    pub states: (usize, usize),
    /// The remembered scenes mixed into /missing and /outlier and their share.
    pub memory: Option<(usize, f64)>,
    /// The completer file mixed into /missing and /outlier and its share.
    pub completer: Option<(PathBuf, f64)>,
    /// `--json`.
    pub json: bool,
    /// The zenoh bridge, if asked for.
    pub zenoh: Option<Zenoh>,
}

/// `serve --zenoh`: where scenes come from and answers go.
#[derive(Debug, Clone)]
// Read only by the bridge, which a build without the feature lacks.
#[cfg_attr(not(feature = "zenoh"), allow(dead_code))]
pub struct Zenoh {
    /// The key expression subscribed to.
    pub scenes: String,
    /// The key answers are published on.
    pub answers: String,
    /// The zenoh configuration file, if any.
    pub config: Option<PathBuf>,
}

/// Checks `--zenoh` against the build.
fn zenoh(a: crate::args::ZenohArgs) -> Result<Option<Zenoh>> {
    let Some(scenes) = a.zenoh else { return Ok(None) };
    if !cfg!(feature = "zenoh") {
        anyhow::bail!(
            "--zenoh: this cinet was built without zenoh; build it with `cargo install --path \
             crates/cinet-cli --features zenoh`"
        );
    }
    if let Some(path) = &a.zenoh_config {
        std::fs::metadata(path)
            .map_err(|e| anyhow::anyhow!("{}: the zenoh configuration: {e}", path.display()))?;
    }
    Ok(Some(Zenoh { scenes, answers: a.zenoh_answers, config: a.zenoh_config }))
}

/// Resolves `cinet serve`.
pub fn serve(a: ServeArgs) -> Result<Serve> {
    let p = a.policy;
    if let Some(never) = p.model {
        match never {}
    }
    let net = p.net.as_deref().map(load_net).transpose()?;
    // Built once to check the name and threshold; the learner builds its own.
    p.policy.build_online(net.clone(), p.threshold)?;
    if !(a.snapshot_every > 0.0 && a.snapshot_every.is_finite()) {
        let reason = "must be a positive number of seconds";
        return Err(cinet::Error::param("snapshot-every", a.snapshot_every, reason).into());
    }
    cinet_bits::save::check_writable(&a.out)
        .map_err(|e| anyhow::anyhow!("{}: cannot write snapshots there: {e}", a.out.display()))?;
    let start = start(&a.context_model, a.resume)?;
    let (options, drop) = read_options(a.input)?;
    Ok(Serve {
        listen: a.listen,
        start,
        out: a.out,
        snapshot_every: std::time::Duration::from_secs_f64(a.snapshot_every),
        policy: (p.policy, net, p.threshold),
        schedule: schedule(a.warmup, a.decide_every)?,
        options,
        cleanup: cinet_lda::Cleanup { min_scenes: 0, drop },
        fold_in: a.contexts.fold_in,
        states: (a.contexts.states, a.contexts.states_every),
        memory: memory(&a.memory, a.contexts.fold_in)?,
        completer: completer(a.completer, a.contexts.fold_in)?,
        json: a.json,
        zenoh: zenoh(a.zenoh)?,
    })
}
