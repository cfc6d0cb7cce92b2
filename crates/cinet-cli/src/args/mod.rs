//! Raw command-line arguments, as clap parses them: the low layer, which
//! `crate::resolve` turns into checked library parameters once per command.
//! Closed sets and counts are typed here (`values`), so a bad name or a
//! count out of range is a clap error naming the flag (exit 2). The
//! command-line contract (`../shared/docs/design.md`) fixes the names of
//! these flags: add, don't rename.

mod net;
mod reproduce;
pub mod values;

use std::path::PathBuf;

use cinet::reasoning::FoldInMethod;
use cinet::PolicySpec;
use clap::{Args, Parser, Subcommand};

pub use net::{BuildArgs, DatasetArgs, EvaluateArgs, NetSpecArgs, TrainArgs};
pub use reproduce::{
    EstimateExperimentArgs, Fig4Args, Fig5Args, KrecoveryArgs, LikeArgs, RealArgs, ReproduceArgs,
    ReproduceReasoningArgs, ReproduceWhat, Table1Args,
};
use values::NotHere;

/// The version `--version` prints: the crate's version and the git commit built.
pub const VERSION: &str =
    concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("CINET_COMMIT"), ")");

/// cinet: incremental context modeling for robots.
///
/// Logs go to standard error; RUST_LOG sets their level (e.g. RUST_LOG=debug,
/// RUST_LOG=cinet=info); the default shows warnings only.
#[derive(Parser, Debug)]
#[command(name = "cinet", version = VERSION)]
pub struct Cli {
    /// No progress on standard error (errors and notes still go there).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Sample a corpus from the LDA generative model; writes FILE and FILE.truth.json.
    Synth(SynthArgs),
    /// Fit LDA with K contexts by collapsed Gibbs sampling.
    Fit(FitArgs),
    /// Sample a world of known contexts and watch the online loop grow a model of it.
    Demo(DemoArgs),
    /// Build a training set for the increment network (or merge shards of one).
    Dataset(DatasetArgs),
    /// Train an increment network on a dataset.
    Train(TrainArgs),
    /// Score an increment network on a dataset's worlds (by default the held-out test worlds).
    Evaluate(EvaluateArgs),
    /// Reproduce a table or figure of the paper.
    Reproduce(ReproduceArgs),
    /// Grow a model of a whole corpus from one context until the policy says stop.
    Estimate(EstimateArgs),
    /// The online loop: scenes one at a time, in file order; the model grows as the policy says.
    Run(RunArgs),
    /// For each scene, the objects most likely missing from it.
    Missing(MissingArgs),
    /// For each scene, the object least explained by the rest of it.
    Outlier(OutlierArgs),
    /// What each context of a model is: size, share of scenes, top objects, a name.
    Inspect(InspectArgs),
    /// Each scene's context distribution and most likely context, learning nothing.
    Infer(InferArgs),
    /// Train a completer on the scenes a model learned from: a network that names the
    /// objects a scene lacks, for `missing` and `outlier --completer`.
    TrainCompleter(TrainCompleterArgs),
    /// An HTTP JSON service around one context model: learn from POSTed
    /// scenes, answer infer, missing, outlier and the model summary.
    ///
    /// Routes: POST /scenes (a body is one scene, as one input line; learns
    /// and answers the `run` line), POST /infer, POST /missing?top=N, POST
    /// /outlier (answer those commands' lines, learning nothing), GET
    /// /model?top=N (`inspect`'s object), GET /health ({"ok": true,
    /// "contexts": k, "scenes": n}). A bad body is a 400 with {"error": ...}.
    /// Snapshots go to --out every --snapshot-every seconds and on SIGINT or SIGTERM.
    Serve(ServeArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(CompletionsArgs),
    /// Print the man page (roff) of cinet, or write one page per command into a directory.
    Man(ManArgs),
}

/// `cinet completions`.
#[derive(Args, Debug)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_name = "SHELL")]
    pub shell: clap_complete::Shell,
}

