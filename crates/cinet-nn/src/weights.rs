//! Weight files: safetensors with PyTorch's tensor names and layout.
//!
//! Owns: [`save`], [`load`], [`to_bytes`], [`from_bytes`] and [`Checkpoint`]. Tensors are F32,
//! named and shaped as `torch.nn.{RNN,GRU,LSTM}` (`weight_ih_l0` `[G·H, I]`, ...) plus
//! `head.weight` `[1, H]`, `head.bias` `[1]`. Metadata: `format` = `cinet-nn`,
//! `format_version` = `1`, `cell`, `layers`, `hidden`, `input`, `checksum` (FNV-1a 64 of the
//! tensor bytes, in tensor order) and the caller's own string entries. The checksum is
//! checked where present and optional on load, so a file written by PyTorch (below) loads.
//! Does not own: what the caller's entries mean.
//!
//! Loading in PyTorch (the `head.` entries are a `torch.nn.Linear(hidden, 1)`):
//!
//! ```python
//! import torch
//! from safetensors import safe_open
//! with safe_open("net.safetensors", "pt") as f:
//!     meta = f.metadata()
//!     sd = {k: f.get_tensor(k) for k in f.keys()}
//! Cell = {"rnn": torch.nn.RNN, "gru": torch.nn.GRU, "lstm": torch.nn.LSTM}[meta["cell"]]
//! rnn = Cell(int(meta["input"]), int(meta["hidden"]), int(meta["layers"]), batch_first=True)
//! rnn.load_state_dict({k: v for k, v in sd.items() if not k.startswith("head.")})
//! head = torch.nn.Linear(int(meta["hidden"]), 1)
//! head.load_state_dict({"weight": sd["head.weight"], "bias": sd["head.bias"]})
//! # x: [batch, len, input]; with lengths, read out[b, len_b - 1] (or pack the batch)
//! out, _ = rnn(x)
//! p = torch.sigmoid(head(out[:, -1]))
//! ```

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use safetensors::{Dtype, SafeTensors, View};

use crate::cell::CellKind;
use crate::error::{Error, Result};
use crate::network::{Network, NetworkConfig};

/// The `format` metadata value of every cinet-nn file.
pub const FORMAT: &str = "cinet-nn";
/// The `format_version` this build writes and reads.
pub const FORMAT_VERSION: &str = "1";
/// Metadata keys the crate writes itself; callers' entries may not use them.
pub const RESERVED_KEYS: [&str; 7] =
    ["format", "format_version", "cell", "layers", "hidden", "input", "checksum"];

/// A network with the caller's metadata, as stored in a weight file.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// The network.
    pub network: Network,
    /// The caller's metadata entries (reserved keys removed).
    pub metadata: BTreeMap<String, String>,
}

/// One tensor's little-endian F32 bytes, as a safetensors view (also [`crate::bag`]'s).
pub(crate) struct Bytes {
    pub(crate) shape: Vec<usize>,
    pub(crate) data: Vec<u8>,
}

impl View for &Bytes {
    fn dtype(&self) -> Dtype {
        Dtype::F32
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> std::borrow::Cow<'_, [u8]> {
        std::borrow::Cow::Borrowed(&self.data)
    }
    fn data_len(&self) -> usize {
        self.data.len()
    }
}

/// FNV-1a 64 over byte chunks, printed as 16 hex digits.
fn checksum<'a>(chunks: impl Iterator<Item = &'a [u8]>) -> String {
    format!("{:016x}", cinet_bits::fnv1a(chunks.flatten()))
}

