//! A bag network: predicts one item of a set from the others.
//!
//! Owns: [`BagNet`] (one hidden ReLU layer over the mean-scaled bag of items, a softmax
//! over every item the bag lacks), its training ([`BagNet::train`], settings [`BagConfig`];
//! leave-one-out examples from each set, items of the rest dropped at random, Adam with L2
//! decay) and its file ([`BagNet::to_bytes`], [`BagNet::from_bytes`]: safetensors, `format` =
//! `cinet-nn-bag`). Items are ids `0..items`; knows nothing of scenes or labels, which the
//! caller keeps in the file's metadata.
//!
//! The net is one product of the input with `w1` (a sum of the bag's rows), one with `w2`:
//!
//! ```text
//! h = relu(b1 + Σ_{g ∈ bag} w1[g] / √|bag|),   p(o | bag) ∝ exp(b2[o] + h · w2[·, o]), o ∉ bag.
//! ```
//!
//! Training is on one thread and its products split at fixed rows, so the same seed gives the
//! same bits on any machine with the same kernels.

use std::collections::BTreeMap;

use safetensors::{Dtype, SafeTensors};

use crate::error::{Error, Result};
use crate::optim::{Adam, AdamConfig};
use crate::rng::SplitMix64;
use crate::scalar::{gemm_nn, gemm_tn, transpose};
use crate::weights::Bytes;

/// The `format` metadata value of a bag network's file.
pub const BAG_FORMAT: &str = "cinet-nn-bag";
/// The `format_version` this build writes and reads.
pub const BAG_FORMAT_VERSION: &str = "1";
/// The most weights a net may have (8 GiB of f32, before Adam's two copies).
const MAX_PARAMS: usize = 1 << 31;
/// Metadata keys the crate writes itself.
const RESERVED: [&str; 4] = ["format", "format_version", "items", "hidden"];

/// How a [`BagNet`] is shaped and trained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BagConfig {
    /// Hidden units.
    pub hidden: usize,
    /// Passes over the examples (one per item of each set of two or more).
    pub epochs: usize,
    /// Chance that each other item of a set is left out of an example's input (one is
    /// always kept), so the net learns from bags smaller than the sets.
    pub drop: f64,
    /// L2 decay on every parameter, added to the gradient.
    pub weight_decay: f64,
    /// Adam's learning rate.
    pub lr: f64,
    /// Examples a step.
    pub batch: usize,
    /// Seed of the initial weights, the order and the drops.
    pub seed: u64,
}

impl Default for BagConfig {
    /// 1024 hidden units, 20 epochs, drop 0.3, decay 1e-4, lr 1e-3, batch 256, seed 0: the
    /// units and epochs cross-validated on SUN RGB-D's training scenes
    /// (`bench/completer_cv.sh`), the rest as first tried there.
    fn default() -> Self {
        BagConfig {
            hidden: 1024,
            epochs: 20,
            drop: 0.3,
            weight_decay: 1e-4,
            lr: 1e-3,
            batch: 256,
            seed: 0,
        }
    }
}

impl BagConfig {
    fn check(&self) -> Result<()> {
        let bad = |what: String| Err(Error::Bag(what));
        if self.hidden == 0 || self.batch == 0 {
            return bad(
                "a bag network needs at least one hidden unit and one example a step".into()
            );
        }
        if !(0.0..1.0).contains(&self.drop) {
            return bad(format!("drop must be in [0, 1), not {}", self.drop));
        }
        let decay_ok = self.weight_decay >= 0.0 && self.weight_decay.is_finite();
        if !(self.lr > 0.0 && self.lr.is_finite() && decay_ok) {
            return bad("the learning rate must be positive and the decay at least 0".into());
        }
        Ok(())
    }
}

/// A trained bag network over `items` items.
#[derive(Debug, Clone, PartialEq)]
pub struct BagNet {
    items: usize,
    hidden: usize,
    /// `[w1 (items × hidden), b1 (hidden), w2 (hidden × items), b2 (items)]`, flat.
    params: Vec<f32>,
}

impl BagNet {
    fn split(&self) -> (&[f32], &[f32], &[f32], &[f32]) {
        let (v, h) = (self.items, self.hidden);
        let (w1, rest) = self.params.split_at(v * h);
        let (b1, rest) = rest.split_at(h);
        let (w2, b2) = rest.split_at(h * v);
        (w1, b1, w2, b2)
    }

    /// The number of items.
    pub fn items(&self) -> usize {
        self.items
    }

