//! Scene completion: a network trained on the scenes a model learned from to name the
//! object a scene lacks, as a third answer about objects beside the contexts' and the
//! memory's. Owns training it from a model, its file (the objects it knows by label) and its
//! answer over a model's vocabulary; the network is [`cinet_nn::BagNet`], mixing is
//! [`super::Ensemble::with_completer`]'s. Not for theta or `infer`: it has no contexts.
//!
//! Why: the contexts and the memory are counts of what was seen together; a network trained
//! to predict each object of a scene from the rest of it learns which objects tell which. On
//! SUN RGB-D's training split (five folds, 5,217 held-out queries, `bench/completer_cv.sh`) a
//! K = 21 model with 200 remembered scenes puts the removed object in the top 5 in 0.445 of
//! queries and names a uniformly drawn intruder in 0.757; with the default completer mixed in
//! at [`DEFAULT_SHARE`], 0.465 and 0.775.

use std::collections::BTreeMap;
use std::path::Path;

use cinet_lda::{LdaModel, Vocabulary};
use cinet_nn::{BagConfig, BagNet};

use super::distinct;
use crate::error::{Error, Result};

/// The completer's share of a mixed answer; the contexts and the memory, mixed as
/// [`super::Ensemble::with_memory`] mixes them, have the rest. Chosen by five-fold
/// cross-validation on SUN RGB-D's training scenes (`bench/completion_cv.sh`).
pub const DEFAULT_SHARE: f64 = 0.35;

/// The metadata key of the network file that lists its objects (a JSON array of labels,
/// in item order).
const OBJECTS_KEY: &str = "objects";

/// A completer and the objects it knows, by label.
#[derive(Debug, Clone, PartialEq)]
pub struct Completer {
    net: BagNet,
    objects: Vec<String>,
}

impl Completer {
    /// Trains a network on the scenes `model` holds, over its vocabulary.
    pub fn train(model: &LdaModel, config: &BagConfig) -> Result<Self> {
        let scenes: Vec<Vec<u32>> =
            (0..model.scenes()).map(|d| distinct(model.scene_objects(d))).collect();
        let objects = model.vocabulary().labels().to_vec();
        let net = BagNet::train(objects.len(), &scenes, config)?;
        Ok(Completer { net, objects })
    }

    /// The objects the network knows, in its item order.
    pub fn objects(&self) -> &[String] {
        &self.objects
    }

    /// The network.
    pub fn net(&self) -> &BagNet {
        &self.net
    }

    /// Writes the network file (safetensors, `format` `cinet-nn-bag`, the objects under
    /// `objects`).
    pub fn save(&self, path: &Path) -> Result<()> {
        let list = serde_json::to_string(&self.objects).expect("labels are JSON strings");
        let meta = BTreeMap::from([(OBJECTS_KEY.to_string(), list)]);
        let bytes = self.net.to_bytes(&meta)?;
        std::fs::write(path, bytes).map_err(|e| Error::io(path, e))
    }

    /// Reads [`Completer::save`]'s file.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        if bytes.trim_ascii_start().starts_with(b"{") {
            let found = "it is JSON: a model or scenes? `cinet train-completer` writes completers";
            return Err(Error::wrong_kind("completer", found).in_file(path));
        }
        let in_file = |problem: String| Error::damaged("completer", problem).in_file(path);
        let (net, meta) = BagNet::from_bytes(&bytes).map_err(|e| in_file(e.to_string()))?;
        let objects: Vec<String> = meta
            .get(OBJECTS_KEY)
            .and_then(|s| serde_json::from_str(s).ok())
            .ok_or_else(|| in_file(format!("no {OBJECTS_KEY:?} list of labels in the metadata")))?;
        if objects.len() != net.items() {
            return Err(in_file(format!(
                "{} labels for a network of {} objects",
                objects.len(),
                net.items()
            )));
        }
        Ok(Completer { net, objects })
    }

    /// The network's objects as ids of `vocabulary` (`None` for one it lacks), so that
    /// [`Aligned::p_objects`] can answer over a model that knows other objects too.
    pub fn align(self, vocabulary: &Vocabulary) -> Aligned {
        let mut to_net = vec![None; vocabulary.len()];
        for (i, label) in self.objects.iter().enumerate() {
            if let Some(id) = vocabulary.id(label) {
                to_net[id as usize] = Some(i as u32);
            }
        }
        Aligned { completer: self, to_net }
    }
}

