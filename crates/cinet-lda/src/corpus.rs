//! A corpus: scenes as object ids over one [`Vocabulary`]. Reading files is
//! in [`crate::scenes`]; this module only holds the data.

use crate::Vocabulary;

/// One scene: the objects seen in it, as vocabulary ids. An object seen twice
/// appears twice.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scene {
    /// Object ids, in the order they were listed.
    pub objects: Vec<u32>,
    /// The scene's category, where the input names one (`--category-field`).
    pub category: Option<String>,
}

/// Scenes over a shared vocabulary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Corpus {
    /// Labels of the object ids used in `scenes`.
    pub vocabulary: Vocabulary,
    /// The scenes, in input order.
    pub scenes: Vec<Scene>,
}

impl Corpus {
    /// An empty corpus.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a scene given by labels, growing the vocabulary; returns its index.
    pub fn push_labels<S: AsRef<str>>(
        &mut self,
        labels: impl IntoIterator<Item = S>,
        category: Option<String>,
    ) -> usize {
        let objects = labels.into_iter().map(|l| self.vocabulary.insert(l.as_ref())).collect();
        self.scenes.push(Scene { objects, category });
        self.scenes.len() - 1
    }

    /// The total number of object occurrences (tokens).
    pub fn tokens(&self) -> usize {
        self.scenes.iter().map(|s| s.objects.len()).sum()
    }

    /// The number of scenes.
    pub fn len(&self) -> usize {
        self.scenes.len()
    }

    /// Whether the corpus holds no scene.
    pub fn is_empty(&self) -> bool {
        self.scenes.is_empty()
    }
}

/// What [`Corpus::cleaned`] removes: labels named outright (a detector's
/// `unknown`) and objects seen in fewer than `min_scenes` scenes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cleanup {
    /// Keep only objects present in at least this many scenes (0 or 1: all).
    pub min_scenes: usize,
    /// Labels dropped wherever they appear.
    pub drop: Vec<String>,
}

/// What a clean-up removed, so nothing is lost silently.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct CleanupReport {
    /// Each dropped label that occurred, with its token count, in the order given.
    pub dropped_labels: Vec<(String, usize)>,
    /// Objects removed for being in fewer than `min_scenes` scenes.
    pub rare_objects: usize,
    /// Their tokens.
    pub rare_tokens: usize,
    /// Objects kept.
    pub objects: usize,
    /// Scenes left with no object (kept, empty, so scene indices stay those of the input).
    pub emptied_scenes: usize,
}

impl Corpus {
    /// The corpus without the objects `cleanup` names, over a vocabulary of
    /// the objects kept (in their first-seen order), and what was removed.
    /// Every scene stays, at its index, even when emptied.
    pub fn cleaned(&self, cleanup: &Cleanup) -> (Corpus, CleanupReport) {
        let v = self.vocabulary.len();
        let mut in_scenes = vec![0usize; v];
        let mut tokens = vec![0usize; v];
        let mut last = vec![usize::MAX; v];
        for (d, s) in self.scenes.iter().enumerate() {
            for &o in &s.objects {
                tokens[o as usize] += 1;
                if last[o as usize] != d {
                    last[o as usize] = d;
                    in_scenes[o as usize] += 1;
                }
            }
        }
        let mut report = CleanupReport::default();
        let mut keep = vec![true; v];
        for label in &cleanup.drop {
            if let Some(o) = self.vocabulary.id(label) {
                if keep[o as usize] {
                    keep[o as usize] = false;
                    report.dropped_labels.push((label.clone(), tokens[o as usize]));
                }
            }
        }
        for o in 0..v {
            if keep[o] && in_scenes[o] < cleanup.min_scenes {
                keep[o] = false;
                report.rare_objects += 1;
                report.rare_tokens += tokens[o];
            }
        }
        let mut out = Corpus::new();
        for s in &self.scenes {
            let kept = s.objects.iter().filter(|&&o| keep[o as usize]);
            let labels: Vec<&str> = kept.map(|&o| self.vocabulary.label(o)).collect();
            report.emptied_scenes += (labels.is_empty() && !s.objects.is_empty()) as usize;
            out.push_labels(labels, s.category.clone());
        }
        report.objects = out.vocabulary.len();
        (out, report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cleanup_drops_named_and_rare_objects_and_reports_them() {
        let mut c = Corpus::new();
        c.push_labels(["cup", "unknown", "plate"], None);
        c.push_labels(["cup", "plate", "unknown", "unknown"], Some("kitchen".into()));
        c.push_labels(["desk", "lamp"], None);
        c.push_labels(["cup"], None);
        let opts = Cleanup { min_scenes: 2, drop: vec!["unknown".into(), "absent".into()] };
        let (out, r) = c.cleaned(&opts);
        assert_eq!(r.dropped_labels, vec![("unknown".to_string(), 3)]);
        assert_eq!((r.rare_objects, r.rare_tokens, r.objects, r.emptied_scenes), (2, 2, 2, 1));
        assert_eq!(out.len(), 4);
        assert_eq!(out.vocabulary.labels(), &["cup".to_string(), "plate".to_string()]);
        assert_eq!(out.scenes[1].category.as_deref(), Some("kitchen"));
        assert!(out.scenes[2].objects.is_empty());
        assert_eq!(out.tokens(), 5);
    }
}
