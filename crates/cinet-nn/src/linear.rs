//! The output head: one linear unit on the top layer's last step of each sequence,
//! `logit = head.weight · h[len - 1] + head.bias` (`torch.nn.Linear(H, 1)`).
//!
//! Owns: the head's forward and backward over a packed batch. Does not own: the sigmoid and
//! the loss (see `loss`), which work on the logits for numerical stability.

use crate::batch::Packing;
use crate::scalar::Scalar;

/// Logits in sorted order: `logits[k] = w · h[last_row(k)] + b`.
pub(crate) fn forward<T: Scalar>(w: &[T], b: T, h: &[T], pk: &Packing, logits: &mut [T]) {
    let hd = w.len();
    for (k, z) in logits.iter_mut().enumerate().take(pk.batch()) {
        let row = &h[pk.last_row(k) * hd..][..hd];
        *z = row.iter().zip(w).fold(b, |acc, (&x, &w)| acc + x * w);
    }
}

/// From `dlogits` (sorted order): head gradients `dw`, `db` (overwritten), and the top
/// layer's `dh`, which is zeroed and then set at each sequence's last row.
pub(crate) fn backward<T: Scalar>(
    w: &[T],
    h: &[T],
    pk: &Packing,
    dlogits: &[T],
    dh: &mut [T],
    dw: &mut [T],
    db: &mut T,
) {
    let hd = w.len();
    dh[..pk.rows() * hd].fill(T::ZERO);
    dw.fill(T::ZERO);
    *db = T::ZERO;
    for (k, &dz) in dlogits.iter().enumerate().take(pk.batch()) {
        let r = pk.last_row(k) * hd;
        for j in 0..hd {
            dw[j] += dz * h[r + j];
            dh[r + j] = dz * w[j];
        }
        *db += dz;
    }
}
