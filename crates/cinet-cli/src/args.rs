//! Raw command-line arguments, as clap parses them. The command-line
//! contract (`../shared/docs/design.md`) fixes the names of these flags: add, don't rename.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// cinet: incremental context modeling for robots.
#[derive(Parser, Debug)]
#[command(name = "cinet", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Sample a corpus from the LDA generative model; writes FILE and FILE.truth.json.
    Synth(SynthArgs),
    /// Fit LDA with K contexts by collapsed Gibbs sampling.
    Fit(FitArgs),
    /// Sample a world with a known number of contexts, fit it, and show what was found.
    Demo(DemoArgs),
    /// Build a training set for the increment network (or merge shards of one).
    Dataset(DatasetArgs),
    /// Train an increment network on a dataset.
    Train(TrainArgs),
    /// Score an increment network on a dataset's held-out worlds.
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
}

/// The policy and the context model's settings.
#[derive(Args, Debug, Clone)]
pub struct PolicyArgs {
    /// A trained network file; without it, the default network inside cinet is used.
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// cinet, rule-ambiguity, rule-entropy, fixed:K, metric:caojuan2009 or metric:deveaud2014.
    #[arg(long, default_value = "cinet")]
    pub policy: String,
    /// The cinet policy adds a context when p exceeds this.
    #[arg(long, default_value_t = 0.5)]
    pub threshold: f64,
    /// Never grow past this many contexts.
    #[arg(long, default_value_t = 60)]
    pub max_contexts: usize,
    #[arg(long, default_value_t = 0.9)]
    pub alpha: f64,
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Args, Debug)]
pub struct EstimateArgs {
    #[command(flatten)]
    pub input: ScenesArgs,
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// Evaluate every k0 from 1 to KMAX without stopping (the paper's Figure 4 curve).
    #[arg(long)]
    pub sweep: Option<usize>,
    /// Write the final context model here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub input: ScenesArgs,
    #[command(flatten)]
    pub policy: PolicyArgs,
    /// Continue from a saved context model instead of starting empty.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Ask the policy after every N-th scene only.
    #[arg(long, default_value_t = 1)]
    pub decide_every: usize,
    /// Scenes to learn from before the policy is first asked: the network was
    /// trained on corpora of 250 scenes and more, and on a handful of scenes no
    /// decision has evidence behind it.
    #[arg(long, default_value_t = 100)]
    pub warmup: usize,
    /// Write the context model here at the end (also when a bad line stops the run).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object per scene, then a summary line.
    #[arg(long)]
    pub json: bool,
}

/// How a dataset is built.
#[derive(Args, Debug, Clone)]
pub struct BuildArgs {
    /// The paper's scale: 27,005 training pairs (10% validation) and 3,410 test pairs.
    #[arg(long)]
    pub paper: bool,
    #[arg(long, default_value_t = 1)]
    pub k_min: usize,
    #[arg(long, default_value_t = 10)]
    pub k_max: usize,
    /// Worlds for training and validation (default 900; 4,910 with --paper).
    #[arg(long)]
    pub train_worlds: Option<usize>,
    /// Held-out test worlds (default 100; 620 with --paper).
    #[arg(long)]
    pub test_worlds: Option<usize>,
    /// Scenes per world.
    #[arg(long, default_value_t = 500)]
    pub scenes: usize,
    /// Objects per scene.
    #[arg(long, default_value_t = 100)]
    pub scene_size: usize,
    /// Gibbs sweeps of the first fit (k0 = 1).
    #[arg(long, default_value_t = 100)]
    pub sweeps: usize,
    /// Gibbs sweeps after each added context.
    #[arg(long, default_value_t = 40)]
    pub grow_sweeps: usize,
    /// Vary each world: corpus size, Poisson scene sizes from 8 objects up, presence-only, alpha.
    #[arg(long)]
    pub varied: bool,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Args, Debug)]
