//! The interleaved sampler ([`crate::Sampler::Interleaved`]): two scenes in
//! flight, so the CPU runs two chains of dependent draws at once instead of
//! one. Opt-in: it is not the chain of the exact sampler, whose draws every
//! committed result was made with.
//!
//! What differs from the exact step: the scenes are cut into two streams of
//! about equal tokens (scenes `0..h` and `h..D`), and a sweep draws a pair at
//! a time, the next token of each stream (each stream going through its
//! scenes in order; once one has run out, the other finishes alone, draw by
//! draw as the exact step). Both draws of a pair are computed from the
//! counts as they stood before the pair, then both are counted: n_dk is
//! exact (a scene is in one stream), n_wk too unless both tokens are the
//! same object, when the second does not see the first's move (counts stay
//! exact either way); and n_k is stale: the weights use 1 / (n_k + V beta)
//! as it stood at the last refresh, every [`REFRESH`] draws, with the
//! token's own count removed (1 / (n_k - 1 + V beta) in its old context).
//! n_k is in the thousands where this matters and a few dozen draws move it
//! by a few counts, so the conditional barely changes; the recovery tests
//! and the benchmark check that it does not show.
//!
//! Why: the register kernel holds stream A in the low 128-bit half of each
//! 256-bit register and stream B in the high half, four contexts a block as
//! the exact kernel, so every step of a draw, the blocked scan and the carries
//! between blocks included, does both draws in one instruction; and a draw
//! is computed straight from the counts (no weights computed twice, as the
//! exact kernel does), the two chains of the pair hiding each other's wait.
//!
//! The arithmetic, defined by [`sweep_scalar`]: weight_k = ((n_dk + alpha) *
//! (n_wk + beta)) * inv_k, then [`super::block_prefix`], u = uniform *
//! total (a pair's two uniforms from one 64-bit number, `two_uniforms`),
//! and the draw counted as in the exact step. The register kernel does the same operations lane by lane, so the
//! two agree bit for bit (tested), and a seed gives the same chain on every
//! machine.

use super::{block_prefix, count_below, Counts, Layout, Path, Priors, Tokens};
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

    /// Moves on to the next scene with tokens if this one is done; false if
    /// none is left.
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

/// A pair's two uniforms in [0, 1), 24 bits each, from one 64-bit number:
/// its top 24 bits for stream A, the next 24 for B (xoshiro256++'s bits are
/// all of one quality).
#[inline(always)]
fn two_uniforms(rng: &mut Rng) -> (f32, f32) {
    let x = rng.next_u64();
    let scale = 1.0 / (1u32 << 24) as f32;
    ((x >> 40) as f32 * scale, ((x >> 16) & 0xFF_FFFF) as f32 * scale)
}

/// `n` interleaved sweeps: the register kernel where the CPU has AVX2 (and
/// K <= 32), else [`sweep_scalar`]; the same draws either way.
pub(crate) fn sweeps(n: usize, rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    #[cfg(target_arch = "x86_64")]
    if c.k <= 32 && super::simd::fits(c.nk) && super::simd::has_avx2() {
        return simd::sweeps(n, rng, pr, c, t, first);
    }
    sweeps_scalar(n, rng, pr, c, t, first)
}

/// `n` of [`sweep_scalar`].
fn sweeps_scalar(n: usize, rng: &mut Rng, pr: Priors, c: Counts, t: Tokens, first: usize) {
    for _ in 0..n {
        let c = Counts { k: c.k, nd: &mut *c.nd, nw: &mut *c.nw, nk: &mut *c.nk };
        let t = Tokens { objects: t.objects, z: &mut *t.z, starts: t.starts };
        sweep_scalar(rng, pr, c, t, first);
    }
}

/// The rows of nw [`sweeps_laid_out`] reads for `k` contexts and `tokens`
/// tokens: the register kernel's whole blocks of four where it runs, else
/// unpadded.
pub(crate) fn layout(k: usize, tokens: usize) -> Layout {
    #[cfg(target_arch = "x86_64")]
    if k <= 32 && tokens < 1 << 24 && super::simd::has_avx2() {
        return Layout { path: Path::Avx2, width: 4 * k.div_ceil(4) };
    }
    let _ = tokens;
    Layout { path: Path::Scalar, width: k }
}

