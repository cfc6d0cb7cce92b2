//! The raw flags of the network commands: `dataset`, `train`, `evaluate`.

use std::path::PathBuf;

use cinet::dataset::Split;
use cinet::features::Design;
use cinet_nn::CellKind;
use clap::Args;

use super::values::{self, NotHere, Shard};

/// How a dataset is built.
#[derive(Args, Debug, Clone)]
pub struct BuildArgs {
    /// The paper's scale: 27,005 training pairs (10% validation) and 3,410 test pairs.
    #[arg(long)]
    pub paper: bool,
    /// The smallest true number of contexts of a world.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = values::at_least(1))]
    pub k_min: usize,
    /// The largest true number of contexts of a world.
    #[arg(long, value_name = "K", default_value_t = 10, value_parser = values::at_least(1))]
    pub k_max: usize,
    /// Worlds for training and validation (default 900; 4,910 with --paper).
    #[arg(long, value_name = "N")]
    pub train_worlds: Option<usize>,
    /// Held-out test worlds (default 100; 620 with --paper).
    #[arg(long, value_name = "N")]
    pub test_worlds: Option<usize>,
    /// Scenes per world.
    #[arg(long, value_name = "N", default_value_t = 500, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Objects per scene.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = values::at_least(1))]
    pub scene_size: usize,
    /// Gibbs sweeps of the first fit (k0 = 1).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub sweeps: usize,
    /// Gibbs sweeps after each added context.
    #[arg(long, value_name = "N", default_value_t = 40)]
    pub grow_sweeps: usize,
    /// Token updates each fit is given, in place of --sweeps and --grow-sweeps: budget / tokens
    /// sweeps, from 40 up to 1000, as the held-out policy fits (sparse worlds get many).
    #[arg(long, value_name = "T", value_parser = values::at_least(1), conflicts_with_all = ["sweeps", "grow_sweeps"])]
    pub budget: Option<usize>,
    /// Vary each world: corpus size, Poisson scene sizes from 8 objects up, presence-only, alpha.
    #[arg(long)]
    pub varied: bool,
    /// Draw a share of the worlds (--like-share) from LDA models of these real scenes (JSON
    /// Lines, labels under `objects`), one per k, alpha and beta learned, as `synth --like`
    /// samples: the real scene sizes, each object once, false detections.
    #[arg(long, value_name = "FILE")]
    pub like: Option<PathBuf>,
    /// The share of worlds drawn from the --like calibrations, in [0, 1].
    #[arg(long, value_name = "X", default_value_t = 1.0 / 3.0, requires = "like")]
    pub like_share: f64,
    /// Gibbs sweeps of each --like calibration.
    #[arg(long, value_name = "N", default_value_t = 300, requires = "like")]
    pub like_sweeps: usize,
    /// Seed of every world and fit; the dataset follows from it.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `cinet dataset`.
#[derive(Args, Debug)]
pub struct DatasetArgs {
    /// How the dataset is built.
    #[command(flatten)]
    pub build: BuildArgs,
    /// Build only shard I of N (worlds w with w mod N = I), e.g. `--shard 0/4`.
    #[arg(long, value_name = "I/N", value_parser = clap::value_parser!(Shard))]
    pub shard: Option<Shard>,
    /// Instead of building, join these shard files into the whole dataset.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub merge: Vec<PathBuf>,
    /// Worker threads (default, or 0: all cores). The dataset does not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// The dataset file to write.
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// The network and how to train it.
#[derive(Args, Debug, Clone)]
pub struct NetSpecArgs {
    /// The recurrent cell.
    #[arg(long, default_value = "lstm", value_parser = values::cell())]
    pub cell: CellKind,
    /// Stacked recurrent layers.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = values::at_least(1))]
    pub layers: usize,
    /// Hidden units per layer.
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = values::at_least(1))]
    pub hidden: usize,
    /// What the network reads at each k0: p(c|o) (pc), p(o|c) (po), both, p(c|o) with
    /// unseen objects at 1/k0 (pc-masked), or per-context statistics (stats).
    #[arg(long, value_name = "DESIGN", default_value = "pc", value_parser = values::design())]
    pub input: Design,
    /// Adam's step size.
    #[arg(long, default_value_t = 1e-3)]
    pub lr: f32,
    /// L2 penalty on the weights.
    #[arg(long, default_value_t = 1e-3)]
    pub l2: f32,
    /// The most epochs to train.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = values::at_least(1))]
    pub max_epochs: usize,
    /// Epochs without a better validation loss before stopping.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub patience: usize,
    /// Weigh both classes equally in the loss (about 82% of labels are "add").
    #[arg(long)]
    pub class_weighted: bool,
    /// Seed of the initial weights and the batch order.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `cinet train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// A dataset file from `cinet dataset`.
    #[arg(long, value_name = "FILE")]
    pub dataset: PathBuf,
    /// The network and its training.
    #[command(flatten)]
    pub net: NetSpecArgs,
    /// The network file to write (safetensors).
    #[arg(long, value_name = "NET")]
    pub out: PathBuf,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet evaluate`.
#[derive(Args, Debug)]
pub struct EvaluateArgs {
    /// A dataset file from `cinet dataset`.
    #[arg(long, value_name = "FILE")]
    pub dataset: PathBuf,
    /// A network file from `cinet train`.
    #[arg(long, value_name = "NET")]
    pub net: PathBuf,
    /// Refused: `--model` names a context or LDA model; a network goes to `--net`.
    #[arg(long, hide = true, value_name = "MODEL", value_parser = values::net_not_model)]
    pub model: Option<NotHere>,
    /// Which worlds to score.
    #[arg(long, default_value = "test", value_parser = values::split())]
    pub split: Split,
    /// Decide "add" when p exceeds this (0 to 1).
    #[arg(long, value_name = "P", default_value_t = 0.5)]
    pub threshold: f32,
    /// Print one JSON object on standard output.
    #[arg(long)]
    pub json: bool,
}