/// `cinet man`.
#[derive(Args, Debug)]
pub struct ManArgs {
    /// Write cinet.1 and one cinet-COMMAND.1 per command here instead of
    /// printing cinet.1 on standard output.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Where scenes come from and how to read them.
#[derive(Args, Debug, Clone)]
pub struct ScenesArgs {
    /// JSON Lines scenes; `-` is standard input.
    #[arg(long, value_name = "FILE")]
    pub scenes: PathBuf,
    /// How each line is read.
    #[command(flatten)]
    pub format: SceneFormatArgs,
    /// Skip lines that are not valid scenes (and report them) instead of stopping.
    #[arg(long)]
    pub skip_bad: bool,
    /// Keep only objects seen in at least N scenes (whole-corpus commands;
    /// what was removed is reported).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub min_scenes: usize,
}

/// The policy that decides when to add a context, and its network.
#[derive(Args, Debug, Clone)]
pub struct PolicyArgs {
    /// A trained network file (`cinet train --out`); without it, the default
    /// network inside cinet is used.
    #[arg(long, value_name = "NET")]
    pub net: Option<PathBuf>,
    /// Refused: `--model` names a context or LDA model; a network goes to `--net`.
    #[arg(long, hide = true, value_name = "MODEL", value_parser = values::net_not_model)]
    pub model: Option<NotHere>,
    /// cinet (the network), heldout, hdp, rule-split, rule-ambiguity, rule-entropy,
    /// fixed:K, or (estimate only) metric:caojuan2009, metric:deveaud2014,
    /// metric:griffiths2004, metric:arun2010, metric:perplexity, irbm or dibm.
    #[arg(long, value_name = "NAME", default_value_t = PolicySpec::Cinet,
          value_parser = clap::value_parser!(PolicySpec))]
    pub policy: PolicySpec,
    /// The cinet policy adds a context when p(add) exceeds this (0 to 1).
    #[arg(long, value_name = "P", default_value_t = 0.5)]
    pub threshold: f64,
}

/// The settings of a new context model.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    // Options, not defaults, so `run --resume` can tell a flag given from
    // one left out; the defaults are ContextModelParams's.
    /// Never grow past this many contexts [default: 60]
    #[arg(long, value_name = "K", value_parser = values::at_least(1))]
    pub max_contexts: Option<usize>,
    /// Dirichlet prior of each scene's context mixture (> 0) [default: 0.9]
    #[arg(long)]
    pub alpha: Option<f64>,
    /// Dirichlet prior of each context's objects (> 0) [default: 0.01]
    #[arg(long)]
    pub beta: Option<f64>,
    /// Seed of the sampler and of every split test; same seed, same model [default: 0]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run the whole-corpus sweeps (the first fit, those after each growth
    /// or shed) on N threads, as `fit --threads` samples: the same model at
    /// any N, but not the one made without the flag. Not saved in the model
    /// file; with `--resume`, the resumed model's sweeps run on N.
    #[arg(long, value_name = "N", value_parser = values::at_least(1))]
    pub threads: Option<usize>,
    /// Learn symmetric alpha and beta by Minka's fixed point after the first
    /// fit and after each growth or shed (--alpha, --beta are the start; the
    /// held-out policy then walks once, at the learned priors); the learned
    /// values go into the model file and the output (`learned_priors`). With
    /// `--resume`, refused unless the saved model learned them too.
    #[arg(long)]
    pub learn_priors: bool,
}

