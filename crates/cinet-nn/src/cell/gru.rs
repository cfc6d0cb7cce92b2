//! GRU step, as `torch.nn.GRU` (gate blocks r, z, n):
//! `r = σ(W_ir x + b_ir + W_hr h + b_hr)`, `z = σ(W_iz x + b_iz + W_hz h + b_hz)`,
//! `n = tanh(W_in x + b_in + r ⊙ (W_hn h + b_hn))`, `h' = (1 - z) ⊙ n + z ⊙ h`.

use crate::scalar::Scalar;

/// Forward rows. `xp`, `hp`: `n × 3H` projections (`xp` holds `b_ih`, `hp` lacks `b_hh`);
/// writes activated gates `act` (`n × 3H`), `hn = W_hn h + b_hn` (`n × H`) and `h`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn forward_rows<T: Scalar>(
    hd: usize,
    xp: &[T],
    hp: &[T],
    b_hh: &[T],
    hprev: &[T],
    act: &mut [T],
    hn: &mut [T],
    h: &mut [T],
) {
    let g3 = 3 * hd;
    for k in 0..h.len() / hd {
        let (xp, hp, act) = (&xp[k * g3..][..g3], &hp[k * g3..][..g3], &mut act[k * g3..][..g3]);
        let (hn, h, hprev) = (&mut hn[k * hd..][..hd], &mut h[k * hd..][..hd], &hprev[k * hd..]);
        for j in 0..hd {
            let r = (xp[j] + hp[j] + b_hh[j]).sigmoid();
            let z = (xp[hd + j] + hp[hd + j] + b_hh[hd + j]).sigmoid();
            let hnj = hp[2 * hd + j] + b_hh[2 * hd + j];
            let n = (xp[2 * hd + j] + r * hnj).tanh();
            act[j] = r;
            act[hd + j] = z;
            act[2 * hd + j] = n;
            hn[j] = hnj;
            h[j] = n + z * (hprev[j] - n);
        }
    }
}

/// Backward rows: from `dh` (`n × H`) to the pre-activation gradients of the input path `dgx`
/// and of the recurrent path `dgh` (`n × 3H`; they differ in the n block by the factor r), and
/// the direct term `dh_prev += z ⊙ dh` when there is a previous step.
#[allow(clippy::too_many_arguments)]
pub(crate) fn backward_rows<T: Scalar>(
    hd: usize,
    act: &[T],
    hn: &[T],
    hprev: &[T],
    dh: &[T],
    dgx: &mut [T],
    dgh: &mut [T],
    mut dh_prev: Option<&mut [T]>,
) {
    let g3 = 3 * hd;
    for k in 0..dh.len() / hd {
        let (act, dgx, dgh) = (&act[k * g3..][..g3], &mut dgx[k * g3..][..g3], &mut dgh[k * g3..]);
        let (hn, hprev, dh) = (&hn[k * hd..][..hd], &hprev[k * hd..][..hd], &dh[k * hd..][..hd]);
        for j in 0..hd {
            let (r, z, n) = (act[j], act[hd + j], act[2 * hd + j]);
            let dpn = dh[j] * (T::ONE - z) * (T::ONE - n * n);
            let dpz = dh[j] * (hprev[j] - n) * z * (T::ONE - z);
            let dpr = dpn * hn[j] * r * (T::ONE - r);
            dgx[j] = dpr;
            dgx[hd + j] = dpz;
            dgx[2 * hd + j] = dpn;
            dgh[j] = dpr;
            dgh[hd + j] = dpz;
            dgh[2 * hd + j] = dpn * r;
        }
        if let Some(dp) = dh_prev.as_deref_mut() {
            for ((d, &z), &g) in dp[k * hd..][..hd].iter_mut().zip(&act[hd..2 * hd]).zip(dh) {
                *d += z * g;
            }
        }
    }
}
