//! The interleaved sampler ([`crate::Sampler::Interleaved`]): two scenes in
//! flight, their tokens taken in turns, so the CPU runs two chains of
//! dependent draws at once instead of one. Opt-in: it is not the chain of
//! the exact sampler, whose draws every committed result was made with.
//!
//! What differs from the exact step: the scenes are cut into two streams of
//! about equal tokens (scenes `0..h` and `h..D`), and a sweep takes one token
//! from each in turn, each stream going through its scenes in order (the
//! stream that runs out first leaves the other to finish alone). n_dk is
//! exact (a scene is in one stream). n_wk is exact too: the steps read and
//! write nw rows in program order, so a token sees the other stream's last
//! draw of the same object (the CPU forwards the store; no fix-up needed).
//! Only n_k is stale: the weights use 1 / (n_k + V beta) as it stood at the
//! last refresh, every [`REFRESH`] draws, with the token's own count removed
//! (1 / (n_k - 1 + V beta) in its old context). n_k itself is kept exact.
//! n_k is in the thousands where this matters, and a few dozen draws move
//! it by a few counts, so the conditional barely changes; the recovery tests
//! and the benchmark check that it does not show.
//!
//! Not keeping n_k exact is what breaks the chain: with it exact, each
//! draw would wait for the other stream's. Within a stream the draw is
//! computed straight from the counts (no weights computed twice, as the
//! exact kernel does), which halves the arithmetic; the other stream hides
//! the longer chain.
//!
//! The arithmetic, defined by [`sweep_scalar`]: weight_k = ((n_dk + alpha) *
//! (n_wk + beta)) * inv_k, then [`super::block_prefix`], u = uniform_f32 *
//! total, and the draw counted as in the exact step. The register kernel
//! does the same operations, so the two agree bit for bit (tested), and
//! a seed gives the same chain on every machine.

use super::{block_prefix, count_below, Counts, Priors, Tokens};
use crate::rng::Rng;

/// Draws between refreshes of the stale 1 / (n_k + V beta).
pub(crate) const REFRESH: usize = 32;

/// The first scene of the second stream: the first scene with at least half
/// the tokens before it (so 0 only if there are no tokens).
fn split(starts: &[usize]) -> usize {
    let total = starts.last().copied().unwrap_or(0);
    let d = starts.len().saturating_sub(1);
    starts[..d].partition_point(|&s| 2 * s < total)
}

/// A stream's place: the scene `scene` whose tokens `j..hi` are still to
/// come, and the scenes `next..end` after it.
#[derive(Clone, Copy)]
struct Cursor {
    scene: usize,
    j: usize,
    hi: usize,
    next: usize,
    end: usize,
}

impl Cursor {
    fn new(from: usize, to: usize) -> Cursor {
        Cursor { scene: from, j: 0, hi: 0, next: from, end: to }
    }

    /// Moves on to the next scene with tokens; false if none is left.
    #[inline]
    fn advance(&mut self, starts: &[usize]) -> bool {
        while self.j == self.hi {
            if self.next >= self.end {
                return false;
            }
            self.scene = self.next;
            self.j = starts[self.next];
            self.hi = starts[self.next + 1];
            self.next += 1;
        }
        true
    }
}

/// `n` interleaved sweeps: the register kernel where it applies, else
/// [`sweep_scalar`]; the same draws either way.
pub(crate) fn sweeps(n: usize, rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    #[cfg(target_arch = "x86_64")]
    if c.k <= 32 && super::simd::fits(c.nk) {
        return simd::sweeps(super::simd::has_avx2(), n, rng, pr, c, t, first);
    }
    for _ in 0..n {
        let c = Counts { k: c.k, nd: &mut *c.nd, nw: &mut *c.nw, nk: &mut *c.nk };
        let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
        sweep_scalar(rng, pr, c, t, first);
    }
}

