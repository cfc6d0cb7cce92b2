//! The report of `reproduce real`: Markdown, CSV and the figure's panels
//! from what [`super::run`] gave. Not for: running anything.

use std::fmt::Write as _;

use super::{SeedFit, SetReport};
use crate::plot::{Plot, Series};
use crate::table::Table;
use crate::{Error, Figure, Result};

/// The report: one Markdown table per set, the command that made it.
pub fn markdown(reports: &[SetReport], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# The number of contexts in real detections\n\n`{command}`\n");
    let _ = writeln!(
        s,
        "Each policy's count by `estimate` and by `run` (the scenes in file order, from an empty \
         model, with the alpha `estimate` chose; *run, stream* is its count before the end of the \
         input, where the held-out policy counts every scene once more and the model grows or \
         sheds to that count), the NMI and purity of the scenes' most probable \
         contexts against the categories (by the model's state: the context with the most of \
         the scene's objects, ties to the first; *NMI, infer*: the context `cinet infer` \
         answers for the scene, fold-in over the contexts averaged over 50 states), and the held-out log-likelihood per object of a plain \
         fixed-K LDA at that count (five folds, each held-out scene's objects predicted from the \
         rest of it), against the best fixed K from 1 up at the same alpha.\n"
    );
    for r in reports {
        let (bk, bs) = r.best_fixed();
        let _ = writeln!(s, "## {}\n\n{}; {} scenes, {} categories, {} objects kept ({} seen in fewer scenes removed). Yardstick at alpha {}: best fixed K = {bk}, {bs:.4} nats an object.\n", r.name, r.source, r.scenes, r.categories, r.objects.0, r.objects.1, r.yard_alpha);
        let _ = writeln!(s, "| policy | estimate | run | run, stream | alpha | NMI | purity | NMI, infer | held-out LL at the count | short of the best fixed K | seconds (estimate, run) |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|");
        for row in &r.rows {
            let f = row.first();
            let run = f.run.map_or("-".into(), |k| k.to_string());
            let stream = f.run_stream.map_or("-".into(), |k| k.to_string());
            let secs = match row.seconds.1 {
                Some(t) => format!("{:.0}, {t:.0}", row.seconds.0),
                None => format!("{:.0}", row.seconds.0),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {run} | {stream} | {} | {:.3} | {:.3} | {:.3} | {:.4} | {:.2}% | {secs} |",
                row.policy,
                f.estimate,
                row.alpha,
                f.nmi,
                f.purity,
                f.nmi_infer,
                row.heldout,
                r.gap(row.heldout)
            );
        }
        s.push('\n');
        seeds_table(&mut s, r);
        reasoning_table(&mut s, r);
    }
    s
}

/// The set's scene reasoning, when it was measured.
fn reasoning_table(s: &mut String, r: &SetReport) {
    let Some(x) = &r.reasoning else {
        return;
    };
    let _ = writeln!(
        s,
        "Scene reasoning: {} scenes held out (a seeded fifth), every model grown on the other {} \
         as `estimate` grows it (seed {}); {} trials a task from the held-out scenes, as `reproduce \
         reasoning` draws them (one object removed: is it in the top 5? one intruder added, \
         drawn uniformly or by popularity: is it the least explained?). Models answer with \
         their contexts averaged over 50 states. The yardstick's best K was chosen on every \
         scene of the set, the held-out ones too: a reference that favours itself.\n",
        x.scenes.1,
        x.scenes.0,
        r.rows.first().map_or(0, |row| row.first().seed),
        x.trials
    );
    if x.trials == 0 {
        let _ = writeln!(
            s,
            "No held-out scene can make a trial: each holds fewer than two of the objects kept, \
             or all of them. Nothing is scored.\n"
        );
        return;
    }
    let _ = writeln!(
        s,
        "| method | K | missing top-5 | intruder (uniform) | (popular) | missing top-5 less \
         co-occurrence's | intruder (uniform) less co-occurrence's |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for row in &x.rows {
        let k = row.contexts.map_or("-".into(), |k| k.to_string());
        let (m, o) = row.vs_cooccurrence.map_or(("-".into(), "-".into()), |(m, o)| {
            (crate::reasoning::signed(m), crate::reasoning::signed(o))
        });
        let _ = writeln!(
            s,
            "| {} | {k} | {:.3} | {:.3} | {:.3} | {m} | {o} |",
            row.method, row.missing_top5, row.intruder, row.intruder_popular
        );
    }
    let _ = writeln!(
        s,
        "\nThe last two columns are paired on the same trials, with the 95% half-width of the \
         difference (standard errors clustered by held-out scene: each is drawn about {} times).\n",
        x.trials.div_ceil(x.scenes.1.max(1))
    );
}