    /// The number of hidden units.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Trains a net over `items` items on `sets` (each a list of ids below `items`, repeats
    /// counted once; sets of fewer than two distinct items teach nothing and are skipped).
    pub fn train(items: usize, sets: &[Vec<u32>], config: &BagConfig) -> Result<BagNet> {
        config.check()?;
        if items == 0 {
            return Err(Error::Bag("a bag network needs at least one item".into()));
        }
        if let Some(&o) = sets.iter().flatten().find(|&&o| o as usize >= items) {
            return Err(Error::Bag(format!("item {o} is not below the {items} items")));
        }
        let (v, h, b) = (items, config.hidden, config.batch);
        let n =
            v.checked_mul(h).and_then(|vh| vh.checked_mul(2)).and_then(|x| x.checked_add(v + h));
        if n.is_none_or(|n| n > MAX_PARAMS) {
            return Err(Error::Bag(format!(
                "{items} items and {h} hidden units make more than {MAX_PARAMS} weights"
            )));
        }
        let mut rng = SplitMix64::new(config.seed);
        // Uniform with the variance of N(0, 0.1²).
        let a = 0.1 * 3f64.sqrt();
        let mut params: Vec<f32> = vec![0.0; 2 * v * h + h + v];
        let (w1, rest) = params.split_at_mut(v * h);
        w1.iter_mut().for_each(|x| *x = rng.symmetric(a) as f32);
        rest[h..h + h * v].iter_mut().for_each(|x| *x = rng.symmetric(a) as f32);
        let mut net = BagNet { items, hidden: h, params };
        let sets: Vec<Vec<u32>> = sets
            .iter()
            .map(|s| {
                // First-seen order: the drops follow it.
                let mut seen = vec![false; items];
                s.iter()
                    .copied()
                    .filter(|&o| !std::mem::replace(&mut seen[o as usize], true))
                    .collect()
            })
            .collect();
        let mut examples: Vec<(u32, u32)> = Vec::new();
        for (i, s) in sets.iter().enumerate() {
            if s.len() >= 2 {
                examples.extend(s.iter().map(|&o| (i as u32, o)));
            }
        }
        let mut adam =
            Adam::<f32>::new(AdamConfig { lr: config.lr, ..Default::default() }, net.params.len());
        let mut grads = vec![0f32; net.params.len()];
        let (mut hid, mut z, mut dh, mut w2t) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut bags: Vec<Vec<u32>> = Vec::new();
        for _ in 0..config.epochs {
            rng.shuffle(&mut examples);
            for chunk in examples.chunks(b) {
                let n = chunk.len();
                bags.clear();
                for &(i, o) in chunk {
                    let rest: Vec<u32> =
                        sets[i as usize].iter().copied().filter(|&g| g != o).collect();
                    let mut keep: Vec<u32> =
                        rest.iter().copied().filter(|_| rng.next_f64() >= config.drop).collect();
                    if keep.is_empty() {
                        keep.push(rest[0]);
                    }
                    bags.push(keep);
                }
                let (w1, b1, w2, b2) = net.split();
                net.hidden_layer(&bags, w1, b1, &mut hid);
                z.clear();
                (0..n).for_each(|_| z.extend_from_slice(b2));
                gemm_nn(n, v, h, &hid, w2, 1.0, &mut z, 1);
                // Softmax over the items the example's set lacks, minus the one-hot target,
                // over n: the gradient of the mean cross-entropy at the logits.
                for (r, &(i, o)) in z.chunks_exact_mut(v).zip(chunk) {
                    for &g in &sets[i as usize] {
                        if g != o {
                            r[g as usize] = f32::NEG_INFINITY;
                        }
                    }
                    softmax(r);
                    r[o as usize] -= 1.0;
                    r.iter_mut().for_each(|x| *x /= n as f32);
                }
                let (gw1, rest) = grads.split_at_mut(v * h);
                let (gb1, rest) = rest.split_at_mut(h);
                let (gw2, gb2) = rest.split_at_mut(h * v);
                gb2.fill(0.0);
                z.chunks_exact(v).for_each(|r| gb2.iter_mut().zip(r).for_each(|(g, x)| *g += x));
                gemm_tn(h, v, n, &hid, &z, 0.0, gw2, 1);
                transpose(h, v, w2, &mut w2t);
                dh.clear();
                dh.resize(n * h, 0.0);
                gemm_nn(n, h, v, &z, &w2t, 0.0, &mut dh, 1);
                dh.iter_mut().zip(&hid).for_each(|(d, &x)| {
                    if x <= 0.0 {
                        *d = 0.0
                    }
                });
                gb1.fill(0.0);
                gw1.fill(0.0);
                for (d, bag) in dh.chunks_exact(h).zip(&bags) {
                    gb1.iter_mut().zip(d).for_each(|(g, x)| *g += x);
                    let scale = 1.0 / (bag.len() as f32).sqrt();
                    for &g in bag {
                        let row = &mut gw1[g as usize * h..][..h];
                        row.iter_mut().zip(d).for_each(|(w, x)| *w += scale * x);
                    }
                }
                let wd = config.weight_decay as f32;
                grads.iter_mut().zip(&net.params).for_each(|(g, p)| *g += wd * p);
                adam.step(&mut net.params, &grads);
            }
        }
        Ok(net)
    }

