//! The register kernel: K <= 32 contexts as up to eight 128-bit blocks.
//!
//! Why it is fast: from one draw to the next the only dependency is the drawn
//! context itself. Each step computes its weights twice, as if the previous
//! draw were not yet counted (`w0`) and as if it were counted in every lane
//! (`w1`: n_dk + 1 within the same scene, n_k + 1), and picks lane by lane
//! with the previous draw's one-hot mask; both are off the critical path,
//! which is left with the blend, the blocked scan, u * total, the compare,
//! and turning the count back into a mask, all in vector registers. The
//! scene's nd row and nk live in registers; nw rows (padded to whole blocks)
//! are loaded and stored whole, so store-to-load forwarding always meets a
//! same-size store. Only SSE2 operations are used, so the baseline build and
//! the AVX2 build run the same arithmetic; there is no FMA.

use super::{Counts, Priors, Tokens};
use crate::rng::Rng;
use std::arch::x86_64::*;

/// Blocks of four contexts the kernel holds in registers.
pub(super) const MAX_BLOCKS: usize = 8;

/// Whether the kernel's f32 shortcuts are exact: fewer than 2^24 tokens
/// in all (so in any scene or context), so float(n) + 1 = float(n + 1).
pub(super) fn fits(nk: &[u32]) -> bool {
    nk.iter().map(|&n| n as u64).sum::<u64>() < 1 << 24
}

/// Whether the CPU runs the AVX2 build (AVX2 and POPCNT).
pub(super) fn has_avx2() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("popcnt")
}

/// Whether the CPU runs the AVX-512 build (AVX-512F and VL on top of AVX2).
pub(super) fn has_avx512() -> bool {
    has_avx2() && is_x86_feature_detected!("avx512f") && is_x86_feature_detected!("avx512vl")
}

/// The instruction sets the kernel is compiled for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Isa {
    Sse2,
    Avx2,
    Avx512,
}

/// The width of the kernel's rows of nw for `k` contexts on `isa`: whole
/// blocks of four, or of sixteen for the 512-bit kernel.
pub(super) fn row_width(isa: Isa, k: usize) -> usize {
    let nb = k.div_ceil(4);
    // The 512-bit kernel holds 16 contexts a register, rows padded to
    // match; at K <= ZMM_FROM * 4 - 4 the 128-bit one, in its AVX-512
    // build, is faster (a shorter chain from one draw to the next).
    if isa == Isa::Avx512 && nb >= ZMM_FROM {
        16 * nb.div_ceil(4)
    } else {
        4 * nb
    }
}

/// `n` sweeps with `k.div_ceil(4)` blocks; `isa` must be one the CPU has.
pub(super) fn sweep(
    isa: Isa,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    tokens: Tokens,
    first: usize,
) {
    let k = c.k;
    let kp = row_width(isa, k);
    let mut nw = pad_rows(c.nw, k, kp);
    let padded = Counts { k, nd: &mut *c.nd, nw: &mut nw, nk: &mut *c.nk };
    sweep_padded(isa, n, rng, pr, padded, tokens, first);
    unpad_rows(&nw, kp, c.nw, k);
}

/// `nw` (rows of `k`) copied into rows of `kp >= k`, the padding zero: the
/// register kernels load and store whole blocks.
pub(super) fn pad_rows(nw: &[u32], k: usize, kp: usize) -> Vec<u32> {
    let mut padded = vec![0u32; nw.len() / k * kp];
    for (dst, src) in padded.chunks_exact_mut(kp).zip(nw.chunks_exact(k)) {
        dst[..k].copy_from_slice(src);
    }
    padded
}

/// The first `k` counts of each row of `padded` (rows of `kp`) back into `nw`.
pub(super) fn unpad_rows(padded: &[u32], kp: usize, nw: &mut [u32], k: usize) {
    for (src, dst) in padded.chunks_exact(kp).zip(nw.chunks_exact_mut(k)) {
        dst.copy_from_slice(&src[..k]);
    }
}

