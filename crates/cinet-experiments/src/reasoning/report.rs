//! The report of `reproduce reasoning`: the protocol as prose, the results
//! table and the choices made on train, in Markdown; the results table alone
//! in CSV.
//!
//! For: turning a [`Report`] into the texts the CLI writes. Not for: any
//! number in them (all are computed by [`super::run`]).

use std::fmt::Write as _;

use super::{Paired, Report, Row, SIZE_BUCKETS};
use crate::table::Table;

/// A number as the Markdown tables print it: three decimals, or `—` for none.
fn cell(x: Option<f64>) -> String {
    x.map_or("—".into(), |x| format!("{x:.3}"))
}

/// A number as the CSV prints it: four decimals, or empty for none.
fn csv_cell(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x:.4}"))
}

/// A row's accuracies in the results table's order (missing top-1, 5 and
/// 10, the two intruders, the two category columns), `None` where it has none.
fn accuracies(r: &Row) -> [Option<f64>; 7] {
    let m = r.missing.map(|m| m.map(Some)).unwrap_or([None; 3]);
    let (u, p, k, c) = (r.outlier_uniform, r.outlier_popular, r.category_knn, r.category_centroid);
    [m[0], m[1], m[2], u, p, k, c]
}

impl Report {
    /// The report as Markdown; `command` and its wall-clock time head it.
    pub fn markdown(&self, command: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Scene reasoning: {}\n", self.dataset);
        let _ = writeln!(s, "Command: `{command}`  ");
        let _ = writeln!(s, "Time: {:.1} s (one thread).\n", self.seconds);
        self.protocol(&mut s);
        s.push_str(&self.results().markdown());
        let notes: Vec<&Row> = self.rows.iter().filter(|r| !r.note.is_empty()).collect();
        if !notes.is_empty() {
            let _ = writeln!(s);
            for r in notes {
                let _ = writeln!(s, "- *{}*: {}", r.method, r.note);
            }
        }
        let _ = write!(s, "\n{}", self.by_size());
        let _ = write!(s, "\n{}", self.against_cooccurrence());
        let mut priors = Table::new(["alpha", "beta", "validation missing top-5"]);
        for (a, b, t) in &self.validation {
            priors.push([a.to_string(), b.to_string(), format!("{t:.3}")]);
        }
        let _ = write!(s, "\n## Choices made on train\n\n{}", priors.markdown());
        let mut deveaud =
            Table::new(["K", "Deveaud 2014 (higher is better)", "validation missing top-5"]);
        let mut ks: Vec<usize> =
            self.deveaud.iter().chain(&self.validation_k).map(|&(k, _)| k).collect();
        ks.sort_unstable();
        ks.dedup();
        let at = |xs: &[(usize, f64)], k: usize| xs.iter().find(|x| x.0 == k).map(|x| x.1);
        for k in ks {
            let (d, v) = (at(&self.deveaud, k), at(&self.validation_k, k));
            deveaud.push([k.to_string(), d.map_or("—".into(), |d| format!("{d:.4}")), cell(v)]);
        }
        let _ = write!(s, "\n{}", deveaud.markdown());
        s
    }

