//! The object vocabulary: labels to dense ids and back. It only grows, so an
//! id once given stays valid for the life of a model.

use std::collections::HashMap;

/// Object labels in id order, with the reverse index.
///
/// Labels are arbitrary UTF-8 strings; ids are dense, `0..len()`, in order of
/// first appearance.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Vocabulary {
    labels: Vec<String>,
    index: HashMap<String, u32>,
}

impl Vocabulary {
    /// An empty vocabulary.
    pub fn new() -> Self {
        Self::default()
    }

    /// A vocabulary of these labels, in this order; repeated labels keep their
    /// first id.
    pub fn from_labels<S: AsRef<str>>(labels: impl IntoIterator<Item = S>) -> Self {
        let mut v = Self::new();
        for l in labels {
            v.insert(l.as_ref());
        }
        v
    }

    /// The id of `label`, adding it if it is new.
    pub fn insert(&mut self, label: &str) -> u32 {
        if let Some(&id) = self.index.get(label) {
            return id;
        }
        let id = u32::try_from(self.labels.len()).expect("more than 2^32 object labels");
        self.labels.push(label.to_owned());
        self.index.insert(label.to_owned(), id);
        id
    }

    /// The id of `label`, if known.
    pub fn id(&self, label: &str) -> Option<u32> {
        self.index.get(label).copied()
    }

    /// The ids of the known labels of `labels` (input order, repeats kept)
    /// and the positions in `labels` of those it does not know: the one
    /// label-to-id step of fold-in and scene reasoning.
    pub fn resolve<S: AsRef<str>>(&self, labels: &[S]) -> (Vec<u32>, Vec<usize>) {
        let (mut ids, mut unknown) = (Vec::with_capacity(labels.len()), vec![]);
        for (i, l) in labels.iter().enumerate() {
            match self.id(l.as_ref()) {
                Some(w) => ids.push(w),
                None => unknown.push(i),
            }
        }
        (ids, unknown)
    }

    /// The label of `id`.
    ///
    /// # Panics
    /// If `id >= self.len()`.
    #[track_caller]
    pub fn label(&self, id: u32) -> &str {
        &self.labels[id as usize]
    }

    /// All labels, in id order.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// The number of labels.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// Whether there are no labels.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_dense_and_stable() {
        let mut v = Vocabulary::new();
        assert_eq!(v.insert("cup"), 0);
        assert_eq!(v.insert("plate"), 1);
        assert_eq!(v.insert("cup"), 0);
        assert_eq!(v.id("plate"), Some(1));
        assert_eq!(v.id("fridge"), None);
        assert_eq!(v.label(1), "plate");
        assert_eq!(v.len(), 2);
    }
}
