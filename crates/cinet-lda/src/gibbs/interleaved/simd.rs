//! The register kernel of the interleaved sampler (x86_64 with AVX2, K <=
//! 32): stream A in the low 128-bit half of each 256-bit register, stream B
//! in the high half. Its draws are [`super::sweep_scalar`]'s, bit for bit.

use super::super::{Counts, Priors, Tokens};
use super::{split, Cursor, Plain, REFRESH};
use crate::rng::Rng;
use std::arch::x86_64::*;

/// -1 at index 32, 0 elsewhere: four lanes from `32 - c + 4 b` are
/// block b of the one-hot mask of context c (c < 32, b < 8).
static ONE_HOT: [i32; 64] = {
    let mut t = [0i32; 64];
    t[32] = -1;
    t
};

/// Scenes shorter than this on average (SUN RGB-D's are 8.4 long, the
/// synthetic benchmark's 100) run the kernel that keeps the two scene
/// rows apart (`SPLIT`); the same draws either way. For nd in rows of K
/// (with nd in whole blocks, `super::sweeps_laid_out` takes the other).
const SPLIT_BELOW: usize = 24;

/// `n` sweeps on a padded copy of nw (rows of whole blocks), nd as it is
/// (a padded copy of it too gained nothing on SUN RGB-D at K = 25, where
/// its copies cost about what it saved).
pub(super) fn sweeps(n: usize, rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    sweeps_split(short_scenes(&t), false, n, rng, pr, c, t, first)
}

/// Whether `t`'s scenes are short enough for the `SPLIT` variant.
pub(super) fn short_scenes(t: &Tokens) -> bool {
    let scenes = t.starts.len().saturating_sub(1).max(1);
    t.objects.len() < SPLIT_BELOW * scenes
}

/// [`sweeps`] with the kernel variant given (`split`), on a padded copy of
/// nd too if `pad_nd`; the same draws either way.
#[allow(clippy::too_many_arguments)]
pub(super) fn sweeps_split(
    split: bool,
    pad_nd: bool,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    t: Tokens,
    first: usize,
) {
    let (k, kp) = (c.k, 4 * c.k.div_ceil(4));
    let mut nw = super::super::simd::pad_rows(c.nw, k, kp);
    if pad_nd {
        let mut nd = super::super::simd::pad_rows(c.nd, k, kp);
        let padded = Counts { k, nd: &mut nd, nw: &mut nw, nk: c.nk };
        sweeps_padded(split, kp, n, rng, pr, padded, t, first);
        super::super::simd::unpad_rows(&nd, kp, c.nd, k);
    } else {
        let padded = Counts { k, nd: c.nd, nw: &mut nw, nk: c.nk };
        sweeps_padded(split, k, n, rng, pr, padded, t, first);
    }
    super::super::simd::unpad_rows(&nw, kp, c.nw, k);
}

/// [`sweeps_split`] with `c.nw` already in rows of whole blocks of four
/// (padding zero, and left so) and `c.nd` in rows `nd_width` wide: K, or
/// whole blocks too (padding zero, and left so). Whole blocks spare the
/// masked load and store of each scene's last block and keep a row's last
/// store from sharing 16 bytes with the next row's first load (most
/// likely what costs: the profile's hot spots are those first loads): in
/// the partitioned sweep's cells on SUN RGB-D (K = 25, 4.2 tokens a scene
/// in a cell) 2-4% faster sweeps, one thread or two.
#[allow(clippy::too_many_arguments)]
pub(super) fn sweeps_padded(
    split: bool,
    nd_width: usize,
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
    assert!(super::super::simd::has_avx2(), "no AVX2");
    assert!(c.nw.len().is_multiple_of(4 * nb), "nw is not in whole padded rows");
    assert!(nd_width == k || nd_width == 4 * nb, "nd rows neither K nor whole blocks wide");
    assert!(c.nd.len().is_multiple_of(nd_width), "nd is not in whole rows");
    let nw = c.nw;
    for _ in 0..n {
        let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
        macro_rules! dispatch {
            ($($n:literal)*) => {
                match nb {
                    $(
                        // SAFETY: the CPU has AVX2 (asserted above).
                        $n if split => unsafe {
                            kernel::<$n, true>(rng, pr, k, nd_width, c.nd, nw, c.nk, t, first)
                        },
                        // SAFETY: as above.
                        $n => unsafe {
                            kernel::<$n, false>(rng, pr, k, nd_width, c.nd, nw, c.nk, t, first)
                        },
                    )*
                    _ => unreachable!(),
                }
            };
        }
        dispatch!(1 2 3 4 5 6 7 8);
    }
}