/// Every set's scene-reasoning rows as CSV (none where it was not measured).
pub fn reasoning_csv(reports: &[SetReport]) -> String {
    let mut t = Table::new(
        [
            "set",
            "method",
            "contexts",
            "missing_top5",
            "intruder_uniform",
            "intruder_popular",
            "trials",
            "train_scenes",
            "test_scenes",
        ]
        .into_iter()
        .chain(crate::reasoning::PAIRED_COLUMNS),
    )
    .quoted("method");
    for r in reports {
        let Some(x) = &r.reasoning else { continue };
        for row in &x.rows {
            t.push(
                [
                    r.name.clone(),
                    row.method.clone(),
                    row.contexts.map_or(String::new(), |k| k.to_string()),
                    format!("{:.4}", row.missing_top5),
                    format!("{:.4}", row.intruder),
                    format!("{:.4}", row.intruder_popular),
                    x.trials.to_string(),
                    x.scenes.0.to_string(),
                    x.scenes.1.to_string(),
                ]
                .into_iter()
                .chain(crate::reasoning::paired_cells(row.vs_cooccurrence)),
            );
        }
    }
    t.csv()
}

/// Each row's fits over the seeds, when there is more than one: the counts
/// at each seed, the mean NMI (and range) by state and by `cinet infer`.
fn seeds_table(s: &mut String, r: &SetReport) {
    let Some(first) = r.rows.first().filter(|row| row.seeds.len() > 1) else {
        return;
    };
    let seeds: Vec<String> = first.seeds.iter().map(|f| f.seed.to_string()).collect();
    let _ = writeln!(
        s,
        "The same from seeds {} (the scenes as above; every fit from each seed):\n",
        seeds.join(", ")
    );
    let _ = writeln!(
        s,
        "| policy | estimate | run | run, stream | NMI, mean (range) | purity, mean | NMI infer, mean (range) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---:|---|");
    for row in &r.rows {
        let list = |f: &dyn Fn(&SeedFit) -> Option<usize>| -> String {
            let got: Vec<String> =
                row.seeds.iter().map(|x| f(x).map_or("-".into(), |k| k.to_string())).collect();
            got.join(", ")
        };
        let spread = |f: &dyn Fn(&SeedFit) -> f64| -> (f64, f64, f64) {
            let v: Vec<f64> = row.seeds.iter().map(f).collect();
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            (
                mean,
                v.iter().copied().fold(f64::INFINITY, f64::min),
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            )
        };
        let (n, n0, n1) = spread(&|x| x.nmi);
        let (i, i0, i1) = spread(&|x| x.nmi_infer);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {n:.3} ({n0:.3}-{n1:.3}) | {:.3} | {i:.3} ({i0:.3}-{i1:.3}) |",
            row.policy,
            list(&|x| Some(x.estimate)),
            list(&|x| x.run),
            list(&|x| x.run_stream),
            spread(&|x| x.purity).0,
        );
    }
    s.push('\n');
}

/// Every row's fit at every seed as CSV.
pub fn seeds_csv(reports: &[SetReport]) -> String {
    let mut t = Table::new([
        "set",
        "policy",
        "seed",
        "estimate",
        "run",
        "run_stream",
        "nmi",
        "purity",
        "nmi_infer",
    ]);
    for r in reports {
        for row in &r.rows {
            for f in &row.seeds {
                t.push([
                    r.name.clone(),
                    row.policy.clone(),
                    f.seed.to_string(),
                    f.estimate.to_string(),
                    f.run.map_or(String::new(), |k| k.to_string()),
                    f.run_stream.map_or(String::new(), |k| k.to_string()),
                    format!("{:.4}", f.nmi),
                    format!("{:.4}", f.purity),
                    format!("{:.4}", f.nmi_infer),
                ]);
            }
        }
    }
    t.csv()
}