    /// The protocol's bullet points and the trials' precision.
    fn protocol(&self, s: &mut String) {
        let p = &self.params;
        let _ = writeln!(
            s,
            "- Split: {}; {} train, {} test scenes.",
            self.split, self.scenes.0, self.scenes.1
        );
        let _ = writeln!(
            s,
            "{}- Trials: {} per task, drawn from the {} test scenes with at least two distinct objects known to the \
             training vocabulary (each reused with fresh draws until there are at least {}). Labels unseen in \
             training are dropped from every method's input; {} test scenes held one or more.",
            if p.min_scenes > 1 {
                format!(
                    "- Objects: kept if seen in at least {} training scenes: {} kept, {} removed \
                     from every scene, train and test.\n",
                    p.min_scenes, self.rare.1, self.rare.0
                )
            } else {
                String::new()
            },
            self.trials,
            self.eligible,
            p.min_trials,
            self.with_unknown
        );
        let _ = writeln!(
            s,
            "- Missing: one known object removed at random; the rest of the training vocabulary ranked. \
             Out of context: the same removal, plus an intruder absent from the scene, drawn uniformly from the \
             training vocabulary (*uniform*) or by training popularity (*popular*, harder); a trial counts if the \
             intruder gets the lowest score."
        );
        let _ = writeln!(
            s,
            "- Category: {} categories in train; {} train and {} test scenes with a category (empty and `idk` \
             left out). kNN: cosine on theta, {} neighbours, similarity-weighted vote. Centroid: nearest mean of \
             unit-length theta. theta of train scenes is also from fold-in, as at test time.",
            self.categories.0, self.categories.1, self.categories.2, p.knn
        );
        let _ = writeln!(
            s,
            "- LDA: collapsed Gibbs, {} sweeps, alpha = {}, beta = {} (chosen on a {:.0}% validation part of \
             train by missing top-5, never on test; table below). Seed {}. Rows with *{} states*: \
             each model's contexts averaged over {} states of its chain (the saved state and {} \
             more {} of a copy; `cinet missing`'s default `--states`); the other rows read \
             the saved state alone.\n",
            p.sweeps,
            self.priors.0,
            self.priors.1,
            p.validation_share * 100.0,
            p.seed,
            p.states,
            p.states,
            p.states.saturating_sub(1),
            match p.states_every {
                1 => "sweeps".to_owned(),
                e => format!("states, one every {e} sweeps,"),
            }
        );
        let half = 1.96 * (0.25 / self.trials.max(1) as f64).sqrt();
        let _ = writeln!(
            s,
            "Accuracies are shares of the {} trials; the 95% binomial half-width is at most {half:.3} \
             (all methods see the same trials, so their differences are paired and somewhat tighter).\n",
            self.trials
        );
    }

    /// The results table as the Markdown shows it, `—` where a method does not do a task.
    fn results(&self) -> Table {
        let mut t = Table::new([
            "method",
            "K",
            "missing top-1",
            "top-5",
            "top-10",
            "out of context (uniform)",
            "(popular)",
            "category kNN",
            "category centroid",
        ]);
        for r in &self.rows {
            let head = [r.method.clone(), r.contexts.map_or("—".into(), |k| k.to_string())];
            t.push(head.into_iter().chain(accuracies(r).map(cell)));
        }
        t
    }

    /// Missing top-5 and the uniform intruder by scene size, as a Markdown
    /// section.
    fn by_size(&self) -> String {
        let names: Vec<String> = SIZE_BUCKETS.iter().map(|&(a, b)| bucket_name(a, b)).collect();
        let mut head = vec!["method".to_owned()];
        head.extend(names.iter().map(|n| format!("missing top-5, {n}")));
        head.extend(names.iter().map(|n| format!("intruder (uniform), {n}")));
        let mut t = Table::new(head);
        for r in self.rows.iter().filter(|r| r.missing_by_size.is_some()) {
            let mut row = vec![r.method.clone()];
            for by in [r.missing_by_size, r.outlier_by_size] {
                row.extend((0..3).map(|b| cell(self.in_bucket(by, b))));
            }
            t.push(row);
        }
        let counts: Vec<String> = names
            .iter()
            .zip(self.trials_by_size)
            .map(|(n, c)| format!("{c} trials of {n}"))
            .collect();
        format!(
            "## By scene size\n\nThe same trials by the distinct known objects of the test scene before \
             the removal: {}.\n\n{}",
            counts.join(", "),
            t.markdown()
        )
    }

    /// Each row's lead over co-occurrence on the same trials, as a Markdown
    /// section.
    fn against_cooccurrence(&self) -> String {
        let mut t = Table::new([
            "method",
            "missing top-5 less co-occurrence's",
            "intruder (uniform) less co-occurrence's",
        ]);
        for r in &self.rows {
            if let Some((m, o)) = r.vs_cooccurrence {
                t.push([r.method.clone(), signed(m), signed(o)]);
            }
        }
        format!(
            "## Against co-occurrence\n\nEach method's accuracy less co-occurrence's, on the same \
             trials, with the 95% half-width of the difference (standard errors clustered by test \
             scene, as a scene reused with fresh draws is one draw). A lead whose interval holds 0 \
             is not one.\n\n{}",
            t.markdown()
        )
    }

    /// A by-size accuracy of bucket `b`: none where the bucket has no trials.
    fn in_bucket(&self, by: Option<[f64; 3]>, b: usize) -> Option<f64> {
        by.filter(|_| self.trials_by_size[b] > 0).map(|x| x[b])
    }