/// Serialises `net` with the caller's `extra` metadata.
pub fn to_bytes(net: &Network, extra: &BTreeMap<String, String>) -> Result<Vec<u8>> {
    if let Some(k) = extra.keys().find(|k| RESERVED_KEYS.contains(&k.as_str())) {
        let expected = "a key other than the reserved ones";
        return Err(Error::InvalidConfig { field: "metadata key", value: k.clone(), expected });
    }
    let tensors: Vec<(String, Bytes)> = net
        .tensors()
        .iter()
        .map(|t| {
            let data = net.params()[t.range.clone()].iter().flat_map(|x| x.to_le_bytes()).collect();
            (t.name.clone(), Bytes { shape: t.shape.clone(), data })
        })
        .collect();
    let c = net.config();
    let mut meta: HashMap<String, String> = extra.clone().into_iter().collect();
    for (k, v) in [
        ("format", FORMAT.to_string()),
        ("format_version", FORMAT_VERSION.to_string()),
        ("cell", c.cell.name().to_string()),
        ("layers", c.layers.to_string()),
        ("hidden", c.hidden.to_string()),
        ("input", c.input.to_string()),
        ("checksum", checksum(tensors.iter().map(|(_, b)| &b.data[..]))),
    ] {
        meta.insert(k.to_string(), v);
    }
    let bytes = safetensors::serialize(tensors.iter().map(|(n, b)| (n.as_str(), b)), Some(meta))
        .map_err(|e| Error::Damaged { path: PathBuf::from("<memory>"), reason: e.to_string() })?;
    Ok(canonical_header(bytes))
}

/// The same safetensors file with its JSON header's keys sorted (the
/// tensors' and the metadata's): safetensors writes the metadata from a
/// `HashMap`, whose order changes from run to run, and one network must
/// always give the same bytes. Data offsets are relative to the data, so
/// only the header changes; it is padded with spaces to 8 bytes as
/// safetensors pads it.
fn canonical_header(bytes: Vec<u8>) -> Vec<u8> {
    type Sorted = BTreeMap<String, serde_json::Value>;
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
    let mut header: Sorted =
        serde_json::from_slice(&bytes[8..8 + n]).expect("safetensors writes a JSON object");
    if let Some(meta) = header.get_mut("__metadata__") {
        let sorted: Sorted = serde_json::from_value(meta.take()).expect("metadata is an object");
        *meta = serde_json::to_value(sorted).expect("strings serialise");
    }
    let mut text = serde_json::to_vec(&header).expect("JSON values serialise");
    text.resize(text.len().next_multiple_of(8), b' ');
    let mut out = Vec::with_capacity(8 + text.len() + bytes.len() - 8 - n);
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(&text);
    out.extend_from_slice(&bytes[8 + n..]);
    out
}

/// Writes `net` and `extra` to `path`.
pub fn save(net: &Network, path: &Path, extra: &BTreeMap<String, String>) -> Result<()> {
    let bytes = to_bytes(net, extra)?;
    cinet_bits::save::write_bytes_atomic(path, &bytes)
        .map_err(|source| Error::Io { path: path.into(), error: source })
}

/// Reads a network from `path`, refusing damaged, foreign, other-version or misshapen files.
pub fn load(path: &Path) -> Result<Checkpoint> {
    let bytes =
        std::fs::read(path).map_err(|source| Error::Io { path: path.into(), error: source })?;
    from_bytes(&bytes, path)
}

