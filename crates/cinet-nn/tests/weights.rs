//! Weight files: round trips, PyTorch names and shapes, and every refusal.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use cinet_nn::weights::{from_bytes, load, save, to_bytes};
use cinet_nn::{CellKind, Error, Network, NetworkConfig};
use safetensors::tensor::TensorView;
use safetensors::Dtype;

fn net(cell: CellKind, layers: usize) -> Network {
    Network::new(NetworkConfig { cell, layers, hidden: 5, input: 7 }, 1).unwrap()
}

/// A fresh directory for one test, removed when the test ends.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("cinet-nn-weights-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn extra() -> BTreeMap<String, String> {
    [("features", "p_c+p_o"), ("lr", "0.001")].map(|(k, v)| (k.into(), v.into())).into()
}

/// A safetensors file with the given tensors (all F32 zeros of `shape`) and metadata.
fn raw_file(tensors: &[(&str, Vec<usize>)], meta: &[(&str, &str)]) -> Vec<u8> {
    let bufs: Vec<Vec<u8>> =
        tensors.iter().map(|(_, s)| vec![0u8; 4 * s.iter().product::<usize>()]).collect();
    let views = tensors
        .iter()
        .zip(&bufs)
        .map(|((n, s), b)| (n.to_string(), TensorView::new(Dtype::F32, s.clone(), b).unwrap()));
    let meta: HashMap<String, String> =
        meta.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    safetensors::serialize(views, Some(meta)).unwrap()
}

#[test]
fn round_trip_keeps_every_bit_and_the_metadata() {
    let dir = Scratch::new("round-trip");
    for cell in CellKind::ALL {
        for layers in 1..=3 {
            let n = net(cell, layers);
            let path = dir.path(&format!("{cell}{layers}.safetensors"));
            save(&n, &path, &extra()).unwrap();
            let back = load(&path).unwrap();
            assert_eq!(back.network, n);
            assert_eq!(back.metadata, extra());
        }
    }
}

#[test]
fn names_and_shapes_are_pytorchs() {
    let n = net(CellKind::Lstm, 2);
    let bytes = to_bytes(&n, &BTreeMap::new()).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let shape = |name: &str| st.tensor(name).unwrap().shape().to_vec();
    assert_eq!(shape("weight_ih_l0"), [20, 7]);
    assert_eq!(shape("weight_hh_l0"), [20, 5]);
    assert_eq!(shape("bias_ih_l0"), [20]);
    assert_eq!(shape("bias_hh_l1"), [20]);
    assert_eq!(shape("weight_ih_l1"), [20, 5]);
    assert_eq!(shape("head.weight"), [1, 5]);
    assert_eq!(shape("head.bias"), [1]);
    let (_, header) = safetensors::SafeTensors::read_metadata(&bytes).unwrap();
    let meta = header.metadata().clone().unwrap();
    for (k, v) in [
        ("format", "cinet-nn"),
        ("format_version", "1"),
        ("cell", "lstm"),
        ("layers", "2"),
        ("hidden", "5"),
        ("input", "7"),
    ] {
        assert_eq!(meta[k], v, "{k}");
    }
    // Row-major PyTorch layout: weight_ih_l0[r][c] is element r * 7 + c.
    let w = st.tensor("weight_ih_l0").unwrap();
    let second = f32::from_le_bytes(w.data()[4..8].try_into().unwrap());
    assert_eq!(second, n.tensor("weight_ih_l0").unwrap()[1]);
}

fn refuse(bytes: &[u8]) -> Error {
    from_bytes(bytes, Path::new("x.safetensors")).unwrap_err()
}

#[test]
fn refuses_damaged_files() {
    let good = to_bytes(&net(CellKind::Gru, 1), &extra()).unwrap();
    assert!(matches!(refuse(&good[..good.len() - 3]), Error::Damaged { .. }));
    assert!(matches!(refuse(&good[..5]), Error::Damaged { .. }));
    assert!(matches!(refuse(b""), Error::Damaged { .. }));
    let mut flipped = good.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 0x10; // a bit of head.bias
    let err = refuse(&flipped);
    assert!(matches!(err, Error::Damaged { .. }), "{err}");
    assert!(err.to_string().contains("x.safetensors"), "{err}");
    let dir = Scratch::new("damaged");
    let missing = dir.path("does-not-exist.safetensors");
    assert!(matches!(load(&missing), Err(Error::Io { .. })));
}

