//! The collapsed Gibbs step (Griffiths & Steyvers 2004) on raw count arrays:
//! a plain reference version and the fast ones the models use. All of them
//! do the same f32 arithmetic in the same order, so they agree bit for bit;
//! the equivalence test at the foot holds every path to it. The model state
//! lives in [`crate::LdaModel`].
//!
//! For a token of object w in scene d, with the token's own count removed:
//! p(z = k) ∝ (n_dk + alpha) (n_wk + beta) / (n_k + V beta).
//!
//! The arithmetic, defined by [`resample_plain`] and [`block_prefix`]:
//! weight_k = ((n_dk + alpha) * (n_wk + beta)) * (1 / (n_k + V beta)); the
//! cumulative weights are summed in blocks of four lanes (a two-step
//! Hillis-Steele scan inside each block, zero-padded, plus the running total
//! of the earlier blocks); total = the sum of the block sums in order;
//! u = uniform_f32 * total; the draw is the number of k < K - 1 whose
//! cumulative weight is at most u. The blocks are what a 128-bit SIMD
//! register holds, so the vector kernel and the scalar code compute the very
//! same operations.
//!
//! The kernels: scalar (any K); 128-bit registers, K <= 32, built for SSE2,
//! AVX2 and AVX-512VL (the last one only for K <= 12); and 512-bit registers
//! with opmasks for 13 <= K <= 32 on AVX-512 (16 contexts a register, the
//! carries between blocks still block by block, 1 / (n_k + V beta) kept per
//! lane). [`sweeps_fast`] picks the fastest the CPU has; every one gives the
//! draws of [`resample_plain`], which the test at the foot checks for K from
//! 1 to 40 on every path the machine runs.

use crate::rng::Rng;

/// Sampling constants, in the kernels' precision.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Priors {
    pub alpha: f32,
    pub beta: f32,
    /// V * beta.
    pub vbeta: f32,
}

/// Count arrays: scene-major `nd` (D x K), object-major `nw` (V x K), `nk`.
pub(crate) struct Counts<'a> {
    pub k: usize,
    pub nd: &'a mut [u32],
    pub nw: &'a mut [u32],
    pub nk: &'a mut [u32],
}

/// Tokens of some scenes: object ids, their contexts, and scene boundaries
/// (`starts[i]..starts[i + 1]` are the tokens of scene `first + i`).
pub(crate) struct Tokens<'a> {
    pub objects: &'a [u32],
    pub z: &'a mut [u32],
    pub starts: &'a [usize],
}

/// Weights to cumulative weights, in place, blocked in fours; returns the
/// total. Within a block (padded with zeros) the local sums are
/// `[x0, x1 + x0, x2 + (x1 + x0), (x3 + x2) + (x1 + x0)]`, two adds deep, and
/// each entry gets the total of the earlier blocks added (`carry + local`).
/// This is the reference for the SIMD scan, which does exactly these
/// operations. Rounding is monotone, so for non-negative weights the result
/// never decreases (`x2 + s1 >= s1`, `(x3 + x2) + s1 >= x2 + s1`, and a block
/// starts at `carry + x0 >= carry`, the previous block's last entry), which
/// the SIMD draw relies on.
pub(crate) fn block_prefix(x: &mut [f32]) -> f32 {
    let mut carry = 0.0f32;
    for blk in x.chunks_mut(4) {
        let g = |i: usize| blk.get(i).copied().unwrap_or(0.0);
        let (x0, x1, x2, x3) = (g(0), g(1), g(2), g(3));
        let (s1, s3) = (x1 + x0, x3 + x2);
        let local = [x0, s1, x2 + s1, s3 + s1];
        for (c, l) in blk.iter_mut().zip(local) {
            *c = carry + l;
        }
        carry += local[3];
    }
    carry
}