/// The logged new contexts `added` into the additions of `delta` (A's
/// and B's alternate).
#[inline]
fn count_added(delta: &mut [[u32; 32]; 4], added: &[u8]) {
    for (i, &c) in added.iter().enumerate() {
        let d = &mut delta[1 + 2 * (i & 1)][c as usize & 31];
        *d = d.wrapping_add(1);
    }
}

/// `cnt` plus the four arrays of changes, which are left zero.
#[target_feature(enable = "avx2")]
#[inline]
fn fold(cnt: &mut [u32; 32], delta: &mut [[u32; 32]; 4]) {
    for i in 0..4 {
        let at = |a: &[u32; 32]| {
            // SAFETY: 8 lanes of 32 (i < 4).
            unsafe { _mm256_loadu_si256(a.as_ptr().add(8 * i).cast()) }
        };
        let mut c = at(cnt);
        for d in delta.iter_mut() {
            c = _mm256_add_epi32(c, at(d));
            // SAFETY: as above.
            unsafe {
                _mm256_storeu_si256(d.as_mut_ptr().add(8 * i).cast(), _mm256_setzero_si256())
            };
        }
        // SAFETY: as above.
        unsafe { _mm256_storeu_si256(cnt.as_mut_ptr().add(8 * i).cast(), c) };
    }
}

/// Lanes below `n` (of 4): the real lanes of a row's last block.
#[target_feature(enable = "avx2")]
#[inline]
fn first_lanes(n: usize) -> __m128i {
    _mm_cmpgt_epi32(_mm_set1_epi32(n as i32), _mm_setr_epi32(0, 1, 2, 3))
}

/// Block `b` of a row (zero past its end); a last block of fewer than
/// four lanes by a masked load (a copy of a few lanes would call memcpy,
/// at every scene's end).
#[target_feature(enable = "avx2")]
#[inline]
fn load_block(row: &[u32], b: usize) -> __m128i {
    let q = &row[4 * b..];
    if q.len() >= 4 {
        let q: &[u32; 4] = q[..4].try_into().unwrap();
        // SAFETY: 4 readable lanes.
        unsafe { _mm_loadu_si128(q.as_ptr().cast()) }
    } else {
        // SAFETY: only the lanes below q.len() (< 4) are read.
        unsafe { _mm_maskload_epi32(q.as_ptr().cast(), first_lanes(q.len())) }
    }
}

/// Stores block `b` into a row (the lanes within it).
#[target_feature(enable = "avx2")]
#[inline]
fn store_block(row: &mut [u32], b: usize, v: __m128i) {
    let q = &mut row[4 * b..];
    if q.len() >= 4 {
        let q: &mut [u32; 4] = (&mut q[..4]).try_into().unwrap();
        // SAFETY: 4 writable lanes.
        unsafe { _mm_storeu_si128(q.as_mut_ptr().cast(), v) }
    } else {
        let n = q.len();
        // SAFETY: only the lanes below q.len() (< 4) are written.
        unsafe { _mm_maskstore_epi32(q.as_mut_ptr().cast(), first_lanes(n), v) }
    }
}

