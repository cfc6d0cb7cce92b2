//! LSTM step, as `torch.nn.LSTM` (gate blocks i, f, g, o):
//! `i, f, o = σ(·)`, `g = tanh(·)` of `W_ih x + b_ih + W_hh h + b_hh`,
//! `c' = f ⊙ c + i ⊙ g`, `h' = o ⊙ tanh(c')`.

use std::ops::Range;

use crate::scalar::Scalar;

/// Forward rows. `xp`, `hp`: `n × 4H` projections (`xp` holds `b_ih`, `hp` lacks `b_hh`);
/// writes activated gates `act` (`n × 4H`), the cell state `c`, `tc = tanh(c)` and `h`.
///
/// Compiled three times, for the baseline (SSE2), AVX2 and AVX-512F, the widest the CPU
/// has running: the activations take eight or sixteen lanes instead of four (a third of a
/// default-network step). All do the same IEEE operations lane by lane, so they give the
/// same bits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn forward_rows<T: Scalar>(
    hd: usize,
    xp: &[T],
    hp: &[T],
    b_hh: &[T],
    cprev: &[T],
    act: &mut [T],
    c: &mut [T],
    tc: &mut [T],
    h: &mut [T],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx512f") {
        // SAFETY: the CPU has AVX-512F (checked just above).
        return unsafe { forward_rows_avx512(hd, xp, hp, b_hh, cprev, act, c, tc, h) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { forward_rows_avx2(hd, xp, hp, b_hh, cprev, act, c, tc, h) };
    }
    forward_rows_any(hd, xp, hp, b_hh, cprev, act, c, tc, h)
}

/// [`forward_rows_any`] compiled for AVX2.
///
/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn forward_rows_avx2<T: Scalar>(
    hd: usize,
    xp: &[T],
    hp: &[T],
    b_hh: &[T],
    cprev: &[T],
    act: &mut [T],
    c: &mut [T],
    tc: &mut [T],
    h: &mut [T],
) {
    forward_rows_any(hd, xp, hp, b_hh, cprev, act, c, tc, h)
}

/// [`forward_rows_any`] compiled for AVX-512F.
///
/// # Safety
/// The CPU has AVX-512F.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn forward_rows_avx512<T: Scalar>(
    hd: usize,
    xp: &[T],
    hp: &[T],
    b_hh: &[T],
    cprev: &[T],
    act: &mut [T],
    c: &mut [T],
    tc: &mut [T],
    h: &mut [T],
) {
    forward_rows_any(hd, xp, hp, b_hh, cprev, act, c, tc, h)
}

/// [`forward_rows`] for whatever features its caller is compiled with (always inlined).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn forward_rows_any<T: Scalar>(
    hd: usize,
    xp: &[T],
    hp: &[T],
    b_hh: &[T],
    cprev: &[T],
    act: &mut [T],
    c: &mut [T],
    tc: &mut [T],
    h: &mut [T],
) {
    let g4 = 4 * hd;
    for k in 0..h.len() / hd {
        let (xp, hp, act) = (&xp[k * g4..][..g4], &hp[k * g4..][..g4], &mut act[k * g4..][..g4]);
        // Separate loops per activation so that each vectorises.
        let pre = |a: &mut [T], r: Range<usize>, f: fn(T) -> T| {
            for (a, ((&x, &h), &b)) in
                a[r.clone()].iter_mut().zip(xp[r.clone()].iter().zip(&hp[r.clone()]).zip(&b_hh[r]))
            {
                *a = f(x + h + b);
            }
        };
        pre(act, 0..2 * hd, T::sigmoid);
        pre(act, 2 * hd..3 * hd, T::tanh);
        pre(act, 3 * hd..g4, T::sigmoid);
        let (c, tc, h) = (&mut c[k * hd..][..hd], &mut tc[k * hd..][..hd], &mut h[k * hd..][..hd]);
        let cprev = &cprev[k * hd..][..hd];
        for j in 0..hd {
            let (i, f, g, o) = (act[j], act[hd + j], act[2 * hd + j], act[3 * hd + j]);
            c[j] = f * cprev[j] + i * g;
            tc[j] = c[j].tanh();
            h[j] = o * tc[j];
        }
    }
}