/// `cinet estimate`.
#[derive(Args, Debug)]
pub struct EstimateArgs {
    /// The corpus.
    #[command(flatten)]
    pub input: ScenesArgs,
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// The context model.
    #[command(flatten)]
    pub context_model: ModelArgs,
    /// Evaluate every k0 from 1 to KMAX without stopping (the paper's Figure 4 curve).
    #[arg(long, value_name = "KMAX", value_parser = values::at_least(1))]
    pub sweep: Option<usize>,
    /// Write the final context model here.
    #[arg(long, value_name = "MODEL")]
    pub out: Option<PathBuf>,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The stream of scenes.
    #[command(flatten)]
    pub input: ScenesArgs,
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// The context model, where it starts empty.
    #[command(flatten)]
    pub context_model: ModelArgs,
    /// Continue from a saved context model instead of starting empty.
    #[arg(long, value_name = "MODEL")]
    pub resume: Option<PathBuf>,
    /// Ask the policy after every N-th scene only.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub decide_every: usize,
    /// Scenes to learn from before the policy is first asked: the network was
    /// trained on corpora of 250 scenes and more, and on a handful of scenes no
    /// decision has evidence behind it.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub warmup: usize,
    /// Write the context model here at the end (also when a bad line stops
    /// the run, on SIGINT, SIGTERM and SIGHUP, and when standard output's
    /// reader goes away); every save is atomic.
    #[arg(long, value_name = "MODEL")]
    pub out: Option<PathBuf>,
    /// Also save the model after every N scenes.
    #[arg(long, value_name = "N", value_parser = values::at_least(1))]
    pub checkpoint_every: Option<usize>,
    /// Also save the model when T seconds have passed since the last save
    /// [default with --out: 300]
    #[arg(long, value_name = "T")]
    pub checkpoint_secs: Option<f64>,
    /// Print one JSON object per scene, then a summary line.
    #[arg(long)]
    pub json: bool,
}

/// `cinet synth`.
#[derive(Args, Debug)]
pub struct SynthArgs {
    /// The true number of contexts k (with --like: the contexts fitted to the real scenes,
    /// default 25).
    #[arg(long, value_name = "K", value_parser = values::at_least(1),
          required_unless_present = "like")]
    pub contexts: Option<usize>,
    /// Number of scenes (with --like: as many as the real file has, by default).
    #[arg(long, value_name = "N", required_unless_present = "like")]
    pub scenes: Option<usize>,
    /// Sample scenes that look like these real ones (JSON Lines, labels under `objects`): an
    /// LDA of --contexts contexts is fitted to them (alpha and beta learned), and scenes are
    /// drawn with the real scene sizes, each object once, and false detections at the share the
    /// fit finds (`cinet reproduce like` shows how close they come).
    #[arg(long, value_name = "FILE",
          conflicts_with_all = ["objects", "scene_size", "poisson", "presence_only", "alpha", "beta"])]
    pub like: Option<PathBuf>,
    /// Gibbs sweeps of the --like fit.
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = values::at_least(1),
          requires = "like")]
    pub like_sweeps: usize,
    /// Vocabulary size.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub objects: usize,
    /// Objects per scene (the mean, with --poisson).
    #[arg(long, value_name = "N", default_value_t = 100.0)]
    pub scene_size: f64,
    /// Draw each scene's size from a Poisson distribution with mean --scene-size.
    #[arg(long)]
    pub poisson: bool,
    /// Each object at most once per scene, as in real detections.
    #[arg(long)]
    pub presence_only: bool,
    /// Dirichlet prior of each scene's context mixture (> 0).
    #[arg(long, default_value_t = 0.9)]
    pub alpha: f64,
    /// Dirichlet prior of each context's objects (> 0).
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    /// Seed of the sampler; same seed, same corpus.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The corpus file to write (JSON Lines); the truth goes to FILE.truth.json.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// The corpus.
    #[command(flatten)]
    pub input: ScenesArgs,
    /// Number of contexts K.
    #[arg(long, value_name = "K", value_parser = values::at_least(1))]
    pub contexts: usize,
    /// Gibbs sweeps over the corpus.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub sweeps: usize,
    /// Seed of the sampler; same seed, same fit.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sample on N threads, scenes and objects cut into two groups each, the
    /// cells that share neither sampled at once (Yan et al. 2009): the same
    /// model for a seed at any N, but not the model of the sampler run
    /// without the flag. More than two threads gain nothing.
    #[arg(long, value_name = "N", value_parser = values::at_least(1))]
    pub threads: Option<usize>,
    /// The sampler's kernel: `exact` (the sequential chain) or
    /// `interleaved` (two scenes in flight, a draw from each at a time:
    /// faster, n_k up to 32 draws stale, not the exact chain). With
    /// `--threads`, the kernel each cell of the partition runs.
    #[arg(long, value_name = "NAME", default_value = "exact", value_parser = values::sampler())]
    pub sampler: cinet_lda::Sampler,
    /// Dirichlet prior of each scene's context mixture (> 0).
    #[arg(long, default_value_t = 0.9)]
    pub alpha: f64,
    /// Dirichlet prior of each context's objects (> 0).
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    /// Write the fitted LDA model (state, vocabulary, hyperparameters) here,
    /// for `missing` and `outlier --model`.
    #[arg(long, value_name = "MODEL")]
    pub out: Option<PathBuf>,
    /// A truth file from `cinet synth`: report topic recovery against it.
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Learn symmetric alpha and beta by Minka's fixed point every 10 sweeps
    /// after the first 50 (`--alpha`, `--beta` are the start); the learned
    /// values go into the model and the output.
    #[arg(long)]
    pub learn_priors: bool,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// The true number of contexts of the sampled world.
    #[arg(long, value_name = "K", default_value_t = 6, value_parser = values::at_least(1))]
    pub contexts: usize,
    /// Scenes of the sampled world.
    #[arg(long, value_name = "N", default_value_t = 800, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Scenes before the network is first asked.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub warmup: usize,
    /// Seed of the world and of the model.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The directory the plot (demo.png, demo.svg) goes to.
    #[arg(long, value_name = "DIR", default_value = "cinet-demo")]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// How a scene is read against a model's contexts (`infer`, `missing`,