/// [`sweep`] with `c.nw` already in rows of [`row_width`], padding zero (and
/// left so).
pub(super) fn sweep_padded(
    isa: Isa,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    tokens: Tokens,
    first: usize,
) {
    let k = c.k;
    let nb = k.div_ceil(4);
    assert!((1..=MAX_BLOCKS).contains(&nb), "k = {k} out of the kernel's range");
    match isa {
        Isa::Sse2 => {}
        Isa::Avx2 => assert!(has_avx2()),
        Isa::Avx512 => assert!(has_avx512()),
    }
    assert!(fits(c.nk), "too many tokens for the f32 kernel");
    let zmm = isa == Isa::Avx512 && nb >= ZMM_FROM;
    assert!(c.nw.len().is_multiple_of(row_width(isa, k)), "nw is not in whole padded rows");
    let nw = c.nw;
    let mut nk = [[0u32; 4]; MAX_BLOCKS];
    for (j, &n) in c.nk.iter().enumerate() {
        nk[j / 4][j % 4] = n;
    }
    for _ in 0..n {
        let t = Tokens { objects: tokens.objects, z: &mut *tokens.z, starts: tokens.starts };
        macro_rules! dispatch {
            ($($n:literal)*) => {
                match (nb, isa) {
                    $(
                        // SAFETY: the CPU has AVX-512F/VL, AVX2 and POPCNT
                        // (asserted above).
                        ($n, Isa::Avx512) if zmm => unsafe {
                            zmm::kernel::<$n>(rng, pr, k, c.nd, nw, &mut nk, t, first)
                        },
                        // SAFETY: as above.
                        ($n, Isa::Avx512) => unsafe {
                            kernel_avx512::<$n>(rng, pr, k, c.nd, nw, &mut nk, t, first)
                        },
                        // SAFETY: the CPU has AVX2 and POPCNT (asserted above).
                        ($n, Isa::Avx2) => unsafe {
                            kernel_avx2::<$n>(rng, pr, k, c.nd, nw, &mut nk, t, first)
                        },
                        // SAFETY: SSE2 is part of the x86_64 baseline.
                        ($n, Isa::Sse2) => unsafe {
                            kernel_sse2::<$n>(rng, pr, k, c.nd, nw, &mut nk, t, first)
                        },
                    )*
                    _ => unreachable!(),
                }
            };
        }
        dispatch!(1 2 3 4 5 6 7 8);
    }
    for (j, n) in c.nk.iter_mut().enumerate() {
        *n = nk[j / 4][j % 4];
    }
}

#[target_feature(enable = "sse2")]
#[inline]
pub(super) fn load(a: &[u32; 4]) -> __m128i {
    // SAFETY: `a` is 16 readable bytes; loadu has no alignment demand.
    unsafe { _mm_loadu_si128(a.as_ptr().cast()) }
}

#[target_feature(enable = "sse2")]
#[inline]
pub(super) fn store(a: &mut [u32; 4], v: __m128i) {
    // SAFETY: `a` is 16 writable bytes; storeu has no alignment demand.
    unsafe { _mm_storeu_si128(a.as_mut_ptr().cast(), v) }
}