/// Backward rows: from `dh` and the cell-state gradient `dc` arriving from the next step
/// (`n × H`; zero for a sequence's last step) to the pre-activation gradients `dg` (`n × 4H`),
/// and `dc_prev = f ⊙ dc_total` when there is a previous step.
#[allow(clippy::too_many_arguments)]
pub(crate) fn backward_rows<T: Scalar>(
    hd: usize,
    act: &[T],
    cprev: &[T],
    tc: &[T],
    dh: &[T],
    dc: &[T],
    dg: &mut [T],
    mut dc_prev: Option<&mut [T]>,
) {
    let g4 = 4 * hd;
    for k in 0..dh.len() / hd {
        let (act, dg) = (&act[k * g4..][..g4], &mut dg[k * g4..][..g4]);
        let (cprev, tc) = (&cprev[k * hd..][..hd], &tc[k * hd..][..hd]);
        let (dh, dc) = (&dh[k * hd..][..hd], &dc[k * hd..][..hd]);
        let mut dcp = dc_prev.as_deref_mut().map(|d| &mut d[k * hd..][..hd]);
        for j in 0..hd {
            let (i, f, g, o) = (act[j], act[hd + j], act[2 * hd + j], act[3 * hd + j]);
            let dct = dc[j] + dh[j] * o * (T::ONE - tc[j] * tc[j]);
            dg[j] = dct * g * i * (T::ONE - i);
            dg[hd + j] = dct * cprev[j] * f * (T::ONE - f);
            dg[2 * hd + j] = dct * i * (T::ONE - g * g);
            dg[3 * hd + j] = dh[j] * tc[j] * o * (T::ONE - o);
            if let Some(d) = dcp.as_deref_mut() {
                d[j] = dct * f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_and_avx512_builds_give_the_baseline_bits() {
        let avx2 = std::arch::is_x86_feature_detected!("avx2");
        let avx512 = std::arch::is_x86_feature_detected!("avx512f");
        eprintln!("checked against the baseline: AVX2 {avx2}, AVX-512F {avx512} (as the CPU has)");
        // Two rows of H = 13 (lanes left over), pre-activations out to ±30 (the clamps).
        let (hd, rows) = (13, 2);
        let val = |i: usize, s: usize| ((i * s) % 1201) as f32 / 20.0 - 30.0;
        let (xp, hp): (Vec<f32>, Vec<f32>) =
            (0..rows * 4 * hd).map(|i| (val(i, 7919), val(i, 104_729) / 3.0)).unzip();
        let b_hh: Vec<f32> = (0..4 * hd).map(|i| val(i, 31) / 30.0).collect();
        let cprev: Vec<f32> = (0..rows * hd).map(|i| val(i, 17) / 10.0).collect();
        let run = |build: &str| {
            let (mut act, mut c) = (vec![0.0f32; rows * 4 * hd], vec![0.0f32; rows * hd]);
            let (mut tc, mut h) = (c.clone(), c.clone());
            let (a, cc, t, hh) = (&mut act[..], &mut c[..], &mut tc[..], &mut h[..]);
            match build {
                // SAFETY: the CPU has AVX2 (checked where called).
                "avx2" => unsafe { forward_rows_avx2(hd, &xp, &hp, &b_hh, &cprev, a, cc, t, hh) },
                // SAFETY: the CPU has AVX-512F (checked where called).
                "avx512" => unsafe {
                    forward_rows_avx512(hd, &xp, &hp, &b_hh, &cprev, a, cc, t, hh)
                },
                _ => forward_rows_any(hd, &xp, &hp, &b_hh, &cprev, a, cc, t, hh),
            }
            [act, c, tc, h].map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>())
        };
        let baseline = run("baseline");
        if avx2 {
            assert_eq!(run("avx2"), baseline);
        }
        if avx512 {
            assert_eq!(run("avx512"), baseline);
        }
    }
}
