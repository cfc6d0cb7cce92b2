//! `reproduce fig4`: the paper's Figure 4, the network's p(add a context)
//! over k0 on worlds of true k = 5, 7, 10, 15 and 20, one panel per k with
//! the mean and the min-max band over the worlds.
//!
//! For: the sweeps behind the figure, its CSV and its panels. Not for: how
//! the panels look ([`crate::plot`]) or where they are written (the CLI).

use cinet::net::IncrementNet;

use crate::plot::{Plot, Series};
use crate::sweep::SweepPoint;
use crate::table::Table;
use crate::worlds::sweeps;
use crate::{Figure, Progress, Result};

/// The true numbers of contexts, one panel each.
const TRUTHS: [usize; 5] = [5, 7, 10, 15, 20];

/// Settings of the figure.
#[derive(Debug, Clone)]
pub struct Fig4Params {
    /// The network whose p is drawn.
    pub net: IncrementNet,
    /// Worlds at each true k (default 3).
    pub worlds: usize,
    /// Scenes per world (default 1000).
    pub scenes: usize,
}

impl Default for Fig4Params {
    fn default() -> Self {
        Fig4Params { net: cinet::net::default_net(), worlds: 3, scenes: 1000 }
    }
}

/// Sweeps every world to k + 5 contexts; the figure's CSV holds k, world,
/// k0, p and the system entropy of every point.
pub fn run(p: &Fig4Params, progress: Progress) -> Result<Figure> {
    let nets = [p.net.clone()];
    let jobs: Vec<(usize, usize)> =
        TRUTHS.iter().flat_map(|&k| (0..p.worlds).map(move |s| (k, s))).collect();
    let all = sweeps(&jobs, p.scenes, false, &|k| k + 5, &nets, progress)?;
    let mut data = Table::new(["k", "world", "k0", "p_increment", "entropy"]);
    for (&(k, s), pts) in jobs.iter().zip(&all) {
        for pt in pts {
            data.push([
                k.to_string(),
                s.to_string(),
                pt.contexts.to_string(),
                format!("{:.6}", pt.p_cinet[0]),
                format!("{:.6}", pt.entropy),
            ]);
        }
    }
    let panels = TRUTHS
        .iter()
        .map(|&k| {
            let runs: Vec<&Vec<SweepPoint>> =
                jobs.iter().zip(&all).filter(|((kk, _), _)| *kk == k).map(|(_, p)| p).collect();
            panel(k, &runs)
        })
        .collect();
    Ok(Figure { data, panels, columns: 3 })
}

/// The panel of true k: mean p over the worlds at each k0, and its min-max band.
fn panel(k: usize, runs: &[&Vec<SweepPoint>]) -> Plot {
    let mut points = vec![];
    let mut band = vec![];
    for k0 in 1..=k + 5 {
        let ps: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.iter().find(|p| p.contexts == k0))
            .map(|p| p.p_cinet[0])
            .collect();
        if ps.is_empty() {
            continue;
        }
        let mean = ps.iter().sum::<f64>() / ps.len() as f64;
        let (lo, hi) = ps.iter().fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
        points.push((k0 as f64, mean));
        band.push((k0 as f64, lo, hi));
    }
    Plot {
        title: format!("true k = {k} ({} worlds; mean, min-max)", runs.len()),
        x_label: "contexts in the model (k0)".into(),
        y_label: "p(add a context)".into(),
        series: vec![Series { name: "cinet".into(), points, band }],
        y_range: Some((0.0, 1.0)),
        x_range: Some((1.0, (k + 5) as f64)),
        vlines: vec![(k as f64, "true k".into())],
    }
}