    /// `out` (rows × hidden) = relu(b1 + Σ_{g ∈ bag} w1\[g\] / √|bag|) for each bag.
    fn hidden_layer(&self, bags: &[Vec<u32>], w1: &[f32], b1: &[f32], out: &mut Vec<f32>) {
        let h = self.hidden;
        out.clear();
        for bag in bags {
            let start = out.len();
            out.extend_from_slice(b1);
            let row = &mut out[start..];
            let scale = 1.0 / (bag.len() as f32).sqrt();
            for &g in bag {
                row.iter_mut().zip(&w1[g as usize * h..][..h]).for_each(|(x, w)| *x += scale * w);
            }
            row.iter_mut().for_each(|x| *x = x.max(0.0));
        }
    }

    /// p(o | bag) for every item: 0 on the bag's items, a softmax over the others. `None`
    /// for an empty bag, or one naming an item not below [`BagNet::items`].
    pub fn p_items(&self, bag: &[u32]) -> Option<Vec<f64>> {
        if bag.is_empty() || bag.iter().any(|&o| o as usize >= self.items) {
            return None;
        }
        let mut distinct = bag.to_vec();
        distinct.sort_unstable();
        distinct.dedup();
        let (w1, b1, w2, b2) = self.split();
        let mut hid = Vec::new();
        self.hidden_layer(std::slice::from_ref(&distinct), w1, b1, &mut hid);
        // One row: dot products in a fixed order, the same bits whatever the CPU's kernels.
        let mut z: Vec<f32> = b2.to_vec();
        for (x, row) in hid.iter().zip(w2.chunks_exact(self.items)) {
            if *x != 0.0 {
                z.iter_mut().zip(row).for_each(|(z, w)| *z += x * w);
            }
        }
        distinct.iter().for_each(|&g| z[g as usize] = f32::NEG_INFINITY);
        softmax(&mut z);
        Some(z.into_iter().map(f64::from).collect())
    }

    /// The file: safetensors with `w1` `[items, hidden]`, `b1`, `w2` `[hidden, items]`,
    /// `b2`, and metadata `format`, `format_version`, `items`, `hidden` and the caller's
    /// entries.
    pub fn to_bytes(&self, metadata: &BTreeMap<String, String>) -> Result<Vec<u8>> {
        if let Some(k) = metadata.keys().find(|k| RESERVED.contains(&k.as_str())) {
            return Err(Error::Bag(format!("metadata key {k:?} is the crate's own")));
        }
        let (w1, b1, w2, b2) = self.split();
        let (v, h) = (self.items, self.hidden);
        let tensors = [
            ("w1", vec![v, h], w1),
            ("b1", vec![h], b1),
            ("w2", vec![h, v], w2),
            ("b2", vec![v], b2),
        ];
        let views: Vec<(&str, Bytes)> = tensors
            .iter()
            .map(|(name, shape, data)| {
                let data = data.iter().flat_map(|x| x.to_le_bytes()).collect();
                (*name, Bytes { shape: shape.clone(), data })
            })
            .collect();
        let mut meta: std::collections::HashMap<String, String> =
            metadata.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
        meta.insert("format".into(), BAG_FORMAT.into());
        meta.insert("format_version".into(), BAG_FORMAT_VERSION.into());
        meta.insert("items".into(), v.to_string());
        meta.insert("hidden".into(), h.to_string());
        safetensors::serialize(views.iter().map(|(n, t)| (*n, t)), Some(meta))
            .map_err(|e| Error::Bag(format!("writing a bag network: {e}")))
    }