/// A [`Completer`] read over one model's vocabulary.
#[derive(Debug, Clone, PartialEq)]
pub struct Aligned {
    completer: Completer,
    /// For each id of the model's vocabulary, the network's item.
    to_net: Vec<Option<u32>>,
}

impl Aligned {
    /// p(o | ids) over the model's vocabulary: the network's answer on the objects of `ids`
    /// it knows, renormalised over the objects both know (0 for the others and for those of
    /// `ids`). `None` where it knows none of `ids`.
    pub fn p_objects(&self, ids: &[u32]) -> Option<Vec<f64>> {
        let bag: Vec<u32> =
            ids.iter().filter_map(|&o| self.to_net.get(o as usize).copied().flatten()).collect();
        let p = self.completer.net.p_items(&bag)?;
        let mut out: Vec<f64> =
            self.to_net.iter().map(|i| i.map_or(0.0, |i| p[i as usize])).collect();
        let sum: f64 = out.iter().sum();
        if sum <= 0.0 {
            return None;
        }
        out.iter_mut().for_each(|x| *x /= sum);
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{test_world, Ensemble, FoldInMethod, Reasoner};
    use super::*;

    fn small() -> BagConfig {
        BagConfig { hidden: 32, epochs: 20, batch: 32, lr: 1e-2, ..Default::default() }
    }

    #[test]
    fn completer_tells_what_too_few_contexts_cannot_and_share_zero_changes_nothing() {
        // Four well-separated contexts, fitted with one: the contexts alone answer every
        // scene with the objects popular overall; a completer trained on the same scenes
        // names each scene's own.
        let (_, one) = test_world::four_and_one(32);
        let completer = Completer::train(&one, &small()).unwrap();
        assert_eq!(completer.objects(), one.vocabulary().labels());
        let alone = Ensemble::of(Reasoner::new(&one, FoldInMethod::FixedPoint));
        let aligned = || completer.clone().align(one.vocabulary());
        let none = alone.clone().with_completer(aligned(), 0.0);
        let mixed = alone.clone().with_completer(aligned(), 0.5);
        let (hits_alone, hits_mixed) = test_world::own_context_hits(&alone, &none, &mixed);
        assert_eq!(hits_mixed, 16, "the completer names each scene's own missing objects");
        assert!(hits_alone <= 8, "one context cannot: {hits_alone} of 16");
    }

    #[test]
    fn the_file_round_trips_and_answers_over_another_vocabulary() {
        let (_, model) = test_world::world_and_model(4, 33);
        let completer = Completer::train(&model, &BagConfig { epochs: 2, ..small() }).unwrap();
        let dir = std::env::temp_dir().join(format!("cinet-completer-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("c.safetensors");
        completer.save(&path).unwrap();
        assert_eq!(Completer::load(&path).unwrap(), completer);
        // A model that knows two of its objects and one it never saw.
        let mut vocabulary = Vocabulary::new();
        let (a, b) = (test_world::label(0, 0), test_world::label(0, 1));
        for l in [a.as_str(), "zebra", b.as_str()] {
            vocabulary.insert(l);
        }
        let aligned = completer.clone().align(&vocabulary);
        let p = aligned.p_objects(&[0]).unwrap();
        assert_eq!(p, vec![0.0, 0.0, 1.0], "only b is left to name");
        assert_eq!(aligned.p_objects(&[1]), None, "the completer knows nothing of zebra");
        // Not a completer file: the error names the file.
        let bad = dir.join("bad.safetensors");
        std::fs::write(&bad, b"{}").unwrap();
        let e = Completer::load(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.safetensors"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
