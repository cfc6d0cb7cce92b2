//! Resolving `cinet reproduce`: each experiment's flags to its parameter
//! struct in `cinet-experiments`, with the networks it compares loaded.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use cinet::IncrementNet;
use cinet_experiments::estimate::EstimateParams;
use cinet_experiments::fig4::Fig4Params;
use cinet_experiments::fig5::Fig5Params;
use cinet_experiments::reasoning::ExperimentParams;
use cinet_experiments::table1::Table1Params;

use super::{load_net, net_or_default};
use crate::args::{
    EstimateExperimentArgs, Fig4Args, Fig5Args, KrecoveryArgs, LikeArgs, RealArgs, ReproduceArgs,
    ReproduceReasoningArgs, ReproduceWhat, Table1Args,
};

/// `cinet reproduce ...`, resolved.
pub enum Reproduce {
    /// Table I.
    Table1(Table1),
    /// Scene reasoning.
    Reasoning(Reasoning),
    /// The number of contexts each decider finds.
    Estimate(EstimateExperiment),
    /// Figure 4.
    Fig4(Fig4),
    /// Figure 5.
    Fig5(Fig5),
    /// Real detections.
    Real(Real),
    /// Calibrated worlds against real ones.
    Like(LikeArgs),
    /// The k every decider finds.
    Krecovery(Krecovery),
}

/// Resolves `cinet reproduce ...`.
pub fn reproduce(a: ReproduceArgs) -> Result<Reproduce> {
    Ok(match a.what {
        ReproduceWhat::Table1(t) => Reproduce::Table1(table1(t)),
        ReproduceWhat::Reasoning(r) => Reproduce::Reasoning(reasoning(r)),
        ReproduceWhat::Estimate(e) => Reproduce::Estimate(estimate(e)?),
        ReproduceWhat::Fig4(f) => Reproduce::Fig4(fig4(f)?),
        ReproduceWhat::Fig5(f) => Reproduce::Fig5(fig5(f)?),
        ReproduceWhat::Real(r) => Reproduce::Real(real(r)?),
        ReproduceWhat::Like(l) => Reproduce::Like(l),
        ReproduceWhat::Krecovery(k) => Reproduce::Krecovery(krecovery(k)?),
    })
}

/// `reproduce krecovery`, resolved: the network loaded; the real scenes
/// are read by the command.
pub struct Krecovery {
    /// The arguments as given.
    pub args: KrecoveryArgs,
    /// The network of the cinet policy.
    pub net: IncrementNet,
}

fn krecovery(a: KrecoveryArgs) -> Result<Krecovery> {
    Ok(Krecovery { net: net_or_default(a.net.as_deref())?, args: a })
}