/// Parses a weight file's bytes; `origin` names the file in errors.
pub fn from_bytes(bytes: &[u8], origin: &Path) -> Result<Checkpoint> {
    let path = || origin.to_path_buf();
    let damaged =
        |e: safetensors::SafeTensorError| Error::Damaged { path: path(), reason: e.to_string() };
    if let Some(found) = not_safetensors(bytes) {
        return Err(Error::NotSafetensors { path: path(), found });
    }
    let (_, header) = SafeTensors::read_metadata(bytes).map_err(damaged)?;
    let st = SafeTensors::deserialize(bytes).map_err(damaged)?;
    let meta = header.metadata().clone().unwrap_or_default();
    let config = read_config(&meta, origin)?;
    let mut params = Vec::new();
    let mut raw: Vec<&[u8]> = Vec::new();
    for spec in config.tensors() {
        let view = st
            .tensor(&spec.name)
            .map_err(|_| Error::MissingTensor { path: path(), tensor: spec.name.clone() })?;
        if view.dtype() != Dtype::F32 || view.shape() != spec.shape {
            let found = format!("{:?} {:?}", view.dtype(), view.shape());
            let (tensor, expected) = (spec.name.clone(), spec.shape.clone());
            return Err(Error::TensorShape { path: path(), tensor, expected, found });
        }
        raw.push(view.data());
        let le = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        params.extend(view.data().chunks_exact(4).map(le));
    }
    let known: Vec<String> = config.tensors().into_iter().map(|t| t.name).collect();
    if let Some(extra) = st.names().into_iter().find(|n| !known.iter().any(|k| k == n)) {
        return Err(Error::UnexpectedTensor { path: path(), tensor: extra.to_string() });
    }
    // A file written elsewhere (PyTorch's `safetensors.torch.save_file`)
    // has no checksum: safetensors' own header and length checks stand.
    if let Some(stored) = meta.get("checksum") {
        let sum = checksum(raw.into_iter());
        if *stored != sum {
            let reason = format!("checksum {stored:?} does not match the tensors ({sum})");
            return Err(Error::Damaged { path: path(), reason });
        }
    }
    let network = Network::from_params(config, params).map_err(|e| Error::BadMetadata {
        path: path(),
        key: "config",
        problem: e.to_string(),
    })?;
    let metadata = meta.into_iter().filter(|(k, _)| !RESERVED_KEYS.contains(&k.as_str())).collect();
    Ok(Checkpoint { network, metadata })
}

/// What a file that cannot be safetensors looks like (`None` if it may be
/// one): a safetensors file starts with its header's length, then the JSON header.
fn not_safetensors(bytes: &[u8]) -> Option<String> {
    if bytes.first() == Some(&b'{') {
        return Some("it is JSON text: a model file? those go to --model or --resume".into());
    }
    if bytes.starts_with(b"CINETDS") {
        return Some("it is a dataset file: those go to --dataset".into());
    }
    // Too short or cut inside the header: a damaged file, which safetensors reports.
    if bytes.len() <= 8 || bytes[8] == b'{' {
        return None;
    }
    Some("it does not start as safetensors does (a header length, then a JSON header)".into())
}

/// Checks `format` and `format_version`, then reads the network's shape from the metadata.
fn read_config(meta: &HashMap<String, String>, origin: &Path) -> Result<NetworkConfig> {
    let path = origin.to_path_buf();
    if meta.get("format").map(String::as_str) != Some(FORMAT) {
        return Err(Error::ForeignFormat { path, found: meta.get("format").cloned() });
    }
    let version = meta.get("format_version");
    if version.map(String::as_str) != Some(FORMAT_VERSION) {
        let found = version.cloned();
        return Err(Error::FormatVersion { path, found, expected: FORMAT_VERSION });
    }
    let get = |key: &'static str| {
        let v = meta.get(key).ok_or_else(|| Error::BadMetadata {
            path: path.clone(),
            key,
            problem: "missing".into(),
        })?;
        Ok::<_, Error>((key, v))
    };
    let bad = |key, problem: String| Error::BadMetadata { path: path.clone(), key, problem };
    let (key, cell) = get("cell")?;
    let cell: CellKind = cell.parse().map_err(|e: Error| bad(key, e.to_string()))?;
    let num = |key| {
        let (key, v) = get(key)?;
        v.parse::<usize>().map_err(|e| bad(key, format!("{v:?}: {e}")))
    };
    let (layers, hidden, input) = (num("layers")?, num("hidden")?, num("input")?);
    let config = NetworkConfig { cell, layers, hidden, input };
    config.check().map_err(|e| bad("layers/hidden/input", e.to_string()))?;
    Ok(config)
}