/// The draw for uniform `u` (already scaled by the total): the number of
/// cumulative weights among the first K - 1 at or below `u`, which (as they
/// never decrease) is the inverse-CDF search capped at K - 1.
fn count_below(cdf: &[f32], u: f32) -> usize {
    cdf[..cdf.len() - 1].iter().map(|&c| (c <= u) as usize).sum()
}

/// The reference step, written for clarity: resamples the context of one
/// token of object `w` in the scene whose counts are `nd`.
pub(crate) fn resample_plain(
    rng: &mut Rng,
    pr: Priors,
    nd: &mut [u32],
    nw: &mut [u32],
    nk: &mut [u32],
    old: usize,
    cdf: &mut [f32],
) -> usize {
    nd[old] -= 1;
    nw[old] -= 1;
    nk[old] -= 1;
    for k in 0..nd.len() {
        let inv = 1.0 / (nk[k] as f32 + pr.vbeta);
        cdf[k] = (nd[k] as f32 + pr.alpha) * (nw[k] as f32 + pr.beta) * inv;
    }
    let total = block_prefix(cdf);
    let u = rng.uniform_f32() * total;
    let new = count_below(cdf, u);
    nd[new] += 1;
    nw[new] += 1;
    nk[new] += 1;
    new
}

/// One sweep of the reference step over `tokens`, scene `first` first.
#[cfg(test)]
pub(crate) fn sweep_plain(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    let k = c.k;
    let mut cdf = vec![0.0f32; k];
    for (i, bounds) in t.starts.windows(2).enumerate() {
        let d = first + i;
        let nd = &mut c.nd[d * k..(d + 1) * k];
        for j in bounds[0]..bounds[1] {
            let w = t.objects[j] as usize;
            let nw = &mut c.nw[w * k..(w + 1) * k];
            t.z[j] = resample_plain(rng, pr, nd, nw, c.nk, t.z[j] as usize, &mut cdf) as u32;
        }
    }
}

/// The kernels [`sweep_fast`] chooses between; all give the same draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Path {
    /// Scalar, any K, any target.
    Scalar,
    /// 128-bit SSE2 blocks held in registers, K up to 32.
    #[cfg(target_arch = "x86_64")]
    Sse2,
    /// The same kernel compiled with AVX2 (VEX encoding, POPCNT).
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// AVX-512F/VL: up to K = 12 the same kernel in EVEX encoding (32
    /// vector registers, fewer spills), from K = 13 the 512-bit kernel
    /// (`simd::zmm`: 16 contexts a register, 1 / (n_k + V beta) kept lane by
    /// lane instead of divided anew each step); the same draws either way.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

/// One sweep, fast: the same draws as [`sweep_plain`].
#[cfg(test)]
pub(crate) fn sweep_fast(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    sweeps_fast(1, rng, pr, c, t, first)
}

/// `n` sweeps, fast: the same draws as `n` of [`sweep_plain`]. The register
/// kernels pad nw once for all of them.
pub(crate) fn sweeps_fast(n: usize, rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    sweeps_with(best_path(&c, &t, n), n, rng, pr, c, t, first)
}

/// The fastest path for `n` sweeps. The register kernel copies nw into a
/// padded layout, which a sweep of a few scenes does not repay.
fn best_path(c: &Counts, t: &Tokens, n: usize) -> Path {
    #[cfg(target_arch = "x86_64")]
    if c.k <= 4 * simd::MAX_BLOCKS
        && n.saturating_mul(t.objects.len()).saturating_mul(16) >= c.nw.len()
        && simd::fits(c.nk)
    {
        return if simd::has_avx512() {
            Path::Avx512
        } else if simd::has_avx2() {
            Path::Avx2
        } else {
            Path::Sse2
        };
    }
    let _ = (c, t, n);
    Path::Scalar
}

/// One sweep on the given path.
#[cfg(test)]
pub(crate) fn sweep_with(
    path: Path,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    t: Tokens,
    first: usize,
) {
    sweeps_with(path, 1, rng, pr, c, t, first)
}