// The kernel is written once and compiled twice: for the baseline
// (SSE2) and with AVX2 enabled, which gives VEX three-operand encodings
// of the very same operations.
macro_rules! define_kernel {
    ($name:ident, $features:literal) => {
        /// `nd` is D x K unpadded, `nw` is V x 4NB padded with zeros, `nk` holds
        /// K counts in its first NB blocks, padding zero. Every scene and
        /// the whole of nk hold fewer than 2^24 tokens, so counts plus one
        /// are exact in f32.
        #[allow(clippy::too_many_arguments)]
        #[target_feature(enable = $features)]
        fn $name<const NB: usize>(
            rng: &mut Rng,
            pr: Priors,
            k: usize,
            nd: &mut [u32],
            nw: &mut [u32],
            nk: &mut [[u32; 4]; MAX_BLOCKS],
            t: Tokens,
            first: usize,
        ) {
            use std::array::from_fn;
            debug_assert!(k <= 4 * NB && k + 4 > 4 * NB);
            let iota: [__m128i; NB] = from_fn(|b| {
                let i = 4 * b as i32;
                _mm_setr_epi32(i, i + 1, i + 2, i + 3)
            });
            // alpha in real lanes, 0 in the padding: padding weights are
            // then (0 + 0) * ... = 0 (the previous-draw mask never selects
            // a padding lane, so w1 there does not matter).
            let kv = _mm_set1_epi32(k as i32);
            let alpha: [__m128; NB] = from_fn(|b| {
                let real = _mm_castsi128_ps(_mm_cmplt_epi32(iota[b], kv));
                _mm_and_ps(_mm_set1_ps(pr.alpha), real)
            });
            // All-ones (a NaN) in lanes K-1 and up: OR-ed into u, they
            // make `cdf <= u` false there, so the draw is capped at K - 1.
            let kv1 = _mm_set1_epi32(k as i32 - 1);
            let uncounted: [__m128; NB] = from_fn(|b| {
                _mm_castsi128_ps(_mm_cmpgt_epi32(iota[b], _mm_sub_epi32(kv1, _mm_set1_epi32(1))))
            });
            // Lane 0 of block 0 has "all at or below u" before it.
            let lead = _mm_castsi128_ps(_mm_set1_epi32(-1));
            let odd = _mm_castsi128_ps(_mm_setr_epi32(0, -1, 0, -1));
            let beta = _mm_set1_ps(pr.beta);
            let vbeta = _mm_set1_ps(pr.vbeta);
            let one = _mm_set1_ps(1.0);
            let zero = _mm_setzero_ps();
            // A local copy keeps the generator's state in registers.
            let mut r = rng.clone();

            // Counts without the previous draw, which is `e_prev` (-1 in its lane).
            let mut nk_v: [__m128i; NB] = from_fn(|b| load(&nk[b]));
            let mut e_prev = [_mm_setzero_si128(); NB];
            let kp = 4 * NB;
            for (i, bounds) in t.starts.windows(2).enumerate() {
                let (lo, hi) = (bounds[0], bounds[1]);
                if lo == hi {
                    continue;
                }
                let d = first + i;
                let row_d = &mut nd[d * k..(d + 1) * k];
                // Whole blocks straight from the row, the last one from
                // its lanes in registers: a copy through a buffer (four-byte
                // stores, a sixteen-byte load) cannot be forwarded, and
                // would hold up the scene's first draw.
                let mut nd_v: [__m128i; NB] = from_fn(|b| {
                    if b + 1 < NB {
                        let q: &[u32; 4] = row_d[4 * b..4 * b + 4].try_into().unwrap();
                        load(q)
                    } else {
                        let g = |i: usize| row_d.get(4 * b + i).copied().unwrap_or(0) as i32;
                        _mm_setr_epi32(g(0), g(1), g(2), g(3))
                    }
                });
                let mut buf = [[0u32; 4]; NB];
                // Once this scene has a draw, the previous draw is in its
                // nd too: `same` is then all ones, `same_f` 1.0.
                let mut same = _mm_setzero_si128();
                let mut same_f = zero;
                for j in lo..hi {
                    let old = t.z[j] as i32;
                    let w = t.objects[j] as usize;
                    let oldv = _mm_set1_epi32(old);
                    let eo: [__m128i; NB] = from_fn(|b| _mm_cmpeq_epi32(iota[b], oldv));
                    // Remove the token (adding -1 in its lane).
                    let nd0: [__m128i; NB] = from_fn(|b| _mm_add_epi32(nd_v[b], eo[b]));
                    let nk0: [__m128i; NB] = from_fn(|b| _mm_add_epi32(nk_v[b], eo[b]));
                    let row: &mut [u32] = &mut nw[w * kp..][..kp];
                    let row0: [__m128i; NB] = from_fn(|b| {
                        let q: &[u32; 4] = row[4 * b..4 * b + 4].try_into().unwrap();
                        _mm_add_epi32(load(q), eo[b])
                    });
                    // w0: the previous draw not counted; w1: counted in
                    // this lane. Counts below 2^24: float(n) + 1 = float(n + 1).
                    let wts: [__m128; NB] = from_fn(|b| {
                        let fk = _mm_cvtepi32_ps(nk0[b]);
                        let inv0 = _mm_div_ps(one, _mm_add_ps(fk, vbeta));
                        let inv1 = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(fk, one), vbeta));
                        let fd = _mm_cvtepi32_ps(nd0[b]);
                        let a0 = _mm_add_ps(fd, alpha[b]);
                        let a1 = _mm_add_ps(_mm_add_ps(fd, same_f), alpha[b]);
                        let bw = _mm_add_ps(_mm_cvtepi32_ps(row0[b]), beta);
                        let w0 = _mm_mul_ps(_mm_mul_ps(a0, bw), inv0);
                        let w1 = _mm_mul_ps(_mm_mul_ps(a1, bw), inv1);
                        let flip = _mm_and_ps(_mm_xor_ps(w0, w1), _mm_castsi128_ps(e_prev[b]));
                        _mm_xor_ps(w0, flip)
                    });
                    // The blocked scan of `block_prefix`: odd lanes add
                    // their left neighbour, the upper pair adds lane 1,
                    // then the carry of earlier blocks.
                    let local: [__m128; NB] = from_fn(|b| {
                        let x = wts[b];
                        // [0, x0, 0, x2].
                        let left = _mm_castsi128_ps(_mm_slli_si128::<4>(_mm_castps_si128(x)));
                        let left = _mm_and_ps(left, odd);
                        let s = _mm_add_ps(x, left);
                        _mm_add_ps(s, _mm_shuffle_ps::<0x50>(zero, s))
                    });
                    let mut cdf = local;
                    let mut carry = zero;
                    for b in 1..NB {
                        let tb = _mm_shuffle_ps::<0xFF>(local[b - 1], local[b - 1]);
                        carry = if b == 1 { tb } else { _mm_add_ps(carry, tb) };
                        cdf[b] = _mm_add_ps(local[b], carry);
                    }
                    // The last lane of the last block, local + carry, as
                    // carry + its block total: both already broadcast, so
                    // no shuffle after the last add.
                    let tl = _mm_shuffle_ps::<0xFF>(local[NB - 1], local[NB - 1]);
                    let total = if NB == 1 { tl } else { _mm_add_ps(carry, tl) };
                    let uni = _mm_set1_ps(r.uniform_f32());
                    // The cumulative weights never decrease, so the lanes
                    // at or below u are a prefix, and the draw is the
                    // first lane outside it: one-hot without counting.
                    // (The NaN lanes enter before the multiply, keeping
                    // the OR off the critical path.)
                    let le: [__m128; NB] = from_fn(|b| {
                        let u = _mm_mul_ps(_mm_or_ps(uni, uncounted[b]), total);
                        _mm_cmple_ps(cdf[b], u)
                    });
                    // prev = the lane to the left (across blocks; all
                    // ones left of lane 0), by two float shuffles.
                    let e: [__m128i; NB] = from_fn(|b| {
                        let before = if b == 0 { lead } else { le[b - 1] };
                        let t = _mm_shuffle_ps::<0x0F>(before, le[b]);
                        let prev = _mm_shuffle_ps::<0x98>(t, le[b]);
                        _mm_castps_si128(_mm_andnot_ps(le[b], prev))
                    });
                    let mut bits = 0u32;
                    for (b, l) in le.iter().enumerate() {
                        bits |= (_mm_movemask_ps(*l) as u32) << (4 * b);
                    }
                    let new = bits.count_ones();
                    debug_assert!(new < k as u32 && bits == (1 << new) - 1, "{bits:b}");
                    for b in 0..NB {
                        let q: &mut [u32; 4] = (&mut row[4 * b..4 * b + 4]).try_into().unwrap();
                        store(q, _mm_sub_epi32(row0[b], e[b]));
                    }
                    // Count the previous draw now (subtracting its -1).
                    nk_v = from_fn(|b| _mm_sub_epi32(nk0[b], e_prev[b]));
                    nd_v = from_fn(|b| _mm_sub_epi32(nd0[b], _mm_and_si128(e_prev[b], same)));
                    t.z[j] = new;
                    e_prev = e;
                    same = _mm_set1_epi32(-1);
                    same_f = one;
                }
                // The scene's last draw goes into its nd row.
                for b in 0..NB {
                    store(&mut buf[b], _mm_sub_epi32(nd_v[b], e_prev[b]));
                }
                for (j, n) in row_d.iter_mut().enumerate() {
                    *n = buf[j / 4][j % 4];
                }
            }
            for b in 0..NB {
                store(&mut nk[b], _mm_sub_epi32(nk_v[b], e_prev[b]));
            }
            *rng = r;
        }
    };
}

