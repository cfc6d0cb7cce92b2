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
//!
//! [`partition`] runs the same step on threads, scenes and objects cut into
//! groups so that the cells sampled at once share neither (Yan et al.
//! 2009): another chain, the same at any thread count. [`interleaved`] is the
//! opt-in one-thread sampler with two scenes in flight
//! ([`crate::Sampler::Interleaved`]): another chain too, with its own plain
//! definition that its register kernel matches bit for bit.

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
        return fastest_register_path();
    }
    let _ = (c, t, n);
    Path::Scalar
}

/// The register kernel of the widest instruction set this machine has.
#[cfg(target_arch = "x86_64")]
fn fastest_register_path() -> Path {
    if simd::has_avx512() {
        Path::Avx512
    } else if simd::has_avx2() {
        Path::Avx2
    } else {
        Path::Sse2
    }
}

impl Path {
    /// The register kernel's instruction set; `None` for the scalar kernel.
    #[cfg(target_arch = "x86_64")]
    fn isa(self) -> Option<simd::Isa> {
        match self {
            Path::Scalar => None,
            Path::Sse2 => Some(simd::Isa::Sse2),
            Path::Avx2 => Some(simd::Isa::Avx2),
            Path::Avx512 => Some(simd::Isa::Avx512),
        }
    }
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
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = path.isa() {
        return simd::sweep(isa, n, rng, pr, c, t, first);
    }
    let _ = path;
    for _ in 0..n {
        let c = Counts { k: c.k, nd: &mut *c.nd, nw: &mut *c.nw, nk: &mut *c.nk };
        let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
        sweep_scalar(rng, pr, c, t, first)
    }
}

/// A kernel chosen for a whole run, and the layout of nw it reads: rows of
/// `width` counts, the first K real and the rest zero. The scalar kernel's
/// rows are unpadded; the register kernels' are whole blocks.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    path: Path,
    /// The row width of nw.
    pub width: usize,
}

/// The fastest kernel for `k` contexts and `tokens` tokens in all, without
/// [`best_path`]'s question of whether padding pays: the caller keeps nw
/// padded for the whole run.
pub(crate) fn layout(k: usize, tokens: usize) -> Layout {
    #[cfg(target_arch = "x86_64")]
    if k <= 4 * simd::MAX_BLOCKS && tokens < 1 << 24 {
        let path = fastest_register_path();
        let isa = path.isa().expect("a register kernel");
        return Layout { path, width: simd::row_width(isa, k) };
    }
    let _ = tokens;
    Layout { path: Path::Scalar, width: k }
}

/// `n` sweeps with `c.nw` in `layout`'s rows: the same draws as
/// [`sweeps_fast`] on the unpadded counts.
pub(crate) fn sweeps_laid_out(
    layout: Layout,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    t: Tokens,
    first: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = layout.path.isa() {
        return simd::sweep_padded(isa, n, rng, pr, c, t, first);
    }
    sweeps_with(Path::Scalar, n, rng, pr, c, t, first)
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

/// The partitioned sweep for threads (`partition.rs`).
pub(crate) mod partition;

/// The interleaved sampler, two scenes in flight (`interleaved.rs`).
pub(crate) mod interleaved;

/// The vector kernels (`simd.rs`).
#[cfg(target_arch = "x86_64")]
mod simd;

/// What the samplers' tests share: a random state and its counts.
#[cfg(test)]
pub(crate) mod test_state {
    use crate::rng::Rng;

    /// A small random state: scenes of the given lengths over `v` objects,
    /// random assignments; (objects, z, starts).
    pub(crate) fn state(
        k: usize,
        v: usize,
        lens: &[usize],
        seed: u64,
    ) -> (Vec<u32>, Vec<u32>, Vec<usize>) {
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

    /// n_dk, n_wk and n_k of a state.
    pub(crate) fn counts(
        k: usize,
        v: usize,
        objects: &[u32],
        z: &[u32],
        starts: &[usize],
    ) -> [Vec<u32>; 3] {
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
}

#[cfg(test)]
mod tests {
    use super::test_state::{counts, state};
    use super::*;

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
