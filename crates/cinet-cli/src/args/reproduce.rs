//! The raw flags of `cinet reproduce`: one struct per experiment.

use std::path::PathBuf;

use cinet::features::Design;
use cinet_nn::CellKind;
use clap::{Args, Subcommand};

use super::values;

/// `cinet reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Which table or figure.
    #[command(subcommand)]
    pub what: ReproduceWhat,
}

/// The experiments.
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
    /// Real detections (SUN RGB-D, AI2-THOR): each policy's count by estimate and run, NMI and
    /// purity, the fixed-K held-out yardstick, Figures 7 and 8.
    Real(RealArgs),
    /// Worlds calibrated to real detections (synth --like) and the paper's generator against
    /// SUN RGB-D and AI2-THOR: sizes, rank-frequency, co-occurrence, Figure 2.
    Like(LikeArgs),
    /// The number of contexts every decider finds on dense, presence-only and calibrated
    /// corpora at k = 2..30: exact answers, mean absolute error, seconds per corpus.
    Krecovery(KrecoveryArgs),
}

/// `cinet reproduce krecovery`.
#[derive(Args, Debug)]
pub struct KrecoveryArgs {
    /// Where krecovery.md and krecovery.{csv,svg,png} go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The network of the cinet policy; without it, the default network.
    #[arg(long, value_name = "NET")]
    pub net: Option<PathBuf>,
    /// True numbers of contexts.
    #[arg(long, value_name = "KS", value_delimiter = ',', default_value = "2,3,5,7,10,15,20,30",
          value_parser = values::at_least(1))]
    pub truths: Vec<usize>,
    /// Worlds at each k and kind.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = values::at_least(1))]
    pub seeds: usize,
    /// Scenes per world.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Every walk goes up to this many contexts.
    #[arg(long, value_name = "K", default_value_t = 40, value_parser = values::at_least(2))]
    pub kmax: usize,
    /// The kinds of corpus: paper, presence, calibrated.
    #[arg(
        long,
        value_name = "KINDS",
        value_delimiter = ',',
        default_value = "paper,presence,calibrated"
    )]
    pub kinds: Vec<cinet_experiments::krecovery::Kind>,
    /// The real scenes the calibrated worlds are fitted to (labels under `objects`); `none`
    /// leaves that kind out.
    #[arg(long, value_name = "FILE", default_value = "../shared/data/sunrgbd/scenes.jsonl")]
    pub like: PathBuf,
    /// The deciders run on their own through `estimate`, besides the walkers (cinet, the
    /// rules and the metrics of a model, always there); `heldout` may be added (minutes a corpus).
    #[arg(long, value_name = "NAMES", value_delimiter = ',',
          default_value = "hdp,irbm,dibm,metric:perplexity",
          value_parser = clap::value_parser!(cinet::policy::PolicySpec))]
    pub counters: Vec<cinet::policy::PolicySpec>,
    /// Print one JSON object on standard output (the files written, the time taken).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce table1`.
#[derive(Args, Debug)]
pub struct Table1Args {
    /// Where table1.md, table1.json and the networks go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Use this dataset instead of building the paper-scale one (and saving it as DIR/dataset.bin).
    #[arg(long, value_name = "FILE")]
    pub dataset: Option<PathBuf>,
    /// Input designs to train, comma-separated.
    #[arg(long, value_name = "DESIGNS", value_delimiter = ',',
          default_value = "pc,po,both,pc-masked,stats", value_parser = values::design())]
    pub inputs: Vec<Design>,
    /// Recurrent cells to train, comma-separated.
    #[arg(long, value_name = "CELLS", value_delimiter = ',', default_value = "rnn,gru,lstm",
          value_parser = values::cell())]
    pub cells: Vec<CellKind>,
    /// Depths (stacked layers) to train, comma-separated.
    #[arg(long, value_name = "NS", value_delimiter = ',', default_value = "1,2,3",
          value_parser = values::at_least(1))]
    pub layers: Vec<usize>,
    /// The most epochs of each training.
    #[arg(long, value_name = "N", default_value_t = 100, value_parser = values::at_least(1))]
    pub max_epochs: usize,
    /// Epochs without a better validation loss before a training stops.
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub patience: usize,
    /// Seed of every network.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object on standard output (the files written, the time taken).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce estimate`.