define_kernel!(kernel_sse2, "sse2");
define_kernel!(kernel_avx2, "avx2,popcnt");
define_kernel!(kernel_avx512, "avx2,popcnt,avx512f,avx512vl");

/// The fewest blocks of four at which the AVX-512 path runs [`zmm`].
const ZMM_FROM: usize = 4;

/// The same draws with 512-bit registers: 16 contexts (four blocks) a
/// register for every lane-wise step (the counts, the weights, the scan
/// inside each block, the compare), opmasks for the one-hot updates, and
/// only the carry between blocks done block by block in 128-bit
/// registers, in the order of [`super::block_prefix`]. Lane for lane the
/// very operations of the 128-bit kernel, so the draws are bit-identical:
/// an even lane's `x + 0` of the scan is a masked-off add (x + 0 = x for
/// the non-negative weights), and the lanes from K - 1 up are masked out
/// of the compare instead of made NaN.
mod zmm {
    use super::super::{Priors, Tokens};
    use super::MAX_BLOCKS;
    use crate::rng::Rng;
    use std::arch::x86_64::*;

    /// Block `b` (of four) of `v`.
    #[target_feature(enable = "avx512f,avx512vl")]
    #[inline]
    fn block(v: __m512, b: usize) -> __m128 {
        match b {
            0 => _mm512_castps512_ps128(v),
            1 => _mm512_extractf32x4_ps::<1>(v),
            2 => _mm512_extractf32x4_ps::<2>(v),
            _ => _mm512_extractf32x4_ps::<3>(v),
        }
    }

