//! Elman RNN step, as `torch.nn.RNN` with `nonlinearity = "tanh"`:
//! `h' = tanh(W_ih x + b_ih + W_hh h + b_hh)`.

use crate::scalar::Scalar;

/// `h = tanh(xp + hp + b_hh)` row by row; `xp` already holds `b_ih`.
pub(crate) fn forward_rows<T: Scalar>(hd: usize, xp: &[T], hp: &[T], b_hh: &[T], h: &mut [T]) {
    let rows = h.chunks_exact_mut(hd).zip(xp.chunks_exact(hd)).zip(hp.chunks_exact(hd));
    for ((h, xp), hp) in rows {
        for j in 0..hd {
            h[j] = (xp[j] + hp[j] + b_hh[j]).tanh();
        }
    }
}

/// Pre-activation gradient `dg = dh · (1 - h²)`.
pub(crate) fn backward_rows<T: Scalar>(h: &[T], dh: &[T], dg: &mut [T]) {
    for ((dg, &h), &dh) in dg.iter_mut().zip(h).zip(dh) {
        *dg = dh * (T::ONE - h * h);
    }
}
