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