    /// `v` with block `b` (1 to 3) set to `x`.
    #[target_feature(enable = "avx512f,avx512vl")]
    #[inline]
    fn set_block(v: __m512, b: usize, x: __m128) -> __m512 {
        match b {
            1 => _mm512_insertf32x4::<1>(v, x),
            2 => _mm512_insertf32x4::<2>(v, x),
            _ => _mm512_insertf32x4::<3>(v, x),
        }
    }

    /// `NB` blocks of four contexts (K <= 4 NB < K + 4), in one register
    /// if NB <= 4, else two. `nw` rows are padded to 16 or 32 lanes.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx512f,avx512vl,avx2,popcnt,bmi1")]
    pub(super) fn kernel<const NB: usize>(
        rng: &mut Rng,
        pr: Priors,
        k: usize,
        nd: &mut [u32],
        nw: &mut [u32],
        nk: &mut [[u32; 4]; MAX_BLOCKS],
        t: Tokens,
        first: usize,
    ) {
        debug_assert!(k <= 4 * NB && k + 4 > 4 * NB);
        let nz = if NB > 4 { 2 } else { 1 };
        let kp = 16 * nz;
        assert!(nw.len().is_multiple_of(kp));
        // Lanes of real contexts, per register; lanes that may be drawn (below K - 1).
        let real_bits: u32 = if k == 32 { !0 } else { (1u32 << k) - 1 };
        let drawable: u32 = (1u32 << (k - 1)) - 1;
        let real = [real_bits as u16, (real_bits >> 16) as u16];
        let alpha = [
            _mm512_maskz_mov_ps(real[0], _mm512_set1_ps(pr.alpha)),
            _mm512_maskz_mov_ps(real[1], _mm512_set1_ps(pr.alpha)),
        ];
        let beta = _mm512_set1_ps(pr.beta);
        let vbeta = _mm512_set1_ps(pr.vbeta);
        let one = _mm512_set1_ps(1.0);
        let ones = _mm512_set1_epi32(1);
        let zero = _mm512_setzero_ps();
        let mut r = rng.clone();
        let nk_flat: &mut [u32; 4 * MAX_BLOCKS] = nk.as_flattened_mut().try_into().unwrap();
        // `cnt` (n_k without the previous draw) as scalars, and its
        // 1 / (n + V beta) and 1 / (n + 1 + V beta) lane by lane: a step
        // changes two lanes, whose new values are two scalar divisions
        // (the same correctly rounded 1 / (float(n) + V beta) as a vector
        // division's lane) instead of four or eight 512-bit ones.
        let cnt = nk_flat;
        let inv = |n: u32| 1.0 / (n as f32 + pr.vbeta);
        let inv_of = |z: usize, plus: u32| {
            // SAFETY: 16 lanes at 0 and at 16 of a 32-lane array.
            let n = unsafe { _mm512_loadu_epi32(cnt.as_ptr().add(16 * z).cast()) };
            let f = _mm512_cvtepi32_ps(_mm512_add_epi32(n, _mm512_set1_epi32(plus as i32)));
            _mm512_div_ps(one, _mm512_add_ps(f, vbeta))
        };
        let mut inv0v = [inv_of(0, 0), inv_of(1, 0)];
        let mut inv1v = [inv_of(0, 1), inv_of(1, 1)];
        // The previous draw, one bit and its index, not yet in nd_v / cnt.
        let (mut mp, mut p): (u32, usize) = (0, 0);
        for (i, bounds) in t.starts.windows(2).enumerate() {
            let (lo, hi) = (bounds[0], bounds[1]);
            if lo == hi {
                continue;
            }
            let d = first + i;
            let row_d = &mut nd[d * k..(d + 1) * k];
            // SAFETY: masked loads touch only the row's k lanes (lanes at
            // 16 and up only if k > 16).
            let mut nd_v = [
                unsafe { _mm512_maskz_loadu_epi32(real[0], row_d.as_ptr().cast()) },
                if nz == 2 {
                    unsafe { _mm512_maskz_loadu_epi32(real[1], row_d.as_ptr().add(16).cast()) }
                } else {
                    _mm512_setzero_si512()
                },
            ];
            // Whether the previous draw is in this scene (all ones once it has one).
            let mut same: u32 = 0;
            let mut same_f = zero;
            for j in lo..hi {
                let old = t.z[j];
                let w = t.objects[j] as usize;
                let mo = 1u32 << old;
                let row: &mut [u32] = &mut nw[w * kp..][..kp];
                let mut nd0 = [_mm512_setzero_si512(); 2];
                let mut row0 = [_mm512_setzero_si512(); 2];
                let mut local = [zero; 2];
                // The token out of n_k: 1 / (n_k - 1 + V beta) in its lane.
                let c_o = _mm512_set1_ps(inv(cnt[old as usize] - 1));
                cnt[old as usize] -= 1;
                let mut inv0 = [zero; 2];
                let mut inv1 = [zero; 2];
                for z in 0..nz {
                    let (mo_z, mp_z) = ((mo >> (16 * z)) as u16, (mp >> (16 * z)) as u16);
                    nd0[z] = _mm512_mask_sub_epi32(nd_v[z], mo_z, nd_v[z], ones);
                    // SAFETY: `row` has kp = 16 nz lanes.
                    let rw = unsafe { _mm512_loadu_epi32(row.as_ptr().add(16 * z).cast()) };
                    row0[z] = _mm512_mask_sub_epi32(rw, mo_z, rw, ones);
                    inv0[z] = _mm512_mask_mov_ps(inv0v[z], mo_z, c_o);
                    inv1[z] = _mm512_mask_mov_ps(inv1v[z], mo_z, inv0v[z]);
                    let (inv0, inv1) = (inv0[z], inv1[z]);
                    let fd = _mm512_cvtepi32_ps(nd0[z]);
                    let a0 = _mm512_add_ps(fd, alpha[z]);
                    let a1 = _mm512_add_ps(_mm512_add_ps(fd, same_f), alpha[z]);
                    let bw = _mm512_add_ps(_mm512_cvtepi32_ps(row0[z]), beta);
                    let w0 = _mm512_mul_ps(_mm512_mul_ps(a0, bw), inv0);
                    let w1 = _mm512_mul_ps(_mm512_mul_ps(a1, bw), inv1);
                    // LLVM would fold the select into w1's last multiply
                    // (merge-masked), which then waits for the mask: 4
                    // cycles on the chain from one draw to the next
                    // instead of 1. The empty asm keeps them apart.
                    let mut w1 = w1;
                    // SAFETY: an empty asm block: no instruction, it only
                    // names w1's register.
                    unsafe {
                        std::arch::asm!("/* {0} */", inout(zmm_reg) w1,
                            options(pure, nomem, nostack, preserves_flags));
                    }
                    let x = _mm512_mask_mov_ps(w0, mp_z, w1);
                    // [x0, x1 + x0, x2, x3 + x2], then lanes 2, 3 plus lane 1.
                    let s = _mm512_mask_add_ps(x, 0xAAAA, x, _mm512_permute_ps::<0xA0>(x));
                    local[z] = _mm512_mask_add_ps(s, 0xCCCC, s, _mm512_permute_ps::<0x55>(s));
                }
                // The carries, block by block: carry_b = carry_{b-1} + t_{b-1}.
                // Each block's total in all its lanes, one shuffle a register.
                let tz = [_mm512_permute_ps::<0xFF>(local[0]), _mm512_permute_ps::<0xFF>(local[1])];
                let mut cz = [zero; 2];
                let mut carry = _mm_setzero_ps();
                for b in 1..NB {
                    let tb = block(tz[(b - 1) / 4], (b - 1) % 4);
                    carry = if b == 1 { tb } else { _mm_add_ps(carry, tb) };
                    cz[b / 4] = if b % 4 == 0 {
                        _mm512_zextps128_ps512(carry)
                    } else {
                        set_block(cz[b / 4], b % 4, carry)
                    };
                }
                // The total: the last block's last lane plus its carry
                // (carry + the block's total, both already broadcast).
                let tl = block(tz[(NB - 1) / 4], (NB - 1) % 4);
                let total = if NB == 1 { tl } else { _mm_add_ps(carry, tl) };
                let u = _mm512_broadcastss_ps(_mm_mul_ps(_mm_set1_ps(r.uniform_f32()), total));
                let mut bits = 0u32;
                for z in 0..nz {
                    // Block 0 has no carry (local + 0 would be local).
                    let cdf = if z == 0 && NB == 1 {
                        local[0]
                    } else if z == 0 {
                        _mm512_mask_add_ps(local[0], 0xFFF0, local[0], cz[0])
                    } else {
                        _mm512_add_ps(local[1], cz[1])
                    };
                    let m = (drawable >> (16 * z)) as u16;
                    bits |= (_mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(m, cdf, u) as u32) << (16 * z);
                }
                let new = bits.count_ones();
                debug_assert!(new < k as u32 && bits == (1 << new) - 1, "{bits:b}");
                let mn = (bits + 1) & !bits;
                // The previous draw into n_k: its lane moves up by one.
                let c_p = _mm512_set1_ps(inv(cnt[p] + 2));
                cnt[p] += (mp != 0) as u32;
                for z in 0..nz {
                    let (mn_z, mp_z) = ((mn >> (16 * z)) as u16, (mp >> (16 * z)) as u16);
                    let rw = _mm512_mask_add_epi32(row0[z], mn_z, row0[z], ones);
                    // SAFETY: `row` has kp = 16 nz lanes.
                    unsafe { _mm512_storeu_epi32(row.as_mut_ptr().add(16 * z).cast(), rw) };
                    inv0v[z] = _mm512_mask_mov_ps(inv0[z], mp_z, inv1[z]);
                    inv1v[z] = _mm512_mask_mov_ps(inv1[z], mp_z, c_p);
                    let ms_z = mp_z & (same >> (16 * z)) as u16;
                    nd_v[z] = _mm512_mask_add_epi32(nd0[z], ms_z, nd0[z], ones);
                }
                t.z[j] = new;
                mp = mn;
                p = new as usize;
                same = !0;
                same_f = one;
            }
            // The scene's last draw goes into its nd row.
            for z in 0..nz {
                let mp_z = (mp >> (16 * z)) as u16;
                let v = _mm512_mask_add_epi32(nd_v[z], mp_z, nd_v[z], ones);
                // SAFETY: masked stores touch only the row's k lanes.
                unsafe {
                    _mm512_mask_storeu_epi32(row_d.as_mut_ptr().add(16 * z).cast(), real[z], v)
                };
            }
        }
        cnt[p] += (mp != 0) as u32;
        *rng = r;
    }
}
