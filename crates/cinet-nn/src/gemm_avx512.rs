//! The f32 product C = A·B + beta·C on AVX-512, for the batched products of
//! training and [`predict`](crate::Network::predict) where the CPU has
//! AVX-512F (`scalar` picks it; elsewhere `matrixmultiply` computes them).
//!
//! Owns: [`available`], [`gemm`] and [`gemm_if_available`]. Every entry of C
//! gets the operations of `matrixmultiply`'s sgemm with its fused
//! multiply-add kernels (FMA-AVX2 and AVX-512 alike), in the same order: k is
//! cut into blocks of [`KC`]; within a block a sum starts at zero and takes
//! one fused multiply-add per k, in order; the first block's sum overwrites C
//! (beta 0) or is added to beta·C, each later one is added to C. Only the
//! tiling across rows and columns differs, which no entry sees, so both paths
//! give the same bits (the tests hold this kernel and `matrixmultiply` to a
//! scalar model of that order). `matrixmultiply`'s kernels for CPUs without
//! FMA multiply and add apart, so those CPUs differ from both, as before.
//!
//! It is faster because it packs nothing: B has contiguous rows in all our
//! products (the cells' weights are transposed once a batch), so a tile
//! reads A and B where they lie, where `matrixmultiply` spent a fifth of
//! LSTM-3's training time copying both into its panels.
//! Does not own: which products come here, or the threads (`scalar`).

use crate::scalar::check_view;

/// The k block of `matrixmultiply`'s sgemm (its `S_KC`): the bits depend on it.
pub(crate) const KC: usize = 256;

/// Rows of C a tile: 12 rows by two registers are 24 sums, all the
/// registers hold besides the two of B and a broadcast.
#[cfg(target_arch = "x86_64")]
const MR: usize = 12;

/// Columns of C a tile: two registers of 16.
#[cfg(target_arch = "x86_64")]
const NR: usize = 32;

/// Whether the CPU runs [`gemm`] (AVX-512F).
pub(crate) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx512f");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// [`gemm`] with `matrixmultiply`'s strided views, if the CPU has AVX-512F and B and C have
/// contiguous rows (all the batched products); false, computing nothing, otherwise.
#[allow(clippy::too_many_arguments)]
#[track_caller]
pub(crate) fn gemm_if_available(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    sa: (usize, usize),
    b: &[f32],
    (rsb, csb): (usize, usize),
    beta: f32,
    c: &mut [f32],
    (rsc, csc): (usize, usize),
) -> bool {
    let run = csb == 1 && csc == 1 && available();
    if run {
        gemm(m, k, n, a, sa, b, rsb, beta, c, rsc);
    }
    run
}

/// C (m×n, row stride `rsc`) = A·B + beta·C (beta 0 overwrites, NaN included), for A m×k
/// with (row, column) strides `sa` and B k×n with row stride `rsb` and contiguous rows.
///
/// # Panics
/// If the CPU lacks AVX-512F (see [`available`]) or a view exceeds its slice.
#[allow(clippy::too_many_arguments)]
#[track_caller]
pub(crate) fn gemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    sa: (usize, usize),
    b: &[f32],
    rsb: usize,
    beta: f32,
    c: &mut [f32],
    rsc: usize,
) {
    assert!(available(), "gemm_avx512::gemm without AVX-512F");
    check_view(a.len(), m, k, sa);
    check_view(b.len(), k, n, (rsb, 1));
    check_view(c.len(), m, n, (rsc, 1));
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        // An empty sum: C = beta·C, as matrixmultiply does.
        for i in 0..m {
            for e in &mut c[i * rsc..i * rsc + n] {
                *e = if beta == 0.0 { 0.0 } else { beta * *e };
            }
        }
        return;
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: the CPU has AVX-512F (asserted above); check_view proved that every entry
    // (i, p) of A, (p, j) of B and (i, j) of C the kernel touches lies in its slice, and `c`
    // is borrowed mutably, so it aliases neither `a` nor `b`.
    unsafe {
        run(m, k, n, a.as_ptr(), sa, b.as_ptr(), rsb, beta, c.as_mut_ptr(), rsc)
    }
}