/// `outlier`, and `serve`'s queries).
#[derive(Args, Debug)]
pub struct ContextsArgs {
    /// How each scene's context mixture is estimated, the model's contexts held
    /// fixed: by deterministic EM (fixed-point) or 50 Gibbs sweeps seeded per scene (gibbs).
    #[arg(long, value_name = "METHOD", default_value = "fixed-point",
          value_parser = values::fold_in())]
    pub fold_in: FoldInMethod,
    /// States of the model's chain its contexts are averaged over: the model's
    /// state and N - 1 more of a copy (the model is not changed; the same model
    /// gives the same answers), taken before the first scene (`serve`: by a thread
    /// of their own after each change of the model, while queries come or once
    /// learning pauses). 1 uses the model's state alone.
    #[arg(long, value_name = "N", default_value_t = cinet::reasoning::DEFAULT_STATES,
          value_parser = values::at_least(1))]
    pub states: usize,
    /// Sweeps between two of those states. 1 takes consecutive states; 10 spreads them over
    /// more of the posterior at 10 times the sweeps (on SUN RGB-D's test split the grown
    /// model's intruder score rises from 0.757 to 0.766, `reproduce reasoning --states-every`).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub states_every: usize,
}

/// The scenes a model learned from, mixed into its answers about objects
/// (`missing`, `outlier`, and `serve`'s).
#[derive(Args, Debug)]
pub struct MemoryArgs {
    /// Also answer from the N scenes the model learned from that are most like the
    /// query (cosine on their sets of objects, the nearest weighing most), mixed with the
    /// contexts' answer (`missing`, `outlier`, `serve`'s /missing and /outlier; `--neighbour-share`). Cross-validated on
    /// SUN RGB-D's training scenes, 200 of them raise a K = 21 model's missing top-5 from
    /// 0.412 to 0.445 and its intruder score from 0.738 to 0.757
    /// (`bench/scene_memory_cv.sh`). 0 asks the contexts alone.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub neighbours: usize,
    /// The neighbours' share of a mixed answer, from 0 (the contexts alone) to 1.
    #[arg(long, value_name = "W", default_value_t = cinet::reasoning::memory::DEFAULT_SHARE,
          value_parser = values::share)]
    pub neighbour_share: f64,
}

/// A completer mixed into the answers about objects (`missing`, `outlier`, and `serve`'s).
#[derive(Args, Debug)]
pub struct CompleterArgs {
    /// Also answer with this completer (`cinet train-completer`), mixed with the contexts'
    /// answer and the neighbours' (`missing`, `outlier`, `serve`'s /missing and /outlier;
    /// `--completer-share`). Cross-validated on SUN RGB-D's
    /// training scenes (`bench/completer_cv.sh`), it raises a K = 21 model's missing top-5
    /// with 200 neighbours from 0.445 to 0.465 and its intruder score from 0.757 to 0.775.
    #[arg(long, value_name = "FILE")]
    pub completer: Option<PathBuf>,
    /// The completer's share of a mixed answer, from 0 to 1; the contexts and the
    /// neighbours, mixed as `--neighbour-share` says, have the rest.
    #[arg(long, value_name = "W", default_value_t = cinet::reasoning::completion::DEFAULT_SHARE,
          value_parser = values::share)]
    pub completer_share: f64,
}

