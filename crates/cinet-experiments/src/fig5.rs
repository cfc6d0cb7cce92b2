//! `reproduce fig5`: the paper's Figure 5, system entropy and contexts as
//! scenes arrive, for the policies fixed:k, rule-ambiguity, rule-entropy,
//! rule-split and cinet, each run online over the same world, and the
//! incremental Boltzmann machines (iRBM, diBM) taking the same scenes one at
//! a time; two panels per true k.
//!
//! For: the online runs behind the figure, its CSV and its panels. Not for:
//! the online loop itself (`cinet::online`) or how the panels look
//! ([`crate::plot`]).

use cinet::context_model::{ContextModel, ContextModelParams};
use cinet::net::IncrementNet;
use cinet::online::{self, Schedule};
use cinet::policy::{Decider, PolicySpec};
use rayon::prelude::*;

use crate::machines::{Machine, Point};
use crate::plot::{Plot, Series};
use crate::table::Table;
use crate::worlds::world;
use crate::{Figure, Progress, Result};

/// Settings of the figure.
///
/// | name | default | purpose |
/// |---|---|---|
/// | `net` | the default network | cinet's network |
/// | `truths` | 5, 10 | true numbers of contexts, one world each |
/// | `scenes` | 1000 | scenes per world |
/// | `schedule` | warm-up 100, every 10th scene, settle 0.1 | when each policy is asked (`cinet::Schedule`, as `cinet run` asks) |
#[derive(Debug, Clone)]
pub struct Fig5Params {
    /// cinet's network.
    pub net: IncrementNet,
    /// True numbers of contexts.
    pub truths: Vec<usize>,
    /// Scenes per world.
    pub scenes: usize,
    /// When each policy is asked.
    pub schedule: Schedule,
}

impl Default for Fig5Params {
    fn default() -> Self {
        Fig5Params {
            net: cinet::net::default_net(),
            truths: vec![5, 10],
            scenes: 1000,
            schedule: Schedule { every: 10, ..Schedule::default() },
        }
    }
}

/// Runs every policy over each world; the figure's CSV holds k, policy,
/// scene, contexts and system entropy of every step.
pub fn run(p: &Fig5Params, progress: Progress) -> Result<Figure> {
    let mut data = Table::new(["k", "policy", "scene", "contexts", "entropy"]);
    let mut panels = vec![];
    for &k in &p.truths {
        let mut entropy = vec![];
        let mut contexts = vec![];
        for (name, run) in runs(k, p, progress)? {
            for s in &run {
                data.push([
                    k.to_string(),
                    name.clone(),
                    s.scene.to_string(),
                    s.contexts.to_string(),
                    format!("{:.6}", s.entropy),
                ]);
            }
            entropy.push(Series {
                name: name.clone(),
                points: run.iter().map(|s| (s.scene as f64, s.entropy)).collect(),
                band: vec![],
            });
            contexts.push(Series {
                name,
                points: run.iter().map(|s| (s.scene as f64, s.contexts as f64)).collect(),
                band: vec![],
            });
        }
        let plot = |title: String, y: &str, series| Plot {
            title,
            x_label: "scenes seen".into(),
            y_label: y.into(),
            series,
            y_range: None,
            x_range: None,
            vlines: vec![],
        };
        panels.push(plot(
            format!("system entropy, true k = {k}"),
            "H = 0.9 H(o|c) + 0.1 H(c|s) (nats)",
            entropy,
        ));
        panels.push(plot(format!("contexts, true k = {k}"), "contexts", contexts));
    }
    Ok(Figure { data, panels, columns: 2 })
}

/// The machines' entropy is measured every this many scenes (it reads every
/// scene seen so far, where the context model keeps a running cache).
const MACHINE_EVERY: usize = 10;

/// Each policy's and machine's line over the world of true k (seed index
/// 0), run in parallel, in the order they are drawn.
fn runs(k: usize, p: &Fig5Params, progress: Progress) -> Result<Vec<(String, Vec<Point>)>> {
    let w = world(k, 0, p.scenes, false)?;
    let labels: Vec<Vec<String>> = w
        .corpus
        .scenes()
        .iter()
        .map(|s| s.objects.iter().map(|&o| w.corpus.vocabulary().label(o).to_string()).collect())
        .collect();
    // cinet last, so its line is drawn over fixed:k where the two coincide.
    let names = [
        "irbm".into(),
        "dibm".into(),
        format!("fixed:{k}"),
        "rule-ambiguity".into(),
        "rule-entropy".into(),
        "rule-split".into(),
        "cinet".to_string(),
    ];
    let ids: Vec<&[u32]> = w.corpus.scenes().iter().map(|s| s.objects.as_slice()).collect();
    let runs: Vec<Result<Vec<Point>>> = names
        .par_iter()
        .map(|name| {
            if let Some(kind) = Machine::named(name) {
                let line = kind.line(&ids, MACHINE_EVERY, ContextModelParams::default().seed)?;
                progress(&format!("ran {name} on the k = {k} world"));
                return Ok(line);
            }
            let Decider::Policy(mut policy) =
                name.parse::<PolicySpec>()?.build(Some(p.net.clone()), 0.5)?
            else {
                unreachable!("fig5 runs policies only")
            };
            let mut m = ContextModel::new(ContextModelParams::default())?;
            let steps = labels
                .iter()
                .map(|l| {
                    let s = online::scheduled_step(&mut m, l, policy.as_mut(), &p.schedule);
                    Point { scene: s.scene, contexts: s.contexts, entropy: s.entropy }
                })
                .collect();
            progress(&format!("ran {name} on the k = {k} world"));
            Ok(steps)
        })
        .collect();
    names.into_iter().zip(runs).map(|(name, run)| Ok((name, run?))).collect()
}
