//! The `reproduce like` experiment: how closely a calibrated world
//! (`cinet_lda::calibrate`, `cinet synth --like`) and the paper's generator
//! (alpha 0.9, beta 0.01) look like real detections, side by side: scene
//! sizes, how many scenes hold each object (rank-frequency), how many hold
//! each pair of objects (co-occurrence), and the paper's Figure 2, the
//! context-object frequencies of an LDA fitted to each.
//!
//! Owns the comparison and its report. Not for: reading the data (the CLI's).

use std::collections::HashMap;
use std::fmt::Write as _;

use cinet_lda::calibrate::{calibrate, Calibration};
use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_lda::{Corpus, LdaModel, LdaParams};

use crate::plot::{Plot, Series};
use crate::table::Table;
use crate::{Figure, Progress, Result};

/// Settings of the comparison.
#[derive(Debug, Clone)]
pub struct LikeParams {
    /// Each real set: its name, its corpus, the contexts to calibrate with.
    pub sets: Vec<(String, Corpus, usize)>,
    /// Sweeps of the calibration fit and of Figure 2's fits.
    pub sweeps: usize,
    /// Seed of every fit and draw.
    pub seed: u64,
}

/// What a corpus looks like.
#[derive(Debug, Clone, PartialEq)]
pub struct Look {
    /// Which corpus (`real`, `calibrated`, `paper generator`).
    pub name: String,
    /// Scenes.
    pub scenes: usize,
    /// Mean distinct objects a scene.
    pub mean_size: f64,
    /// `sizes[n]`: scenes of n distinct objects.
    pub sizes: Vec<usize>,
    /// Scenes holding each object, largest first (objects in no scene left out).
    pub object_scenes: Vec<usize>,
    /// Scenes holding each pair of objects, largest first.
    pub pair_scenes: Vec<usize>,
    /// Figure 2: p(o|c) of a fitted LDA sorted within each context, averaged over contexts.
    pub context_object: Vec<f64>,
}

/// One real set's three looks and the calibration.
#[derive(Debug, Clone)]
pub struct LikeReport {
    /// The set's name.
    pub name: String,
    /// Real, calibrated, paper generator.
    pub looks: Vec<Look>,
    /// What was fitted to the real scenes.
    pub calibration: Calibration,
}

/// Runs the comparison on every set.
///
/// # Errors
/// A set without objects, or a calibration that cannot be sampled.
pub fn run(p: &LikeParams, progress: Progress) -> Result<Vec<LikeReport>> {
    p.sets
        .iter()
        .map(|(name, real, k)| {
            let c = calibrate(real, *k, p.sweeps, p.seed)?;
            progress(&format!(
                "{name}: calibrated {k} contexts, alpha {:.3}, beta {:.4}, false share {:.3}",
                c.alpha, c.beta, c.false_share
            ));
            let like = c.sample(real.len(), p.seed)?.corpus;
            let mean = real.tokens() as f64 / real.len().max(1) as f64;
            let paper = sample_world(&WorldParams {
                contexts: *k,
                scenes: real.len(),
                objects: real.vocabulary().len(),
                scene_size: SceneSize::Poisson(mean),
                alpha: 0.9,
                beta: 0.01,
                presence_only: true,
                seed: p.seed,
            })?
            .corpus;
            let looks = [("real", real), ("calibrated", &like), ("paper generator", &paper)]
                .into_iter()
                .map(|(n, corpus)| look(n, corpus, *k, p.sweeps, p.seed))
                .collect::<Result<_>>()?;
            Ok(LikeReport { name: name.clone(), looks, calibration: c })
        })
        .collect()
}

fn look(name: &str, corpus: &Corpus, k: usize, sweeps: usize, seed: u64) -> Result<Look> {
    let mut sizes = vec![];
    let mut objects: HashMap<u32, usize> = HashMap::new();
    let mut pairs: HashMap<(u32, u32), usize> = HashMap::new();
    for s in corpus.scenes() {
        let mut o = s.objects.clone();
        o.sort_unstable();
        o.dedup();
        if sizes.len() <= o.len() {
            sizes.resize(o.len() + 1, 0);
        }
        sizes[o.len()] += 1;
        for (i, &a) in o.iter().enumerate() {
            *objects.entry(a).or_default() += 1;
            for &b in &o[i + 1..] {
                *pairs.entry((a, b)).or_default() += 1;
            }
        }
    }
    let sorted = |m: Vec<usize>| {
        let mut m = m;
        m.sort_unstable_by(|a, b| b.cmp(a));
        m
    };
    let lp = LdaParams { alpha: 0.1, beta: 0.01, sweeps, seed, ..LdaParams::new(k) };
    let lda = LdaModel::fit(corpus, &lp.check()?);
    let phi = lda.p_object_given_context();
    let v = phi.first().map_or(0, Vec::len);
    let mut context_object = vec![0.0; v];
    for row in &phi {
        let mut r = row.clone();
        r.sort_unstable_by(|a, b| b.total_cmp(a));
        for (m, x) in context_object.iter_mut().zip(r) {
            *m += x / k as f64;
        }
    }
    Ok(Look {
        name: name.into(),
        scenes: corpus.len(),
        mean_size: sizes.iter().enumerate().map(|(n, &c)| n * c).sum::<usize>() as f64
            / corpus.len().max(1) as f64,
        sizes,
        object_scenes: sorted(objects.into_values().collect()),
        pair_scenes: sorted(pairs.into_values().collect()),
        context_object,
    })
}