/// `cinet train-completer`.
#[derive(Args, Debug)]
pub struct TrainCompleterArgs {
    /// A context model (`cinet estimate` or `cinet run --out`) or an LDA model (`cinet fit
    /// --out`): the scenes it holds are the training scenes.
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Where the completer goes (safetensors, the objects it knows in its metadata).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Hidden units.
    #[arg(long, value_name = "N", default_value_t = cinet_nn::BagConfig::default().hidden,
          value_parser = values::at_least(1))]
    pub hidden: usize,
    /// Passes over the training examples (one per object of each scene of two or more).
    #[arg(long, value_name = "N", default_value_t = cinet_nn::BagConfig::default().epochs,
          value_parser = values::at_least(1))]
    pub epochs: usize,
    /// Chance that each other object of a scene is left out of an example's input.
    #[arg(long, value_name = "P", default_value_t = cinet_nn::BagConfig::default().drop)]
    pub drop: f64,
    /// Seed of the initial weights, the example order and the drops.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// A model and the scenes to ask it about (`missing`, `outlier`).
#[derive(Args, Debug)]
pub struct QueryArgs {
    /// A context model (`cinet estimate` or `cinet run --out`) or an LDA
    /// model (`cinet fit --out`).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// The scenes to ask about.
    #[command(flatten)]
    pub input: ScenesArgs,
    /// How a scene is read against the model's contexts.
    #[command(flatten)]
    pub contexts: ContextsArgs,
    /// Chains whose answers are averaged (`missing`, `outlier`): the model's
    /// and N - 1 more fitted from random starts on the model's own scenes at
    /// its K and priors (`--chain-sweeps` each, seeded by `--seed`), every
    /// one averaged over `--states` states. 1 asks the model alone.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub chains: usize,
    /// Gibbs sweeps of each chain `--chains` adds.
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = values::at_least(1))]
    pub chain_sweeps: usize,
    /// The remembered scenes mixed into the answers.
    #[command(flatten)]
    pub memory: MemoryArgs,
    /// The completer mixed into the answers.
    #[command(flatten)]
    pub completer: CompleterArgs,
    /// Seed of the gibbs fold-in (one seed per scene is derived from it).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object per scene, one per line, on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet missing`.
#[derive(Args, Debug)]
pub struct MissingArgs {
    /// The model and the scenes.
    #[command(flatten)]
    pub query: QueryArgs,
    /// How many objects to list per scene.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = values::at_least(1))]
    pub top: usize,
}

/// `cinet outlier`.
#[derive(Args, Debug)]
pub struct OutlierArgs {
    /// The model and the scenes.
    #[command(flatten)]
    pub query: QueryArgs,
}

