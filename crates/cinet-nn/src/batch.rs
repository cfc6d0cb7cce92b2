//! Packing a batch of variable-length sequences for the recurrent layers.
//!
//! Owns: [`Packing`] and [`pack`]. Sequences are sorted by length (longest first, stable) and
//! laid out time-major with only the live rows of each step, like PyTorch's `PackedSequence`.
//! This is exactly "pad at the end and read `h[len - 1]`" of a one-directional network, minus
//! the wasted work: padded steps are never computed, so they get zero gradient by construction.
//! Does not own: the data set or the labels (see `train`).

use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// Where each step's rows sit in a packed batch.
#[derive(Debug, Clone, Default)]
pub(crate) struct Packing {
    /// `order[k]` = position in the caller's batch of the sequence in sorted slot `k`.
    pub order: Vec<usize>,
    /// Sequence lengths in sorted order (non-increasing).
    pub lens: Vec<usize>,
    /// `sizes[t]` = number of sequences longer than `t` (the live rows of step `t`).
    pub sizes: Vec<usize>,
    /// `offsets[t]` = first packed row of step `t`; `offsets[steps]` = total rows.
    pub offsets: Vec<usize>,
}

impl Packing {
    /// Number of sequences.
    pub fn batch(&self) -> usize {
        self.lens.len()
    }

    /// Number of time steps (the longest length).
    pub fn steps(&self) -> usize {
        self.sizes.len()
    }

    /// Total number of packed rows (sum of the lengths).
    pub fn rows(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0)
    }

    /// The packed row of the last step of the sequence in sorted slot `k`.
    pub fn last_row(&self, k: usize) -> usize {
        self.offsets[self.lens[k] - 1] + k
    }
}

/// Packs `seqs` (each `len × input` values, steps concatenated) into `pk` and `x`, reusing
/// their allocations. `x` becomes `rows × input`, row-major.
pub(crate) fn pack<T: Scalar>(
    seqs: &[&[f32]],
    input: usize,
    pk: &mut Packing,
    x: &mut Vec<T>,
) -> Result<()> {
    if seqs.is_empty() {
        return Err(Error::EmptyData { what: "batch" });
    }
    for (index, s) in seqs.iter().enumerate() {
        if s.is_empty() || s.len() % input != 0 {
            return Err(Error::BadSequence { index, len: s.len(), input });
        }
    }
    pk.order.clear();
    pk.order.extend(0..seqs.len());
    // Stable sort: ties keep the caller's order, so packing is deterministic.
    pk.order.sort_by_key(|&i| std::cmp::Reverse(seqs[i].len()));
    pk.lens.clear();
    pk.lens.extend(pk.order.iter().map(|&i| seqs[i].len() / input));
    let steps = pk.lens[0];
    pk.sizes.clear();
    pk.sizes.extend((0..steps).map(|t| pk.lens.iter().take_while(|&&l| l > t).count()));
    pk.offsets.clear();
    pk.offsets.push(0);
    for t in 0..steps {
        pk.offsets.push(pk.offsets[t] + pk.sizes[t]);
    }
    x.resize(pk.rows() * input, T::ZERO);
    let mut rows = x.chunks_exact_mut(input);
    for t in 0..steps {
        for &i in &pk.order[..pk.sizes[t]] {
            let src = &seqs[i][t * input..(t + 1) * input];
            for (d, &s) in rows.next().expect("rows() rows").iter_mut().zip(src) {
                *d = T::from_f32(s);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_longest_first_time_major() {
        // Input dimension 1; sequence i holds values 10*i + step.
        let a = [0.0, 1.0];
        let b = [10.0, 11.0, 12.0];
        let c = [20.0];
        let (mut pk, mut x) = (Packing::default(), Vec::<f64>::new());
        pack(&[&a[..], &b, &c], 1, &mut pk, &mut x).unwrap();
        assert_eq!(pk.order, [1, 0, 2]);
        assert_eq!(pk.lens, [3, 2, 1]);
        assert_eq!(pk.sizes, [3, 2, 1]);
        assert_eq!(pk.offsets, [0, 3, 5, 6]);
        assert_eq!(x, [10.0, 0.0, 20.0, 11.0, 1.0, 12.0]);
        assert_eq!((pk.last_row(0), pk.last_row(1), pk.last_row(2)), (5, 4, 2));
    }

    #[test]
    fn refuses_ragged_and_empty() {
        let (mut pk, mut x) = (Packing::default(), Vec::<f32>::new());
        let err = pack(&[&[1.0, 2.0][..], &[1.0, 2.0, 3.0]], 2, &mut pk, &mut x).unwrap_err();
        assert!(matches!(err, Error::BadSequence { index: 1, len: 3, input: 2 }));
        assert!(pack::<f32>(&[], 2, &mut pk, &mut x).is_err());
        assert!(pack::<f32>(&[&[][..]], 2, &mut pk, &mut x).is_err());
    }
}
