//! The data of `reproduce reasoning`: scenes with their categories, split
//! into training and test scenes, and the helpers that turn them into
//! corpora and id lists over the training vocabulary.
//!
//! For: the split (official or seeded stratified) and the conversions the
//! protocol needs. Not for: reading scene files (the CLI reads them and hands
//! over labels, categories and split tags).

use std::collections::BTreeMap;

use cinet_lda::rng::Rng;
use cinet_lda::{Corpus, Vocabulary};

/// One scene of a data set: its labels and its category, if it has a usable one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LabeledScene {
    /// Object labels.
    pub labels: Vec<String>,
    /// Category; `None` for an empty one or `idk` (left out of the category task).
    pub category: Option<String>,
}

/// A data set split into training and test scenes.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// Name for the report.
    pub name: String,
    /// How the split was made, for the report.
    pub split: String,
    /// Scenes to fit on.
    pub train: Vec<LabeledScene>,
    /// Scenes to evaluate on.
    pub test: Vec<LabeledScene>,
}

impl Dataset {
    /// Splits `scenes` (labels, category, split tag). If every scene's tag
    /// is `train` or `test` that split is used (SUN RGB-D's official one);
    /// otherwise a seeded stratified split puts `round(n / 3)` of each
    /// category's n scenes in test. Categories `""` and `idk` become `None`.
    pub fn split(
        name: &str,
        scenes: Vec<(Vec<String>, Option<String>, Option<String>)>,
        seed: u64,
    ) -> Dataset {
        let official = !scenes.is_empty()
            && scenes.iter().all(|s| matches!(s.2.as_deref(), Some("train" | "test")));
        let clean = |c: Option<String>| c.filter(|c| !c.is_empty() && c != "idk");
        let mut d =
            Dataset { name: name.into(), split: String::new(), train: vec![], test: vec![] };
        if official {
            d.split = "official split (the `split` field: fit on train, evaluate on test)".into();
            for (labels, c, s) in scenes {
                let scene = LabeledScene { labels, category: clean(c) };
                if s.as_deref() == Some("test") {
                    d.test.push(scene)
                } else {
                    d.train.push(scene)
                }
            }
            return d;
        }
        d.split = format!(
            "no official split: seeded stratified split (seed {seed}), a third of each category in test"
        );
        let mut by_cat: BTreeMap<Option<String>, Vec<Vec<String>>> = BTreeMap::new();
        for (labels, c, _) in scenes {
            by_cat.entry(clean(c)).or_default().push(labels);
        }
        let mut rng = Rng::new(seed);
        for (cat, mut group) in by_cat {
            rng.shuffle(&mut group);
            let n_test = (group.len() as f64 / 3.0).round() as usize;
            for (i, labels) in group.into_iter().enumerate() {
                let scene = LabeledScene { labels, category: cat.clone() };
                if i < n_test {
                    d.test.push(scene)
                } else {
                    d.train.push(scene)
                }
            }
        }
        d
    }
}

impl Dataset {
    /// The data set with the objects seen in fewer than `min_scenes` training
    /// scenes removed from every scene, train and test, and how many objects
    /// that removed. `min_scenes` of 0 or 1 keeps everything.
    pub fn without_rare(&self, min_scenes: usize) -> (Dataset, usize) {
        if min_scenes <= 1 {
            return (self.clone(), 0);
        }
        let mut df: BTreeMap<&str, usize> = BTreeMap::new();
        for s in &self.train {
            let mut seen: Vec<&str> = s.labels.iter().map(String::as_str).collect();
            seen.sort_unstable();
            seen.dedup();
            seen.into_iter().for_each(|l| *df.entry(l).or_default() += 1);
        }
        let rare = df.values().filter(|&&n| n < min_scenes).count();
        let keep = |s: &LabeledScene| LabeledScene {
            labels: s
                .labels
                .iter()
                .filter(|l| df.get(l.as_str()).is_some_and(|&n| n >= min_scenes))
                .cloned()
                .collect(),
            category: s.category.clone(),
        };
        let d = Dataset {
            name: self.name.clone(),
            split: self.split.clone(),
            train: self.train.iter().map(keep).collect(),
            test: self.test.iter().map(keep).collect(),
        };
        (d, rare)
    }
}

/// Scenes as ids over `vocabulary` (unknown labels dropped) and how many had any.
pub(super) fn to_ids(scenes: &[LabeledScene], vocabulary: &Vocabulary) -> (Vec<Vec<u32>>, usize) {
    let mut with_unknown = 0;
    let ids = scenes
        .iter()
        .map(|s| {
            let ids: Vec<u32> = s.labels.iter().filter_map(|l| vocabulary.id(l)).collect();
            with_unknown += (ids.len() < s.labels.len()) as usize;
            ids
        })
        .collect();
    (ids, with_unknown)
}

pub(super) fn corpus_of<'a>(scenes: impl IntoIterator<Item = &'a LabeledScene>) -> Corpus {
    let mut c = Corpus::new();
    for s in scenes {
        c.push_labels(&s.labels, s.category.clone());
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rare_objects_are_counted_in_train_and_removed_everywhere() {
        let s = |t: &str, l: &[&str]| {
            (l.iter().map(|x| x.to_string()).collect(), Some("k".to_owned()), Some(t.to_owned()))
        };
        let d = Dataset::split(
            "x",
            vec![
                s("train", &["cup", "plate", "cup"]),
                s("train", &["cup", "fork"]),
                s("test", &["plate", "cup", "zebra"]),
            ],
            0,
        );
        // cup is in 2 training scenes (a repeat counts once), plate and fork in 1.
        let (kept, rare) = d.without_rare(2);
        assert_eq!(rare, 2);
        assert_eq!(kept.train[0].labels, ["cup", "cup"]);
        assert_eq!(kept.train[1].labels, ["cup"]);
        assert_eq!(kept.test[0].labels, ["cup"], "test keeps what train keeps");
        assert_eq!(d.without_rare(1).0, d);
    }

    #[test]
    fn an_official_split_is_kept_and_idk_is_no_category() {
        let s = |t: &str, c: &str| (vec!["a".to_owned()], Some(c.to_owned()), Some(t.to_owned()));
        let d = Dataset::split("x", vec![s("train", "idk"), s("test", ""), s("train", "k")], 0);
        assert_eq!((d.train.len(), d.test.len()), (2, 1));
        assert_eq!(d.train[0].category, None);
        assert_eq!(d.test[0].category, None);
        assert_eq!(d.train[1].category.as_deref(), Some("k"));
        assert!(d.split.starts_with("official"));
    }
}