/// `n` sweeps on the given path.
pub(crate) fn sweeps_with(
    path: Path,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    t: Tokens,
    first: usize,
) {
    match path {
        Path::Scalar => {
            for _ in 0..n {
                let c = Counts { k: c.k, nd: &mut *c.nd, nw: &mut *c.nw, nk: &mut *c.nk };
                let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
                sweep_scalar(rng, pr, c, t, first)
            }
        }
        #[cfg(target_arch = "x86_64")]
        Path::Sse2 => simd::sweep(simd::Isa::Sse2, n, rng, pr, c, t, first),
        #[cfg(target_arch = "x86_64")]
        Path::Avx2 => simd::sweep(simd::Isa::Avx2, n, rng, pr, c, t, first),
        #[cfg(target_arch = "x86_64")]
        Path::Avx512 => simd::sweep(simd::Isa::Avx512, n, rng, pr, c, t, first),
    }
}

/// The scalar sweep for any K: 1 / (n_k + V beta) is kept per context and
/// refreshed only for the two contexts a step changes, taking the division
/// out of the dependency chain; the blocked scan and the counting draw are
/// shorter chains than a serial sum and a search.
fn sweep_scalar(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    let k = c.k;
    let mut inv: Vec<f32> = c.nk.iter().map(|&n| 1.0 / (n as f32 + pr.vbeta)).collect();
    let mut cdf = vec![0.0f32; k];
    for (i, bounds) in t.starts.windows(2).enumerate() {
        let d = first + i;
        let nd = &mut c.nd[d * k..(d + 1) * k];
        for j in bounds[0]..bounds[1] {
            let w = t.objects[j] as usize;
            let nw = &mut c.nw[w * k..(w + 1) * k];
            let old = t.z[j] as usize;
            nd[old] -= 1;
            nw[old] -= 1;
            c.nk[old] -= 1;
            inv[old] = 1.0 / (c.nk[old] as f32 + pr.vbeta);
            for (((cd, &a), &b), &v) in cdf.iter_mut().zip(&*nd).zip(&*nw).zip(&inv) {
                *cd = (a as f32 + pr.alpha) * (b as f32 + pr.beta) * v;
            }
            let total = block_prefix(&mut cdf);
            let u = rng.uniform_f32() * total;
            let new = count_below(&cdf, u);
            nd[new] += 1;
            nw[new] += 1;
            c.nk[new] += 1;
            inv[new] = 1.0 / (c.nk[new] as f32 + pr.vbeta);
            t.z[j] = new as u32;
        }
    }
}

