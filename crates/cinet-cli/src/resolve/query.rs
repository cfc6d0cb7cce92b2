//! `missing`, `outlier`, `infer` and `train-completer` resolved: the model and scenes to ask,
//! and what is mixed into the answers (chains, the scene memory, a completer), with the
//! combinations that cannot be asked for refused. `serve` shares [`memory`] and [`completer`].

use std::path::PathBuf;

use anyhow::Result;
use cinet::reasoning::FoldInMethod;

use super::{check_out, stream, Scenes};
use crate::args::{CompleterArgs, InferArgs, MemoryArgs, MissingArgs, OutlierArgs, QueryArgs};

/// `cinet missing` and `cinet outlier`, resolved.
pub struct Query {
    /// The context or LDA model file.
    pub model: PathBuf,
    /// The scenes to ask about.
    pub scenes: Scenes,
    /// How a scene's mixture is estimated.
    pub fold_in: FoldInMethod,
    /// States of the chain the contexts are averaged over and the sweeps between two
    /// (`--states`, `--states-every`).
    pub states: (usize, usize),
    /// Chains whose answers are averaged (`--chains`) and the sweeps of each added one.
    pub chains: (usize, usize),
    /// The remembered scenes mixed in and their share (`--neighbours`,
    /// `--neighbour-share`); `None` for the contexts alone.
    pub memory: Option<(usize, f64)>,
    /// The completer file mixed in and its share (`--completer`, `--completer-share`).
    pub completer: Option<(PathBuf, f64)>,
    /// Seed of the gibbs fold-in.
    pub seed: u64,
    /// `--json`.
    pub json: bool,
}

/// `--neighbours` and `--neighbour-share`: `None` for the contexts alone.
pub(super) fn memory(m: &MemoryArgs, fold_in: FoldInMethod) -> Result<Option<(usize, f64)>> {
    if m.neighbours > 0 && fold_in == FoldInMethod::Gibbs {
        let reason = "--neighbours mixes with the fixed point's answers; drop --fold-in gibbs";
        return Err(cinet::Error::param("fold-in", "gibbs", reason).into());
    }
    Ok((m.neighbours > 0).then_some((m.neighbours, m.neighbour_share)))
}

/// `--completer` and `--completer-share`: `None` without a completer.
pub(super) fn completer(c: CompleterArgs, fold_in: FoldInMethod) -> Result<Option<(PathBuf, f64)>> {
    if c.completer.is_some() && fold_in == FoldInMethod::Gibbs {
        let reason = "--completer mixes with the fixed point's answers; drop --fold-in gibbs";
        return Err(cinet::Error::param("fold-in", "gibbs", reason).into());
    }
    Ok(c.completer.map(|f| (f, c.completer_share)))
}

fn query(a: QueryArgs) -> Result<Query> {
    if a.chains > 1 && a.contexts.fold_in == FoldInMethod::Gibbs {
        let reason = "--chains folds in by the fixed point; drop --fold-in gibbs";
        return Err(cinet::Error::param("fold-in", "gibbs", reason).into());
    }
    let memory = memory(&a.memory, a.contexts.fold_in)?;
    let completer = completer(a.completer, a.contexts.fold_in)?;
    let (model, fold_in, seed, json) = (a.model, a.contexts.fold_in, a.seed, a.json);
    let states = (a.contexts.states, a.contexts.states_every);
    let chains = (a.chains, a.chain_sweeps);
    let scenes = stream(a.input)?;
    Ok(Query { model, scenes, fold_in, states, chains, memory, completer, seed, json })
}

/// `cinet missing`, resolved.
pub struct Missing {
    /// The model and the scenes.
    pub query: Query,
    /// Objects listed per scene (>= 1).
    pub top: usize,
}

/// Resolves `cinet missing`.
pub fn missing(a: MissingArgs) -> Result<Missing> {
    Ok(Missing { query: query(a.query)?, top: a.top })
}

/// Resolves `cinet outlier`.
pub fn outlier(a: OutlierArgs) -> Result<Query> {
    query(a.query)
}

/// `cinet infer`, resolved.
pub struct Infer {
    /// The model and the scenes.
    pub query: Query,
    /// Scores as fold-in weights.
    pub weigh_scores: bool,
}

/// Resolves `cinet infer`.
pub fn infer(a: InferArgs) -> Result<Infer> {
    if a.query.chains > 1 {
        let reason = "the chains' contexts are not one another's, so their thetas cannot be \
                      averaged; --chains is for missing and outlier";
        return Err(cinet::Error::param("chains", a.query.chains, reason).into());
    }
    if a.query.memory.neighbours > 0 {
        let reason = "a scene's neighbours are no context; --neighbours is for missing and outlier";
        return Err(cinet::Error::param("neighbours", a.query.memory.neighbours, reason).into());
    }
    if let Some(f) = &a.query.completer.completer {
        let reason = "a completer has no contexts; --completer is for missing and outlier";
        return Err(cinet::Error::param("completer", f.display(), reason).into());
    }
    if a.weigh_scores && a.query.contexts.fold_in == FoldInMethod::Gibbs {
        let reason = "--weigh-scores folds in by the fixed point; drop --fold-in gibbs";
        return Err(cinet::Error::param("fold-in", "gibbs", reason).into());
    }
    Ok(Infer { query: query(a.query)?, weigh_scores: a.weigh_scores })
}

/// `cinet train-completer`, resolved.
pub struct TrainCompleter {
    /// The model whose scenes it learns from.
    pub model: PathBuf,
    /// The completer file.
    pub out: PathBuf,
    /// The network's shape and training.
    pub config: cinet_nn::BagConfig,
    /// `--json`.
    pub json: bool,
}

/// Resolves `cinet train-completer`.
pub fn train_completer(a: crate::args::TrainCompleterArgs) -> Result<TrainCompleter> {
    if !(0.0..1.0).contains(&a.drop) {
        return Err(cinet::Error::param("drop", a.drop, "want a number from 0 to below 1").into());
    }
    check_out(&a.out)?;
    let config = cinet_nn::BagConfig {
        hidden: a.hidden,
        epochs: a.epochs,
        drop: a.drop,
        seed: a.seed,
        ..Default::default()
    };
    Ok(TrainCompleter { model: a.model, out: a.out, config, json: a.json })
}