/// One interleaved sweep, plainly: the definition the register kernel
/// follows. Any K.
pub(crate) fn sweep_scalar(rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    let k = c.k;
    let h = split(t.starts);
    let mut cur = [Cursor::new(0, h), Cursor::new(h, t.starts.len() - 1)];
    let mut live = [true, true];
    let (mut inv, mut invm, mut cdf) = (vec![0.0f32; k], vec![0.0f32; k], vec![0.0f32; k]);
    let mut draws = 0usize;
    while live[0] || live[1] {
        for s in 0..2 {
            if !live[s] {
                continue;
            }
            if !cur[s].advance(t.starts) {
                live[s] = false;
                continue;
            }
            if draws.is_multiple_of(REFRESH) {
                for ((i, im), &n) in inv.iter_mut().zip(&mut invm).zip(&*c.nk) {
                    *i = 1.0 / (n as f32 + pr.vbeta);
                    *im = 1.0 / (n.saturating_sub(1) as f32 + pr.vbeta);
                }
            }
            draws += 1;
            let j = cur[s].j;
            cur[s].j += 1;
            let d = first + cur[s].scene;
            let nd = &mut c.nd[d * k..(d + 1) * k];
            let w = t.objects[j] as usize;
            let nw = &mut c.nw[w * k..(w + 1) * k];
            let old = t.z[j] as usize;
            nd[old] -= 1;
            nw[old] -= 1;
            for (i, cd) in cdf.iter_mut().enumerate() {
                let v = if i == old { invm[i] } else { inv[i] };
                *cd = ((nd[i] as f32 + pr.alpha) * (nw[i] as f32 + pr.beta)) * v;
            }
            let total = block_prefix(&mut cdf);
            let u = rng.uniform_f32() * total;
            let new = count_below(&cdf, u);
            nd[new] += 1;
            nw[new] += 1;
            c.nk[old] -= 1;
            c.nk[new] += 1;
            t.z[j] = new as u32;
        }
    }
}

/// The register kernel (x86_64, K <= 32): blocks of four contexts in
/// 128-bit registers, as in the exact kernel.
#[cfg(target_arch = "x86_64")]
mod simd {
    use super::super::simd::{has_avx2, load, store};
    use super::super::{Counts, Priors, Tokens};
    use super::{split, Cursor, REFRESH};
    use crate::rng::Rng;
    use std::arch::x86_64::*;

    /// -1 at index 32, 0 elsewhere: four lanes from `32 - c + 4 b` are
    /// block b of the one-hot mask of context c (c < 32, b < 8).
    static ONE_HOT: [i32; 64] = {
        let mut t = [0i32; 64];
        t[32] = -1;
        t
    };

    /// `n` sweeps on padded copies of nw and n_k: the 256-bit kernel if
    /// `wide` (the CPU must have AVX2), else the 128-bit SSE2 one.
    pub(super) fn sweeps(
        wide: bool,
        n: usize,
        rng: &mut Rng,
        pr: Priors,
        c: Counts,
        t: Tokens,
        first: usize,
    ) {
        let k = c.k;
        let nb = k.div_ceil(4);
        assert!((1..=8).contains(&nb), "k = {k} out of the kernel's range");
        assert!(!wide || has_avx2(), "no AVX2 for the 256-bit kernel");
        // Rows of whole registers: 8 lanes for the 256-bit kernel, 4 else.
        let kp = if wide { 8 * k.div_ceil(8) } else { 4 * nb };
        let mut nw = vec![0u32; c.nw.len() / k * kp];
        for (dst, src) in nw.chunks_exact_mut(kp).zip(c.nw.chunks_exact(k)) {
            dst[..k].copy_from_slice(src);
        }
        let mut cnt = [0u32; 32];
        cnt[..k].copy_from_slice(c.nk);
        for _ in 0..n {
            let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
            macro_rules! dispatch {
                ($($n:literal $y:literal)*) => {
                    match (nb, wide) {
                        $(
                            // SAFETY: the CPU has AVX2 (asserted above).
                            ($n, true) => unsafe {
                                kernel_ymm::<$n, $y>(rng, pr, k, c.nd, &mut nw, &mut cnt, t, first)
                            },
                            // SAFETY: SSE2 is part of the x86_64 baseline.
                            ($n, false) => unsafe {
                                kernel_sse2::<$n>(rng, pr, k, c.nd, &mut nw, &mut cnt, t, first)
                            },
                        )*
                        _ => unreachable!(),
                    }
                };
            }
            dispatch!(1 1 2 1 3 2 4 2 5 3 6 3 7 4 8 4);
        }
        for (src, dst) in nw.chunks_exact(kp).zip(c.nw.chunks_exact_mut(k)) {
            dst.copy_from_slice(&src[..k]);
        }
        c.nk.copy_from_slice(&cnt[..k]);
    }

    /// `mask ? b : a` lane by lane, in SSE2.
    #[target_feature(enable = "sse2")]
    #[inline]
    fn select_sse2(a: __m128, b: __m128, mask: __m128) -> __m128 {
        _mm_or_ps(_mm_and_ps(mask, b), _mm_andnot_ps(mask, a))
    }

    /// Loads block `b` of an unpadded row of `k` counts (the last block
    /// zero-padded past `k`).
    #[target_feature(enable = "sse2")]
    #[inline]
    fn load_row<const NB: usize>(row: &[u32], b: usize) -> __m128i {
        if b + 1 < NB {
            let q: &[u32; 4] = row[4 * b..4 * b + 4].try_into().unwrap();
            load(q)
        } else {
            let mut tail = [0u32; 4];
            tail[..row.len() - 4 * b].copy_from_slice(&row[4 * b..]);
            load(&tail)
        }
    }