/// The register kernel: K <= 32 contexts as up to eight 128-bit blocks.
///
/// Why it is fast: from one draw to the next the only dependency is the drawn
/// context itself. Each step computes its weights twice, as if the previous
/// draw were not yet counted (`w0`) and as if it were counted in every lane
/// (`w1`: n_dk + 1 within the same scene, n_k + 1), and picks lane by lane
/// with the previous draw's one-hot mask; both are off the critical path,
/// which is left with the blend, the blocked scan, u * total, the compare,
/// and turning the count back into a mask, all in vector registers. The
/// scene's nd row and nk live in registers; nw rows (padded to whole blocks)
/// are loaded and stored whole, so store-to-load forwarding always meets a
/// same-size store. Only SSE2 operations are used, so the baseline build and
/// the AVX2 build run the same arithmetic; there is no FMA.
#[cfg(target_arch = "x86_64")]
mod simd {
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
        let nb = k.div_ceil(4);
        assert!((1..=MAX_BLOCKS).contains(&nb), "k = {k} out of the kernel's range");
        match isa {
            Isa::Sse2 => {}
            Isa::Avx2 => assert!(has_avx2()),
            Isa::Avx512 => assert!(has_avx512()),
        }
        assert!(fits(c.nk), "too many tokens for the f32 kernel");
        // The 512-bit kernel holds 16 contexts a register, rows padded to
        // match; at K <= ZMM_FROM * 4 - 4 the 128-bit one, in its AVX-512
        // build, is faster (a shorter chain from one draw to the next).
        let zmm = isa == Isa::Avx512 && nb >= ZMM_FROM;
        let kp = if zmm { 16 * nb.div_ceil(4) } else { 4 * nb };
        // Padded copies: every row a whole number of blocks, padding zero.
        let mut nw = vec![0u32; c.nw.len() / k * kp];
        for (dst, src) in nw.chunks_exact_mut(kp).zip(c.nw.chunks_exact(k)) {
            dst[..k].copy_from_slice(src);
        }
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
                                zmm::kernel::<$n>(rng, pr, k, c.nd, &mut nw, &mut nk, t, first)
                            },
                            // SAFETY: as above.
                            ($n, Isa::Avx512) => unsafe {
                                kernel_avx512::<$n>(rng, pr, k, c.nd, &mut nw, &mut nk, t, first)
                            },
                            // SAFETY: the CPU has AVX2 and POPCNT (asserted above).
                            ($n, Isa::Avx2) => unsafe {
                                kernel_avx2::<$n>(rng, pr, k, c.nd, &mut nw, &mut nk, t, first)
                            },
                            // SAFETY: SSE2 is part of the x86_64 baseline.
                            ($n, Isa::Sse2) => unsafe {
                                kernel_sse2::<$n>(rng, pr, k, c.nd, &mut nw, &mut nk, t, first)
                            },
                        )*
                        _ => unreachable!(),
                    }
                };
            }
            dispatch!(1 2 3 4 5 6 7 8);
        }
        for (src, dst) in nw.chunks_exact(kp).zip(c.nw.chunks_exact_mut(k)) {
            dst.copy_from_slice(&src[..k]);
        }
        for (j, n) in c.nk.iter_mut().enumerate() {
            *n = nk[j / 4][j % 4];
        }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn load(a: &[u32; 4]) -> __m128i {
        // SAFETY: `a` is 16 readable bytes; loadu has no alignment demand.
        unsafe { _mm_loadu_si128(a.as_ptr().cast()) }
    }

    #[target_feature(enable = "sse2")]
    #[inline]
    fn store(a: &mut [u32; 4], v: __m128i) {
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
                    _mm_castsi128_ps(_mm_cmpgt_epi32(
                        iota[b],
                        _mm_sub_epi32(kv1, _mm_set1_epi32(1)),
                    ))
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
                    let mut buf = [[0u32; 4]; NB];
                    for (j, &n) in row_d.iter().enumerate() {
                        buf[j / 4][j % 4] = n;
                    }
                    let mut nd_v: [__m128i; NB] = from_fn(|b| load(&buf[b]));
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
                    let tz =
                        [_mm512_permute_ps::<0xFF>(local[0]), _mm512_permute_ps::<0xFF>(local[1])];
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
                        bits |=
                            (_mm512_mask_cmp_ps_mask::<_CMP_LE_OQ>(m, cdf, u) as u32) << (16 * z);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small random state: scenes of the given lengths, random assignments.
    fn state(k: usize, v: usize, lens: &[usize], seed: u64) -> (Vec<u32>, Vec<u32>, Vec<usize>) {
        let mut rng = Rng::new(seed);
        let mut objects = vec![];
        let mut z = vec![];
        let mut starts = vec![0];
        for &len in lens {
            for _ in 0..len {
                objects.push(rng.below(v) as u32);
                z.push(rng.below(k) as u32);
            }
            starts.push(objects.len());
        }
        (objects, z, starts)
    }

    fn counts(k: usize, v: usize, objects: &[u32], z: &[u32], starts: &[usize]) -> [Vec<u32>; 3] {
        let d = starts.len() - 1;
        let (mut nd, mut nw, mut nk) = (vec![0; d * k], vec![0; v * k], vec![0; k]);
        for s in 0..d {
            for j in starts[s]..starts[s + 1] {
                let (w, c) = (objects[j] as usize, z[j] as usize);
                nd[s * k + c] += 1;
                nw[w * k + c] += 1;
                nk[c] += 1;
            }
        }
        [nd, nw, nk]
    }

    /// Every path the machine can run, plus the dispatching `sweep_fast`.
    fn paths(k: usize) -> Vec<Option<Path>> {
        let mut p = vec![None, Some(Path::Scalar)];
        #[cfg(target_arch = "x86_64")]
        if k <= 4 * simd::MAX_BLOCKS {
            p.push(Some(Path::Sse2));
            if simd::has_avx2() {
                p.push(Some(Path::Avx2));
            }
            if simd::has_avx512() {
                p.push(Some(Path::Avx512));
            }
        }
        p
    }

    #[test]
    fn fast_and_plain_sweeps_agree_bit_for_bit() {
        // Varied scene lengths, empty ones among them (first, inner, last).
        let lens = [0, 25, 1, 0, 0, 40, 3, 2, 60, 0, 17, 1, 33, 0];
        let ks = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 20, 24, 25, 29, 32, 33, 40];
        for (seed, k) in ks.into_iter().enumerate() {
            let v = 30;
            let (objects, z0, starts) = state(k, v, &lens, seed as u64 + 1);
            let pr = Priors { alpha: 0.9, beta: 0.01, vbeta: 0.3 };
            // Five whole sweeps (one call of five if `batched`), then one
            // over scenes 2..9 only (`first` > 0).
            let run = |path: Option<Option<Path>>, batched: bool| {
                let mut z = z0.clone();
                let [mut nd, mut nw, mut nk] = counts(k, v, &objects, &z, &starts);
                let mut rng = Rng::new(99);
                let mut sweep = |z: &mut [u32], nd: &mut [u32], a: usize, b: usize, n: usize| {
                    let (s, e) = (starts[a], starts[b]);
                    let st: Vec<usize> = starts[a..=b].iter().map(|x| x - s).collect();
                    let c = Counts { k, nd, nw: &mut nw, nk: &mut nk };
                    let t = Tokens { objects: &objects[s..e], z: &mut z[s..e], starts: &st };
                    match (path, n) {
                        (None, _) => sweep_plain(&mut rng, pr, c, t, a),
                        (Some(None), 1) => sweep_fast(&mut rng, pr, c, t, a),
                        (Some(None), n) => sweeps_fast(n, &mut rng, pr, c, t, a),
                        (Some(Some(p)), 1) => sweep_with(p, &mut rng, pr, c, t, a),
                        (Some(Some(p)), n) => sweeps_with(p, n, &mut rng, pr, c, t, a),
                    }
                };
                if batched {
                    sweep(&mut z, &mut nd, 0, lens.len(), 5);
                } else {
                    for _ in 0..5 {
                        sweep(&mut z, &mut nd, 0, lens.len(), 1);
                    }
                }
                sweep(&mut z, &mut nd, 2, 9, 1);
                (z, nd, nw, nk)
            };
            let want = run(None, false);
            if k > 1 {
                assert_ne!(want.0, z0, "k = {k}: the sweeps moved nothing");
            }
            // The counts still describe the assignments.
            assert_eq!(counts(k, v, &objects, &want.0, &starts), [want.1.clone(), want.2, want.3]);
            let want = run(None, false);
            for p in paths(k) {
                assert_eq!(run(Some(p), false), want, "k = {k}, path {p:?}");
                assert_eq!(run(Some(p), true), want, "k = {k}, path {p:?}, five sweeps a call");
            }
        }
    }

    #[test]
    fn the_blocked_scan_is_the_running_sum() {
        let x: Vec<f32> = (1..=11).map(|i| i as f32).collect();
        let mut c = x.clone();
        let total = block_prefix(&mut c);
        let want: Vec<f32> = x
            .iter()
            .scan(0.0, |s, v| {
                *s += v;
                Some(*s)
            })
            .collect();
        assert_eq!(c, want);
        assert_eq!(total, 66.0);
    }

    #[test]
    fn the_step_follows_the_conditional() {
        // One token alone in its scene, k = 3: the draws follow
        // (0 + alpha)(n_wk + beta)/(n_k + V beta) exactly.
        let pr = Priors { alpha: 1.0, beta: 1.0, vbeta: 2.0 };
        let mut rng = Rng::new(5);
        let mut hits = [0usize; 3];
        let mut cdf = [0.0; 3];
        let n = 200_000;
        let (mut nd, mut nw, mut nk) = ([1, 0, 0], [1, 3, 0], [5, 6, 2]);
        for _ in 0..n {
            let z = resample_plain(&mut rng, pr, &mut nd, &mut nw, &mut nk, 0, &mut cdf);
            hits[z] += 1;
            // Put the token back on context 0 for the next draw.
            nd[z] -= 1;
            nw[z] -= 1;
            nk[z] -= 1;
            nd[0] += 1;
            nw[0] += 1;
            nk[0] += 1;
        }
        // With the token removed: nw = [0, 3, 0], nk = [4, 6, 2].
        let w = [1.0 * 1.0 / 6.0, 1.0 * 4.0 / 8.0, 1.0 * 1.0 / 4.0];
        let s: f64 = w.iter().sum();
        for c in 0..3 {
            let got = hits[c] as f64 / n as f64;
            assert!((got - w[c] / s).abs() < 0.005, "context {c}: {got} vs {}", w[c] / s);
        }
    }
}