/// [`gemm`]'s loops: k blocks, then column panels of [`NR`], then row tiles of [`MR`], so a
/// panel of B (`KC` × `NR`, 32 KB) stays in L1 while the rows of A stream past.
///
/// # Safety
/// The CPU has AVX-512F; k, m, n > 0; the views lie inside their allocations; C aliases
/// neither A nor B.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[allow(clippy::too_many_arguments)]
unsafe fn run(
    m: usize,
    k: usize,
    n: usize,
    a: *const f32,
    (rsa, csa): (usize, usize),
    b: *const f32,
    rsb: usize,
    beta: f32,
    c: *mut f32,
    rsc: usize,
) {
    for p0 in (0..k).step_by(KC) {
        let kc = KC.min(k - p0);
        let beta = if p0 == 0 { beta } else { 1.0 };
        for j0 in (0..n).step_by(NR) {
            let w = NR.min(n - j0);
            let masks = [lanes(w), lanes(w.saturating_sub(16))];
            // SAFETY (the three): entry (p0, j0) of B and (i0, j0) of C, (i0, p0) of A
            // are inside their views.
            let b = unsafe { b.add(p0 * rsb + j0) };
            for i0 in (0..m).step_by(MR) {
                let (a, c) = unsafe { (a.add(i0 * rsa + p0 * csa), c.add(i0 * rsc + j0)) };
                let t = Tile { kc, a, rsa, csa, b, rsb, masks, beta, c, rsc };
                macro_rules! by_rows {
                    ($($r:literal)*) => {
                        match (MR.min(m - i0), w > 16) {
                            // SAFETY: the tile's rows, columns and k block are inside the
                            // views (from the loop bounds), two registers only if w > 16.
                            $(($r, true) => unsafe { t.run::<$r, 2>() },
                              ($r, false) => unsafe { t.run::<$r, 1>() },)*
                            _ => unreachable!("1 to MR rows"),
                        }
                    };
                }
                by_rows!(1 2 3 4 5 6 7 8 9 10 11 12);
            }
        }
    }
}

/// The mask of the first `w` of 16 lanes.
#[cfg(target_arch = "x86_64")]
fn lanes(w: usize) -> u16 {
    if w >= 16 {
        u16::MAX
    } else {
        (1u16 << w) - 1
    }
}

/// One tile of C: its first entries of A, B and C, the strides, the k block's length, the
/// lane masks of its two registers of columns and the beta of this k block.
#[cfg(target_arch = "x86_64")]
struct Tile {
    kc: usize,
    a: *const f32,
    rsa: usize,
    csa: usize,
    b: *const f32,
    rsb: usize,
    masks: [u16; 2],
    beta: f32,
    c: *mut f32,
    rsc: usize,
}