#[test]
fn refuses_foreign_files_and_other_versions() {
    let shapes = vec![("weight_ih_l0", vec![5, 7])];
    let err = refuse(&raw_file(&shapes, &[]));
    assert!(matches!(err, Error::ForeignFormat { found: None, .. }), "{err}");
    let err = refuse(&raw_file(&shapes, &[("format", "pt")]));
    assert!(matches!(err, Error::ForeignFormat { found: Some(_), .. }), "{err}");
    let err = refuse(&raw_file(&shapes, &[("format", "cinet-nn"), ("format_version", "2")]));
    assert!(matches!(err, Error::FormatVersion { .. }), "{err}");
    let err = refuse(&raw_file(&shapes, &[("format", "cinet-nn"), ("format_version", "1")]));
    assert!(matches!(err, Error::BadMetadata { key: "cell", .. }), "{err}");
}

const META: [(&str, &str); 6] = [
    ("format", "cinet-nn"),
    ("format_version", "1"),
    ("cell", "rnn"),
    ("layers", "1"),
    ("hidden", "5"),
    ("input", "7"),
];

fn rnn_tensors() -> Vec<(&'static str, Vec<usize>)> {
    vec![
        ("weight_ih_l0", vec![5, 7]),
        ("weight_hh_l0", vec![5, 5]),
        ("bias_ih_l0", vec![5]),
        ("bias_hh_l0", vec![5]),
        ("head.weight", vec![1, 5]),
        ("head.bias", vec![1]),
    ]
}

#[test]
fn refuses_wrong_missing_and_unexpected_tensors() {
    let mut t = rnn_tensors();
    t[1].1 = vec![5, 6];
    let err = refuse(&raw_file(&t, &META));
    assert!(matches!(&err, Error::TensorShape { tensor, .. } if tensor == "weight_hh_l0"), "{err}");
    let mut t = rnn_tensors();
    t.remove(5);
    let err = refuse(&raw_file(&t, &META));
    assert!(matches!(&err, Error::MissingTensor { tensor, .. } if tensor == "head.bias"), "{err}");
    let mut t = rnn_tensors();
    t.push(("weight_ih_l1", vec![5, 5]));
    let err = refuse(&raw_file(&t, &META));
    assert!(matches!(&err, Error::UnexpectedTensor { tensor, .. } if tensor == "weight_ih_l1"));
    let mut meta = META;
    meta[3] = ("layers", "4");
    assert!(matches!(refuse(&raw_file(&rnn_tensors(), &meta)), Error::BadMetadata { .. }));
    meta[3] = ("layers", "one");
    assert!(matches!(refuse(&raw_file(&rnn_tensors(), &meta)), Error::BadMetadata { .. }));
}

#[test]
fn refuses_reserved_metadata_keys() {
    let mut bad = extra();
    bad.insert("cell".into(), "gru".into());
    let err = to_bytes(&net(CellKind::Rnn, 1), &bad).unwrap_err();
    assert!(matches!(err, Error::InvalidConfig { .. }), "{err}");
}

/// Issue 14, case 12: the metadata came from a `HashMap`, so identical
/// networks gave files whose bytes differed between runs.
#[test]
fn issue_14_identical_networks_give_identical_bytes() {
    let meta: BTreeMap<String, String> =
        (0..12).map(|i| (format!("key{i}"), format!("value{i}"))).collect();
    let n = net(CellKind::Lstm, 2);
    let first = to_bytes(&n, &meta).unwrap();
    for _ in 0..20 {
        assert_eq!(to_bytes(&n, &meta).unwrap(), first);
    }
    // The header is sorted: keys in order, and the file still loads.
    let len = u64::from_le_bytes(first[..8].try_into().unwrap()) as usize;
    assert_eq!(len % 8, 0);
    let header = std::str::from_utf8(&first[8..8 + len]).unwrap();
    let (a, b) = (header.find("\"key0\"").unwrap(), header.find("\"key1\"").unwrap());
    assert!(a < b, "{header}");
    let back = from_bytes(&first, Path::new("mem")).unwrap();
    assert_eq!(back.network, n);
    assert_eq!(back.metadata, meta);
}