/// `n` sweeps with `c.nw` in the rows of `layout` (from [`layout`]) and
/// `c.nd` in rows `nd_width` wide (K, or `layout`'s width): the draws of
/// [`sweeps`].
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweeps_laid_out(
    layout: Layout,
    nd_width: usize,
    n: usize,
    rng: &mut Rng,
    pr: Priors,
    c: Counts,
    t: Tokens,
    first: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if layout.path != Path::Scalar {
        // With nd in whole blocks the joined variant however short the
        // scenes: the split one was about 2% slower there, in the
        // partitioned sweep's cells on SUN RGB-D (K = 25; measured, the
        // cause not pinned down).
        let split = nd_width != layout.width && simd::short_scenes(&t);
        return simd::sweeps_padded(split, nd_width, n, rng, pr, c, t, first);
    }
    let _ = layout;
    assert_eq!(nd_width, c.k, "the plain sweep reads nd in rows of K");
    sweeps_scalar(n, rng, pr, c, t, first)
}

/// The plain state of a sweep: the counts (nw in rows `kp` wide and nd in
/// rows `kd` wide, the first K lanes real, so the kernel's padded rows
/// serve too), the stale inverses and the draws to the next refresh.
struct Plain<'a> {
    pr: Priors,
    k: usize,
    kp: usize,
    kd: usize,
    nd: &'a mut [u32],
    nw: &'a mut [u32],
    nk: &'a mut [u32],
    inv: Vec<f32>,
    invm: Vec<f32>,
    until_refresh: usize,
}

impl Plain<'_> {
    /// 1 / (n_k + V beta) and 1 / (n_k - 1 + V beta) afresh, if due.
    fn tick(&mut self, draws: usize) {
        if self.until_refresh == 0 {
            for ((i, im), &n) in self.inv.iter_mut().zip(&mut self.invm).zip(&*self.nk) {
                *i = 1.0 / (n as f32 + self.pr.vbeta);
                *im = 1.0 / (n.saturating_sub(1) as f32 + self.pr.vbeta);
            }
            self.until_refresh = REFRESH;
        }
        self.until_refresh -= draws;
    }

    /// The cumulative weights of token `j` of scene `d` (its own count
    /// removed) into `cdf`; returns the total.
    fn weights(&self, t: &Tokens, d: usize, j: usize, cdf: &mut [f32]) -> f32 {
        let (k, pr) = (self.k, self.pr);
        let old = t.z[j] as usize;
        let w = t.objects[j] as usize;
        let nd = &self.nd[d * self.kd..][..k];
        let nw = &self.nw[w * self.kp..][..k];
        for (i, cd) in cdf.iter_mut().enumerate() {
            let own = (i == old) as u32;
            let v = if i == old { self.invm[i] } else { self.inv[i] };
            *cd = (((nd[i] - own) as f32 + pr.alpha) * ((nw[i] - own) as f32 + pr.beta)) * v;
        }
        block_prefix(cdf)
    }

    /// Moves token `j` of scene `d` to context `new`.
    fn count(&mut self, t: &mut Tokens, d: usize, j: usize, new: usize) {
        let (old, w) = (t.z[j] as usize, t.objects[j] as usize);
        self.nd[d * self.kd + old] -= 1;
        self.nd[d * self.kd + new] += 1;
        self.nw[w * self.kp + old] -= 1;
        self.nw[w * self.kp + new] += 1;
        self.nk[old] -= 1;
        self.nk[new] += 1;
        t.z[j] = new as u32;
    }

    /// The rest of one stream, draw by draw, each seeing every earlier one.
    fn finish(&mut self, rng: &mut Rng, t: &mut Tokens, cur: &mut Cursor, first: usize) {
        let mut cdf = vec![0.0f32; self.k];
        while cur.advance(t.starts) {
            self.tick(1);
            let (d, j) = (first + cur.scene, cur.j);
            cur.j += 1;
            let total = self.weights(t, d, j, &mut cdf);
            let new = count_below(&cdf, rng.uniform_f32() * total);
            self.count(t, d, j, new);
        }
    }
}