    /// Reads [`BagNet::to_bytes`]'s file: the net and the caller's metadata entries.
    pub fn from_bytes(bytes: &[u8]) -> Result<(BagNet, BTreeMap<String, String>)> {
        let bad = |what: String| Error::Bag(what);
        let (_, header) = SafeTensors::read_metadata(bytes)
            .map_err(|e| bad(format!("not a safetensors file: {e}")))?;
        let meta = header.metadata().clone().unwrap_or_default();
        let get = |k: &str| meta.get(k).ok_or_else(|| bad(format!("no {k:?} in the metadata")));
        if get("format")? != BAG_FORMAT {
            return Err(bad(format!("format {:?}, not {BAG_FORMAT:?}", get("format")?)));
        }
        if get("format_version")? != BAG_FORMAT_VERSION {
            return Err(bad(format!(
                "format version {}; this build reads {BAG_FORMAT_VERSION}",
                get("format_version")?
            )));
        }
        let number = |k: &str| -> Result<usize> {
            get(k)?
                .parse()
                .ok()
                .filter(|&n: &usize| n > 0)
                .ok_or_else(|| bad(format!("{k} is not a positive count")))
        };
        let (v, h) = (number("items")?, number("hidden")?);
        let st = SafeTensors::deserialize(bytes)
            .map_err(|e| bad(format!("not a safetensors file: {e}")))?;
        // Sized by the tensors read (the file's bytes), never by the metadata's counts alone.
        let mut params = Vec::new();
        for (name, shape) in
            [("w1", vec![v, h]), ("b1", vec![h]), ("w2", vec![h, v]), ("b2", vec![v])]
        {
            let t = st.tensor(name).map_err(|_| bad(format!("no tensor {name:?}")))?;
            if t.dtype() != Dtype::F32 || t.shape() != shape.as_slice() {
                return Err(bad(format!(
                    "tensor {name:?} is {:?} {:?}, not F32 {shape:?}",
                    t.dtype(),
                    t.shape()
                )));
            }
            params.extend(
                t.data().chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
        }
        if params.iter().any(|x| !x.is_finite()) {
            return Err(bad("a weight is not finite".into()));
        }
        let callers = meta.into_iter().filter(|(k, _)| !RESERVED.contains(&k.as_str())).collect();
        Ok((BagNet { items: v, hidden: h, params }, callers))
    }
}

/// In place: exp(x - max) normalised; -inf entries become 0.
fn softmax(x: &mut [f32]) {
    let m = x.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    x.iter_mut().for_each(|v| {
        *v = (*v - m).exp();
        sum += *v;
    });
    x.iter_mut().for_each(|v| *v /= sum);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four groups of six items; each set is four or five items of one group.
    fn groups(n: usize, seed: u64) -> Vec<Vec<u32>> {
        let mut rng = SplitMix64::new(seed);
        (0..n)
            .map(|_| {
                let g = rng.below(4) as u32;
                let mut items: Vec<u32> = (0..6).map(|j| g * 6 + j).collect();
                rng.shuffle(&mut items);
                items.truncate(4 + rng.below(2));
                items
            })
            .collect()
    }

    fn small() -> BagConfig {
        BagConfig { hidden: 16, epochs: 30, batch: 32, lr: 1e-2, ..Default::default() }
    }

    #[test]
    fn learns_which_group_a_bag_is_from_and_never_answers_the_bag() {
        let net = BagNet::train(24, &groups(400, 1), &small()).unwrap();
        for g in 0..4u32 {
            let bag = [g * 6, g * 6 + 1, g * 6 + 2];
            let p = net.p_items(&bag).unwrap();
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-5);
            bag.iter().for_each(|&o| assert_eq!(p[o as usize], 0.0));
            let own: f64 = (3..6).map(|j| p[(g * 6 + j) as usize]).sum();
            assert!(own > 0.9, "group {g}: {own}");
        }
        assert_eq!(net.p_items(&[]), None);
        assert_eq!(net.p_items(&[24]), None);
    }

    #[test]
    fn same_seed_same_net_and_the_file_round_trips() {
        let sets = groups(100, 2);
        let cfg = BagConfig { epochs: 2, ..small() };
        let a = BagNet::train(24, &sets, &cfg).unwrap();
        assert_eq!(a, BagNet::train(24, &sets, &cfg).unwrap());
        assert_ne!(a, BagNet::train(24, &sets, &BagConfig { seed: 1, ..cfg }).unwrap());
        let meta = BTreeMap::from([("objects".to_string(), "[]".to_string())]);
        let bytes = a.to_bytes(&meta).unwrap();
        assert_eq!(BagNet::from_bytes(&bytes).unwrap(), (a.clone(), meta));
        let reserved = BTreeMap::from([("items".to_string(), "3".to_string())]);
        assert!(a.to_bytes(&reserved).is_err());
        assert!(BagNet::from_bytes(b"not a file").is_err());
        assert!(BagNet::from_bytes(&bytes[..bytes.len() - 4]).is_err());
    }

    #[test]
    fn bad_settings_and_items_are_errors() {
        let sets = vec![vec![0, 1, 5]];
        assert!(BagNet::train(3, &sets, &small()).is_err());
        // Repeats count once: a set of one item twice teaches nothing, and does not fail.
        assert!(BagNet::train(6, &[vec![3, 3], vec![1, 2, 2]], &small()).is_ok());
        assert!(BagNet::train(0, &[], &small()).is_err());
        assert!(BagNet::train(6, &sets, &BagConfig { drop: 1.0, ..small() }).is_err());
        assert!(BagNet::train(6, &sets, &BagConfig { hidden: 0, ..small() }).is_err());
        let huge = BagConfig { hidden: usize::MAX / 4, ..small() };
        assert!(BagNet::train(6, &sets, &huge).unwrap_err().to_string().contains("weights"));
    }
}