#[derive(Args, Debug)]
pub struct EstimateExperimentArgs {
    /// Where estimate.md and estimate.csv go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Network files to compare (comma-separated) instead of the default network.
    #[arg(long, value_name = "NETS", alias = "models", value_delimiter = ',')]
    pub nets: Vec<PathBuf>,
    /// Use validation worlds (for choosing a network) instead of the test worlds.
    #[arg(long)]
    pub validation: bool,
    /// Worlds at each k = 3..10.
    #[arg(long, value_name = "N", default_value_t = 2, value_parser = values::at_least(1))]
    pub seeds: usize,
    /// Worlds at k = 15 and 20.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub big_seeds: usize,
    /// Scenes per world.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Grow every model to KMAX contexts, evaluating every k0 on the way (as `estimate --sweep`).
    #[arg(long, value_name = "KMAX", alias = "kmax", default_value_t = 30,
          value_parser = values::at_least(1))]
    pub sweep: usize,
    /// Print one JSON object on standard output (the files written, the time taken).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce fig4`.
#[derive(Args, Debug)]
pub struct Fig4Args {
    /// Where fig4.csv, .svg and .png go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The network whose p(add) is drawn; without it, the default network.
    #[arg(long, value_name = "NET", alias = "model")]
    pub net: Option<PathBuf>,
    /// Worlds at each true k.
    #[arg(long, value_name = "N", default_value_t = 3, value_parser = values::at_least(1))]
    pub worlds: usize,
    /// Scenes per world.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Print one JSON object on standard output (the files written, the time taken).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce fig5`.
#[derive(Args, Debug)]
pub struct Fig5Args {
    /// Where fig5.csv, .svg and .png go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The network of the cinet policy; without it, the default network.
    #[arg(long, value_name = "NET", alias = "model")]
    pub net: Option<PathBuf>,
    /// True numbers of contexts, one world each.
    #[arg(long, value_name = "KS", value_delimiter = ',', default_value = "5,10",
          value_parser = values::at_least(1))]
    pub truths: Vec<usize>,
    /// Scenes per world.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub scenes: usize,
    /// Ask each policy after every N-th scene.
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = values::at_least(1))]
    pub decide_every: usize,
    /// Scenes before any policy is first asked (as `cinet run --warmup`).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub warmup: usize,
    /// Print one JSON object on standard output (the files written, the time taken).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce reasoning`.