#[cfg(target_arch = "x86_64")]
impl Tile {
    /// `R` rows by `V` registers of C: sums over the k block from zero, one fused
    /// multiply-add per k, then C = sum (beta 0) or beta·C + sum.
    ///
    /// # Safety
    /// The CPU has AVX-512F; rows `..R` and columns `..16 V` (masked to `masks`) of the tile
    /// and its `kc` steps of k lie inside the views.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn run<const R: usize, const V: usize>(&self) {
        use std::arch::x86_64::*;
        let mut acc = [[_mm512_setzero_ps(); V]; R];
        // SAFETY (every block below): the offsets stay inside the tile (see above); masked
        // loads and stores touch the unmasked lanes only.
        let rows: [*const f32; R] = std::array::from_fn(|r| unsafe { self.a.add(r * self.rsa) });
        for p in 0..self.kc {
            let b = unsafe { self.b.add(p * self.rsb) };
            let bv: [__m512; V] = std::array::from_fn(|v| unsafe {
                _mm512_maskz_loadu_ps(self.masks[v], b.add(16 * v))
            });
            for (acc, row) in acc.iter_mut().zip(rows) {
                let x = _mm512_set1_ps(unsafe { *row.add(p * self.csa) });
                for (acc, &bv) in acc.iter_mut().zip(&bv) {
                    *acc = _mm512_fmadd_ps(x, bv, *acc);
                }
            }
        }
        for (r, acc) in acc.iter().enumerate() {
            for (v, &sum) in acc.iter().enumerate() {
                let (c, mask) = (unsafe { self.c.add(r * self.rsc + 16 * v) }, self.masks[v]);
                let out = if self.beta == 0.0 {
                    sum
                } else {
                    let old = unsafe { _mm512_maskz_loadu_ps(mask, c) };
                    _mm512_add_ps(_mm512_mul_ps(old, _mm512_set1_ps(self.beta)), sum)
                };
                unsafe { _mm512_mask_storeu_ps(c, mask, out) };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order of the module docs, one entry at a time: blocks of KC over k, a sum from
    /// zero by fused multiply-adds, then stored or added to beta·C.
    #[allow(clippy::too_many_arguments)]
    fn model(
        m: usize,
        k: usize,
        n: usize,
        a: &[f32],
        (rsa, csa): (usize, usize),
        b: &[f32],
        rsb: usize,
        beta: f32,
        c: &mut [f32],
        rsc: usize,
    ) {
        for i in 0..m {
            for j in 0..n {
                let e = &mut c[i * rsc + j];
                if k == 0 {
                    *e = if beta == 0.0 { 0.0 } else { beta * *e };
                }
                for p0 in (0..k).step_by(KC) {
                    let mut sum = 0.0f32;
                    for p in p0..k.min(p0 + KC) {
                        sum = a[i * rsa + p * csa].mul_add(b[p * rsb + j], sum);
                    }
                    let beta = if p0 == 0 { beta } else { 1.0 };
                    *e = if beta == 0.0 { sum } else { beta * *e + sum };
                }
            }
        }
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn this_kernel_and_matrixmultiply_give_the_model_order_bit_for_bit() {
        // Rows: under, at and over a tile (and two tiles and a bit); columns: under, at and
        // over one and two registers (50: the hidden size); k: one step, a block less one,
        // exactly one, one and a step, three blocks and a bit; beta 0 (over NaN), 1 and 0.5;
        // A row-major and transposed (gemm_tn's view).
        let shapes =
            [(1, 1, 1), (4, 0, 5), (5, 255, 15), (12, 256, 16), (13, 257, 17), (25, 600, 50)];
        let more = [(11, 1000, 33), (3, 300, 200), (24, 40, 32), (7, 513, 31)];
        #[cfg(target_arch = "x86_64")]
        let fma = std::arch::is_x86_feature_detected!("fma");
        #[cfg(not(target_arch = "x86_64"))]
        let fma = false;
        for (m, k, n) in shapes.into_iter().chain(more) {
            let a: Vec<f32> = (0..m * k).map(|i| ((i * 7919) % 1000) as f32 / 99.9 - 5.0).collect();
            let rsb = n + 3; // rows of B need not be packed tight
            let b: Vec<f32> =
                (0..k * rsb).map(|i| ((i * 104_729) % 997) as f32 / 996.0 - 0.5).collect();
            for sa in [(k, 1), (1, m)] {
                for beta in [0.0, 1.0, 0.5] {
                    let rsc = n + 1;
                    let c0: Vec<f32> = (0..m * rsc)
                        .map(|i| if beta == 0.0 { f32::NAN } else { (i % 13) as f32 - 6.0 })
                        .collect();
                    let mut want = c0.clone();
                    model(m, k, n, &a, sa, &b, rsb, beta, &mut want, rsc);
                    if fma {
                        let mut got = c0.clone();
                        let (sa, rsb, rsc) =
                            ((sa.0 as isize, sa.1 as isize), rsb as isize, rsc as isize);
                        // SAFETY: the views fit the slices (the model read and wrote them).
                        unsafe {
                            matrixmultiply::sgemm(
                                m,
                                k,
                                n,
                                1.0,
                                a.as_ptr(),
                                sa.0,
                                sa.1,
                                b.as_ptr(),
                                rsb,
                                1,
                                beta,
                                got.as_mut_ptr(),
                                rsc,
                                1,
                            )
                        };
                        assert_eq!(bits(&got), bits(&want), "matrixmultiply {m}x{k}x{n} {sa:?}");
                    }
                    if available() {
                        let mut got = c0.clone();
                        gemm(m, k, n, &a, sa, &b, rsb, beta, &mut got, rsc);
                        assert_eq!(bits(&got), bits(&want), "avx512 {m}x{k}x{n} {sa:?} {beta}");
                    }
                }
            }
        }
        // Say what ran, so that a CPU without AVX-512F (or FMA) does not pass silently.
        eprintln!(
            "checked against the model: matrixmultiply {}, the AVX-512 kernel {}",
            if fma {
                "yes (its FMA kernel for this CPU)"
            } else {
                "no (no FMA: its order differs)"
            },
            if available() { "yes" } else { "no (CPU lacks AVX-512F)" },
        );
    }
}
