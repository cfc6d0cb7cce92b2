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

/// Scenes over a shared vocabulary. Every object id of every scene is an id
/// of the vocabulary: [`Corpus::push_labels`] and [`Corpus::from_parts`]
/// see to it, so a sampler never meets an id it cannot index.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Corpus {
    pub(crate) vocabulary: Vocabulary,
    pub(crate) scenes: Vec<Scene>,
}

impl Corpus {
    /// An empty corpus.
    pub fn new() -> Self {
        Self::default()
    }

    /// A corpus of `scenes` over `vocabulary`.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParam`] naming the first scene with an object
    /// id the vocabulary does not have.
    pub fn from_parts(vocabulary: Vocabulary, scenes: Vec<Scene>) -> crate::Result<Corpus> {
        let v = vocabulary.len();
        if let Some(d) = scenes.iter().position(|s| s.objects.iter().any(|&o| o as usize >= v)) {
            let reason = format!("scene {d} names an object id beyond the {v} labels");
            return Err(crate::Error::param("scenes", d, reason));
        }
        Ok(Corpus { vocabulary, scenes })
    }

    /// The labels of the object ids.
    pub fn vocabulary(&self) -> &Vocabulary {
        &self.vocabulary
    }

    /// The scenes, in input order.
    pub fn scenes(&self) -> &[Scene] {
        &self.scenes
    }

    /// Keeps the first `n` scenes (the vocabulary stays).
    pub fn truncate(&mut self, n: usize) {
        self.scenes.truncate(n);
    }

    /// Adds `label` to the vocabulary (unused until a scene names it); returns its id.
    pub fn add_label(&mut self, label: &str) -> u32 {
        self.vocabulary.insert(label)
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
    fn from_parts_refuses_an_id_beyond_the_vocabulary() {
        let v = Vocabulary::from_labels(["cup", "plate"]);
        let ok = vec![Scene { objects: vec![0, 1], category: None }];
        assert_eq!(Corpus::from_parts(v.clone(), ok).unwrap().tokens(), 2);
        let bad = vec![Scene::default(), Scene { objects: vec![2], category: None }];
        let e = Corpus::from_parts(v, bad).unwrap_err().to_string();
        assert!(e.contains("scene 1"), "{e}");
    }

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