pub struct DatasetArgs {
    #[command(flatten)]
    pub build: BuildArgs,
    /// Build only shard I of N (worlds w with w mod N = I), e.g. `--shard 0/4`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Instead of building, join these shard files into the whole dataset.
    #[arg(long, num_args = 1..)]
    pub merge: Vec<PathBuf>,
    /// Worker threads (default: all cores). The dataset does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// The dataset file to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// The network and how to train it.
#[derive(Args, Debug, Clone)]
pub struct NetArgs {
    /// rnn, gru or lstm.
    #[arg(long, default_value = "lstm")]
    pub cell: String,
    #[arg(long, default_value_t = 3)]
    pub layers: usize,
    #[arg(long, default_value_t = 50)]
    pub hidden: usize,
    /// Input design: pc, po, both, pc-masked or stats.
    #[arg(long, default_value = "pc")]
    pub input: String,
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f32,
    /// L2 penalty on the weights.
    #[arg(long, default_value_t = 1e-3)]
    pub l2: f32,
    #[arg(long, default_value_t = 100)]
    pub max_epochs: usize,
    /// Epochs without a better validation loss before stopping.
    #[arg(long, default_value_t = 5)]
    pub patience: usize,
    /// Weigh both classes equally in the loss (about 82% of labels are "add").
    #[arg(long)]
    pub class_weighted: bool,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// A dataset file from `cinet dataset`.
    #[arg(long)]
    pub dataset: PathBuf,
    #[command(flatten)]
    pub net: NetArgs,
    /// The weights file to write (safetensors).
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    #[arg(long)]
    pub dataset: PathBuf,
    /// A weights file from `cinet train`.
    #[arg(long)]
    pub model: PathBuf,
    /// Which worlds to score: train, validation or test.
    #[arg(long, default_value = "test")]
    pub split: String,
    /// Decide "add" when p exceeds this.
    #[arg(long, default_value_t = 0.5)]
    pub threshold: f32,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct Table1Args {
    /// Where table1.md, table1.json and the networks go.
    #[arg(long)]
    pub out: PathBuf,
    /// Use this dataset instead of building the paper-scale one (and saving it as DIR/dataset.bin).
    #[arg(long)]
    pub dataset: Option<PathBuf>,
    /// Input designs to train, comma-separated.
    #[arg(long, default_value = "pc,po,both,pc-masked,stats")]
    pub inputs: String,
    #[arg(long, default_value = "rnn,gru,lstm")]
    pub cells: String,
    #[arg(long, default_value = "1,2,3")]
    pub layers: String,
    #[arg(long, default_value_t = 100)]
    pub max_epochs: usize,
    #[arg(long, default_value_t = 5)]
    pub patience: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Where scenes come from and how to read them.
#[derive(Args, Debug, Clone)]
pub struct ScenesArgs {
    /// JSON Lines scenes; `-` is standard input.
    #[arg(long)]
    pub scenes: PathBuf,
    /// The field holding each scene's array of object labels.
    #[arg(long, default_value = "objects")]
    pub objects_field: String,
    /// Skip lines that are not valid scenes (and report them) instead of stopping.
    #[arg(long)]
    pub skip_bad: bool,
}

#[derive(Args, Debug)]
pub struct SynthArgs {
    /// The true number of contexts k.
    #[arg(long)]
    pub contexts: usize,
    /// Number of scenes.
    #[arg(long)]
    pub scenes: usize,
    /// Vocabulary size.
    #[arg(long, default_value_t = 1000)]
    pub objects: usize,
    /// Objects per scene (the mean, with --poisson).
    #[arg(long, default_value_t = 100.0)]
    pub scene_size: f64,
    /// Draw each scene's size from a Poisson distribution with mean --scene-size.
    #[arg(long)]
    pub poisson: bool,
    /// Each object at most once per scene, as in real detections.
    #[arg(long)]
    pub presence_only: bool,
    /// Dirichlet prior of each scene's context mixture.
    #[arg(long, default_value_t = 0.9)]
    pub alpha: f64,
    /// Dirichlet prior of each context's objects.
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The corpus file to write (JSON Lines); the truth goes to FILE.truth.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct FitArgs {
    #[command(flatten)]
    pub input: ScenesArgs,
    /// Number of contexts K.
    #[arg(long)]
    pub contexts: usize,
    #[arg(long, default_value_t = 200)]
    pub sweeps: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    #[arg(long, default_value_t = 0.9)]
    pub alpha: f64,
    #[arg(long, default_value_t = 0.01)]
    pub beta: f64,
    /// Write the fitted model (state, vocabulary, hyperparameters) here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A truth file from `cinet synth`: report topic recovery against it.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// The true number of contexts of the sampled world.
    #[arg(long, default_value_t = 6)]
    pub contexts: usize,
    #[arg(long, default_value_t = 800)]
    pub scenes: usize,
    /// Scenes before the network is first asked.
    #[arg(long, default_value_t = 100)]
    pub warmup: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the plot goes.
    #[arg(long, default_value = "cinet-demo")]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// A model and the scenes to ask it about (`missing`, `outlier`).
#[derive(Args, Debug)]
pub struct QueryArgs {
    /// The context model file (`cinet fit --out`).
    #[arg(long)]
    pub model: PathBuf,
    #[command(flatten)]
    pub input: ScenesArgs,
    /// How a scene's contexts are estimated with the model's fixed: `fixed-point`
    /// (deterministic EM) or `gibbs` (50 sweeps, seeded per scene).
    #[arg(long, default_value = "fixed-point", value_parser = ["fixed-point", "gibbs"])]
    pub fold_in: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object per scene, one per line, on standard output.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct MissingArgs {
    #[command(flatten)]
    pub query: QueryArgs,
    /// How many objects to list per scene.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
}

#[derive(Args, Debug)]
pub struct OutlierArgs {
    #[command(flatten)]
    pub query: QueryArgs,
}

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    #[command(subcommand)]
    pub what: ReproduceWhat,
}

#[derive(Subcommand, Debug)]
pub enum ReproduceWhat {
    /// Table I: 3 cells x 3 depths x 3 inputs, and the inputs that hide the objects-seen count.
    Table1(Table1Args),
    /// Missing object, out-of-context object and scene category, LDA against baselines.
    Reasoning(ReproduceReasoningArgs),
    /// The number of contexts each policy finds on worlds the network never saw.
    Estimate(EstimateExperimentArgs),
    /// Figure 4: p(add a context) over k0 at true k = 5, 7, 10, 15, 20.
    Fig4(Fig4Args),
    /// Figure 5: system entropy and contexts as scenes arrive, per policy.
    Fig5(Fig5Args),
}

#[derive(Args, Debug)]
pub struct EstimateExperimentArgs {
    #[arg(long)]
    pub out: PathBuf,
    /// Network files to compare (comma-separated) instead of the default network.
    #[arg(long, value_delimiter = ',')]
    pub models: Vec<PathBuf>,
    /// Use validation worlds (for choosing a network) instead of the test worlds.
    #[arg(long)]
    pub validation: bool,
    /// Worlds at each k = 3..10.
    #[arg(long, default_value_t = 2)]
    pub seeds: usize,
    /// Worlds at k = 15 and 20.
    #[arg(long, default_value_t = 3)]
    pub big_seeds: usize,
    #[arg(long, default_value_t = 1000)]
    pub scenes: usize,
    /// Grow every model to this many contexts.
    #[arg(long, default_value_t = 30)]
    pub kmax: usize,
}

#[derive(Args, Debug)]
pub struct Fig4Args {
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Worlds at each true k.
    #[arg(long, default_value_t = 3)]
    pub worlds: usize,
    #[arg(long, default_value_t = 1000)]
    pub scenes: usize,
}

#[derive(Args, Debug)]
pub struct Fig5Args {
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// True numbers of contexts, one world each.
    #[arg(long, value_delimiter = ',', default_value = "5,10")]
    pub truths: Vec<usize>,
    #[arg(long, default_value_t = 1000)]
    pub scenes: usize,
    /// Ask each policy after every N-th scene.
    #[arg(long, default_value_t = 10)]
    pub decide_every: usize,
    /// Scenes before any policy is first asked (as `cinet run --warmup`).
    #[arg(long, default_value_t = 100)]
    pub warmup: usize,
}

#[derive(Args, Debug)]
pub struct ReproduceReasoningArgs {
    /// The scene file (JSON Lines). A `split` field of train/test is used as the split.
    #[arg(long)]
    pub data: PathBuf,
    /// The directory to write reasoning.md and reasoning.csv to.
    #[arg(long)]
    pub out: PathBuf,
    /// The category field; by default `scene_type` (SUN RGB-D), else `room_type` (AI2-THOR).
    #[arg(long)]
    pub category_field: Option<String>,
    /// The field holding each scene's array of object labels.
    #[arg(long, default_value = "objects")]
    pub objects_field: String,
    /// Gibbs sweeps of every LDA fit.
    #[arg(long, default_value_t = 300)]
    pub sweeps: usize,
    /// Test scenes are reused with fresh draws until each task has this many trials.
    #[arg(long, default_value_t = 1000)]
    pub min_trials: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object (where the report went) on standard output.
    #[arg(long)]
    pub json: bool,
}