/// The rows of every set as CSV.
pub fn csv(reports: &[SetReport]) -> String {
    let mut t = Table::new([
        "set",
        "policy",
        "estimate",
        "run",
        "alpha",
        "nmi",
        "purity",
        "heldout_ll",
        "gap_percent",
        "best_fixed_k",
        "estimate_seconds",
        "run_seconds",
        "run_stream",
        "nmi_infer",
    ]);
    for r in reports {
        for row in &r.rows {
            let f = row.first();
            t.push([
                r.name.clone(),
                row.policy.clone(),
                f.estimate.to_string(),
                f.run.map_or(String::new(), |k| k.to_string()),
                row.alpha.to_string(),
                format!("{:.4}", f.nmi),
                format!("{:.4}", f.purity),
                format!("{:.5}", row.heldout),
                format!("{:.3}", r.gap(row.heldout)),
                r.best_fixed().0.to_string(),
                format!("{:.1}", row.seconds.0),
                row.seconds.1.map_or(String::new(), |t| format!("{t:.1}")),
                f.run_stream.map_or(String::new(), |k| k.to_string()),
                format!("{:.4}", f.nmi_infer),
            ]);
        }
    }
    t.csv()
}

/// The yardstick (held-out score against fixed K, each policy's count marked),
/// Figure 7 and Figure 8, one row of panels per set.
pub fn figure(reports: &[SetReport]) -> Result<Figure> {
    if reports.is_empty() {
        return Err(Error::Msg("no set to plot".into()));
    }
    let mut data = Table::new(["set", "panel", "series", "x", "y"]);
    let mut panels = vec![];
    for r in reports {
        let yard = Series {
            name: format!("fixed K, alpha {}", r.yard_alpha),
            points: r.yard.iter().map(|&(k, s)| (k as f64, s)).collect(),
            band: vec![],
        };
        let vlines = r
            .rows
            .iter()
            .filter(|row| !row.policy.starts_with("fixed"))
            .map(|row| (row.first().estimate as f64, row.policy.clone()))
            .collect();
        panels.push(Plot {
            title: format!("{}: held-out log-likelihood per object", r.name),
            x_label: "K".into(),
            y_label: "nats".into(),
            series: vec![yard],
            vlines,
            ..Plot::default()
        });
        let p7 = Series {
            name: "cinet".into(),
            points: r.fig7.iter().map(|&(k, p)| (k as f64, p)).collect(),
            band: vec![],
        };
        panels.push(Plot {
            title: format!("{}: p(add a context) against k0 (Figure 7)", r.name),
            x_label: "k0".into(),
            y_label: "p".into(),
            series: vec![p7],
            y_range: Some((0.0, 1.0)),
            ..Plot::default()
        });
        let p8 = r
            .fig8
            .iter()
            .map(|(name, steps)| Series {
                name: name.clone(),
                points: steps.iter().map(|&(n, h, _)| (n as f64, h)).collect(),
                band: vec![],
            })
            .collect();
        panels.push(Plot {
            title: format!("{}: system entropy as scenes arrive (Figure 8)", r.name),
            x_label: "scenes seen".into(),
            y_label: "nats".into(),
            series: p8,
            ..Plot::default()
        });
        for &(k, s) in &r.yard {
            data.push([
                r.name.clone(),
                "yardstick".into(),
                "fixed".into(),
                k.to_string(),
                format!("{s:.5}"),
            ]);
        }
        for &(k, p) in &r.fig7 {
            data.push([
                r.name.clone(),
                "fig7".into(),
                "cinet".into(),
                k.to_string(),
                format!("{p:.5}"),
            ]);
        }
        for (name, steps) in &r.fig8 {
            for &(n, h, c) in steps {
                data.push([
                    r.name.clone(),
                    "fig8".into(),
                    name.clone(),
                    n.to_string(),
                    format!("{h:.5}"),
                ]);
                let _ = c;
            }
        }
    }
    Ok(Figure { data, panels, columns: 3 })
}