/// An A/B harness, not a test: every path in turns on the benchmark corpus,
/// timed by the thread's CPU time (steadier than wall time on a shared
/// machine). `K=25 cargo test --release -p cinet-lda --lib path_timings --
/// --ignored --nocapture`. It asserts nothing.
#[cfg(test)]
mod timing {
    use super::*;

    fn cpu_ns() -> u64 {
        let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap();
        s.split_whitespace().next().unwrap().parse().unwrap()
    }

    #[test]
    #[ignore]
    fn path_timings() {
        let k: usize = std::env::var("K").ok().and_then(|s| s.parse().ok()).unwrap_or(10);
        let world = crate::synth::sample_world(&crate::synth::WorldParams {
            seed: 1,
            ..crate::synth::WorldParams::new(k, 1440)
        })
        .unwrap();
        let params =
            crate::LdaParams { sweeps: 0, seed: 1, ..crate::LdaParams::new(k) }.check().unwrap();
        let m0 = crate::LdaModel::init(&world.corpus, &params);
        let mut ps = vec![Path::Scalar];
        #[cfg(target_arch = "x86_64")]
        {
            ps.push(Path::Sse2);
            if simd::has_avx2() {
                ps.push(Path::Avx2);
            }
            if simd::has_avx512() {
                ps.push(Path::Avx512);
            }
        }
        for round in 0..3 {
            for &p in &ps {
                let mut m = m0.clone();
                let t0 = cpu_ns();
                for _ in 0..100 {
                    let pr = m.priors();
                    let c = Counts { k: m.k, nd: &mut m.nd, nw: &mut m.nw, nk: &mut m.nk };
                    let t = Tokens { objects: &m.objects, z: &mut m.z, starts: &m.starts };
                    sweep_with(p, &mut m.rng, pr, c, t, 0);
                }
                let s = (cpu_ns() - t0) as f64 / 1e9;
                println!(
                    "round {round} k {k} {p:?}: {:.1} M tok/s (cpu)",
                    100.0 * m.tokens() as f64 / s / 1e6
                );
            }
        }
    }
}