/// `reproduce table1`, resolved.
pub struct Table1 {
    /// The grid and its training.
    pub params: Table1Params,
    /// A dataset file to use instead of building the paper-scale one.
    pub dataset: Option<PathBuf>,
    /// The output directory.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

fn table1(a: Table1Args) -> Table1 {
    let params = Table1Params {
        inputs: a.inputs,
        cells: a.cells,
        layers: a.layers,
        max_epochs: a.max_epochs,
        patience: a.patience,
        seed: a.seed,
    };
    Table1 { params, dataset: a.dataset, out: a.out, json: a.json }
}

/// `reproduce reasoning`, resolved.
pub struct Reasoning {
    /// The scene file.
    pub data: PathBuf,
    /// The output directory.
    pub out: PathBuf,
    /// The category fields tried, in order; the first any scene has is used.
    pub category_fields: Vec<String>,
    /// The field holding the object labels.
    pub objects_field: String,
    /// The experiment (its seed also splits the data where it has no split).
    pub params: ExperimentParams,
    /// `--json`.
    pub json: bool,
}

/// Resolves `reproduce reasoning`.
fn reasoning(a: ReproduceReasoningArgs) -> Reasoning {
    let category_fields = match a.category_field {
        Some(f) => vec![f],
        None => vec!["scene_type".into(), "room_type".into()],
    };
    let params = ExperimentParams {
        sweeps: a.sweeps,
        seed: a.seed,
        min_trials: a.min_trials,
        min_scenes: a.min_scenes,
        states_every: a.states_every,
        ..ExperimentParams::default()
    };
    let (data, out, objects_field, json) = (a.data, a.out, a.objects_field, a.json);
    Reasoning { data, out, category_fields, objects_field, params, json }
}

/// `reproduce estimate`, resolved.
pub struct EstimateExperiment {
    /// The experiment, its networks loaded.
    pub params: EstimateParams,
    /// The output directory.
    pub out: PathBuf,
    /// The command as a user would type it, for the report.
    pub command: String,
    /// `--json`.
    pub json: bool,
}

fn estimate(a: EstimateExperimentArgs) -> Result<EstimateExperiment> {
    let command = format!("cinet reproduce estimate{}", flags(&a));
    let params = EstimateParams {
        nets: nets(&a.nets)?,
        validation: a.validation,
        seeds: a.seeds,
        big_seeds: a.big_seeds,
        scenes: a.scenes,
        kmax: a.sweep,
    };
    Ok(EstimateExperiment { params, out: a.out, command, json: a.json })
}

/// The networks to compare, with their names: the default one when none is given.
fn nets(paths: &[PathBuf]) -> Result<Vec<(String, IncrementNet)>> {
    if paths.is_empty() {
        return Ok(vec![("cinet".into(), cinet::default_net())]);
    }
    paths
        .iter()
        .map(|p| {
            let stem = p.file_stem().map_or("?".into(), |s| s.to_string_lossy().into_owned());
            Ok((format!("cinet ({stem})"), load_net(p)?))
        })
        .collect()
}

/// The flags of an estimate experiment as a user would type them.
fn flags(a: &EstimateExperimentArgs) -> String {
    let mut f = String::new();
    if a.validation {
        f.push_str(" --validation");
    }
    if a.seeds != 2 {
        let _ = write!(f, " --seeds {}", a.seeds);
    }
    if a.big_seeds != 3 {
        let _ = write!(f, " --big-seeds {}", a.big_seeds);
    }
    if a.scenes != 1000 {
        let _ = write!(f, " --scenes {}", a.scenes);
    }
    if a.sweep != 30 {
        let _ = write!(f, " --sweep {}", a.sweep);
    }
    if !a.nets.is_empty() {
        let names: Vec<String> = a.nets.iter().map(|p| p.display().to_string()).collect();
        let _ = write!(f, " --nets {}", names.join(","));
    }
    let _ = write!(f, " --out {}", a.out.display());
    f
}

/// `reproduce fig4`, resolved.
pub struct Fig4 {
    /// The figure, its network loaded.
    pub params: Fig4Params,
    /// The output directory.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

fn fig4(a: Fig4Args) -> Result<Fig4> {
    let params =
        Fig4Params { net: net_or_default(a.net.as_deref())?, worlds: a.worlds, scenes: a.scenes };
    Ok(Fig4 { params, out: a.out, json: a.json })
}

/// `reproduce fig5`, resolved.
pub struct Fig5 {
    /// The figure, its network loaded.
    pub params: Fig5Params,
    /// The output directory.
    pub out: PathBuf,
    /// `--json`.
    pub json: bool,
}

fn fig5(a: Fig5Args) -> Result<Fig5> {
    let params = Fig5Params {
        net: net_or_default(a.net.as_deref())?,
        truths: a.truths,
        scenes: a.scenes,
        schedule: super::schedule(a.warmup, a.decide_every)?,
    };
    Ok(Fig5 { params, out: a.out, json: a.json })
}

/// `reproduce real`, resolved: the network loaded, the sets checked by name.
pub struct Real {
    /// The arguments as given.
    pub args: RealArgs,
    /// The network of the cinet policy.
    pub net: cinet::IncrementNet,
}

/// The sets `reproduce real --sets` knows.
const REAL_SETS: [&str; 5] = ["ai2", "sun8", "sun25", "sun", "sun8all"];

fn real(a: RealArgs) -> Result<Real> {
    for s in &a.sets {
        if !REAL_SETS.contains(&s.as_str()) {
            anyhow::bail!("--sets: unknown set {s:?}; the sets are {}", REAL_SETS.join(", "));
        }
    }
    for p in &a.policies {
        p.parse::<cinet::PolicySpec>()?;
    }
    Ok(Real { net: net_or_default(a.net.as_deref())?, args: a })
}