    /// The training scenes and the trials as JSON Lines, for scoring other
    /// tools on exactly these queries (`bench/reasoning_vs_tomotopy.py`). A
    /// header line (format and version, the data set, the vocabulary), one
    /// `{"train": [labels]}` line per training scene, then one line per
    /// trial: `scene` (its test scene in the trials' pool), `rest`,
    /// `removed`, and the `uniform` and `popular` intruders with the scene
    /// each is inserted into. Holds the data's labels: written beside the
    /// report, not committed with it.
    pub fn trials_jsonl(&self) -> String {
        let (vocab, train, trials) = &self.queries;
        let names = |ids: &[u32]| ids.iter().map(|&o| vocab.label(o)).collect::<Vec<_>>();
        let mut s = serde_json::json!({
            "format": TRIALS_FORMAT, "version": TRIALS_VERSION, "dataset": self.dataset,
            "min_scenes": self.params.min_scenes, "seed": self.params.seed,
            "vocabulary": vocab.labels(), "train_scenes": train.len(), "trials": trials.len(),
        })
        .to_string();
        s.push('\n');
        for scene in train {
            s.push_str(&serde_json::json!({ "train": names(scene) }).to_string());
            s.push('\n');
        }
        for t in trials {
            let line = serde_json::json!({
                "scene": t.scene, "rest": names(&t.rest), "removed": vocab.label(t.removed),
                "uniform": { "scene": names(&t.uniform.0), "intruder": vocab.label(t.uniform.1) },
                "popular": { "scene": names(&t.popular.0), "intruder": vocab.label(t.popular.1) },
            });
            s.push_str(&line.to_string());
            s.push('\n');
        }
        s
    }

    /// The results table as CSV, one line per method, empty cells for `—`.
    pub fn csv(&self) -> String {
        let mut t = Table::new(
            [
                "dataset",
                "method",
                "contexts",
                "missing_top1",
                "missing_top5",
                "missing_top10",
                "outlier_uniform",
                "outlier_popular",
                "category_knn",
                "category_centroid",
                "trials",
            ]
            .into_iter()
            .map(String::from)
            .chain(size_columns("missing_top5"))
            .chain(size_columns("outlier_uniform"))
            .chain(PAIRED_COLUMNS.map(String::from)),
        )
        .quoted("method");
        for r in &self.rows {
            let contexts = r.contexts.map_or(String::new(), |k| k.to_string());
            t.push(
                [self.dataset.clone(), r.method.clone(), contexts]
                    .into_iter()
                    .chain(accuracies(r).map(csv_cell))
                    .chain([self.trials.to_string()])
                    .chain(
                        [r.missing_by_size, r.outlier_by_size]
                            .into_iter()
                            .flat_map(|by| (0..3).map(move |b| csv_cell(self.in_bucket(by, b)))),
                    )
                    .chain(paired_cells(r.vs_cooccurrence)),
            );
        }
        t.csv()
    }
}

/// The `format` of [`Report::trials_jsonl`]'s header.
pub const TRIALS_FORMAT: &str = "cinet-reasoning-trials";

/// Its `version`; a reader refuses others.
pub const TRIALS_VERSION: u32 = 1;

/// The CSV columns of [`Row::vs_cooccurrence`].
pub(crate) const PAIRED_COLUMNS: [&str; 4] = [
    "missing_top5_vs_cooccurrence",
    "missing_top5_vs_cooccurrence_half",
    "outlier_uniform_vs_cooccurrence",
    "outlier_uniform_vs_cooccurrence_half",
];

/// The CSV cells of [`PAIRED_COLUMNS`], empty for none.
pub(crate) fn paired_cells(p: Option<(Paired, Paired)>) -> [String; 4] {
    let c = |x: Option<f64>| csv_cell(x);
    [c(p.map(|p| p.0.diff)), c(p.map(|p| p.0.half)), c(p.map(|p| p.1.diff)), c(p.map(|p| p.1.half))]
}

/// A paired difference as the Markdown prints it: `+0.011 ± 0.009`.
pub(crate) fn signed(p: Paired) -> String {
    format!("{:+.3} ± {:.3}", p.diff, p.half)
}

/// A size bucket as the tables name it: `2-4 objects`, `10+ objects`.
fn bucket_name(from: usize, to: usize) -> String {
    if to == usize::MAX {
        format!("{from}+ objects")
    } else {
        format!("{from}-{to} objects")
    }
}

/// The CSV columns of one measure by size bucket: `missing_top5_2_4`, `missing_top5_10_up`.
fn size_columns(measure: &str) -> impl Iterator<Item = String> + '_ {
    SIZE_BUCKETS.iter().map(move |&(a, b)| {
        if b == usize::MAX {
            format!("{measure}_{a}_up")
        } else {
            format!("{measure}_{a}_{b}")
        }
    })
}