/// One sweep: NB blocks of four contexts (K <= 4 NB < K + 4), each in a
/// 256-bit register, stream A's in the low half and B's in the high
/// one. `nw` rows are 4 NB wide, zero past K; `nd` rows `kd` wide (K, or
/// 4 NB with zero past K); fewer than 2^24 tokens.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2,bmi1")]
fn kernel<const NB: usize, const SPLIT: bool>(
    rng: &mut Rng,
    pr: Priors,
    k: usize,
    kd: usize,
    nd: &mut [u32],
    nw: &mut [u32],
    nk: &mut [u32],
    t: Tokens,
    first: usize,
) {
    use std::array::from_fn;
    debug_assert!(k <= 4 * NB && k + 4 > 4 * NB);
    // Context of each lane, the same in both halves.
    let lanes = |b: usize| {
        let i = 4 * b as i32;
        _mm256_setr_epi32(i, i + 1, i + 2, i + 3, i, i + 1, i + 2, i + 3)
    };
    // alpha in real lanes, 0 in the padding, whose weights are then 0.
    let alpha: [__m256; NB] = from_fn(|b| {
        let real = _mm256_cmpgt_epi32(_mm256_set1_epi32(k as i32), lanes(b));
        _mm256_and_ps(_mm256_set1_ps(pr.alpha), _mm256_castsi256_ps(real))
    });
    // NaN from lane K-1 up (OR-ed into u, `cdf <= u` is false there: the
    // draw is at most K - 1), and from lane K up for the compare one lane
    // to the left; only the last block has such lanes.
    let last = lanes(NB - 1);
    let uncounted = _mm256_castsi256_ps(_mm256_cmpgt_epi32(last, _mm256_set1_epi32(k as i32 - 2)));
    let uncounted_left =
        _mm256_castsi256_ps(_mm256_cmpgt_epi32(last, _mm256_set1_epi32(k as i32 - 1)));
    let beta = _mm256_set1_ps(pr.beta);
    let vbeta = _mm256_set1_ps(pr.vbeta);
    let one = _mm256_set1_ps(1.0);
    let zero = _mm256_setzero_ps();
    let zi = _mm256_setzero_si256();
    let mut r = rng.clone();

    // The token slices out of `t`, so the loop keeps them in registers.
    let Tokens { objects, z, starts } = t;
    // The scene bounds index the tokens unchecked below.
    assert!(starts.windows(2).all(|w| w[0] <= w[1]), "scene bounds out of order");
    let n_tok = starts.last().copied().unwrap_or(0);
    assert!(n_tok <= z.len() && n_tok <= objects.len(), "scene bounds past the tokens");
    let rows: &mut [[[u32; 4]; NB]] = nw.as_chunks_mut::<4>().0.as_chunks_mut::<NB>().0;
    // n_k as of the last refresh, and its changes since in four arrays
    // (each stream's removals and additions): one array would chain every
    // draw's read-modify-write of a few counters through memory.
    let mut cnt = [0u32; 32];
    cnt[..k].copy_from_slice(nk);
    let mut delta = [[0u32; 32]; 4];
    // The pairs' new contexts since the last refresh (at most REFRESH).
    let mut added = [0u8; REFRESH];
    let mut n_added = 0usize;
    let mut inv = [zero; NB];
    let mut invm = [zero; NB];
    let mut until_refresh = 0usize;
    let h = split(starts);
    let (mut a, mut b) = (Cursor::new(0, h), Cursor::new(h, starts.len() - 1));
    // The two scenes' rows, A's in the low halves, B's in the high ones,
    // from their first draw to their end; `la`, `lb`: whether loaded.
    // With SPLIT each half apart, joined for a pair: a 128-bit write into
    // a spilled 256-bit register at a scene's end would stall the next
    // pair's load of it, which costs where scenes are short; the join
    // costs an instruction a block where they are long.
    let mut ndv = [[_mm_setzero_si128(); NB]; 2];
    let mut ndj = [zi; NB];
    let (mut la, mut lb) = (false, false);

    // The scene of `$cur` back into nd from half `$half`.
    macro_rules! store_half {
        ($cur:ident, $half:literal) => {{
            let d = first + $cur.scene;
            let row_d = &mut nd[d * kd..][..kd];
            for i in 0..NB {
                let v = if SPLIT {
                    ndv[$half][i]
                } else if $half == 0 {
                    _mm256_castsi256_si128(ndj[i])
                } else {
                    _mm256_extracti128_si256::<1>(ndj[i])
                };
                store_block(row_d, i, v);
            }
        }};
    }
    // The scene of `$cur` from nd into half `$half`.
    macro_rules! load_half {
        ($cur:ident, $half:literal) => {{
            let d = first + $cur.scene;
            let row_d = &nd[d * kd..][..kd];
            for i in 0..NB {
                let v = load_block(row_d, i);
                if SPLIT {
                    ndv[$half][i] = v;
                } else if $half == 0 {
                    ndj[i] = _mm256_inserti128_si256::<0>(ndj[i], v);
                } else {
                    ndj[i] = _mm256_inserti128_si256::<1>(ndj[i], v);
                }
            }
        }};
    }
    // A stream at its scene's end: the row back, the next scene's in;
    // false if it has none left.
    macro_rules! next_scene {
        ($cur:ident, $loaded:ident, $half:literal) => {{
            if $loaded {
                store_half!($cur, $half);
                $loaded = false;
            }
            let more = $cur.advance(starts);
            if more {
                load_half!($cur, $half);
                $loaded = true;
            }
            more
        }};
    }

    loop {
        if a.j == a.hi && !next_scene!(a, la, 0) {
            break;
        }
        if b.j == b.hi && !next_scene!(b, lb, 1) {
            break;
        }
        if until_refresh == 0 {
            // n_k exact again (in registers: as a loop, LLVM calls
            // memset), and its inverses in both halves.
            count_added(&mut delta, &added[..n_added]);
            n_added = 0;
            fold(&mut cnt, &mut delta);
            for i in 0..NB {
                // SAFETY: 4 lanes of 32 (i < 8).
                let c = unsafe { _mm_loadu_si128(cnt.as_ptr().add(4 * i).cast()) };
                let c = _mm256_broadcastsi128_si256(c);
                // n - 1 where n > 0 (saturating, as the plain code).
                let m = _mm256_add_epi32(c, _mm256_cmpgt_epi32(c, zi));
                inv[i] = _mm256_div_ps(one, _mm256_add_ps(_mm256_cvtepi32_ps(c), vbeta));
                invm[i] = _mm256_div_ps(one, _mm256_add_ps(_mm256_cvtepi32_ps(m), vbeta));
            }
            until_refresh = REFRESH;
        }
        until_refresh -= 2;

        let (ja, jb) = (a.j, b.j);
        a.j += 1;
        b.j += 1;
        // SAFETY: j < hi <= the tokens (checked above).
        let (oa, wa, ob, wb) = unsafe {
            (
                *z.get_unchecked(ja) as usize & 31,
                *objects.get_unchecked(ja) as usize,
                *z.get_unchecked(jb) as usize & 31,
                *objects.get_unchecked(jb) as usize,
            )
        };
        // (Contexts are below K <= 32; the masks only spare checks.)
        // SAFETY: 32 - o + 32 <= 64 entries.
        let (ha, hb) = unsafe { (ONE_HOT.as_ptr().add(32 - oa), ONE_HOT.as_ptr().add(32 - ob)) };
        let pa: *mut [u32; 4] = rows[wa].as_mut_ptr();
        let pb: *mut [u32; 4] = rows[wb].as_mut_ptr();
        // SAFETY: 16 readable bytes at each (4 i + 4 <= 32 entries from ha, hb).
        let eo: [__m256i; NB] =
            from_fn(|i| unsafe { _mm256_loadu2_m128i(hb.add(4 * i).cast(), ha.add(4 * i).cast()) });
        let nd0: [__m256i; NB] = from_fn(|i| {
            let n = if SPLIT { _mm256_set_m128i(ndv[1][i], ndv[0][i]) } else { ndj[i] };
            _mm256_add_epi32(n, eo[i])
        });
        // SAFETY: blocks i < NB of two rows of NB blocks.
        let row0: [__m256i; NB] = from_fn(|i| unsafe {
            _mm256_add_epi32(_mm256_loadu2_m128i(pb.add(i).cast(), pa.add(i).cast()), eo[i])
        });
        let local: [__m256; NB] = from_fn(|i| {
            let iv = _mm256_blendv_ps(inv[i], invm[i], _mm256_castsi256_ps(eo[i]));
            let x = _mm256_add_ps(_mm256_cvtepi32_ps(nd0[i]), alpha[i]);
            let y = _mm256_add_ps(_mm256_cvtepi32_ps(row0[i]), beta);
            let x = _mm256_mul_ps(_mm256_mul_ps(x, y), iv);
            // The blocked scan of `block_prefix`, in each half: odd
            // lanes add their left neighbour, the upper pair lane 1.
            let s = _mm256_add_ps(
                x,
                _mm256_castsi256_ps(_mm256_slli_epi64::<32>(_mm256_castps_si256(x))),
            );
            _mm256_add_ps(s, _mm256_shuffle_ps::<0x50>(zero, s))
        });
        // The carries, block by block, each half its own.
        let tot: [__m256; NB] = from_fn(|i| _mm256_permute_ps::<0xFF>(local[i]));
        let mut carry = [zero; NB];
        for i in 1..NB {
            carry[i] = if i == 1 { tot[0] } else { _mm256_add_ps(carry[i - 1], tot[i - 1]) };
        }
        let total = if NB == 1 { tot[0] } else { _mm256_add_ps(carry[NB - 1], tot[NB - 1]) };
        let (ua, ub) = super::two_uniforms(&mut r);
        let uni = _mm256_set_m128(_mm_set1_ps(ub), _mm_set1_ps(ua));
        let u = _mm256_mul_ps(uni, total);
        let u_last = _mm256_mul_ps(_mm256_or_ps(uni, uncounted), total);
        let u_left = _mm256_mul_ps(_mm256_or_ps(uni, uncounted_left), total);
        // The cumulative weights never decrease, so the draw is the
        // first lane above u whose left neighbour is not: one-hot from
        // two compares, the left neighbour's cumulative weight being
        // the carry plus the local sum one lane over (0 left of lane 0,
        // always at or below u).
        let e: [__m256i; NB] = from_fn(|i| {
            let (uh, ul) = if i + 1 == NB { (u_last, u_left) } else { (u, u) };
            let cdf = if i == 0 { local[0] } else { _mm256_add_ps(local[i], carry[i]) };
            let le = _mm256_cmp_ps::<_CMP_LE_OQ>(cdf, uh);
            let shifted =
                _mm256_castsi256_ps(_mm256_slli_si256::<4>(_mm256_castps_si256(local[i])));
            let left = if i == 0 { shifted } else { _mm256_add_ps(shifted, carry[i]) };
            _mm256_castps_si256(_mm256_andnot_ps(le, _mm256_cmp_ps::<_CMP_LE_OQ>(left, ul)))
        });
        // Eight bits a block: A's four, then B's.
        let mut bits = 0u64;
        for (i, x) in e.iter().enumerate() {
            bits |= (_mm256_movemask_ps(_mm256_castsi256_ps(*x)) as u64) << (8 * i);
        }
        let ta = (bits & 0x0F0F_0F0F_0F0F_0F0F).trailing_zeros() as usize;
        let tb = (bits & 0xF0F0_F0F0_F0F0_F0F0).trailing_zeros() as usize;
        // Bit 8 i + l is context 4 i + l (`& 31` only spares a check).
        let na = (ta - 4 * (ta >> 3)) & 31;
        let nb = (tb - 4 * (tb >> 3) - 4) & 31;
        debug_assert!(bits == (1 << (na / 4 * 8 + na % 4)) | (1 << (nb / 4 * 8 + nb % 4 + 4)));
        // SAFETY: blocks i < NB of the two rows, as loaded.
        unsafe {
            if wa != wb {
                for i in 0..NB {
                    let v = _mm256_sub_epi32(row0[i], e[i]);
                    _mm_storeu_si128(pa.add(i).cast(), _mm256_castsi256_si128(v));
                    _mm_storeu_si128(pb.add(i).cast(), _mm256_extracti128_si256::<1>(v));
                }
            } else {
                // One object, one row: A's move plus B's.
                for i in 0..NB {
                    let v = _mm256_sub_epi32(row0[i], e[i]);
                    let db = _mm256_extracti128_si256::<1>(_mm256_sub_epi32(eo[i], e[i]));
                    _mm_storeu_si128(
                        pa.add(i).cast(),
                        _mm_add_epi32(_mm256_castsi256_si128(v), db),
                    );
                }
            }
        }
        for i in 0..NB {
            let n = _mm256_sub_epi32(nd0[i], e[i]);
            if SPLIT {
                ndv[0][i] = _mm256_castsi256_si128(n);
                ndv[1][i] = _mm256_extracti128_si256::<1>(n);
            } else {
                ndj[i] = n;
            }
        }
        // The removals now (their counters are known early); the
        // additions logged and counted at the refresh: a count bumped
        // at an address known only at the draw's end holds up the
        // loads after it.
        delta[0][oa] = delta[0][oa].wrapping_sub(1);
        delta[2][ob] = delta[2][ob].wrapping_sub(1);
        added[n_added & 31] = na as u8;
        added[(n_added + 1) & 31] = nb as u8;
        n_added += 2;
        // SAFETY: as above.
        unsafe {
            *z.get_unchecked_mut(ja) = na as u32;
            *z.get_unchecked_mut(jb) = nb as u32;
        }
    }
    // The rows in registers back; n_k exact; the rest draw by draw.
    if la {
        store_half!(a, 0);
    }
    if lb {
        store_half!(b, 1);
    }
    count_added(&mut delta, &added[..n_added]);
    fold(&mut cnt, &mut delta);
    nk.copy_from_slice(&cnt[..k]);
    let lanes_of = |v: &[__m256; NB]| {
        let mut out = vec![0.0f32; 4 * NB];
        for (i, x) in v.iter().enumerate() {
            // SAFETY: 4 writable lanes at 4 i.
            unsafe { _mm_storeu_ps(out.as_mut_ptr().add(4 * i), _mm256_castps256_ps128(*x)) };
        }
        out.truncate(k);
        out
    };
    let (inv, invm) = (lanes_of(&inv), lanes_of(&invm));
    let mut t = Tokens { objects, z, starts };
    let mut p = Plain {
        pr,
        k,
        kp: 4 * NB,
        kd,
        nd,
        nw: rows.as_flattened_mut().as_flattened_mut(),
        nk,
        inv,
        invm,
        until_refresh,
    };
    p.finish(&mut r, &mut t, &mut a, first);
    p.finish(&mut r, &mut t, &mut b, first);
    *rng = r;
}