/// `cinet inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// A context model (`cinet estimate`, `run --out`) or an LDA model (`cinet fit --out`).
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// Objects listed per context.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = values::at_least(1))]
    pub top: usize,
    /// A JSON object from context id to name (`{"0": "kitchen", "3": null}`;
    /// null removes a name): the names are stored in MODEL and stay with it.
    #[arg(long, value_name = "FILE")]
    pub names: Option<PathBuf>,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet infer`.
#[derive(Args, Debug)]
pub struct InferArgs {
    /// The model and the scenes.
    #[command(flatten)]
    pub query: QueryArgs,
    /// Weigh each object by its score in the fold-in (scores in [0, 1];
    /// unscored objects weigh 1): a detection at 0.5 moves the scene's
    /// context mixture half as much as a sure one. Always the fixed point.
    #[arg(long)]
    pub weigh_scores: bool,
}

/// `cinet serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// The address to listen on, e.g. 127.0.0.1:8080 (port 0: any free port,
    /// printed on start).
    #[arg(long, value_name = "ADDR")]
    pub listen: std::net::SocketAddr,
    /// Continue from a saved context model (an earlier snapshot) instead of starting empty.
    #[arg(long, value_name = "MODEL")]
    pub resume: Option<PathBuf>,
    /// Where snapshots of the context model go (written atomically).
    #[arg(long, value_name = "MODEL")]
    pub out: PathBuf,
    /// Seconds between snapshots (taken only if the model changed); one is
    /// always taken on SIGINT or SIGTERM.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    pub snapshot_every: f64,
    /// The policy.
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// The context model, where it starts empty.
    #[command(flatten)]
    pub context_model: ModelArgs,
    /// Ask the policy after every N-th scene only.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub decide_every: usize,
    /// Scenes to learn from before the policy is first asked.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub warmup: usize,
    /// How a POSTed scene is read.
    #[command(flatten)]
    pub input: SceneFormatArgs,
    /// How /infer, /missing and /outlier read a scene against the model's contexts, as the
    /// commands do (the defaults are theirs, so the answers are theirs).
    #[command(flatten)]
    pub contexts: ContextsArgs,
    /// The remembered scenes mixed into /missing and /outlier, as the commands mix them.
    #[command(flatten)]
    pub memory: MemoryArgs,
    /// The completer mixed into /missing and /outlier, as the commands mix it.
    #[command(flatten)]
    pub completer: CompleterArgs,
    /// Print the address served on as one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
    /// The zenoh bridge.
    #[command(flatten)]
    pub zenoh: ZenohArgs,
}

/// `serve`'s zenoh bridge (ROS 2 speaks zenoh through rmw_zenoh): scenes in
/// on a key expression, answers out on a key. Needs a build with `--features zenoh`.
#[derive(Args, Debug, Clone)]
pub struct ZenohArgs {
    /// Also learn from the samples published on this zenoh key expression, each one
    /// scene read as a POSTed scene is (e.g. a vision_msgs Detection2DArray as JSON).
    #[arg(long, value_name = "KEYEXPR")]
    pub zenoh: Option<String>,
    /// The key each answer (the scene's `run` line, or {"error": ...}) is published on.
    #[arg(long, value_name = "KEY", default_value = "cinet/contexts", requires = "zenoh")]
    pub zenoh_answers: String,
    /// A zenoh configuration file (JSON5): mode, endpoints to connect to or listen on,
    /// scouting. Without it, zenoh's defaults (a peer that scouts by multicast).
    #[arg(long, value_name = "FILE", requires = "zenoh")]
    pub zenoh_config: Option<PathBuf>,
}

/// How a scene line is read: the format flags shared by every command that
/// reads scenes (flattened into [`ScenesArgs`]) and by `serve`.
#[derive(Args, Debug, Clone)]
pub struct SceneFormatArgs {
    /// The field holding each scene's array of objects; a dotted path
    /// (`perception.objects`) reads a nested field. With `--format
    /// vision-msgs` the default is `detections`.
    #[arg(long, value_name = "FIELD", default_value = "objects")]
    pub objects_field: String,
    /// What an element of the objects array is: auto (a label, a {label,
    /// score} object or a vision_msgs Detection2D, element by element; a
    /// line without `objects` but with `detections` reads that), labels, or
    /// vision-msgs (a Detection2DArray message per line).
    #[arg(long, value_name = "FORMAT", default_value = "auto", value_parser = values::input_format())]
    pub format: cinet_lda::scenes::InputFormat,
    /// Leave out objects scored below this (objects without a score are kept).
    /// In learning a kept object counts once whatever its score; `infer
    /// --weigh-scores` also weighs by it.
    #[arg(long, value_name = "S")]
    pub min_score: Option<f64>,
    /// The field (a dotted path) holding each scene's id or timestamp: passed
    /// through, as written, as `id` on every output line.
    #[arg(long, value_name = "FIELD")]
    pub id_field: Option<String>,
    /// Drop this label wherever it appears (a detector's `unknown`); repeat
    /// for several. What was removed is reported.
    #[arg(long, value_name = "LABEL")]
    pub drop: Vec<String>,
}