impl Look {
    /// The share of all object occurrences that the 10 most common objects make.
    pub fn top10_share(&self) -> f64 {
        let all: usize = self.object_scenes.iter().sum();
        self.object_scenes.iter().take(10).sum::<usize>() as f64 / all.max(1) as f64
    }

    /// The share of distinct pairs seen in one scene only.
    pub fn single_pairs(&self) -> f64 {
        let once = self.pair_scenes.iter().filter(|&&n| n == 1).count();
        once as f64 / self.pair_scenes.len().max(1) as f64
    }
}

/// The report: one table per set.
pub fn markdown(reports: &[LikeReport], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Synthetic worlds against real detections\n\n`{command}`\n");
    let _ = writeln!(
        s,
        "Each real set beside a world calibrated to it (`cinet synth --like`: an LDA fitted to \
         the real scenes, alpha and beta learned, scene sizes drawn from the real ones, each \
         object present once, false detections at the fitted share) and beside the paper's \
         generator at the real scenes' mean size (alpha 0.9, beta 0.01, presence only, as many \
         objects and scenes). Figure 2's curve is p(o|c) of an LDA fitted to each world, sorted \
         within each context and averaged over contexts.\n"
    );
    for r in reports {
        let c = &r.calibration;
        let _ = writeln!(
            s,
            "## {}\n\nCalibration: {} contexts, alpha {:.4}, beta {:.4}, false detections {:.1}% of objects.\n",
            r.name,
            c.contexts,
            c.alpha,
            c.beta,
            100.0 * c.false_share
        );
        let _ = writeln!(s, "| world | scenes | mean size | objects seen | top-10 objects' share | distinct pairs | pairs seen once | p(o\\|c) of the top object |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for l in &r.looks {
            let _ = writeln!(
                s,
                "| {} | {} | {:.2} | {} | {:.3} | {} | {:.3} | {:.3} |",
                l.name,
                l.scenes,
                l.mean_size,
                l.object_scenes.len(),
                l.top10_share(),
                l.pair_scenes.len(),
                l.single_pairs(),
                l.context_object.first().copied().unwrap_or(0.0)
            );
        }
        s.push('\n');
    }
    s
}

/// Four panels a set: sizes, object rank-frequency, pair rank-frequency,
/// Figure 2; the drawn points as CSV.
pub fn figure(reports: &[LikeReport]) -> Figure {
    let mut data = Table::new(["set", "panel", "world", "x", "y"]);
    let mut panels = vec![];
    for r in reports {
        let mut panel = |title: &str, x: &str, y: &str, of: &dyn Fn(&Look) -> Vec<(f64, f64)>| {
            let series: Vec<Series> = r
                .looks
                .iter()
                .map(|l| {
                    let points = of(l);
                    for &(px, py) in &points {
                        data.push([
                            r.name.clone(),
                            title.into(),
                            l.name.clone(),
                            px.to_string(),
                            format!("{py:.6}"),
                        ]);
                    }
                    Series { name: l.name.clone(), points, band: vec![] }
                })
                .collect();
            panels.push(Plot {
                title: format!("{}: {title}", r.name),
                x_label: x.into(),
                y_label: y.into(),
                series,
                ..Plot::default()
            });
        };
        let log_rank = |v: &[usize]| -> Vec<(f64, f64)> {
            // Log-spaced ranks keep the curve readable and the files small.
            let mut ranks: Vec<usize> =
                (0..60).map(|i| (10f64.powf(i as f64 / 10.0)) as usize).collect();
            ranks.dedup();
            ranks
                .into_iter()
                .filter(|&i| i <= v.len())
                .map(|i| ((i as f64).log10(), (v[i - 1] as f64).log10()))
                .collect()
        };
        panel("scene sizes", "distinct objects in the scene", "share of scenes", &|l| {
            let n = l.scenes.max(1) as f64;
            l.sizes.iter().enumerate().take(80).map(|(s, &c)| (s as f64, c as f64 / n)).collect()
        });
        panel("objects by rank", "log10 rank", "log10 scenes holding it", &|l| {
            log_rank(&l.object_scenes)
        });
        panel("object pairs by rank", "log10 rank", "log10 scenes holding the pair", &|l| {
            log_rank(&l.pair_scenes)
        });
        panel(
            "Figure 2: context-object frequencies",
            "rank within the context",
            "mean p(o|c)",
            &|l| {
                l.context_object
                    .iter()
                    .take(30)
                    .enumerate()
                    .map(|(i, &p)| (i as f64 + 1.0, p))
                    .collect()
            },
        );
    }
    Figure { data, panels, columns: 4 }
}