    /// Stores block `b` into an unpadded row of `k` counts.
    #[target_feature(enable = "sse2")]
    #[inline]
    fn store_row<const NB: usize>(row: &mut [u32], b: usize, v: __m128i) {
        if b + 1 < NB {
            let q: &mut [u32; 4] = (&mut row[4 * b..4 * b + 4]).try_into().unwrap();
            store(q, v)
        } else {
            let mut tail = [0u32; 4];
            store(&mut tail, v);
            let n = row.len() - 4 * b;
            row[4 * b..].copy_from_slice(&tail[..n]);
        }
    }

    // Written as a macro, as the exact kernel's (one build here: the
    // 256-bit kernel serves AVX2).
    macro_rules! define_kernel {
        ($name:ident, $features:literal, $select:ident) => {
            /// One sweep. `nw` is V x 4NB, padded with zeros; `cnt` is n_k,
            /// padded with zeros; fewer than 2^24 tokens in all.
            #[allow(clippy::too_many_arguments)]
            #[target_feature(enable = $features)]
            fn $name<const NB: usize>(
                rng: &mut Rng,
                pr: Priors,
                k: usize,
                nd: &mut [u32],
                nw: &mut [u32],
                cnt: &mut [u32; 32],
                t: Tokens,
                first: usize,
            ) {
                use std::array::from_fn;
                debug_assert!(k <= 4 * NB && k + 4 > 4 * NB);
                let last = _mm_setr_epi32(0, 1, 2, 3);
                let last = _mm_add_epi32(last, _mm_set1_epi32(4 * (NB as i32 - 1)));
                // alpha in real lanes, 0 in the padding, whose weights are
                // then 0.
                let real = _mm_castsi128_ps(_mm_cmplt_epi32(last, _mm_set1_epi32(k as i32)));
                let alpha: [__m128; NB] = from_fn(|b| {
                    let a = _mm_set1_ps(pr.alpha);
                    if b + 1 == NB {
                        _mm_and_ps(a, real)
                    } else {
                        a
                    }
                });
                // NaN in lanes K-1 and up of the last block (OR-ed into u,
                // `cdf <= u` is false there: the draw is at most K - 1), and
                // from lane K up for the compare one lane to the left.
                let uncounted =
                    _mm_castsi128_ps(_mm_cmpgt_epi32(last, _mm_set1_epi32(k as i32 - 2)));
                let uncounted_left =
                    _mm_castsi128_ps(_mm_cmpgt_epi32(last, _mm_set1_epi32(k as i32 - 1)));
                let beta = _mm_set1_ps(pr.beta);
                let vbeta = _mm_set1_ps(pr.vbeta);
                let one = _mm_set1_ps(1.0);
                let zero = _mm_setzero_ps();
                let zi = _mm_setzero_si128();
                let mut r = rng.clone();

                // nw as rows of NB blocks.
                let rows: &mut [[[u32; 4]; NB]] = nw.as_chunks_mut::<4>().0.as_chunks_mut::<NB>().0;
                // The scene bounds index the tokens unchecked below.
                assert!(t.starts.windows(2).all(|w| w[0] <= w[1]), "scene bounds out of order");
                let n_tok = t.starts.last().copied().unwrap_or(0);
                assert!(
                    n_tok <= t.z.len() && n_tok <= t.objects.len(),
                    "scene bounds past the tokens"
                );
                let h = split(t.starts);
                let mut inv = [zero; NB];
                let mut invm = [zero; NB];
                let mut until_refresh = 0usize;

                // A stream whose scene is done: its row back, the next
                // scene's in (`$ndv` holds the row in registers from the
                // scene's first draw to its end), or `$live` false if none.
                macro_rules! switch {
                    ($cur:ident, $ndv:ident, $loaded:ident, $live:ident) => {
                        if $loaded {
                            let d = first + $cur.scene;
                            let row_d = &mut nd[d * k..(d + 1) * k];
                            for b in 0..NB {
                                store_row::<NB>(row_d, b, $ndv[b]);
                            }
                            $loaded = false;
                        }
                        if $cur.advance(t.starts) {
                            let d = first + $cur.scene;
                            let row_d = &nd[d * k..(d + 1) * k];
                            $ndv = from_fn(|b| load_row::<NB>(row_d, b));
                            $loaded = true;
                        } else {
                            $live = false;
                        }
                    };
                }
                // n_k's changes since the last refresh, in four arrays (the
                // two streams' removals and additions): one array would
                // chain every draw's read-modify-write of a few counters
                // through memory. Folded into `cnt` at each refresh.
                let mut delta = [[0u32; 32]; 4];
                // 1 / (n_k + V beta) and 1 / (n_k - 1 + V beta) afresh.
                macro_rules! refresh {
                    () => {
                        for i in 0..32 {
                            let mut n = cnt[i];
                            for dl in &mut delta {
                                n = n.wrapping_add(dl[i]);
                                dl[i] = 0;
                            }
                            cnt[i] = n;
                        }
                        for b in 0..NB {
                            let q: &[u32; 4] = cnt[4 * b..4 * b + 4].try_into().unwrap();
                            let c = load(q);
                            // n - 1 where n > 0 (saturating, as the plain code).
                            let m = _mm_add_epi32(c, _mm_cmpgt_epi32(c, zi));
                            inv[b] = _mm_div_ps(one, _mm_add_ps(_mm_cvtepi32_ps(c), vbeta));
                            invm[b] = _mm_div_ps(one, _mm_add_ps(_mm_cvtepi32_ps(m), vbeta));
                        }
                    };
                }
                // One draw of a stream with a token left in its scene.
                macro_rules! draw {
                    ($cur:ident, $ndv:ident, $s:literal) => {{
                        let j = $cur.j;
                        $cur.j += 1;
                        // SAFETY: j < hi <= the tokens (checked above).
                        let (old, w) = unsafe {
                            (*t.z.get_unchecked(j) as usize, *t.objects.get_unchecked(j) as usize)
                        };
                        // Contexts are below K <= 32; the mask only spares a check.
                        let old = old & 31;
                        // SAFETY: 32 - old + 32 <= 64 entries.
                        let hot = unsafe { ONE_HOT.as_ptr().add(32 - old) };
                        let eo: [__m128i; NB] = from_fn(|b| {
                            // SAFETY: 16 readable bytes (4 b + 4 <= 32).
                            unsafe { _mm_loadu_si128(hot.add(4 * b).cast()) }
                        });
                        let nd0: [__m128i; NB] = from_fn(|b| _mm_add_epi32($ndv[b], eo[b]));
                        let row: &mut [[u32; 4]; NB] = &mut rows[w];
                        let row0: [__m128i; NB] = from_fn(|b| _mm_add_epi32(load(&row[b]), eo[b]));
                        let wts: [__m128; NB] = from_fn(|b| {
                            let iv = $select(inv[b], invm[b], _mm_castsi128_ps(eo[b]));
                            let a = _mm_add_ps(_mm_cvtepi32_ps(nd0[b]), alpha[b]);
                            let bw = _mm_add_ps(_mm_cvtepi32_ps(row0[b]), beta);
                            _mm_mul_ps(_mm_mul_ps(a, bw), iv)
                        });
                        // The blocked scan of `block_prefix`.
                        let local: [__m128; NB] = from_fn(|b| {
                            let x = wts[b];
                            // [0, x0, 0, x2].
                            let left = _mm_castsi128_ps(_mm_slli_epi64::<32>(_mm_castps_si128(x)));
                            let s = _mm_add_ps(x, left);
                            _mm_add_ps(s, _mm_shuffle_ps::<0x50>(zero, s))
                        });
                        let mut cdf = local;
                        let mut carries = [zero; NB];
                        let mut carry = zero;
                        for b in 1..NB {
                            let tb = _mm_shuffle_ps::<0xFF>(local[b - 1], local[b - 1]);
                            carry = if b == 1 { tb } else { _mm_add_ps(carry, tb) };
                            carries[b] = carry;
                            cdf[b] = _mm_add_ps(local[b], carry);
                        }
                        let tl = _mm_shuffle_ps::<0xFF>(local[NB - 1], local[NB - 1]);
                        let total = if NB == 1 { tl } else { _mm_add_ps(carry, tl) };
                        let uni = _mm_set1_ps(r.uniform_f32());
                        let u = _mm_mul_ps(uni, total);
                        let u_last = _mm_mul_ps(_mm_or_ps(uni, uncounted), total);
                        let u_left = _mm_mul_ps(_mm_or_ps(uni, uncounted_left), total);
                        // The draw is the first lane above u whose left
                        // neighbour is not (cumulative weights never
                        // decrease): one-hot from two compares, the left
                        // neighbour's cumulative weight being the carry
                        // plus the local sum one lane over (0 left of
                        // lane 0).
                        let e: [__m128i; NB] = from_fn(|b| {
                            let ub = if b + 1 == NB { u_last } else { u };
                            let ul = if b + 1 == NB { u_left } else { u };
                            let le = _mm_cmple_ps(cdf[b], ub);
                            let shifted =
                                _mm_castsi128_ps(_mm_slli_si128::<4>(_mm_castps_si128(local[b])));
                            let left =
                                if b == 0 { shifted } else { _mm_add_ps(shifted, carries[b]) };
                            _mm_castps_si128(_mm_andnot_ps(le, _mm_cmple_ps(left, ul)))
                        });
                        let mut bits = 0u32;
                        for (b, x) in e.iter().enumerate() {
                            bits |= (_mm_movemask_ps(_mm_castsi128_ps(*x)) as u32) << (4 * b);
                        }
                        // One bit, below K (the mask only spares a check).
                        let new = bits.trailing_zeros() as usize & 31;
                        debug_assert!(bits == 1 << new, "{bits:b}");
                        for b in 0..NB {
                            store(&mut row[b], _mm_sub_epi32(row0[b], e[b]));
                        }
                        $ndv = from_fn(|b| _mm_sub_epi32(nd0[b], e[b]));
                        delta[2 * $s][old] = delta[2 * $s][old].wrapping_sub(1);
                        delta[2 * $s + 1][new] = delta[2 * $s + 1][new].wrapping_add(1);
                        // SAFETY: as above.
                        unsafe { *t.z.get_unchecked_mut(j) = new as u32 };
                    }};
                }

                let (mut c0, mut c1) = (Cursor::new(0, h), Cursor::new(h, t.starts.len() - 1));
                let (mut nd0v, mut nd1v) = ([zi; NB], [zi; NB]);
                let (mut l0, mut l1) = (false, false);
                let (mut live0, mut live1) = (true, true);
                // Both streams in turns while both have tokens. The rare
                // branches (a scene's end; a refresh, which falls before
                // the first of the two draws as the count is even here) come
                // first, so the two draws are one straight run of code,
                // which the CPU overlaps. Memory is touched in program
                // order, so the second draw sees the first's update of a
                // shared nw row. A stream's end moves no count and draws no
                // number, so handing over to the other alone then keeps the
                // order of the plain sweep.
                loop {
                    if c0.j == c0.hi {
                        switch!(c0, nd0v, l0, live0);
                    }
                    if c1.j == c1.hi {
                        switch!(c1, nd1v, l1, live1);
                    }
                    if !(live0 && live1) {
                        break;
                    }
                    if until_refresh == 0 {
                        refresh!();
                        until_refresh = REFRESH;
                    }
                    until_refresh -= 2;
                    draw!(c0, nd0v, 0);
                    draw!(c1, nd1v, 1);
                }
                for (mut c, mut v, mut l, mut live) in
                    [(c0, nd0v, l0, live0), (c1, nd1v, l1, live1)]
                {
                    loop {
                        if c.j == c.hi {
                            switch!(c, v, l, live);
                        }
                        if !live {
                            break;
                        }
                        if until_refresh == 0 {
                            refresh!();
                            until_refresh = REFRESH;
                        }
                        until_refresh -= 1;
                        draw!(c, v, 0);
                    }
                }
                refresh!();
                *rng = r;
            }
        };
    }