/// Issue 14, case 13: a file of the wrong kind said "header too large";
/// a version or format error printed `Some("2")` or `None`.
#[test]
fn issue_14_a_file_of_the_wrong_kind_says_what_it_is() {
    let say = |bytes: &[u8]| refuse(bytes).to_string();
    assert!(say(b"{\"objects\": [\"cup\"]}\n").contains("it is JSON text"), "{}", say(b"{}"));
    assert!(say(b"CINETDS\0\x01\0\0\0rest").contains("dataset file"));
    assert!(say(b"hello world, not a network\n").contains("does not start as safetensors"));
    let foreign = raw_file(&rnn_tensors(), &[("format", "other")]);
    let e = say(&foreign);
    assert!(e.contains("format \"other\"") && !e.contains("Some("), "{e}");
    let v2 = raw_file(&rnn_tensors(), &[("format", "cinet-nn"), ("format_version", "2")]);
    let e = say(&v2);
    assert!(e.contains("format_version \"2\"") && !e.contains("Some("), "{e}");
    let none = raw_file(&rnn_tensors(), &[("format", "cinet-nn")]);
    assert!(say(&none).contains("no format_version"), "{}", say(&none));
}

/// The bytes `safetensors.torch.save_file(rnn.state_dict() | head, metadata)`
/// writes, built here by hand (not through the safetensors crate): an 8-byte
/// little-endian header length, the JSON header (tensors sorted by name, as
/// `save_file` orders equal dtypes, `__metadata__` with string values only,
/// no `checksum`), padded with spaces to 8 bytes, then the tensors' F32
/// bytes back to back. The Python that writes the same file:
///
/// ```python
/// import torch
/// from safetensors.torch import save_file
/// rnn = torch.nn.LSTM(7, 5, 2, batch_first=True); head = torch.nn.Linear(5, 1)
/// sd = dict(rnn.state_dict()) | {f"head.{k}": v for k, v in head.state_dict().items()}
/// save_file(sd, "net.safetensors", metadata={"format": "cinet-nn", "format_version": "1",
///           "cell": "lstm", "layers": "2", "hidden": "5", "input": "7"})
/// ```
fn pytorch_file(n: &Network, meta: &[(&str, &str)]) -> Vec<u8> {
    let mut specs = n.config().tensors();
    specs.sort_by(|a, b| a.name.cmp(&b.name));
    let mut header = String::from("{\"__metadata__\":{");
    let meta: Vec<String> = meta.iter().map(|(k, v)| format!("\"{k}\":\"{v}\"")).collect();
    header += &meta.join(",");
    header += "}";
    let mut data = Vec::new();
    for s in &specs {
        let start = data.len();
        for x in &n.params()[s.range.clone()] {
            data.extend_from_slice(&x.to_le_bytes());
        }
        let shape: Vec<String> = s.shape.iter().map(|d| d.to_string()).collect();
        header += &format!(
            ",\"{}\":{{\"dtype\":\"F32\",\"shape\":[{}],\"data_offsets\":[{start},{}]}}",
            s.name,
            shape.join(","),
            data.len()
        );
    }
    header += "}";
    while header.len() % 8 != 0 {
        header.push(' ');
    }
    let mut out = (header.len() as u64).to_le_bytes().to_vec();
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&data);
    out
}

#[test]
fn a_file_written_by_pytorch_loads_without_a_checksum() {
    let n = net(CellKind::Lstm, 2);
    let meta = [
        ("format", "cinet-nn"),
        ("format_version", "1"),
        ("cell", "lstm"),
        ("layers", "2"),
        ("hidden", "5"),
        ("input", "7"),
        ("note", "from torch"),
    ];
    let bytes = pytorch_file(&n, &meta);
    let back = from_bytes(&bytes, Path::new("torch.safetensors")).unwrap();
    assert_eq!(back.network, n, "every weight where PyTorch put it");
    assert_eq!(back.metadata, BTreeMap::from([("note".to_owned(), "from torch".to_owned())]));
    // A checksum, where present, is still checked.
    let good = to_bytes(&n, &BTreeMap::new()).unwrap();
    let (_, header) = safetensors::SafeTensors::read_metadata(&good).unwrap();
    let sum = header.metadata().as_ref().unwrap()["checksum"].clone();
    let with_sum = [&meta[..6], &[("checksum", sum.as_str())]].concat();
    assert_eq!(from_bytes(&pytorch_file(&n, &with_sum), Path::new("t")).unwrap().network, n);
    let wrong = [&meta[..6], &[("checksum", "0000000000000000")]].concat();
    let e = from_bytes(&pytorch_file(&n, &wrong), Path::new("t")).unwrap_err();
    assert!(matches!(e, Error::Damaged { .. }) && e.to_string().contains("checksum"), "{e}");
}
