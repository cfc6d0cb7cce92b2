//! A trained increment network: a `cinet-nn` network plus the input design
//! and object slots it was trained on, kept together in the weights file's
//! metadata so a network can never be fed features of another design.

use std::collections::BTreeMap;
use std::path::Path;

use cinet_nn::Network;

use crate::error::{Error, Result};
use crate::features::{ContextSummary, Design};

/// A network that answers "add a context?" for a fitted model.
#[derive(Debug, Clone)]
pub struct IncrementNet {
    network: Network,
    design: Design,
    slots: usize,
    metadata: BTreeMap<String, String>,
}

impl IncrementNet {
    /// A network that reads `design` over `slots` object slots, with the
    /// training's `metadata` (parameters, scores) kept beside it.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] if the network's input width is not the design's.
    pub fn new(
        network: Network,
        design: Design,
        slots: usize,
        metadata: BTreeMap<String, String>,
    ) -> Result<IncrementNet> {
        let width = design.width(slots);
        if network.config().input != width {
            let reason = format!("design {} with {slots} slots needs {width}", design.name());
            return Err(Error::param("input width", network.config().input, reason));
        }
        Ok(IncrementNet { network, design, slots, metadata })
    }

    /// The recurrent classifier.
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// The input design it reads.
    pub fn design(&self) -> Design {
        self.design
    }

    /// Object slots of the p(c|o) / p(o|c) designs.
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Everything else recorded at training (parameters, scores).
    pub fn metadata(&self) -> &BTreeMap<String, String> {
        &self.metadata
    }

    /// The token updates each fit of its training worlds was given
    /// ([`crate::dataset::DatasetParams::budget`]), read from the training
    /// metadata; `None` for a network trained on fits of fixed sweeps. A
    /// network reads fits like those it was trained on: `estimate` grows the
    /// model it decides on with this budget (`run`'s online loop keeps the
    /// model's own sweeps).
    pub fn fit_budget(&self) -> Option<usize> {
        let params = self.metadata.get("cinet.dataset_params")?;
        let params: serde_json::Value = serde_json::from_str(params).ok()?;
        params.get("budget")?.as_u64().map(|b| b as usize)
    }

    /// p(add a context) for a model summarised as `summary`.
    pub fn p_increment(&self, summary: &ContextSummary) -> f32 {
        self.network
            .predict_one(&summary.features(self.design))
            .expect("the design fixes the input width")
    }

    /// Writes the weights file (safetensors, PyTorch tensor names).
    pub fn save(&self, path: &Path) -> Result<()> {
        Ok(cinet_nn::weights::save(&self.network, path, &self.full_metadata())?)
    }

    fn full_metadata(&self) -> BTreeMap<String, String> {
        let mut m = self.metadata.clone();
        m.insert("cinet.design".into(), self.design.name().into());
        m.insert("cinet.slots".into(), self.slots.to_string());
        m
    }

    /// Reads a weights file written by [`IncrementNet::save`].
    pub fn load(path: &Path) -> Result<IncrementNet> {
        let c = cinet_nn::weights::load(path)?;
        Self::from_checkpoint(c).map_err(|e| e.in_file(path))
    }

    /// Parses the bytes of a weights file (`name` is used in messages).
    pub fn from_bytes(bytes: &[u8], name: &str) -> Result<IncrementNet> {
        let c = cinet_nn::weights::from_bytes(bytes, Path::new(name))?;
        Self::from_checkpoint(c).map_err(|e| e.in_file(Path::new(name)))
    }

    fn from_checkpoint(c: cinet_nn::weights::Checkpoint) -> Result<IncrementNet> {
        let what = "increment network";
        let mut metadata = c.metadata;
        let design = metadata.remove("cinet.design").ok_or_else(|| {
            Error::wrong_kind(what, "a network without cinet.design in its metadata")
        })?;
        let design = Design::from_name(&design)
            .ok_or_else(|| Error::damaged(what, format!("unknown input design {design:?}")))?;
        let slots: usize = metadata
            .remove("cinet.slots")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| Error::damaged(what, "no valid cinet.slots in the metadata"))?;
        if c.network.config().input != design.width(slots) {
            let problem = format!(
                "input width {} does not fit design {} with {slots} slots",
                c.network.config().input,
                design.name()
            );
            return Err(Error::damaged(what, problem));
        }
        Ok(IncrementNet { network: c.network, design, slots, metadata })
    }
}

/// The network that ships inside cinet (`assets/default-net.safetensors`),
/// used where no network file is given. How it was made and chosen is in
/// the README.
pub fn default_net() -> IncrementNet {
    static BYTES: &[u8] = include_bytes!("../assets/default-net.safetensors");
    IncrementNet::from_bytes(BYTES, "the default network").expect("the shipped network is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_network_loads_and_round_trips() {
        let net = default_net();
        let dir = std::env::temp_dir().join(format!("cinet-net-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("n.safetensors");
        net.save(&path).unwrap();
        let back = IncrementNet::load(&path).unwrap();
        assert_eq!(back.design, net.design);
        assert_eq!(back.network.params(), net.network.params());
        // A network file that is not a cinet increment network is refused.
        let plain =
            cinet_nn::Network::new(cinet_nn::NetworkConfig { input: 5, ..Default::default() }, 1)
                .unwrap();
        cinet_nn::weights::save(&plain, &path, &BTreeMap::new()).unwrap();
        let e = IncrementNet::load(&path).unwrap_err().to_string();
        assert!(e.contains("not a cinet increment network"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_network_knows_the_fit_budget_of_its_training_worlds() {
        let d = default_net();
        assert_eq!(d.fit_budget(), None);
        let with = |params: &str| {
            let meta = BTreeMap::from([("cinet.dataset_params".to_owned(), params.to_owned())]);
            IncrementNet::new(d.network().clone(), d.design(), d.slots(), meta).unwrap()
        };
        let budgeted = crate::dataset::DatasetParams {
            budget: Some(10_000_000),
            ..crate::dataset::DatasetParams::default()
        };
        assert_eq!(with(&serde_json::to_string(&budgeted).unwrap()).fit_budget(), Some(10_000_000));
        let plain = serde_json::to_string(&crate::dataset::DatasetParams::default()).unwrap();
        assert_eq!(with(&plain).fit_budget(), None);
    }
}