/// One interleaved sweep, plainly: the definition the register kernel
/// follows. Any K.
pub(crate) fn sweep_scalar(rng: &mut Rng, pr: Priors, c: Counts, mut t: Tokens, first: usize) {
    let k = c.k;
    let h = split(t.starts);
    let (mut a, mut b) = (Cursor::new(0, h), Cursor::new(h, t.starts.len() - 1));
    let mut p = Plain {
        pr,
        k,
        kp: k,
        kd: k,
        nd: c.nd,
        nw: c.nw,
        nk: c.nk,
        inv: vec![0.0; k],
        invm: vec![0.0; k],
        until_refresh: 0,
    };
    let (mut ca, mut cb) = (vec![0.0f32; k], vec![0.0f32; k]);
    while a.advance(t.starts) && b.advance(t.starts) {
        p.tick(2);
        let (da, ja, db, jb) = (first + a.scene, a.j, first + b.scene, b.j);
        a.j += 1;
        b.j += 1;
        // Both from the counts before the pair.
        let ta = p.weights(&t, da, ja, &mut ca);
        let tb = p.weights(&t, db, jb, &mut cb);
        let (ua, ub) = two_uniforms(rng);
        let na = count_below(&ca, ua * ta);
        let nb = count_below(&cb, ub * tb);
        p.count(&mut t, da, ja, na);
        p.count(&mut t, db, jb, nb);
    }
    p.finish(rng, &mut t, &mut a, first);
    p.finish(rng, &mut t, &mut b, first);
}

/// The register kernel (x86_64 with AVX2, K <= 32).
#[cfg(target_arch = "x86_64")]
mod simd;

#[cfg(test)]
mod tests {
    use super::super::test_state::{counts, state};
    use super::*;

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
                // The plain sweep, or `sweeps` (the register kernel where
                // the CPU has AVX2 and K <= 32), or the kernel's variants:
                // (split, nd padded).
                let run = |plain: bool, split: Option<(bool, bool)>| {
                    let mut z = z0.clone();
                    let [mut nd, mut nw, mut nk] = counts(k, v, &objects, &z, &starts);
                    let mut rng = Rng::new(11);
                    // Three calls of one sweep, then one of two.
                    for n in [1, 1, 1, 2] {
                        if plain {
                            for _ in 0..n {
                                let c = Counts { k, nd: &mut nd, nw: &mut nw, nk: &mut nk };
                                let t = Tokens { objects: &objects, z: &mut z, starts: &starts };
                                sweep_scalar(&mut rng, pr, c, t, 0);
                            }
                        } else {
                            let c = Counts { k, nd: &mut nd, nw: &mut nw, nk: &mut nk };
                            let t = Tokens { objects: &objects, z: &mut z, starts: &starts };
                            match split {
                                #[cfg(target_arch = "x86_64")]
                                Some((split, pad)) if k <= 32 && crate::gibbs::simd::has_avx2() => {
                                    simd::sweeps_split(split, pad, n, &mut rng, pr, c, t, 0)
                                }
                                _ => sweeps(n, &mut rng, pr, c, t, 0),
                            }
                        }
                    }
                    (z, nd, nw, nk, rng)
                };
                let want = run(true, None);
                if k > 1 {
                    assert_ne!(want.0, z0, "k = {k}: nothing moved");
                }
                assert_eq!(
                    counts(k, v, &objects, &want.0, &starts),
                    [want.1.clone(), want.2.clone(), want.3.clone()],
                    "k = {k}: the counts left the assignments"
                );
                // The dispatch, and every kernel variant.
                let variants = [(false, false), (true, false), (false, true), (true, true)];
                for split in [None].into_iter().chain(variants.map(Some)) {
                    assert!(run(false, split) == want, "k = {k}, v = {v}, split {split:?}");
                }
            }
        }
    }
}
