//! Raw command-line arguments, as clap parses them. The command-line
//! contract (`design.md`) fixes the names of these flags: add, don't rename.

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
    /// For each scene, the objects most likely missing from it.
    Missing(MissingArgs),
    /// For each scene, the object least explained by the rest of it.
    Outlier(OutlierArgs),
    /// Run one of the project's experiments and write its report.
    Reproduce(ReproduceArgs),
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
    #[arg(long, default_value_t = 10)]
    pub contexts: usize,
    #[arg(long, default_value_t = 1440)]
    pub scenes: usize,
    #[arg(long, default_value_t = 200)]
    pub sweeps: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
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
    /// Missing object, out-of-context object and scene category, LDA against baselines.
    Reasoning(ReproduceReasoningArgs),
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
