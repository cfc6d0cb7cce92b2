//! The dataset file: a magic tag, a format version, a JSON header with the
//! build parameters, then the pairs in little-endian binary, then an FNV-1a
//! checksum of everything before it. A file of another version, a foreign
//! file, or a damaged one is refused with a message, never half-read.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Dataset, DatasetParams, Pair, Split};
use crate::error::{Error, Result};
use crate::features::{ContextSummary, SummaryParts, STATS};

const MAGIC: &[u8; 8] = b"CINETDS\0";
const WHAT: &str = "dataset";
/// The dataset format version this build reads and writes.
pub const DATASET_FORMAT_VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Header {
    params: DatasetParams,
    shard: (usize, usize),
    pairs: usize,
}

/// The dataset as the bytes of a dataset file.
pub fn to_bytes(d: &Dataset) -> Vec<u8> {
    let mut b = Vec::new();
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&DATASET_FORMAT_VERSION.to_le_bytes());
    let header = serde_json::to_vec(&Header {
        params: d.params.clone(),
        shard: d.shard,
        pairs: d.pairs.len(),
    })
    .expect("a header always serialises");
    b.extend_from_slice(&(header.len() as u32).to_le_bytes());
    b.extend_from_slice(&header);
    for p in &d.pairs {
        put_pair(&mut b, p);
    }
    let sum = cinet_bits::fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

fn put_pair(b: &mut Vec<u8>, p: &Pair) {
    let s = p.summary.parts();
    let u32s =
        |b: &mut Vec<u8>, xs: &[u32]| xs.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
    u32s(b, &[p.world, p.k as u32, p.k0 as u32, split_code(p.split)]);
    u32s(
        b,
        &[
            s.contexts as u32,
            s.slots as u32,
            s.beta.to_bits(),
            s.vocabulary as u32,
            s.seen.len() as u32,
        ],
    );
    u32s(b, &s.seen);
    u32s(b, &s.counts);
    u32s(b, &s.totals);
    s.stats.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()));
}

fn split_code(s: Split) -> u32 {
    match s {
        Split::Train => 0,
        Split::Validation => 1,
        Split::Test => 2,
    }
}

/// Writes a dataset file.
pub fn save(d: &Dataset, path: &Path) -> Result<()> {
    cinet_bits::save::write_bytes_atomic(path, &to_bytes(d)).map_err(|e| Error::io(path, e))
}

/// Reads a dataset file.
pub fn load(path: &Path) -> Result<Dataset> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    from_bytes(&bytes).map_err(|e| e.in_file(path))
}

/// Parses the bytes of a dataset file.
///
/// # Errors
/// [`Error::WrongKind`], [`Error::Version`] or [`Error::Damaged`], naming no file.
pub fn from_bytes(bytes: &[u8]) -> Result<Dataset> {
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(Error::wrong_kind(WHAT, "no dataset tag at its start"));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != DATASET_FORMAT_VERSION {
        let (found, supported) = (version.to_string(), DATASET_FORMAT_VERSION);
        return Err(Error::Version { path: Default::default(), what: WHAT, found, supported });
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    if cinet_bits::fnv1a(body) != u64::from_le_bytes(sum.try_into().unwrap()) {
        return Err(Error::damaged(WHAT, "checksum mismatch"));
    }
    let mut r = Reader { b: body, at: 12 };
    let hlen = r.u32()? as usize;
    let header: Header = serde_json::from_slice(r.take(hlen)?)
        .map_err(|e| Error::damaged(WHAT, format!("header: {e}")))?;
    let (i, n) = header.shard;
    if n == 0 || i >= n || n > header.params.worlds().max(1) {
        let problem = format!(
            "header: shard {i}/{n} is not one of {} worlds' shards",
            header.params.worlds()
        );
        return Err(Error::damaged(WHAT, problem));
    }
    let mut pairs = Vec::with_capacity(header.pairs.min(1 << 20));
    for _ in 0..header.pairs {
        pairs.push(r.pair()?);
    }
    if r.at != body.len() {
        return Err(Error::damaged(WHAT, "trailing bytes after the last pair"));
    }
    Ok(Dataset { params: header.params, shard: header.shard, pairs })
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or_else(truncated)?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u32s(&mut self, n: usize) -> Result<Vec<u32>> {
        let raw = self.take(n.checked_mul(4).ok_or_else(truncated)?)?;
        Ok(raw.chunks_exact(4).map(|c| u32::from_le_bytes(c.try_into().unwrap())).collect())
    }
    fn pair(&mut self) -> Result<Pair> {
        let [world, k, k0, split] = [self.u32()?, self.u32()?, self.u32()?, self.u32()?];
        let split = match split {
            0 => Split::Train,
            1 => Split::Validation,
            2 => Split::Test,
            s => {
                return Err(Error::damaged(WHAT, format!("world {world}: unknown split code {s}")))
            }
        };
        let [contexts, slots, beta, vocabulary, nseen] =
            [self.u32()?, self.u32()?, self.u32()?, self.u32()?, self.u32()?];
        let (kk, n) = (contexts as usize, nseen as usize);
        if kk != k0 as usize || kk == 0 || k0 > k || k > u16::MAX as u32 {
            return Err(Error::damaged(
                WHAT,
                format!("world {world}: inconsistent context counts"),
            ));
        }
        let seen = self.u32s(n)?;
        let counts = self.u32s(n.checked_mul(kk).ok_or_else(truncated)?)?;
        let totals = self.u32s(kk)?;
        let stats = self.u32s(kk * STATS.len())?.into_iter().map(f32::from_bits).collect();
        let summary = ContextSummary::try_from(SummaryParts {
            contexts: kk,
            slots: slots as usize,
            beta: f32::from_bits(beta),
            vocabulary: vocabulary as usize,
            seen,
            counts,
            totals,
            stats,
        })
        .map_err(|e| Error::damaged(WHAT, format!("world {world}: {e}")))?;
        Ok(Pair { world, k: k as u16, k0: k0 as u16, split, summary })
    }
}

fn truncated() -> Error {
    Error::damaged(WHAT, "truncated")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_refusals() {
        let p = super::super::tests::tiny();
        let d = super::super::build(&p, (0, 1), &|_, _| {}).unwrap();
        let bytes = to_bytes(&d);
        assert_eq!(from_bytes(&bytes).unwrap(), d);
        let mut flipped = bytes.clone();
        flipped[bytes.len() / 2] ^= 1;
        assert!(from_bytes(&flipped).unwrap_err().to_string().contains("checksum"));
        assert!(from_bytes(&bytes[..bytes.len() - 20]).is_err());
        assert!(from_bytes(b"PK\x03\x04 not a dataset at all")
            .unwrap_err()
            .to_string()
            .contains("not a cinet dataset"));
        let mut future = bytes.clone();
        future[8] = 9;
        assert!(from_bytes(&future).unwrap_err().to_string().contains("version 9"));
    }
}