    define_kernel!(kernel_sse2, "sse2", select_sse2);

    /// 8 lanes from `row[8 y..]` of an unpadded row of `k` counts (zero
    /// past `k`), for the last register through a copy.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn load_row8<const NY: usize>(row: &[u32], y: usize) -> __m256i {
        let mut tmp = [0u32; 8];
        let src: &[u32] = if y + 1 < NY {
            &row[8 * y..8 * y + 8]
        } else {
            let n = row.len() - 8 * y;
            tmp[..n].copy_from_slice(&row[8 * y..]);
            &tmp
        };
        // SAFETY: `src` has 8 readable lanes.
        unsafe { _mm256_loadu_si256(src.as_ptr().cast()) }
    }

    /// Stores register `y` into an unpadded row of `k` counts.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn store_row8<const NY: usize>(row: &mut [u32], y: usize, v: __m256i) {
        if y + 1 < NY {
            let dst = &mut row[8 * y..8 * y + 8];
            // SAFETY: `dst` has 8 writable lanes.
            unsafe { _mm256_storeu_si256(dst.as_mut_ptr().cast(), v) }
        } else {
            let mut tmp = [0u32; 8];
            // SAFETY: `tmp` has 8 writable lanes.
            unsafe { _mm256_storeu_si256(tmp.as_mut_ptr().cast(), v) };
            let n = row.len() - 8 * y;
            row[8 * y..].copy_from_slice(&tmp[..n]);
        }
    }

    /// The SSE2 kernel's operations on 256-bit registers: two blocks of
    /// four a register, every step lane by lane as there (the scan's
    /// shuffles and shifts stay within 128-bit halves, which are the
    /// blocks), the carries between blocks still one by one; so the same
    /// draws. NB blocks (K <= 4 NB < K + 4) in NY = ceil(NB / 2) registers;
    /// `nw` rows of 8 NY lanes, zero past K; `cnt` n_k, zero past K.
    #[allow(clippy::too_many_arguments)]
    #[target_feature(enable = "avx2,popcnt,bmi1")]
    fn kernel_ymm<const NB: usize, const NY: usize>(
        rng: &mut Rng,
        pr: Priors,
        k: usize,
        nd: &mut [u32],
        nw: &mut [u32],
        cnt: &mut [u32; 32],
        t: Tokens,
        first: usize,
    ) {
        use std::array::from_fn;
        debug_assert!(k <= 4 * NB && k + 4 > 4 * NB && NY == NB.div_ceil(2));
        let lanes = |y: usize| {
            let i = 8 * y as i32;
            _mm256_setr_epi32(i, i + 1, i + 2, i + 3, i + 4, i + 5, i + 6, i + 7)
        };
        let last = lanes(NY - 1);
        let alpha: [__m256; NY] = from_fn(|y| {
            let real = _mm256_cmpgt_epi32(_mm256_set1_epi32(k as i32), lanes(y));
            _mm256_and_ps(_mm256_set1_ps(pr.alpha), _mm256_castsi256_ps(real))
        });
        // NaN from lane K-1 up (the draw is at most K - 1), and from lane K
        // up for the compare one lane to the left; only the last register
        // has such lanes.
        let uncounted =
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(last, _mm256_set1_epi32(k as i32 - 2)));
        let uncounted_left =
            _mm256_castsi256_ps(_mm256_cmpgt_epi32(last, _mm256_set1_epi32(k as i32 - 1)));
        let beta = _mm256_set1_ps(pr.beta);
        let vbeta = _mm256_set1_ps(pr.vbeta);
        let one = _mm256_set1_ps(1.0);
        let zero = _mm256_setzero_ps();
        let zero4 = _mm_setzero_ps();
        let zi = _mm256_setzero_si256();
        let mut r = rng.clone();

        let rows: &mut [[[u32; 8]; NY]] = nw.as_chunks_mut::<8>().0.as_chunks_mut::<NY>().0;
        // The scene bounds index the tokens unchecked below.
        assert!(t.starts.windows(2).all(|w| w[0] <= w[1]), "scene bounds out of order");
        let n_tok = t.starts.last().copied().unwrap_or(0);
        assert!(n_tok <= t.z.len() && n_tok <= t.objects.len(), "scene bounds past the tokens");
        let h = split(t.starts);
        let mut inv = [zero; NY];
        let mut invm = [zero; NY];
        let mut until_refresh = 0usize;
        // n_k's changes since the last refresh, in four arrays (the two
        // streams' removals and additions): one array would chain every
        // draw's read-modify-write of a few counters through memory.
        let mut delta = [[0u32; 32]; 4];

        macro_rules! switch {
            ($cur:ident, $ndv:ident, $loaded:ident, $live:ident) => {
                if $loaded {
                    let d = first + $cur.scene;
                    let row_d = &mut nd[d * k..(d + 1) * k];
                    for y in 0..NY {
                        store_row8::<NY>(row_d, y, $ndv[y]);
                    }
                    $loaded = false;
                }
                if $cur.advance(t.starts) {
                    let d = first + $cur.scene;
                    let row_d = &nd[d * k..(d + 1) * k];
                    $ndv = from_fn(|y| load_row8::<NY>(row_d, y));
                    $loaded = true;
                } else {
                    $live = false;
                }
            };
        }
        macro_rules! refresh {
            () => {
                for i in 0..32 {
                    let mut n = cnt[i];
                    for dl in &mut delta {
                        n = n.wrapping_add(dl[i]);
                        dl[i] = 0;
                    }
                    cnt[i] = n;
                }
                for y in 0..NY {
                    // SAFETY: 8 lanes of 32 (y < 4).
                    let c = unsafe { _mm256_loadu_si256(cnt.as_ptr().add(8 * y).cast()) };
                    // n - 1 where n > 0 (saturating, as the plain code).
                    let m = _mm256_add_epi32(c, _mm256_cmpgt_epi32(c, zi));
                    inv[y] = _mm256_div_ps(one, _mm256_add_ps(_mm256_cvtepi32_ps(c), vbeta));
                    invm[y] = _mm256_div_ps(one, _mm256_add_ps(_mm256_cvtepi32_ps(m), vbeta));
                }
            };
        }
        macro_rules! draw {
            ($cur:ident, $ndv:ident, $s:literal) => {{
                let j = $cur.j;
                $cur.j += 1;
                // SAFETY: j < hi <= the tokens (checked above).
                let (old, w) = unsafe {
                    (*t.z.get_unchecked(j) as usize, *t.objects.get_unchecked(j) as usize)
                };
                // Contexts are below K <= 32; the mask only spares a check.
                let old = old & 31;
                // SAFETY: 32 - old + 32 <= 64 entries.
                let hot = unsafe { ONE_HOT.as_ptr().add(32 - old) };
                let eo: [__m256i; NY] = from_fn(|y| {
                    // SAFETY: 32 readable bytes (8 y + 8 <= 32).
                    unsafe { _mm256_loadu_si256(hot.add(8 * y).cast()) }
                });
                let nd0: [__m256i; NY] = from_fn(|y| _mm256_add_epi32($ndv[y], eo[y]));
                let row: &mut [[u32; 8]; NY] = &mut rows[w];
                let row0: [__m256i; NY] = from_fn(|y| {
                    // SAFETY: 8 readable lanes.
                    let v = unsafe { _mm256_loadu_si256(row[y].as_ptr().cast()) };
                    _mm256_add_epi32(v, eo[y])
                });
                let wts: [__m256; NY] = from_fn(|y| {
                    let iv = _mm256_blendv_ps(inv[y], invm[y], _mm256_castsi256_ps(eo[y]));
                    let a = _mm256_add_ps(_mm256_cvtepi32_ps(nd0[y]), alpha[y]);
                    let bw = _mm256_add_ps(_mm256_cvtepi32_ps(row0[y]), beta);
                    _mm256_mul_ps(_mm256_mul_ps(a, bw), iv)
                });
                // The blocked scan, both halves at once.
                let local: [__m256; NY] = from_fn(|y| {
                    let x = wts[y];
                    // [0, x0, 0, x2] in each half.
                    let left = _mm256_castsi256_ps(_mm256_slli_epi64::<32>(_mm256_castps_si256(x)));
                    let s = _mm256_add_ps(x, left);
                    _mm256_add_ps(s, _mm256_shuffle_ps::<0x50>(zero, s))
                });
                // Each block's total in its four lanes; the carries block
                // by block, as `block_prefix` adds them.
                let tot: [__m256; NY] = from_fn(|y| _mm256_permute_ps::<0xFF>(local[y]));
                let blk = |b: usize| {
                    if b % 2 == 0 {
                        _mm256_castps256_ps128(tot[b / 2])
                    } else {
                        _mm256_extractf128_ps::<1>(tot[b / 2])
                    }
                };
                let mut carry = [zero4; 8];
                for b in 1..NB {
                    carry[b] = if b == 1 { blk(0) } else { _mm_add_ps(carry[b - 1], blk(b - 1)) };
                }
                let total = if NB == 1 { blk(0) } else { _mm_add_ps(carry[NB - 1], blk(NB - 1)) };
                let cy: [__m256; NY] = from_fn(|y| {
                    if y == 0 {
                        _mm256_insertf128_ps::<1>(zero, carry[1])
                    } else {
                        _mm256_set_m128(carry[2 * y + 1], carry[2 * y])
                    }
                });
                let cdf: [__m256; NY] = from_fn(|y| _mm256_add_ps(local[y], cy[y]));
                let uni = _mm256_set1_ps(r.uniform_f32());
                let total = _mm256_set_m128(total, total);
                let u = _mm256_mul_ps(uni, total);
                let u_last = _mm256_mul_ps(_mm256_or_ps(uni, uncounted), total);
                let u_left = _mm256_mul_ps(_mm256_or_ps(uni, uncounted_left), total);
                // One-hot from two compares, as in the SSE2 kernel.
                let e: [__m256i; NY] = from_fn(|y| {
                    let ub = if y + 1 == NY { u_last } else { u };
                    let ul = if y + 1 == NY { u_left } else { u };
                    let le = _mm256_cmp_ps::<_CMP_LE_OQ>(cdf[y], ub);
                    let shifted =
                        _mm256_castsi256_ps(_mm256_slli_si256::<4>(_mm256_castps_si256(local[y])));
                    let left = _mm256_add_ps(shifted, cy[y]);
                    let lok = _mm256_cmp_ps::<_CMP_LE_OQ>(left, ul);
                    _mm256_castps_si256(_mm256_andnot_ps(le, lok))
                });
                let mut bits = 0u32;
                for (y, x) in e.iter().enumerate() {
                    bits |= (_mm256_movemask_ps(_mm256_castsi256_ps(*x)) as u32) << (8 * y);
                }
                // One bit, below K (the mask only spares a check).
                let new = bits.trailing_zeros() as usize & 31;
                debug_assert!(bits == 1 << new, "{bits:b}");
                for y in 0..NY {
                    let v = _mm256_sub_epi32(row0[y], e[y]);
                    // SAFETY: 8 writable lanes.
                    unsafe { _mm256_storeu_si256(row[y].as_mut_ptr().cast(), v) };
                }
                $ndv = from_fn(|y| _mm256_sub_epi32(nd0[y], e[y]));
                delta[2 * $s][old] = delta[2 * $s][old].wrapping_sub(1);
                delta[2 * $s + 1][new] = delta[2 * $s + 1][new].wrapping_add(1);
                // SAFETY: as above.
                unsafe { *t.z.get_unchecked_mut(j) = new as u32 };
            }};
        }

        let (mut c0, mut c1) = (Cursor::new(0, h), Cursor::new(h, t.starts.len() - 1));
        let (mut nd0v, mut nd1v) = ([zi; NY], [zi; NY]);
        let (mut l0, mut l1) = (false, false);
        let (mut live0, mut live1) = (true, true);
        // As in the SSE2 kernel: the rare branches first, then the two draws
        // as one straight run of code.
        loop {
            if c0.j == c0.hi {
                switch!(c0, nd0v, l0, live0);
            }
            if c1.j == c1.hi {
                switch!(c1, nd1v, l1, live1);
            }
            if !(live0 && live1) {
                break;
            }
            if until_refresh == 0 {
                refresh!();
                until_refresh = REFRESH;
            }
            until_refresh -= 2;
            draw!(c0, nd0v, 0);
            draw!(c1, nd1v, 1);
        }
        for (mut c, mut v, mut l, mut live) in [(c0, nd0v, l0, live0), (c1, nd1v, l1, live1)] {
            loop {
                if c.j == c.hi {
                    switch!(c, v, l, live);
                }
                if !live {
                    break;
                }
                if until_refresh == 0 {
                    refresh!();
                    until_refresh = REFRESH;
                }
                until_refresh -= 1;
                draw!(c, v, 0);
            }
        }
        refresh!();
        *rng = r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random state: scenes of the given lengths over `v` objects.
    fn state(k: usize, v: usize, lens: &[usize], seed: u64) -> (Vec<u32>, Vec<u32>, Vec<usize>) {
        let mut rng = Rng::new(seed);
        let (mut objects, mut z, mut starts) = (vec![], vec![], vec![0]);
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

    #[test]
    fn the_split_halves_the_tokens() {
        assert_eq!(split(&[0]), 0);
        assert_eq!(split(&[0, 0, 0]), 0);
        assert_eq!(split(&[0, 10]), 1);
        assert_eq!(split(&[0, 5, 10]), 1);
        assert_eq!(split(&[0, 1, 2, 3, 100]), 4);
        assert_eq!(split(&[0, 90, 91, 100]), 1);
    }

    #[test]
    fn the_kernel_and_the_plain_sweep_agree_bit_for_bit() {
        // Empty scenes first, inside and last; one stream much longer than
        // the other; few objects, so both streams hit the same nw rows.
        let lens = [0, 25, 1, 0, 0, 40, 3, 2, 60, 0, 17, 1, 33, 0, 90, 2];
        let ks = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 20, 24, 25, 29, 32, 33, 40];
        for (seed, k) in ks.into_iter().enumerate() {
            for v in [3, 40] {
                let (objects, z0, starts) = state(k, v, &lens, seed as u64 + 7);
                let pr = Priors { alpha: 0.9, beta: 0.01, vbeta: 0.01 * v as f32 };
                // `None`: the plain sweep; `Some(wide)`: the register
                // kernel, 256-bit or SSE2; both run where the CPU has them.
                let run = |path: Option<bool>| {
                    let mut z = z0.clone();
                    let [mut nd, mut nw, mut nk] = counts(k, v, &objects, &z, &starts);
                    let mut rng = Rng::new(11);
                    // Three calls of one sweep, then one of two.
                    for n in [1, 1, 1, 2] {
                        let c = Counts { k, nd: &mut nd, nw: &mut nw, nk: &mut nk };
                        let t = Tokens { objects: &objects, z: &mut z, starts: &starts };
                        match path {
                            None => {
                                for _ in 0..n {
                                    let c = Counts {
                                        k,
                                        nd: &mut *c.nd,
                                        nw: &mut *c.nw,
                                        nk: &mut *c.nk,
                                    };
                                    let t = Tokens {
                                        objects: t.objects,
                                        z: &mut *t.z,
                                        starts: t.starts,
                                    };
                                    sweep_scalar(&mut rng, pr, c, t, 0);
                                }
                            }
                            #[cfg(target_arch = "x86_64")]
                            Some(wide) if k <= 32 => simd::sweeps(wide, n, &mut rng, pr, c, t, 0),
                            Some(_) => sweeps(n, &mut rng, pr, c, t, 0),
                        }
                    }
                    (z, nd, nw, nk, rng)
                };
                let want = run(None);
                if k > 1 {
                    assert_ne!(want.0, z0, "k = {k}: nothing moved");
                }
                assert_eq!(
                    counts(k, v, &objects, &want.0, &starts),
                    [want.1.clone(), want.2.clone(), want.3.clone()],
                    "k = {k}: the counts left the assignments"
                );
                let mut paths = vec![false];
                #[cfg(target_arch = "x86_64")]
                if crate::gibbs::simd::has_avx2() {
                    paths.push(true);
                }
                for wide in paths {
                    assert!(run(Some(wide)) == want, "k = {k}, v = {v}, wide {wide}");
                }
            }
        }
    }
}