#[derive(Args, Debug)]
pub struct ReproduceReasoningArgs {
    /// The scene file (JSON Lines). A `split` field of train/test is used as the split.
    #[arg(long, value_name = "FILE")]
    pub data: PathBuf,
    /// The directory to write reasoning.md and reasoning.csv to.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The category field; by default `scene_type` (SUN RGB-D), else `room_type` (AI2-THOR).
    #[arg(long, value_name = "FIELD")]
    pub category_field: Option<String>,
    /// The field holding each scene's array of object labels.
    #[arg(long, value_name = "FIELD", default_value = "objects")]
    pub objects_field: String,
    /// Gibbs sweeps of every LDA fit.
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = values::at_least(1))]
    pub sweeps: usize,
    /// Test scenes are reused with fresh draws until each task has this many trials.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = values::at_least(1))]
    pub min_trials: usize,
    /// Sweeps between two of the 50 states the averaged rows' contexts are averaged over
    /// (1: consecutive, as `cinet missing` averages them).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub states_every: usize,
    /// Objects kept if seen in at least this many training scenes; the others are removed from
    /// every scene, train and test, before anything else (1 keeps all).
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub min_scenes: usize,
    /// Seed of the split, every fit and every draw.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object (where the report went) on standard output.
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce real`.
#[derive(Args, Debug)]
pub struct RealArgs {
    /// Where real.md, real.csv, real-seeds.csv, real-reasoning.csv and real-figures.{csv,svg,png}
    /// go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The data folder: sunrgbd/scenes.jsonl (scene_type) and ai2thor/floorplans.jsonl (room_type).
    #[arg(long, value_name = "DIR", default_value = "../shared/data")]
    pub data: PathBuf,
    /// The sets, comma-separated: ai2, sun8 (the 8 largest scene types, 110 scenes each), sun25
    /// (the 25 largest, 35 each), sun (all of SUN RGB-D), sun8all (every scene of the 8 largest
    /// types; not in the default list).
    #[arg(long, value_name = "SETS", value_delimiter = ',', default_value = "ai2,sun8,sun25,sun")]
    pub sets: Vec<String>,
    /// The policies compared, comma-separated (as --policy takes them).
    #[arg(
        long,
        value_name = "POLICIES",
        value_delimiter = ',',
        default_value = "heldout,cinet,rule-split,metric:deveaud2014,hdp,irbm,dibm"
    )]
    pub policies: Vec<String>,
    /// The network of the cinet policy and of Figure 7; without it, the default network.
    #[arg(long, value_name = "NET")]
    pub net: Option<PathBuf>,
    /// The yardstick's largest fixed K.
    #[arg(long, value_name = "K", default_value_t = 40, value_parser = values::at_least(1))]
    pub fixed_kmax: usize,
    /// Figure 7's largest k0.
    #[arg(long, value_name = "K", default_value_t = 30, value_parser = values::at_least(1))]
    pub fig7_kmax: usize,
    /// Objects seen in fewer scenes of a set are removed.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub min_scenes: usize,
    /// Seed of the subsets and of every fit.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Fit every policy and fixed K from this many seeds (SEED, SEED + 1, ...; the subsets stay
    /// drawn from SEED) and report the counts and NMI of each in a second table and real-seeds.csv.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = values::at_least(1))]
    pub seeds: usize,
    /// Also write each set's scenes (JSON Lines: objects, category), to run other tools on them.
    #[arg(long)]
    pub write_sets: bool,
    /// Leave out the scene reasoning on a held-out fifth of each set (each policy grown once
    /// more on the rest; its table in real.md and real-reasoning.csv).
    #[arg(long)]
    pub no_reasoning: bool,
    /// Print one JSON object on standard output (the files written, each set's counts).
    #[arg(long)]
    pub json: bool,
}

/// `cinet reproduce like`.
#[derive(Args, Debug)]
pub struct LikeArgs {
    /// Where like.md and like.{csv,svg,png} go.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The data folder: sunrgbd/scenes.jsonl and ai2thor/floorplans.jsonl.
    #[arg(long, value_name = "DIR", default_value = "../shared/data")]
    pub data: PathBuf,
    /// Contexts calibrated to SUN RGB-D (default: the best fixed K of `reproduce real`'s
    /// held-out yardstick on all of SUN RGB-D).
    #[arg(long, value_name = "K", default_value_t = 25, value_parser = values::at_least(1))]
    pub sun_contexts: usize,
    /// Contexts calibrated to AI2-THOR (default: its 4 room types, where the yardstick is best too).
    #[arg(long, value_name = "K", default_value_t = 4, value_parser = values::at_least(1))]
    pub ai2_contexts: usize,
    /// Gibbs sweeps of every fit.
    #[arg(long, value_name = "N", default_value_t = 300, value_parser = values::at_least(1))]
    pub sweeps: usize,
    /// Seed of every fit and draw.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print one JSON object on standard output (the files written).
    #[arg(long)]
    pub json: bool,
}
